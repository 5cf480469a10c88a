//! Chain-like models: an N-cell mass–spring–damper chain checked cell by cell against
//! its hand-derived equations, a Jacobian with exactly the structural non-zeros of
//! the chain, and (with `BGC_EQUATIONS_PERF=N`) a timing printout of the whole
//! text-to-equations path for large N. Nothing here asserts a time.

mod equations_support;

use std::fmt::Write as _;

use bgc_compiler::ode_eval::evaluate;
use equations_support::{assert_close, check_jacobian, compile, random_point, state};

/// Cell i: a mass on 1-junction `v{i}` joined to the previous node by 0-junction
/// `s{i}`, whose relative-velocity 1-junction carries a spring and a damper.
fn chain_model(n: usize) -> String {
    let mut s = String::from(
        "model Chain {\n param m = 1; param k = 100; param c = 0.5; param push = 1;\n Sf ground (f = 0); Se force (e = push);\n",
    );
    for i in 1..=n {
        let prev = if i == 1 {
            "ground".to_string()
        } else {
            format!("v{}", i - 1)
        };
        let _ = writeln!(
            s,
            " 1 v{i}; I m{i} (m = m); 0 s{i}; 1 r{i}; C k{i} (k = k); R c{i} (r = c);\n {prev} -> s{i} -> v{i}; v{i} -> m{i}; s{i} -> r{i}; r{i} -> k{i}; r{i} -> c{i};"
        );
    }
    let _ = writeln!(s, " force -> v{n};\n}}");
    s
}

/// With v_i = p_i/m, v_0 = 0 and F_i = k·q_i + c·(v_{i−1} − v_i):
/// ṗ_i = F_i − F_{i+1} (+ push for the last cell), q̇_i = v_{i−1} − v_i.
#[test]
fn chain_cells_follow_their_hand_derived_equations() {
    let n = 30;
    let (sys, _) = compile(&chain_model(n));
    assert_eq!(sys.states.len(), 2 * n);
    let p: Vec<usize> = (1..=n).map(|i| state(&sys, &format!("m{i}.p"))).collect();
    let q: Vec<usize> = (1..=n).map(|i| state(&sys, &format!("k{i}.q"))).collect();
    let mut rng = fastrand::Rng::with_seed(43);
    for _ in 0..5 {
        let pt = random_point(
            &mut rng,
            &sys,
            &[
                ("m", 0.5, 2.0),
                ("k", 50.0, 200.0),
                ("c", 0.1, 1.0),
                ("push", -2.0, 2.0),
            ],
        );
        let v = |name| pt.param(&sys, name);
        let speed = |i: usize| if i == 0 { 0.0 } else { pt.x[p[i - 1]] / v("m") };
        let force = |i: usize| {
            if i > n {
                0.0
            } else {
                v("k") * pt.x[q[i - 1]] + v("c") * (speed(i - 1) - speed(i))
            }
        };
        let d = evaluate(&sys, 0.0, &pt.x, &pt.p, &[]).derivatives;
        for i in 1..=n {
            let push = if i == n { v("push") } else { 0.0 };
            assert_close(d[p[i - 1]], force(i) - force(i + 1) + push, "mass");
            assert_close(d[q[i - 1]], speed(i - 1) - speed(i), "spring");
        }
        check_jacobian(&sys, &pt, &[]);
    }
    // ṗ_i reads p_{i−1}, p_i, p_{i+1}, q_i, q_{i+1}; q̇_i reads p_{i−1}, p_i.
    // The first cell has no p_0, the last no p_{n+1} or q_{n+1}.
    let expected = (5 * n - 3) + (2 * n - 1);
    assert_eq!(sys.jacobian.as_ref().expect("symbolic").len(), expected);
}

/// `BGC_EQUATIONS_PERF=10000,100000 cargo test --release --test equations_chain -- --nocapture`
/// prints the time of each stage; without the variable this does nothing.
#[test]
fn chain_timing_when_asked() {
    let Ok(sizes) = std::env::var("BGC_EQUATIONS_PERF") else {
        return;
    };
    for n in sizes
        .split(',')
        .filter_map(|s| s.trim().parse::<usize>().ok())
    {
        let text = chain_model(n);
        let start = std::time::Instant::now();
        let mut world = bgc_compiler::MemoryWorld::new();
        let main = world.add_file("chain.bg", &text);
        let (graph, _) = bgc_compiler::frontend::lower(&mut world, main, None);
        let graph = graph.expect("chain lowers");
        let lowered = start.elapsed();
        let (assignment, _) = bgc_compiler::causality::assign(&graph);
        let assignment = assignment.expect("chain is causal");
        let assigned = start.elapsed();
        let (sys, _) = bgc_compiler::equations::generate(&graph, &assignment);
        let sys = sys.expect("chain equations");
        let generated = start.elapsed();
        println!(
            "N = {n}: front end {:.3} s, causality {:.3} s, equations {:.3} s, total {:.3} s ({} nodes, {} vars, {} Jacobian entries)",
            lowered.as_secs_f64(),
            (assigned - lowered).as_secs_f64(),
            (generated - assigned).as_secs_f64(),
            generated.as_secs_f64(),
            sys.nodes.len(),
            sys.vars.len(),
            sys.jacobian.as_ref().map_or(0, Vec::len)
        );
    }
}
