//! Plans compute bit for bit what the lowered code computes, with fewer dispatches
//! when registers step evenly.

use super::{Kind, Layout, Op, Plan, plan, schedule};
use crate::interp::exec;
use crate::interp::program::{Cmp, Instr, Reg};
use crate::interp::step::Step;
use crate::ode::Func;

/// Registers: 0 = param `k`, 1 = param `c`, 2..2+2n = states (p, q interleaved), then
/// temporaries: per cell `v = p / k`, `rel = v_prev - v`, `f = k * q + c * rel`, and
/// the results `f_i - f_{i+1}`.
fn chain(n: u32) -> (Vec<Instr>, Vec<Reg>, usize) {
    let state = |i: u32| 2 + i;
    let mut next = 2 + 2 * n;
    let mut fresh = || {
        next += 1;
        next - 1
    };
    let mut code = Vec::new();
    let mut forces = Vec::new();
    let mut prev_v = None;
    for i in 0..n {
        let v = fresh();
        code.push(Instr::Div {
            d: v,
            a: state(2 * i),
            b: 0,
        });
        let rel = fresh();
        code.push(match prev_v {
            Some(p) => Instr::Sub { d: rel, a: p, b: v },
            None => Instr::Neg { d: rel, a: v },
        });
        let m = fresh();
        code.push(Instr::Mul { d: m, a: 1, b: rel });
        let f = fresh();
        code.push(Instr::MulAdd {
            d: f,
            a: 0,
            b: state(2 * i + 1),
            c: m,
        });
        forces.push(f);
        prev_v = Some(v);
    }
    let mut results = Vec::new();
    for pair in forces.windows(2) {
        let d = fresh();
        code.push(Instr::Sub {
            d,
            a: pair[0],
            b: pair[1],
        });
        results.push(d);
    }
    (code, results, next as usize)
}

/// The solver of a program without Newton blocks.
fn no_blocks() -> exec::Solver {
    exec::Solver {
        blocks: Vec::new(),
        work: Vec::new(),
        failure: None,
    }
}

fn run(code: &[Instr], results: &[Reg], n_regs: usize, regs: &[f64]) -> (Vec<u64>, usize) {
    let (out, p) = run_with_states(code, results, n_regs, regs, &[]);
    (out, p.ops.len())
}

/// Plan `code` with `states` as its state registers and run it, loading the states
/// where the plan wants them (from their lowered registers in `regs`).
fn run_with_states(
    code: &[Instr],
    results: &[Reg],
    n_regs: usize,
    regs: &[f64],
    states: &[Reg],
) -> (Vec<u64>, Plan) {
    let persistent: Vec<bool> = (0..n_regs).map(|r| r < 2).collect();
    let mut next = n_regs;
    let p = plan(code, results, &persistent, states, &mut next);
    let mut r = regs.to_vec();
    r.resize(next, 0.0);
    if let Some((block, layout)) = p.states {
        for (i, &s) in states.iter().enumerate() {
            r[block + layout.at(i, states.len())] = regs[s as usize];
        }
    }
    for &(block, n, reg) in &p.fills {
        let v = r[reg as usize];
        r[block..block + n].fill(v);
    }
    exec::run(&p, &mut r[..], &mut no_blocks());
    let out = (0..p.n_out).map(|i| r[p.result(i)].to_bits()).collect();
    (out, p)
}

/// A chain's momenta and displacements alternate in the state vector: the plan loads
/// them lane by lane, so every range reads side-by-side registers and nothing is
/// gathered.
#[test]
fn interleaved_states_are_loaded_side_by_side() {
    // Long enough for ranges (see `schedule::MIN_RANGE`).
    for n in [20, 40] {
        let (code, results, n_regs) = chain(n);
        let states: Vec<Reg> = (2..2 + 2 * n).collect();
        let mut rng = fastrand::Rng::with_seed(7 + n as u64);
        let regs: Vec<f64> = (0..n_regs).map(|_| rng.f64() * 2.0 - 1.0).collect();
        let mut scalar = regs.clone();
        exec::run_straight(&code, &mut scalar[..]);
        let expected: Vec<u64> = results
            .iter()
            .map(|&r| scalar[r as usize].to_bits())
            .collect();
        let (got, p) = run_with_states(&code, &results, n_regs, &regs, &states);
        assert_eq!(got, expected, "{n} cells");
        assert_eq!(p.states.map(|(_, l)| l), Some(Layout { k: 2 }));
        // Div, Neg, Sub, Mul, MulAdd and the results' Sub, written in place.
        assert_eq!(p.ops.len(), 6, "{n} cells: {:?}", p.ops);
        assert!(p.ranges.iter().all(|g| g.sliced && g.kind != Kind::Copy));
        assert_eq!(p.gather, None);
    }
}

