//! SCAP on hand-built graphs. Every expected stroke below was derived by hand (the
//! derivation is in the comment above each test); `givers` lists, bond by bond, the
//! element that imposes the effort.

use super::test_graph::TestGraph;
use super::{Outcome, assign_with_report};
use crate::graph::{BondId, ElementKind::*, Var};

/// The name of the element imposing the effort on each bond, in bond order.
fn givers(t: &TestGraph, outcome: &Outcome) -> Vec<String> {
    let assignment = outcome.assignment.as_ref().expect("no conflict");
    let g = &t.graph;
    g.bonds
        .iter()
        .enumerate()
        .map(|(index, bond)| {
            let from_imposes =
                assignment.imposes_effort(g, bond.from.element, BondId(index as u32));
            let giver = if from_imposes {
                bond.from.element
            } else {
                bond.to.element
            };
            g.elements[giver.index()].name.to_string()
        })
        .collect()
}

fn names(t: &TestGraph, ids: &[crate::graph::ElementId]) -> Vec<String> {
    ids.iter()
        .map(|id| t.graph.elements[id.index()].name.to_string())
        .collect()
}

// Se → 1 {I, C, R}: Se gives the effort; the I takes effort from the junction (it is
// the one bond fixing the common flow), so C and R both give effort: all integral.
#[test]
fn mass_spring_damper_is_all_integral() {
    let mut t = TestGraph::new("msd");
    let (src, j) = (t.add(Se, "src"), t.add(One, "j"));
    let (mass, spring, damper) = (t.add(I, "mass"), t.add(C, "spring"), t.add(R, "damper"));
    t.bond(src, j);
    t.bond(j, mass);
    t.bond(j, spring);
    t.bond(j, damper);
    let outcome = assign_with_report(&t.graph);
    assert_eq!(givers(&t, &outcome), ["src", "j", "spring", "damper"]);
    assert!(outcome.diagnostics.is_empty());
    assert!(outcome.report.derivative.is_empty());
    assert!(
        outcome.report.arbitrary.is_empty(),
        "the R is forced by propagation"
    );
}

// Two I's on one 1-junction behind an Se: the first (declaration order) takes the
// junction's effort and fixes the flow; the second must then give effort: derivative.
#[test]
fn two_inertias_on_one_junction_put_the_second_in_derivative_causality() {
    let mut t = TestGraph::new("two_i");
    let (src, j) = (t.add(Se, "src"), t.add(One, "j"));
    let (i1, i2) = (t.add(I, "i1"), t.add(I, "i2"));
    t.bond(src, j);
    t.bond(j, i1);
    t.bond(j, i2);
    let outcome = assign_with_report(&t.graph);
    assert_eq!(givers(&t, &outcome), ["src", "j", "i2"]);
    assert_eq!(names(&t, &outcome.report.derivative), ["i2"]);
}

// Se → 1a {I1} → TF → 1b {I2}: I1 fixes 1a's flow, so the TF gives effort to 1a on
// port 1; a TF passes effort through, so 1b gives effort on port 2, which makes that
// bond fix 1b's flow: I2 has to give effort (derivative).
#[test]
fn inertia_behind_a_transformer_is_derivative() {
    let mut t = TestGraph::new("tf");
    let (src, a, i1, tf) = (
        t.add(Se, "src"),
        t.add(One, "a"),
        t.add(I, "i1"),
        t.add(TF, "tf"),
    );
    let (b, i2) = (t.add(One, "b"), t.add(I, "i2"));
    t.bond(src, a);
    t.bond(a, i1);
    t.bond(a, tf);
    t.bond(tf, b);
    t.bond(b, i2);
    let outcome = assign_with_report(&t.graph);
    assert_eq!(givers(&t, &outcome), ["src", "a", "tf", "b", "i2"]);
    assert_eq!(names(&t, &outcome.report.derivative), ["i2"]);
}

