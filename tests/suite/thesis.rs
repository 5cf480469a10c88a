//! The thesis's nonlinear and vehicle models: stiff hydraulics, the R-S against the
//! passive bicycle, and the semi-active sweep.

use bgc_cli::args::SolverArgs;
use bgc_cli::commands::sweep::{self, Parallel};
use bgc_runtime::Trace;

use crate::closed_form::{build_model, column, passive_transmissibility, simulate};

#[test]
fn stiff_hydraulics_need_far_fewer_steps_with_a_stiff_solver() {
    // Over 1 s, p_B(t) ≈ Q r (1 − e^{−t/τ}) with Q r = 1e-5 m³/s · 1e12 Pa·s/m³ = 10 MPa
    // and τ = (V_A + V_B) r / β = 1.1e-3 · 1e12 / 1.5e9 = 0.7333 s, to ~0.2 % once
    // chamber A has settled (see the model's header): 7.444 MPa at 1 s. The fast
    // chamber's time constant is ~2e-5 s, so an explicit method is held to steps of
    // that size for the whole second while Radau5 is not.
    let system = build_model("models/hydraulic_chambers.bg");
    let run = |solver: &str| {
        simulate(
            &system,
            &[],
            &SolverArgs {
                t_end: Some(1.0),
                solver: Some(solver.to_string()),
                ..SolverArgs::default()
            },
        )
    };
    let (stiff, explicit) = (run("radau5"), run("dopri5"));
    let tau: f64 = 1.1e-3 * 1e12 / 1.5e9;
    let expected = 1e7 * (1.0 - (-1.0 / tau).exp());
    for (name, trace) in [("radau5", &stiff), ("dopri5", &explicit)] {
        let p_b = *column(trace, &system, "p_b").last().expect("rows");
        println!(
            "hydraulic_chambers {name}: {} steps ({} rejected), p_B(1 s) = {p_b:.1} Pa (closed form {expected:.1})",
            trace.stats.steps, trace.stats.rejected
        );
        assert!((p_b - expected).abs() < 5e-3 * expected, "{name}: {p_b}");
    }
    assert!(
        stiff.stats.steps * 10 < explicit.stats.steps,
        "radau5 {} steps, dopri5 {}",
        stiff.stats.steps,
        explicit.stats.steps
    );
}

/// Peak |heave|, peak |pitch|, RMS body acceleration over the run.
struct RideMeasures {
    peak_heave: f64,
    peak_pitch: f64,
    rms_acceleration: f64,
}

fn ride(trace: &Trace, system: &bgc_compiler::ode::System) -> RideMeasures {
    let peak = |name: &str| {
        column(trace, system, name)
            .iter()
            .fold(0.0_f64, |m, v| m.max(v.abs()))
    };
    let acc = column(trace, system, "body_acc");
    let mean_square = acc.iter().map(|a| a * a).sum::<f64>() / acc.len() as f64;
    RideMeasures {
        peak_heave: peak("heave"),
        peak_pitch: peak("pitch"),
        rms_acceleration: mean_square.sqrt(),
    }
}

/// ∫ y dt by the trapezoidal rule over the recorded rows.
fn integral(t: &[f64], y: &[f64]) -> f64 {
    t.windows(2)
        .zip(y.windows(2))
        .map(|(t, y)| (t[1] - t[0]) * (y[0] + y[1]) / 2.0)
        .sum()
}