#[test]
fn chain_plans_agree_with_the_lowered_order() {
    for n in [1, 2, 3, 9, 20, 40] {
        let (code, results, n_regs) = chain(n);
        let mut rng = fastrand::Rng::with_seed(n as u64);
        let regs: Vec<f64> = (0..n_regs).map(|_| rng.f64() * 2.0 - 1.0).collect();
        let mut scalar = regs.clone();
        exec::run_straight(&code, &mut scalar[..]);
        let expected: Vec<u64> = results
            .iter()
            .map(|&r| scalar[r as usize].to_bits())
            .collect();
        let (got, ops) = run(&code, &results, n_regs, &regs);
        assert_eq!(got, expected, "{n} cells");
        if n as usize > schedule::MIN_RANGE {
            // Per kind one range (plus gathers and the result copy), not one per cell.
            assert!(
                ops <= 12,
                "{n} cells: {ops} ops for {} instructions",
                code.len()
            );
        }
    }
}

#[test]
fn newton_blocks_are_barriers() {
    let code = [
        Instr::Add { d: 3, a: 0, b: 1 },
        Instr::Newton { block: 0 },
        Instr::Add { d: 4, a: 1, b: 2 },
    ];
    let persistent = vec![false; 5];
    let mut next = 5;
    let p = plan(&code, &[3, 4], &persistent, &[], &mut next);
    let position = p
        .ops
        .iter()
        .position(|op| matches!(op, Op::One(Instr::Newton { .. })));
    assert_eq!(position, Some(1));
}

/// Registers 0..4 are inputs; `p * q` feeding one `+`/`-` is fused, a product read
/// twice, one that is a result and `c + p * q` (no instruction keeps that order) are not.
#[test]
fn single_use_products_fold_into_their_reader() {
    let code = [
        Instr::Mul { d: 5, a: 0, b: 1 },
        Instr::Add { d: 6, a: 5, b: 2 },
        Instr::Mul { d: 7, a: 1, b: 2 },
        Instr::Sub { d: 8, a: 7, b: 3 },
        Instr::Mul { d: 9, a: 2, b: 3 },
        Instr::Sub { d: 10, a: 0, b: 9 },
        // Read twice.
        Instr::Mul { d: 11, a: 3, b: 4 },
        Instr::Add {
            d: 12,
            a: 11,
            b: 11,
        },
        // A result itself.
        Instr::Mul { d: 13, a: 0, b: 4 },
        Instr::Sub { d: 14, a: 13, b: 1 },
        // `c + p * q`.
        Instr::Mul { d: 15, a: 2, b: 4 },
        Instr::Add { d: 16, a: 1, b: 15 },
    ];
    let results = [6, 8, 10, 12, 13, 14, 16];
    let regs = [0.3, -1.7, 2.9, 1e-3, -4.1];
    let mut scalar = regs.to_vec();
    scalar.resize(17, 0.0);
    exec::run_straight(&code, &mut scalar[..]);
    let expected: Vec<u64> = results
        .iter()
        .map(|&r| scalar[r as usize].to_bits())
        .collect();
    // The values worked out by hand, each product rounded before the sum.
    let by_hand = [
        0.3 * -1.7 + 2.9,
        -1.7 * 2.9 - 1e-3,
        0.3 - 2.9 * 1e-3,
        1e-3 * -4.1 + 1e-3 * -4.1,
        0.3 * -4.1,
        0.3 * -4.1 - -1.7,
        -1.7 + 2.9 * -4.1,
    ];
    let by_hand: Vec<u64> = by_hand.iter().map(|v: &f64| v.to_bits()).collect();
    assert_eq!(expected, by_hand);
    let (got, ops) = run(&code, &results, 17, &regs);
    assert_eq!(got, expected);
    // Three products folded away: 12 instructions in 9 ops.
    assert_eq!(ops, 9);
}

