//! The native engine's fused loops give the step engine's bits: seeded random
//! "stencil" systems of n cells, where each layer of values reads earlier layers (and
//! the states) at the same cell and at neighbours up to three cells away on either
//! side. The plans group each layer's cells into ranges, and the native code fuses
//! consecutive ranges into one loop with each range running some iterations behind the
//! ones it reads (up to six for a read three cells ahead of a value that is itself
//! three cells behind), values passed between trips in machine registers, and the
//! stores of values only the loop reads left out. Any slip in those lags, in what
//! crosses a trip or in which stores are left out changes the results.

mod interp_support;

use bgc_compiler::interp::{Engine, Program};
use bgc_compiler::ode::{self, Func, NodeId};
use bgc_runtime::System;
use interp_support::Builder;

/// One random stencil system: `n` cells, one to three states per cell, three to eight
/// layers.
fn stencil(rng: &mut fastrand::Rng) -> ode::System {
    let mut b = Builder::new("Stencil");
    let n = 17 + rng.usize(..48);
    let per_cell = 1 + rng.usize(..3);
    let scale = b.param_c("scale", 0.5 + rng.f64());
    let bias = b.param_c("bias", rng.f64() - 0.5);
    let edge = b.c(0.25);
    let mut layers: Vec<Vec<NodeId>> = Vec::new();
    for s in 0..per_cell {
        let init = b.c(0.0);
        let cells = (0..n)
            .map(|i| b.state(&format!("x{s}_{i}"), init))
            .collect();
        layers.push(cells);
    }
    let depth = 3 + rng.usize(..6);
    for _ in 0..depth {
        let (src1, off1) = (rng.usize(..layers.len()), rng.i64(-3..=3));
        let (src2, off2) = (rng.usize(..layers.len()), rng.i64(-3..=3));
        let op = rng.usize(..7);
        let at = |layers: &[Vec<NodeId>], src: usize, i: usize, off: i64| {
            let j = i as i64 + off;
            (0..n as i64).contains(&j).then(|| layers[src][j as usize])
        };
        let mut cells = Vec::with_capacity(n);
        for i in 0..n {
            let a = at(&layers, src1, i, off1).unwrap_or(edge);
            let c = at(&layers, src2, i, off2).unwrap_or(edge);
            let node = match op {
                0 => b.add(a, c),
                1 => b.sub(a, c),
                2 => b.mul(a, scale),
                3 => {
                    let m = b.mul(scale, a);
                    b.add(m, c)
                }
                4 => b.div(a, scale),
                5 => {
                    let s = b.call1(Func::Sin, a);
                    b.add(s, bias)
                }
                _ => {
                    let m = b.mul(a, c);
                    b.sub(bias, m)
                }
            };
            cells.push(node);
        }
        layers.push(cells);
    }
    // Each state's derivative is one layer, read at a neighbour of the cell: cell by
    // cell the same, so that the plan lays the cells out in ranges.
    for _ in 0..per_cell {
        let layer = per_cell + rng.usize(..depth);
        let off = rng.i64(-1..=1);
        for i in 0..n {
            let j = (i as i64 + off).clamp(0, n as i64 - 1) as usize;
            b.derivative(layers[layer][j]);
        }
    }
    for k in 0..3 {
        let layer = layers.len() - 1 - rng.usize(..depth.min(3));
        b.output(&format!("y{k}"), layers[layer][rng.usize(..n)]);
    }
    b.finish()
}

#[test]
fn fused_loops_give_the_same_bits_as_the_steps() {
    let mut rng = fastrand::Rng::with_seed(0x5374_656e);
    for seed in 0..120 {
        let sys = stencil(&mut rng);
        let mut native = Program::with_engine(&sys, &[], Engine::Native).expect("no overrides");
        let mut steps = Program::with_engine(&sys, &[], Engine::Steps).expect("no overrides");
        if cfg!(any(target_arch = "x86_64", target_arch = "aarch64")) {
            assert_eq!(native.engine(), Engine::Native, "seed {seed}");
        }
        let (n, o) = (native.n_states(), native.n_outputs());
        for _ in 0..5 {
            let t = rng.f64();
            let x: Vec<f64> = (0..n).map(|_| rng.f64() * 2.0 - 1.0).collect();
            let (mut a, mut b) = (vec![0.0; n], vec![0.0; n]);
            native.rhs(t, &x, &mut a);
            steps.rhs(t, &x, &mut b);
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&a), bits(&b), "seed {seed}: rhs");
            let (mut a, mut b) = (vec![0.0; o], vec![0.0; o]);
            native.outputs(t, &x, &mut a);
            steps.outputs(t, &x, &mut b);
            assert_eq!(bits(&a), bits(&b), "seed {seed}: outputs");
        }
    }
}