// DC motor: Se → 1e {R ra, I la} → GY → 1m {I jm, R bm}. la fixes 1e's flow (the
// current), so ra and the GY give effort to 1e; a GY that imposes effort on port 1
// imposes it on port 2 too, so the GY gives effort to 1m, and jm fixes 1m's flow (the
// speed): both inertias integral, both R's forced.
#[test]
fn dc_motor_through_a_gyrator_is_all_integral() {
    let mut t = TestGraph::new("motor");
    let (v, e, ra, la) = (
        t.add(Se, "v"),
        t.add(One, "e"),
        t.add(R, "ra"),
        t.add(I, "la"),
    );
    let (gy, m, jm, bm) = (
        t.add(GY, "gy"),
        t.add(One, "m"),
        t.add(I, "jm"),
        t.add(R, "bm"),
    );
    t.bond(v, e);
    t.bond(e, ra);
    t.bond(e, la);
    t.bond(e, gy);
    t.bond(gy, m);
    t.bond(m, jm);
    t.bond(m, bm);
    let outcome = assign_with_report(&t.graph);
    assert_eq!(
        givers(&t, &outcome),
        ["v", "ra", "e", "gy", "gy", "m", "bm"]
    );
    assert!(outcome.report.derivative.is_empty());
    assert!(outcome.report.arbitrary.is_empty());
}

// Quarter car: Sf road → 0 tj {C kt} → 1 wheel {I mw} → 0 sj → 1 rel {C ks, R cs},
// sj → 1 body {I mb}. kt gives tj its effort, mw fixes wheel's flow, ks gives effort to
// rel, mb fixes body's flow; then sj's last open bond (to rel) must give sj its effort,
// which fixes rel's flow, so cs gives effort. All storage integral, nothing arbitrary.
#[test]
fn quarter_car_is_all_integral() {
    let mut t = TestGraph::new("quarter_car");
    let (road, tj, kt, wheel) = (
        t.add(Sf, "road"),
        t.add(Zero, "tj"),
        t.add(C, "kt"),
        t.add(One, "wheel"),
    );
    let (mw, sj, rel, ks) = (
        t.add(I, "mw"),
        t.add(Zero, "sj"),
        t.add(One, "rel"),
        t.add(C, "ks"),
    );
    let (cs, body, mb) = (t.add(R, "cs"), t.add(One, "body"), t.add(I, "mb"));
    for (from, to) in [(road, tj), (tj, kt), (tj, wheel), (wheel, mw), (wheel, sj)] {
        t.bond(from, to);
    }
    for (from, to) in [(sj, rel), (rel, ks), (rel, cs), (sj, body), (body, mb)] {
        t.bond(from, to);
    }
    let outcome = assign_with_report(&t.graph);
    assert_eq!(
        givers(&t, &outcome),
        [
            "tj", "kt", "tj", "wheel", "sj", "rel", "ks", "cs", "sj", "body"
        ]
    );
    assert!(outcome.report.derivative.is_empty());
    assert!(outcome.report.arbitrary.is_empty());
}

// Dampers in series with no mass between: Se → 1a {R r1} → 0m {R r2}. Nothing forces
// r1 or r2, so r1 (first declared) is chosen to give effort (its law `e = 2f`); then
// 1a's last bond must fix its flow (1a gives effort to m), which gives m its effort,
// so m gives effort to r2. The r1 bond is the arbitrary choice (an algebraic loop).
#[test]
fn dampers_in_series_need_one_arbitrary_choice() {
    let mut t = TestGraph::new("series");
    let (src, a, r1, m) = (
        t.add(Se, "src"),
        t.add(One, "a"),
        t.add(R, "r1"),
        t.add(Zero, "m"),
    );
    let r2 = t.add(R, "r2");
    t.bond(src, a);
    let r1_bond = t.bond(a, r1);
    t.bond(a, m);
    t.bond(m, r2);
    let outcome = assign_with_report(&t.graph);
    assert_eq!(givers(&t, &outcome), ["src", "r1", "a", "m"]);
    assert_eq!(outcome.report.arbitrary, [r1_bond]);
    assert!(
        outcome.diagnostics.is_empty(),
        "an algebraic loop is not a causality error"
    );
    // r2's only law is `e = 2f`, but it receives effort: inverted.
    assert_eq!(names(&t, &outcome.report.against_law), ["r2"]);
}

