//! The three backends agree: hand-written vs interpreter at random states (to round-off,
//! since the hand derivation orders operations differently), generated vs interpreter
//! bit for bit, and every backend at a state whose derivative is known to be zero.

use bgc_runtime::System;

use crate::{Case, generated, hand, interpreter};

/// rhs, roots and outputs of `sys` at (t, x) after setting its modes there.
fn evaluate(sys: &mut dyn System, t: f64, x: &[f64]) -> [Vec<f64>; 3] {
    sys.init_modes(t, x);
    let mut dx = vec![0.0; sys.n_states()];
    let mut g = vec![0.0; sys.n_roots()];
    let mut y = vec![0.0; sys.n_outputs()];
    sys.rhs(t, x, &mut dx);
    sys.roots(t, x, &mut g);
    sys.outputs(t, x, &mut y);
    [dx, g, y]
}

fn hand_written(case: Case) -> Box<dyn System> {
    match case {
        Case::QuarterCar => Box::new(hand::QuarterCar::new()),
        Case::Bicycle => Box::new(hand::Bicycle::new()),
        Case::HydraulicChambers => Box::new(hand::HydraulicChambers::new()),
        Case::Chain(n) => Box::new(hand::Chain::new(n)),
    }
}

fn generated_code(case: Case) -> Box<dyn System> {
    match case {
        Case::QuarterCar => Box::new(generated::quarter_car::Model::new()),
        Case::Bicycle => Box::new(generated::bicycle::Model::new()),
        Case::HydraulicChambers => Box::new(generated::hydraulic_chambers::Model::new()),
        Case::Chain(10) => Box::new(generated::chain_10::Model::new()),
        Case::Chain(100) => Box::new(generated::chain_100::Model::new()),
        #[cfg(big_chains)]
        Case::Chain(1000) => Box::new(generated::chain_1000::Model::new()),
        Case::Chain(n) => panic!("no generated code for a chain of {n}"),
    }
}

/// |a − b| ≤ 1e-12·(|a| + |b|) + 1e-300 for every entry, naming the first that is not.
fn assert_close(what: &str, a: &[f64], b: &[f64]) {
    assert_eq!(a.len(), b.len(), "{what}: lengths differ");
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        let tol = 1e-12 * (x.abs() + y.abs()) + 1e-300;
        assert!((x - y).abs() <= tol, "{what}[{i}]: {x} vs {y}");
    }
}

const CASES: [Case; 5] = [
    Case::QuarterCar,
    Case::Bicycle,
    Case::HydraulicChambers,
    Case::Chain(10),
    Case::Chain(100),
];

#[test]
fn hand_written_equals_the_interpreter_at_random_states() {
    for case in CASES {
        let sys = case.system();
        for seed in 1..=5 {
            let (t, x) = case.sample(seed);
            let interp = evaluate(&mut interpreter(&sys), t, &x);
            let hand = evaluate(hand_written(case).as_mut(), t, &x);
            for (what, (a, b)) in ["rhs", "roots", "outputs"]
                .iter()
                .zip(interp.iter().zip(&hand))
            {
                assert_close(&format!("{} {what} (seed {seed})", case.name()), a, b);
            }
            // Some entries must be non-zero, or the comparison proves nothing.
            assert!(hand[0].iter().any(|v| v.abs() > 0.0), "{}", case.name());
        }
    }
}

#[test]
fn generated_code_equals_the_interpreter_bit_for_bit() {
    for case in CASES {
        let sys = case.system();
        let (t, x) = case.sample(7);
        let interp = evaluate(&mut interpreter(&sys), t, &x);
        let generated = evaluate(generated_code(case).as_mut(), t, &x);
        let bits = |v: &[Vec<f64>; 3]| -> Vec<Vec<u64>> {
            v.iter()
                .map(|v| v.iter().map(|x| x.to_bits()).collect())
                .collect()
        };
        assert_eq!(bits(&interp), bits(&generated), "{}", case.name());
    }
}

/// The analytic Jacobian of the hand-written hydraulic model equals the compiler's.
#[test]
fn hydraulic_jacobians_agree() {
    let sys = Case::HydraulicChambers.system();
    let mut interp = interpreter(&sys);
    let mut hand = hand::HydraulicChambers::new();
    let (t, x) = Case::HydraulicChambers.sample(3);
    let dense = |s: &mut dyn System| {
        let pattern = s.jacobian_pattern().expect("a Jacobian").to_vec();
        let mut values = vec![0.0; pattern.len()];
        s.jacobian(t, &x, &mut values);
        let mut full = [0.0; 4];
        for ((r, c), v) in pattern.iter().zip(values) {
            full[*r as usize * 2 + *c as usize] += v;
        }
        full
    };
    assert_close("jacobian", &dense(&mut interp), &dense(&mut hand));
}

/// At rest with every spring compressed by F/k = 1 N / 100 N/m, the chain is in
/// equilibrium: every derivative is zero, in every backend.
#[test]
fn chain_equilibrium_is_a_fixed_point_of_every_backend() {
    let n = 100;
    let x: Vec<f64> = (0..2 * n)
        .map(|i| if i % 2 == 1 { -0.01 } else { 0.0 })
        .collect();
    let sys = Case::Chain(n).system();
    let backends: [Box<dyn System>; 3] = [
        Box::new(interpreter(&sys)),
        generated_code(Case::Chain(n)),
        hand_written(Case::Chain(n)),
    ];
    for mut backend in backends {
        let [dx, _, y] = evaluate(backend.as_mut(), 0.0, &x);
        assert!(dx.iter().all(|v| v.abs() < 1e-15), "{dx:?}");
        assert_eq!(y, vec![-0.01, 0.0]);
    }
}