#[test]
fn rs_and_passive_bicycles_compared() {
    let passive_system = build_model("models/bicycle_passive.bg");
    let rs_system = build_model("models/bicycle.bg");
    let passive = simulate(&passive_system, &[], &SolverArgs::default());
    let rs = simulate(&rs_system, &[], &SolverArgs::default());
    let (p, s) = (ride(&passive, &passive_system), ride(&rs, &rs_system));
    println!("bicycle (15 s, bumps h = 0.1 m at 5 s front and 7 s rear):");
    println!("                      passive     R-S semi-active");
    println!(
        "  peak heave [m]      {:.5}     {:.5}",
        p.peak_heave, s.peak_heave
    );
    println!(
        "  peak pitch [rad]    {:.5}     {:.5}",
        p.peak_pitch, s.peak_pitch
    );
    println!(
        "  RMS body acc [m/s²] {:.5}     {:.5}",
        p.rms_acceleration, s.rms_acceleration
    );
    println!(
        "  thesis (Fig. 4.8): the semi-active reduces heave: {}; pitch: {}",
        if s.peak_heave < p.peak_heave {
            "reproduced"
        } else {
            "NOT reproduced"
        },
        if s.peak_pitch < p.peak_pitch {
            "reproduced"
        } else {
            "NOT reproduced"
        },
    );

    for (name, trace, system, m) in [
        ("passive", &passive, &passive_system, &p),
        ("R-S", &rs, &rs_system, &s),
    ] {
        assert!(
            [m.peak_heave, m.peak_pitch, m.rms_acceleration]
                .iter()
                .all(|v| v.is_finite() && *v > 0.0),
            "{name}"
        );
        // Nothing moves before the front wheel reaches the bump at d1/v = 5 s.
        let heave = column(trace, system, "heave");
        let quiet = trace.t.iter().zip(&heave).filter(|(t, _)| **t < 4.999);
        assert!(quiet.into_iter().all(|(_, h)| h.abs() < 1e-12), "{name}");
        // The road pushes the front wheel up first, so the body's first motion is up.
        let first = trace.t.iter().zip(&heave).find(|(_, h)| h.abs() > 1e-9);
        assert!(first.is_some_and(|(t, h)| *h > 0.0 && *t >= 5.0), "{name}");
    }

    // The passive vehicle is linear and time-invariant, at rest before and (7.7 s after
    // the rear bump, with every mode decaying faster than e^{−t}) after the bumps, so
    // ∫ y dt = H(0) ∫ u dt per input. Statically (no gravity, springs unloaded) the
    // corners sit at the road heights: z = (b y_f + a y_r)/(a + b),
    // θ = (y_f − y_r)/(a + b). Both wheels cross the same half-sine, ∫ bump dt =
    // h (l/v) (2/π) = 0.1 · 0.3 · 2/π; with a = b = 1 m, ∫ heave dt = ∫ bump dt and
    // ∫ pitch dt = 0.
    let bump_integral = 0.1 * 0.3 * 2.0 / std::f64::consts::PI;
    let heave_integral = integral(&passive.t, &column(&passive, &passive_system, "heave"));
    let pitch = column(&passive, &passive_system, "pitch");
    let pitch_integral = integral(&passive.t, &pitch);
    let pitch_abs: Vec<f64> = pitch.iter().map(|v| v.abs()).collect();
    let pitch_scale = integral(&passive.t, &pitch_abs);
    println!(
        "passive: ∫heave dt = {heave_integral:.6} m·s (DC gain × ∫bump = {bump_integral:.6}), ∫pitch dt = {pitch_integral:.2e} rad·s (∫|pitch| dt = {pitch_scale:.4})"
    );
    assert!((heave_integral - bump_integral).abs() < 2e-3 * bump_integral);
    assert!(pitch_integral.abs() < 2e-3 * pitch_scale);
}

#[test]
fn semiactive_sweep_is_the_serial_runs_in_grid_order_and_passive_at_ratio_one() {
    // Fig. 3.20's sweep over ω/ω_n, with a second axis F_min/F_max ∈ {1, 0.1}: at 1 the
    // on-off damper is the passive one (c_min = c_max), whose steady ratio is Eq. 3.
    // Runs of 10 s: the slowest transient (ζ = 0.2, σ = 2 s⁻¹) is below e^{−16} of its
    // start when the amplitude window (the last 20 %, 8–10 s ≥ one period at r = 0.5)
    // opens.
    let system = build_model("models/sdof_semiactive.bg");
    let ratios = [0.5, 1.0, 1.5, 2.0, 3.0];
    let axes = vec![
        ("force_ratio".to_string(), vec![1.0, 0.1]),
        ("freq_ratio".to_string(), ratios.to_vec()),
    ];
    let grid = sweep::grid(&axes);
    let options = sweep::grid_options(&system, &grid, &SolverArgs::default()).expect("options");
    let parallel = sweep::run_grid(&system, &options, &grid, Parallel::Yes);
    let serial = sweep::run_grid(&system, &options, &grid, Parallel::No);
    assert_eq!(parallel, serial, "parallel and serial sweeps differ");
    let x_ratio = system
        .outputs
        .iter()
        .position(|o| o.name == "x_ratio")
        .expect("x_ratio output");
    for (point, measures) in grid.iter().zip(&parallel) {
        assert!(
            measures.failure.is_none(),
            "{point:?}: {:?}",
            measures.failure
        );
        let (force_ratio, r) = (point[0].1, point[1].1);
        let amplitude = measures.per_output[x_ratio].0;
        if force_ratio == 1.0 {
            let exact = passive_transmissibility(0.2, r);
            println!(
                "sweep, passive (F_min/F_max = 1) r = {r}: {amplitude:.5} (Eq. 3: {exact:.5})"
            );
            assert!(
                (amplitude - exact).abs() < 0.01 * exact,
                "r = {r}: {amplitude} vs {exact}"
            );
        } else {
            println!("sweep, on-off skyhook (F_min/F_max = 0.1) r = {r}: {amplitude:.5}");
            assert!(amplitude.is_finite() && amplitude > 0.0);
        }
    }
}