/// Chaining puts an op right after the op whose value it reads, and that op then
/// takes the value from the previous step rather than its register.
#[test]
fn dependent_ops_are_chained_through_the_previous_value() {
    let code = [
        Instr::Add { d: 5, a: 0, b: 1 },
        Instr::Mul { d: 6, a: 2, b: 3 },
        Instr::Sub { d: 7, a: 4, b: 5 },
        Instr::Div { d: 8, a: 7, b: 6 },
    ];
    let p = Plan::scalar(&code);
    assert_eq!(
        p.steps,
        [
            Step::Add { d: 5, a: 0, b: 1 },
            Step::SubRX { d: 7, a: 4 },
            Step::Mul { d: 6, a: 2, b: 3 },
            Step::DivRX { d: 8, a: 7 },
        ]
    );
}

/// Random straight-line code that reuses registers (so reordering must respect
/// every read and write), with every kind of instruction: the executed plan leaves
/// every register bit for bit as the lowered order does.
#[test]
fn chained_steps_agree_with_the_lowered_order() {
    let funcs = [Func::Sqrt, Func::Cos, Func::Exp, Func::Abs];
    for seed in 0..40 {
        let mut rng = fastrand::Rng::with_seed(seed);
        let n_regs = 14;
        let mut reg = || rng.u32(0..n_regs);
        let mut code = Vec::new();
        let mut kinds = fastrand::Rng::with_seed(seed + 1000);
        for _ in 0..120 {
            let (d, a, b, c) = (4 + reg() % (n_regs - 4), reg(), reg(), reg());
            code.push(match kinds.u32(0..16) {
                0 => Instr::Copy { d, a },
                1 => Instr::Neg { d, a },
                2 => Instr::Add { d, a, b },
                3 => Instr::Sub { d, a, b },
                4 => Instr::Mul { d, a, b },
                5 => Instr::Div { d, a, b },
                6 => Instr::Square { d, a },
                7 => Instr::MulAdd { d, a, b, c },
                8 => Instr::MulSub { d, a, b, c },
                9 => Instr::NegMulAdd { d, a, b, c },
                10 => Instr::Cmp {
                    op: Cmp::Lt,
                    d,
                    a,
                    b,
                },
                11 => Instr::Select { d, c, a, b },
                12 => Instr::Not { d, a },
                13 => Instr::And { d, a, b },
                _ => Instr::Call1 {
                    f: funcs[kinds.usize(0..funcs.len())],
                    d,
                    a,
                },
            });
        }
        let regs: Vec<f64> = (0..n_regs).map(|_| rng.f64() * 4.0 - 2.0).collect();
        let mut scalar = regs.clone();
        exec::run_straight(&code, &mut scalar[..]);
        let p = Plan::scalar(&code);
        let mut got = regs.clone();
        exec::run(&p, &mut got[..], &mut no_blocks());
        // Rust leaves the sign and payload of a NaN result unspecified (the machine
        // code may take either operand's), so NaNs only have to be NaN on both sides.
        let bits = |r: &[f64]| {
            (r.iter())
                .map(|v| if v.is_nan() { None } else { Some(v.to_bits()) })
                .collect::<Vec<_>>()
        };
        assert_eq!(bits(&got), bits(&scalar), "seed {seed}");
        assert!(scalar.iter().any(|v| !v.is_nan()), "seed {seed}: all NaN");
    }
}

