//! Causal conflicts in several shapes, each with its golden diagnostic. The code, the
//! place and the chain in each golden were checked by hand against the graph.

use expect_test::{Expect, expect};

use super::assign_with_report;
use super::test_graph::TestGraph;
use crate::graph::ElementKind::*;

fn check(t: &TestGraph, expected: Expect) {
    let outcome = assign_with_report(&t.graph);
    assert!(
        outcome.assignment.is_none(),
        "a conflict leaves no assignment"
    );
    expected.assert_eq(&t.render(&outcome.diagnostics));
}

// `road` fixes hub's flow directly; so does `wheel_speed`: C001 at the second bond.
#[test]
fn two_flow_sources_on_one_1_junction() {
    let mut t = TestGraph::new("c");
    let (road, hub, wheel_speed, spring) = (
        t.add(Sf, "road"),
        t.add(One, "hub"),
        t.add(Sf, "wheel_speed"),
        t.add(C, "spring"),
    );
    t.bond(road, hub);
    t.bond(wheel_speed, hub);
    t.bond(hub, spring);
    check(
        &t,
        expect![[r#"
            Error C001: causal conflict: two elements fix the flow of 1-junction `hub`
              at bond wheel_speed -> hub: fixes the flow of 1-junction `hub` a second time
              also bond road -> hub: causality fixed by `road` (Sf)
              note: `road` (Sf) fixes the flow of 1-junction `hub`
              note: `wheel_speed` (Sf) also tries to fix it
              hint: make one of them an effort source, or put a compliance (C) between them on a 0-junction
        "#]],
    );
}

// Se a → 0 j1 → TF t → 0 j2 ← Se b: a's effort reaches the TF through j1, b's through
// j2, so effort enters the TF on both ports (a TF passes effort through): C003, with
// both chains.
#[test]
fn two_effort_sources_meet_through_a_transformer() {
    let mut t = TestGraph::new("c");
    let (a, j1, tf, j2, b) = (
        t.add(Se, "a"),
        t.add(Zero, "j1"),
        t.add(TF, "t"),
        t.add(Zero, "j2"),
        t.add(Se, "b"),
    );
    let c = t.add(C, "c");
    t.bond(a, j1);
    t.bond(j1, tf);
    t.bond(tf, j2);
    t.bond(b, j2);
    t.bond(j2, c);
    check(
        &t,
        expect![[r#"
            Error C003: causal conflict at `t` (TF): a transformer passes effort straight through, but both of its ports are fixed from outside
              at bond t -> j2: port 2's causality clashes with port 1's
              also bond j1 -> t: passed on by 0-junction `j1`
              also bond a -> j1: causality fixed by `a` (Se)
              also bond b -> j2: causality fixed by `b` (Se)
              note: port 1 gets its causality from `a` (Se) through 0-junction `j1`
              note: port 2 gets its causality from `b` (Se) through 0-junction `j2`
              hint: put a storage element (I on a 1-junction, C on a 0-junction) on one side to decouple them
        "#]],
    );
}

// Se a → GY g → 1 k ← Sf b: a GY receiving effort on port 1 receives it on port 2, so
// k gives effort to g, and that bond fixes k's flow; b fixes it too.
#[test]
fn an_effort_source_through_a_gyrator_meets_a_flow_source() {
    let mut t = TestGraph::new("c");
    let (a, g, k, b, c) = (
        t.add(Se, "a"),
        t.add(GY, "g"),
        t.add(One, "k"),
        t.add(Sf, "b"),
        t.add(C, "c"),
    );
    t.bond(a, g);
    t.bond(g, k);
    t.bond(b, k);
    t.bond(k, c);
    check(
        &t,
        expect![[r#"
            Error C001: causal conflict: two elements fix the flow of 1-junction `k`
              at bond g -> k: fixes the flow of 1-junction `k` a second time
              also bond a -> g: causality fixed by `a` (Se)
              also bond b -> k: causality fixed by `b` (Sf)
              note: `b` (Sf) fixes the flow of 1-junction `k`
              note: `a` (Se) also tries to fix it through `g` (GY)
              hint: make one of them an effort source, or put a compliance (C) between them on a 0-junction
        "#]],
    );
}

// Se a → TF t → Se b: both ports have effort imposed from outside: C003.
#[test]
fn a_transformer_between_two_effort_sources() {
    let mut t = TestGraph::new("c");
    let (a, tf, b) = (t.add(Se, "a"), t.add(TF, "t"), t.add(Se, "b"));
    t.bond(a, tf);
    t.bond(tf, b);
    check(
        &t,
        expect![[r#"
            Error C003: causal conflict at `t` (TF): a transformer passes effort straight through, but both of its ports are fixed from outside
              at bond t -> b: port 2's causality clashes with port 1's
              also bond a -> t: causality fixed by `a` (Se)
              note: port 1 gets its causality from `a` (Se)
              note: port 2 gets its causality from `b` (Se)
              hint: put a storage element (I on a 1-junction, C on a 0-junction) on one side to decouple them
        "#]],
    );
}

// Sf s → 0 j → De d: the De imposes (zero) flow like the Sf, so nothing gives j its
// effort: C002, with the detector explained.
#[test]
fn an_effort_detector_on_a_flow_source() {
    let mut t = TestGraph::new("c");
    let (s, j, d) = (t.add(Sf, "s"), t.add(Zero, "j"), t.add(De, "d"));
    t.bond(s, j);
    t.bond(j, d);
    check(
        &t,
        expect![[r#"
            Error C002: causal conflict: nothing fixes the effort of 0-junction `j`
              at element j: every bond here imposes its flow on the junction
              also bond s -> j: causality fixed by `s` (Sf)
              also bond j -> d: causality fixed by `d` (De)
              note: `s` (Sf) imposes the flow on 0-junction `j`
              note: `d` (De) imposes the flow on 0-junction `j`
              note: `d` (De) is an effort detector: it draws no flow, so the graph must give it its effort
              hint: add a compliance (C) on this 0-junction, or make one of the flow sources an effort source
        "#]],
    );
}

// Se a bonded straight to a flow detector Df d: both fix the effort: C004.
#[test]
fn an_effort_source_bonded_to_a_flow_detector() {
    let mut t = TestGraph::new("c");
    let (a, d) = (t.add(Se, "a"), t.add(Df, "d"));
    t.bond(a, d);
    check(
        &t,
        expect![[r#"
            Error C004: causal conflict: `a` (Se) and `d` (Df) both fix the effort of this bond
              at bond a -> d: effort fixed at both ends
              also element a: `a` (Se) fixes its causality
              also element d: `d` (Df) fixes the opposite
              note: `d` (Df) is a flow detector: it takes no effort, so the graph must give it its flow
              hint: connect them through a junction with a storage element (I or C) that can take the difference
        "#]],
    );
}

// Two independent conflicts in one graph are both reported, in element order.
#[test]
fn every_independent_conflict_is_reported() {
    let mut t = TestGraph::new("c");
    let (s1, j1, s2) = (t.add(Se, "s1"), t.add(Zero, "j1"), t.add(Se, "s2"));
    let (f1, j2, f2) = (t.add(Sf, "f1"), t.add(One, "j2"), t.add(Sf, "f2"));
    let (i, c) = (t.add(I, "i"), t.add(C, "c"));
    t.bond(s1, j1);
    t.bond(s2, j1);
    t.bond(j1, i);
    t.bond(f1, j2);
    t.bond(f2, j2);
    t.bond(j2, c);
    let outcome = assign_with_report(&t.graph);
    let codes: Vec<&str> = outcome.diagnostics.iter().map(|d| d.code).collect();
    assert_eq!(codes, ["C001", "C001"]);
    assert_eq!(
        outcome.diagnostics[0].message,
        "causal conflict: two elements fix the effort of 0-junction `j1`"
    );
    assert_eq!(
        outcome.diagnostics[1].message,
        "causal conflict: two elements fix the flow of 1-junction `j2`"
    );
    assert_eq!(
        outcome.report.conflicts.len(),
        4,
        "the two source bonds of each junction"
    );
}