// Same graph, but r2 has the single nonlinear law e = f·|f|: preferred resistors are
// chosen first, so r2 gives effort to m; m gives effort to a, so a's last bond (r1)
// must fix a's flow: a gives effort to r1.
#[test]
fn a_preferred_resistor_is_chosen_before_a_linear_one() {
    let mut t = TestGraph::new("series");
    let (src, a, r1, m) = (
        t.add(Se, "src"),
        t.add(One, "a"),
        t.add(R, "r1"),
        t.add(Zero, "m"),
    );
    let r2 = t.add(R, "r2");
    t.bond(src, a);
    t.bond(a, r1);
    t.bond(a, m);
    let r2_bond = t.bond(m, r2);
    t.law(r2, Var::E, false);
    let outcome = assign_with_report(&t.graph);
    assert_eq!(givers(&t, &outcome), ["src", "a", "m", "r2"]);
    assert_eq!(outcome.report.arbitrary, [r2_bond]);
    // r2 keeps its law; r1 (linear `e = 2f`) receives effort, so it is inverted.
    assert_eq!(names(&t, &outcome.report.against_law), ["r1"]);
}

// Sf → 0 {C, R with only e = f·|f|}: storage goes before resistors, so the C gives the
// junction its effort (integral) and the R must receive it, against its law.
#[test]
fn storage_wins_over_a_resistors_law_form() {
    let mut t = TestGraph::new("prefer");
    let (src, j, c, r) = (
        t.add(Sf, "src"),
        t.add(Zero, "j"),
        t.add(C, "c"),
        t.add(R, "r"),
    );
    t.bond(src, j);
    t.bond(j, c);
    t.bond(j, r);
    t.law(r, Var::E, false);
    let outcome = assign_with_report(&t.graph);
    assert_eq!(givers(&t, &outcome), ["j", "c", "j"]);
    assert!(outcome.report.derivative.is_empty());
    assert_eq!(names(&t, &outcome.report.against_law), ["r"]);
}

// Se → 1 j {I}, j → 0 k twice (k has nothing else). Integral causality for the I
// would make j give effort to k on both bonds, leaving k's effort unfixed: a conflict,
// so the choice is reversed and the I is in derivative causality (indeed the two bonds
// force j's flow to zero). The first j–k bond is then chosen arbitrarily.
#[test]
fn a_choice_that_would_conflict_is_reversed() {
    let mut t = TestGraph::new("reverse");
    let (src, j, i, k) = (
        t.add(Se, "src"),
        t.add(One, "j"),
        t.add(I, "i"),
        t.add(Zero, "k"),
    );
    t.bond(src, j);
    t.bond(j, i);
    let first = t.bond(j, k);
    t.bond(j, k);
    let outcome = assign_with_report(&t.graph);
    assert!(outcome.diagnostics.is_empty());
    assert_eq!(givers(&t, &outcome), ["src", "i", "j", "k"]);
    assert_eq!(names(&t, &outcome.report.derivative), ["i"]);
    assert_eq!(outcome.report.arbitrary, [first]);
}

// A ring 0a ⇄ 1b of two bonds with no element at all: phase 4 chooses bond 0 (effort
// from its `from` end, a), which fixes neither junction; a's last open bond (b → a)
// must then give a its effort, so b gives it, which also fixes b's flow: consistent.
#[test]
fn open_junction_bonds_are_chosen_in_bond_order() {
    let mut t = TestGraph::new("ring");
    let (a, b) = (t.add(Zero, "a"), t.add(One, "b"));
    let first = t.bond(a, b);
    t.bond(b, a);
    let outcome = assign_with_report(&t.graph);
    assert_eq!(givers(&t, &outcome), ["a", "b"]);
    assert_eq!(outcome.report.arbitrary, [first]);
}