/// A select whose `then` arm calls `cos` and whose `else` arm is a product, read with
/// a value both arms share: each arm's own code leaves the step list for an `Arm` op,
/// and every condition (zero, one, NaN) gives what the lowered code gives.
#[test]
fn select_arms_that_call_run_only_when_taken() {
    // 0 = condition, 1 = input, 2 = shared (also a result), 3.. temporaries.
    let code = vec![
        Instr::Neg { d: 2, a: 1 },
        Instr::Mul { d: 3, a: 1, b: 2 },
        Instr::Call1 {
            f: Func::Cos,
            d: 4,
            a: 3,
        },
        Instr::Mul { d: 5, a: 2, b: 2 },
        Instr::Select {
            d: 6,
            c: 0,
            a: 4,
            b: 5,
        },
        Instr::Add { d: 7, a: 6, b: 2 },
    ];
    let results = [7, 2];
    for cond in [0.0, 1.0, f64::NAN] {
        let regs = [cond, 0.75, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
        let (got, p) = run_with_states(&code, &results, 8, &regs, &[]);
        let mut scalar = regs.to_vec();
        exec::run_straight(&code, &mut scalar[..]);
        let want: Vec<u64> = results
            .iter()
            .map(|&r| scalar[r as usize].to_bits())
            .collect();
        assert_eq!(got, want, "condition {cond}");
        assert_eq!(p.arms.len(), 1);
        // The `then` arm holds the product and the cos, the `else` arm its product.
        assert_eq!(p.arms[0].then_code.len(), 2);
        assert_eq!(p.arms[0].else_code.len(), 1);
        assert!(p.ops.iter().any(|op| matches!(op, Op::Arm { i: 0, .. })));
        assert!(
            (p.ops.iter()).all(|op| !matches!(op, Op::One(Instr::Select { .. }))),
            "the arm op is the select"
        );
        assert!(
            (p.ops.iter()).all(|op| !matches!(op, Op::One(Instr::Call1 { .. }))),
            "the cos left the step list"
        );
    }
    // cos(-0.5625) + (-0.75), worked out independently.
    let regs = [1.0, 0.75, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
    let (got, _) = run_with_states(&code, &results, 8, &regs, &[]);
    assert_eq!(f64::from_bits(got[0]), (-0.5625f64).cos() - 0.75);
    // Off the arm: 0.5625 - 0.75.
    let regs = [0.0, 0.75, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
    let (got, _) = run_with_states(&code, &results, 8, &regs, &[]);
    assert_eq!(f64::from_bits(got[0]), 0.5625 - 0.75);
}

/// Arms that only compute (no call) stay in the step list.
#[test]
fn select_arms_without_calls_stay_inline() {
    let code = vec![
        Instr::Mul { d: 2, a: 1, b: 1 },
        Instr::Neg { d: 3, a: 1 },
        Instr::Select {
            d: 4,
            c: 0,
            a: 2,
            b: 3,
        },
    ];
    let regs = [1.0, 3.0, 0.0, 0.0, 0.0];
    let (got, p) = run_with_states(&code, &[4], 5, &regs, &[]);
    assert!(p.arms.is_empty());
    assert_eq!(f64::from_bits(got[0]), 9.0);
}

/// An arm that calls goes first with what it reads, ahead of work that does not feed
/// it, so the call's latency overlaps that work; the results stay those of the
/// lowered code.
#[test]
fn an_arm_that_calls_runs_before_unrelated_work() {
    // 0 = condition, 1, 2 = inputs; 3 = 1/2 (unrelated), 4 = cos(1), 5 = select.
    let code = vec![
        Instr::Div { d: 3, a: 1, b: 2 },
        Instr::Call1 {
            f: Func::Cos,
            d: 4,
            a: 1,
        },
        Instr::Select {
            d: 5,
            c: 0,
            a: 4,
            b: 2,
        },
        Instr::Add { d: 6, a: 5, b: 3 },
    ];
    for cond in [0.0, 1.0] {
        let regs = [cond, 0.5, 4.0, 0.0, 0.0, 0.0, 0.0];
        let (got, p) = run_with_states(&code, &[6], 7, &regs, &[]);
        assert!(matches!(p.ops[0], Op::Arm { .. }), "{:?}", p.ops);
        let want = if cond != 0.0 { 0.5f64.cos() } else { 4.0 } + 0.125;
        assert_eq!(f64::from_bits(got[0]), want);
    }
}
