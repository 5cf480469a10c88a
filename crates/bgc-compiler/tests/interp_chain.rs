//! A mass–spring–damper chain of n cells: the interpreter's rhs equals a hand-written
//! Rust rhs with the same operation order, bit for bit. It also prints ns per rhs call
//! for both (informational only; run with `--release` for meaningful numbers).

mod interp_support;

use std::time::Instant;

use bgc_compiler::interp::Program;
use bgc_compiler::ode;
use bgc_runtime::System;
use interp_support::Builder;

const M: f64 = 1.5;
const K: f64 = 40.0;
const C: f64 = 0.3;
/// Timing rounds per figure (informational printout only).
const ROUNDS: usize = 5;

/// States `[p0, q0, p1, q1, …]`. Cell i: v_i = p_i/m, rel_i = v_{i−1} − v_i (the wall
/// for i = 0), force_i = k·q_i + c·rel_i; ṗ_i = force_i − force_{i+1}, q̇_i = rel_i.
fn chain(n: usize) -> ode::System {
    let mut b = Builder::new("Chain");
    let m = b.param_c("m", M);
    let k = b.param_c("k", K);
    let c = b.param_c("c", C);
    let zero = b.c(0.0);
    let mut states = Vec::new();
    for i in 0..n {
        let init = b.c(0.01 * i as f64);
        let p = b.state(&format!("mass{i}.p"), zero);
        let q = b.state(&format!("spring{i}.q"), init);
        states.push((p, q));
    }
    let mut v = Vec::new();
    for (i, &(p, _)) in states.iter().enumerate() {
        let (var, node) = b.var(&format!("mass{i}.f"));
        let value = b.div(p, m);
        b.assign(var, value);
        v.push(node);
    }
    let (mut rel, mut force) = (Vec::new(), Vec::new());
    for (i, &(_, q)) in states.iter().enumerate() {
        let r = if i == 0 {
            b.neg(v[0])
        } else {
            b.sub(v[i - 1], v[i])
        };
        let spring = b.mul(k, q);
        let damper = b.mul(c, r);
        let (var, node) = b.var(&format!("cell{i}.e"));
        let value = b.add(spring, damper);
        b.assign(var, value);
        rel.push(r);
        force.push(node);
    }
    for i in 0..n {
        let dp = if i + 1 < n {
            b.sub(force[i], force[i + 1])
        } else {
            force[i]
        };
        b.derivative(dp);
        b.derivative(rel[i]);
    }
    b.finish()
}

/// The same equations written by hand, with scratch buffers allocated once.
struct HandWritten {
    v: Vec<f64>,
    rel: Vec<f64>,
    force: Vec<f64>,
}

impl HandWritten {
    // Kept out of line so a profiler (`valgrind --tool=callgrind
    // --toggle-collect='*HandWritten*rhs*'`) can count its instructions alone.
    #[inline(never)]
    fn rhs(&mut self, x: &[f64], dx: &mut [f64]) {
        let n = self.v.len();
        for i in 0..n {
            self.v[i] = x[2 * i] / M;
        }
        for i in 0..n {
            self.rel[i] = if i == 0 {
                -self.v[0]
            } else {
                self.v[i - 1] - self.v[i]
            };
            self.force[i] = K * x[2 * i + 1] + C * self.rel[i];
        }
        for i in 0..n {
            dx[2 * i] = if i + 1 < n {
                self.force[i] - self.force[i + 1]
            } else {
                self.force[i]
            };
            dx[2 * i + 1] = self.rel[i];
        }
    }
}

fn check(n: usize, calls: u32) {
    let mut program = Program::new(&chain(n), &[]).unwrap();
    let mut hand = HandWritten {
        v: vec![0.0; n],
        rel: vec![0.0; n],
        force: vec![0.0; n],
    };
    let x: Vec<f64> = (0..2 * n)
        .map(|i| ((i * 7919) % 101) as f64 / 37.0 - 1.3)
        .collect();
    let (mut dx_i, mut dx_h) = (vec![0.0; 2 * n], vec![0.0; 2 * n]);
    program.rhs(0.0, &x, &mut dx_i);
    hand.rhs(&x, &mut dx_h);
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&dx_i), bits(&dx_h), "n = {n}");
    // A spot check against the formula itself: the last cell's q̇ is v_{n−2} − v_{n−1}.
    assert_eq!(dx_i[2 * n - 1], x[2 * n - 4] / M - x[2 * n - 2] / M);

    // The best of several rounds: on a loaded machine the minimum is the figure least
    // disturbed by other processes.
    let best_of = |f: &mut dyn FnMut()| {
        (0..ROUNDS)
            .map(|_| {
                let start = Instant::now();
                for _ in 0..calls {
                    f();
                }
                start.elapsed().as_nanos() as f64 / f64::from(calls)
            })
            .fold(f64::INFINITY, f64::min)
    };
    let interp = best_of(&mut || program.rhs(0.0, std::hint::black_box(&x), &mut dx_i));
    let handwritten = best_of(&mut || hand.rhs(std::hint::black_box(&x), &mut dx_h));
    println!(
        "chain n = {n}: interpreter {interp:.0} ns/rhs, hand-written {handwritten:.0} ns/rhs, ratio {:.2}",
        interp / handwritten
    );
}

#[test]
fn chain_of_100_cells_matches_hand_written_rust() {
    check(100, 2000);
}

#[test]
fn chain_of_10000_cells_matches_hand_written_rust() {
    check(10_000, 30);
}
