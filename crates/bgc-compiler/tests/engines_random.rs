//! The interpreter's native and step engines give the same bits on random programs:
//! seeded DAGs of every operation the lowering knows (arithmetic, powers, every
//! built-in function, comparisons, logic, selects, relations' modes) over states, time,
//! params and constants, including values that make NaN, infinities and signed zeros.
//! Right-hand side, roots and outputs are compared at random points.

mod interp_support;

use bgc_compiler::interp::{Engine, Program};
use bgc_compiler::ode::{self, BinOp, CmpOp, Func, Node, NodeId, UnOp};
use bgc_runtime::System;
use interp_support::Builder;

const BINARY: [BinOp; 13] = [
    BinOp::Add,
    BinOp::Sub,
    BinOp::Mul,
    BinOp::Div,
    BinOp::Pow,
    BinOp::Lt,
    BinOp::Le,
    BinOp::Gt,
    BinOp::Ge,
    BinOp::Eq,
    BinOp::Ne,
    BinOp::And,
    BinOp::Or,
];

const CMP: [CmpOp; 6] = [
    CmpOp::Lt,
    CmpOp::Le,
    CmpOp::Gt,
    CmpOp::Ge,
    CmpOp::Eq,
    CmpOp::Ne,
];

/// Constants that reach the edge cases: zeros of both signs, ±1, a half, large and
/// tiny magnitudes.
const CONSTANTS: [f64; 9] = [0.0, -0.0, 1.0, -1.0, 0.5, 2.0, 1e300, -1e-300, 3.0];

fn random_system(rng: &mut fastrand::Rng) -> ode::System {
    let mut b = Builder::new("Random");
    let mut pool: Vec<NodeId> = Vec::new();
    let n_states = 1 + rng.usize(..4);
    let mut states = Vec::new();
    for i in 0..n_states {
        let init = b.c(rng.f64() * 2.0 - 1.0);
        states.push(b.state(&format!("x{i}"), init));
    }
    pool.extend(&states);
    pool.push(b.time());
    for i in 0..2 {
        pool.push(b.param_c(&format!("p{i}"), rng.f64() * 4.0 - 2.0));
    }
    for _ in 0..3 {
        pool.push(b.c(CONSTANTS[rng.usize(..CONSTANTS.len())]));
    }
    let ops = 10 + rng.usize(..40);
    for _ in 0..ops {
        let pick = |rng: &mut fastrand::Rng, pool: &[NodeId]| pool[rng.usize(..pool.len())];
        let (a, c) = (pick(rng, &pool), pick(rng, &pool));
        let node = match rng.usize(..10) {
            0..=3 => b.bin(BINARY[rng.usize(..BINARY.len())], a, c),
            4 => {
                let f = Func::ALL[rng.usize(..Func::ALL.len())];
                match f {
                    Func::Atan2 | Func::Min | Func::Max | Func::Hypot => b.call2(f, a, c),
                    _ => b.call1(f, a),
                }
            }
            5 => b.neg(a),
            6 => b.node(Node::Unary(UnOp::Not, a)),
            7 => {
                let third = pick(rng, &pool);
                b.if_(a, c, third)
            }
            8 => b.relation(CMP[rng.usize(..CMP.len())], a, c, None),
            _ => b.mul(a, c),
        };
        pool.push(node);
    }
    // Derivatives and outputs from the last nodes, so most of the DAG is live.
    for _ in 0..n_states {
        let d = pool[pool.len() - 1 - rng.usize(..pool.len().min(8))];
        b.derivative(d);
    }
    for i in 0..4 {
        let y = pool[pool.len() - 1 - rng.usize(..pool.len().min(12))];
        b.output(&format!("y{i}"), y);
    }
    b.finish()
}

/// Bits, with every NaN the same (a NaN's payload is not part of what we promise).
fn bits(v: &[f64]) -> Vec<u64> {
    (v.iter())
        .map(|x| if x.is_nan() { u64::MAX } else { x.to_bits() })
        .collect()
}

#[test]
fn random_programs_give_the_same_bits_on_both_engines() {
    let mut rng = fastrand::Rng::with_seed(0x6267_6330);
    let mut native_programs = 0;
    for seed in 0..200 {
        let sys = random_system(&mut rng);
        let mut native = Program::with_engine(&sys, &[], Engine::Native).expect("no overrides");
        let mut steps = Program::with_engine(&sys, &[], Engine::Steps).expect("no overrides");
        if native.engine() == Engine::Native {
            native_programs += 1;
        }
        let (n, r, o) = (native.n_states(), native.n_roots(), native.n_outputs());
        for _ in 0..20 {
            let t = rng.f64() * 4.0 - 1.0;
            let x: Vec<f64> = (0..n).map(|_| (rng.f64() * 2.0 - 1.0) * 3.0).collect();
            native.init_modes(t, &x);
            steps.init_modes(t, &x);
            let (mut a, mut b) = (vec![0.0; n], vec![0.0; n]);
            native.rhs(t, &x, &mut a);
            steps.rhs(t, &x, &mut b);
            assert_eq!(bits(&a), bits(&b), "seed {seed}: rhs at t = {t}, x = {x:?}");
            let (mut a, mut b) = (vec![0.0; r], vec![0.0; r]);
            native.roots(t, &x, &mut a);
            steps.roots(t, &x, &mut b);
            assert_eq!(bits(&a), bits(&b), "seed {seed}: roots");
            let (mut a, mut b) = (vec![0.0; o], vec![0.0; o]);
            native.outputs(t, &x, &mut a);
            steps.outputs(t, &x, &mut b);
            assert_eq!(bits(&a), bits(&b), "seed {seed}: outputs");
        }
    }
    if cfg!(any(target_arch = "x86_64", target_arch = "aarch64")) {
        assert_eq!(
            native_programs, 200,
            "every program compiles to native code here"
        );
    }
}
