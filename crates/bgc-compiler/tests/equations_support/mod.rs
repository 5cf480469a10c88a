//! Helpers of the equations tests: `.bg` text to an `ode::System`, random points,
//! and finite differences.

// Each test binary uses a different subset of these helpers.
#![allow(dead_code)]

use bgc_compiler::ode::System;
use bgc_compiler::{MemoryWorld, causality, equations, frontend, ode_eval};
use bgc_parser::Diagnostic;

/// Compile model text through the whole front of the pipeline; panics (a test
/// failure) on any error.
pub fn compile(text: &str) -> (System, Vec<Diagnostic>) {
    let mut world = MemoryWorld::new();
    let main = world.add_file("test.bg", text);
    let (graph, diags) = frontend::lower(&mut world, main, None);
    let graph = graph.unwrap_or_else(|| panic!("front-end errors: {diags:#?}"));
    let (assignment, diags) = causality::assign(&graph);
    let assignment = assignment.unwrap_or_else(|| panic!("causality errors: {diags:#?}"));
    let (system, diags) = equations::generate(&graph, &assignment);
    let system = system.unwrap_or_else(|| panic!("equation errors: {diags:#?}"));
    (system, diags)
}

/// The index of the state called `name`.
pub fn state(sys: &System, name: &str) -> usize {
    sys.states
        .iter()
        .position(|s| s.name == name)
        .unwrap_or_else(|| {
            let names: Vec<&str> = sys.states.iter().map(|s| s.name.as_str()).collect();
            panic!("no state `{name}` among {names:?}")
        })
}

pub fn output(sys: &System, name: &str) -> usize {
    sys.outputs
        .iter()
        .position(|o| o.name == name)
        .unwrap_or_else(|| panic!("no output `{name}`"))
}

/// A reproducible random point: states in [-1, 1], the named params drawn in
/// their ranges. Returns (x, params).
pub struct Point {
    pub x: Vec<f64>,
    pub p: Vec<f64>,
}

impl Point {
    pub fn param(&self, sys: &System, name: &str) -> f64 {
        let i = sys
            .params
            .iter()
            .position(|p| p.name == name)
            .unwrap_or_else(|| panic!("no param `{name}`"));
        self.p[i]
    }
}

pub fn random_point(rng: &mut fastrand::Rng, sys: &System, ranges: &[(&str, f64, f64)]) -> Point {
    let overrides: Vec<(String, f64)> = ranges
        .iter()
        .map(|&(name, lo, hi)| (name.to_string(), lo + (hi - lo) * rng.f64()))
        .collect();
    let p = ode_eval::param_values(sys, &overrides).expect("valid overrides");
    let x = (0..sys.states.len())
        .map(|_| 2.0 * rng.f64() - 1.0)
        .collect();
    Point { x, p }
}

pub fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * (1.0 + a.abs().max(b.abs()))
}

#[track_caller]
pub fn assert_close(actual: f64, expected: f64, what: &str) {
    assert!(
        close(actual, expected, 1e-9),
        "{what}: got {actual}, expected {expected}"
    );
}

/// Every symbolic Jacobian entry equals central differences of the derivatives,
/// and every structurally omitted entry's difference is zero.
pub fn check_jacobian(sys: &System, point: &Point, modes: &[f64]) {
    let jac = sys.jacobian.as_ref().expect("a symbolic Jacobian");
    let n = sys.states.len();
    let base = ode_eval::evaluate(sys, 0.3, &point.x, &point.p, modes);
    let mut symbolic = vec![0.0; n * n];
    for entry in jac {
        symbolic[entry.row as usize * n + entry.col as usize] =
            eval_node(sys, entry.value, point, modes);
    }
    for col in 0..n {
        let h = 1e-6 * (1.0 + point.x[col].abs());
        let mut up = point.x.clone();
        up[col] += h;
        let mut down = point.x.clone();
        down[col] -= h;
        let fu = ode_eval::evaluate(sys, 0.3, &up, &point.p, modes).derivatives;
        let fd = ode_eval::evaluate(sys, 0.3, &down, &point.p, modes).derivatives;
        for row in 0..n {
            let numeric = (fu[row] - fd[row]) / (2.0 * h);
            let exact = symbolic[row * n + col];
            // 1e-6 relative, plus the rounding of differencing values of size |f|.
            let tolerance = 1e-6 * exact.abs().max(numeric.abs())
                + 1e-14 * (1.0 + base.derivatives[row].abs()) / h;
            assert!(
                (numeric - exact).abs() <= tolerance,
                "d f{row}/d x{col}: symbolic {exact}, finite difference {numeric}"
            );
        }
    }
}

/// The value of a node that may read variables, by adding it as an output.
pub fn eval_node(
    sys: &System,
    node: bgc_compiler::ode::NodeId,
    point: &Point,
    modes: &[f64],
) -> f64 {
    let mut probe = sys.clone();
    probe.outputs = vec![bgc_compiler::ode::Output {
        name: "probe".into(),
        value: node,
    }];
    ode_eval::evaluate(&probe, 0.3, &point.x, &point.p, modes).outputs[0]
}