/// Se → 1₀{I₀, R₀} → 0₀{C₀} → 1₁{I₁, R₁} → 0₁{C₁} → … with `cells` cells.
fn ladder(cells: usize) -> TestGraph {
    let mut t = TestGraph::new("ladder");
    let mut previous = t.add(Se, "src");
    for cell in 0..cells {
        let (one, zero) = (
            t.add(One, &format!("v{cell}")),
            t.add(Zero, &format!("x{cell}")),
        );
        let (i, r, c) = (
            t.add(I, &format!("m{cell}")),
            t.add(R, &format!("d{cell}")),
            t.add(C, &format!("k{cell}")),
        );
        t.bond(previous, one);
        t.bond(one, i);
        t.bond(one, r);
        t.bond(one, zero);
        t.bond(zero, c);
        previous = zero;
    }
    t
}

// In the ladder each I takes its 1-junction's effort (fixing the flow) and each C
// gives its 0-junction the effort, so every storage element is integral and every R
// is forced: nothing derivative, nothing arbitrary, whatever the length. Sizes 10³
// and 10⁴ check that the worklist scales (a quadratic rescan would crawl at 10⁴);
// `BGC_LADDER_CELLS` runs one more size and prints the time (for measurements only).
#[test]
fn long_ladders_are_all_integral() {
    let extra = std::env::var("BGC_LADDER_CELLS")
        .ok()
        .and_then(|n| n.parse().ok());
    for cells in [1_000, 10_000].into_iter().chain(extra) {
        let t = ladder(cells);
        let started = std::time::Instant::now();
        let outcome = assign_with_report(&t.graph);
        if extra == Some(cells) {
            eprintln!(
                "SCAP on {cells} cells ({} bonds): {:?}",
                t.graph.bonds.len(),
                started.elapsed()
            );
        }
        let assignment = outcome.assignment.as_ref().expect("no conflict");
        assert!(outcome.report.derivative.is_empty());
        assert!(outcome.report.arbitrary.is_empty());
        let inertia = t.id(&format!("m{}", cells - 1));
        let bond = t.graph.elements[inertia.index()].ports[0];
        assert!(
            !assignment.imposes_effort(&t.graph, inertia, bond),
            "the last I receives effort"
        );
    }
}

// Se → 0 {C}: the Se fixes the 0-junction's effort, so the C receives effort:
// derivative causality, not an error.
#[test]
fn a_compliance_across_an_effort_source_is_derivative() {
    let mut t = TestGraph::new("se_c");
    let (src, j, c) = (t.add(Se, "src"), t.add(Zero, "j"), t.add(C, "c"));
    t.bond(src, j);
    t.bond(j, c);
    let outcome = assign_with_report(&t.graph);
    assert!(outcome.diagnostics.is_empty());
    assert_eq!(givers(&t, &outcome), ["src", "j"]);
    assert_eq!(names(&t, &outcome.report.derivative), ["c"]);
}

// The mass–spring–damper with every bond drawn against the usual orientation: the
// strokes belong to the elements, not to the arrows, so the same elements give effort.
#[test]
fn reversed_bonds_keep_the_same_causality() {
    let mut t = TestGraph::new("msd_reversed");
    let (src, j) = (t.add(Se, "src"), t.add(One, "j"));
    let (mass, spring, damper) = (t.add(I, "mass"), t.add(C, "spring"), t.add(R, "damper"));
    t.bond(j, src);
    t.bond(mass, j);
    t.bond(spring, j);
    t.bond(damper, j);
    let outcome = assign_with_report(&t.graph);
    assert_eq!(givers(&t, &outcome), ["src", "j", "spring", "damper"]);
    assert!(outcome.report.derivative.is_empty());
}

// Modulated sources are fixed like plain ones: MSf → 1 {I} ← MSe. The MSf fixes the
// flow, so the I must give effort (derivative) and the MSe gives effort too.
#[test]
fn modulated_sources_have_fixed_causality() {
    let mut t = TestGraph::new("modulated");
    let (f, j, i, e) = (
        t.add(MSf, "f"),
        t.add(One, "j"),
        t.add(I, "i"),
        t.add(MSe, "e"),
    );
    t.bond(f, j);
    t.bond(j, i);
    t.bond(e, j);
    let outcome = assign_with_report(&t.graph);
    assert_eq!(givers(&t, &outcome), ["j", "i", "e"]);
    assert_eq!(names(&t, &outcome.report.derivative), ["i"]);
}
