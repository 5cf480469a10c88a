//! Prints BENCHMARKS.md's runtime tables as Markdown: solver statistics and wall time
//! per bundled model and solver (interpreter), then ns per rhs evaluation and whole
//! simulation time per backend (interpreter, generated, hand-written) with ratios.
//!
//! Run with `cargo run --release -p bgc-bench --bin bench_report [backends]` (with
//! `backends`, only the backend tables); timings are the
//! minimum and median of 5 runs (the minimum is the least disturbed by other load).

use std::hint::black_box;
use std::time::{Duration, Instant};

use bgc_bench::{Case, MODELS, compile, generated, hand, interpreter, options, stepper};
use bgc_runtime::{SolverKind, Stats, System, simulate};

const RUNS: usize = 5;
const SOLVERS: [SolverKind; 3] = [
    SolverKind::Dopri5,
    SolverKind::Rosenbrock23,
    SolverKind::Radau5,
];

fn main() {
    // `bench_report backends` skips the (long) solver table.
    if std::env::args().nth(1).as_deref() != Some("backends") {
        solver_table();
    }
    backend_tables();
}

/// (min, median) of `RUNS` timings of `run`.
fn min_median(mut run: impl FnMut() -> Duration) -> (Duration, Duration) {
    let mut times: Vec<Duration> = (0..RUNS).map(|_| run()).collect();
    times.sort();
    (times[0], times[RUNS / 2])
}

fn ms(d: Duration) -> String {
    format!("{:.3}", d.as_secs_f64() * 1e3)
}

fn solver_table() {
    println!(
        "| model | solver | steps | rejected | rhs evals | Jacobians | LU | events | status | wall min [ms] | wall median [ms] |"
    );
    println!("|---|---|---:|---:|---:|---:|---:|---:|---|---:|---:|");
    for (name, text) in MODELS {
        let sys = match compile(text) {
            Ok(sys) => sys,
            Err(err) => {
                println!(
                    "| {name} | — | does not compile: {} |",
                    err.replace('\n', "; ")
                );
                continue;
            }
        };
        for solver in SOLVERS {
            let mut opts = options(&sys, Some(solver));
            opts.timeout = Some(Duration::from_secs(20));
            let mut last: Option<(Stats, String)> = None;
            let (min, median) = min_median(|| {
                let mut program = interpreter(&sys);
                let started = Instant::now();
                let trace = simulate(&mut program, &opts, &mut |_| {});
                let elapsed = started.elapsed();
                let status = match &trace.status {
                    Ok(()) => "ok".to_string(),
                    Err(err) => format!("failed: {err}"),
                };
                last = Some((trace.stats, status));
                elapsed
            });
            let (s, status) = last.expect("RUNS > 0");
            let default = sys.experiment.solver.as_deref().and_then(SolverKind::parse);
            let mark = if default == Some(solver) {
                " (model's)"
            } else {
                ""
            };
            println!(
                "| {name} | {}{mark} | {} | {} | {} | {} | {} | {} | {status} | {} | {} |",
                solver.name(),
                s.steps,
                s.rejected,
                s.rhs_evals,
                s.jacobian_evals,
                s.lu_decompositions,
                s.events,
                ms(min),
                ms(median)
            );
        }
    }
    println!();
}

/// ns per rhs call: the minimum over `RUNS` batches of at least ~20 ms each.
fn ns_per_rhs(case: Case, sys: &mut dyn System) -> f64 {
    let (t, x) = case.sample(1);
    sys.init_modes(t, &x);
    let mut dx = vec![0.0; sys.n_states()];
    let mut calls = 1u64;
    loop {
        let started = Instant::now();
        for _ in 0..calls {
            sys.rhs(black_box(t), black_box(&x), &mut dx);
            black_box(&mut dx);
        }
        if started.elapsed() > Duration::from_millis(20) {
            break;
        }
        calls *= 2;
    }
    let (min, _) = min_median(|| {
        let started = Instant::now();
        for _ in 0..calls {
            sys.rhs(black_box(t), black_box(&x), &mut dx);
            black_box(&mut dx);
        }
        started.elapsed()
    });
    min.as_secs_f64() * 1e9 / calls as f64
}

/// (min, median) whole-simulation time with the model's experiment, and the stats.
fn simulation(
    case: Case,
    make: &mut dyn FnMut() -> Box<dyn System>,
) -> (Duration, Duration, Stats) {
    let opts = options(&case.system(), None);
    let mut stats = None;
    let (min, median) = min_median(|| {
        let mut sys = make();
        let started = Instant::now();
        let trace = simulate(sys.as_mut(), &opts, &mut |_| {});
        let elapsed = started.elapsed();
        assert!(trace.status.is_ok(), "{}: {:?}", case.name(), trace.status);
        stats = Some(trace.stats);
        elapsed
    });
    (min, median, stats.expect("RUNS > 0"))
}

fn generated_code(case: Case) -> Option<Box<dyn System>> {
    Some(match case {
        Case::QuarterCar => Box::new(generated::quarter_car::Model::new()),
        Case::Bicycle => Box::new(generated::bicycle::Model::new()),
        Case::HydraulicChambers => Box::new(generated::hydraulic_chambers::Model::new()),
        Case::Chain(10) => Box::new(generated::chain_10::Model::new()),
        Case::Chain(100) => Box::new(generated::chain_100::Model::new()),
        #[cfg(big_chains)]
        Case::Chain(1000) => Box::new(generated::chain_1000::Model::new()),
        #[cfg(big_chains)]
        Case::Chain(10_000) => Box::new(generated::chain_10000::Model::new()),
        Case::Chain(_) => return None,
    })
}

fn hand_written(case: Case) -> Box<dyn System> {
    match case {
        Case::QuarterCar => Box::new(hand::QuarterCar::new()),
        Case::Bicycle => Box::new(hand::Bicycle::new()),
        Case::HydraulicChambers => Box::new(hand::HydraulicChambers::new()),
        Case::Chain(n) => Box::new(hand::Chain::new(n)),
    }
}

fn ratio(a: f64, b: f64) -> String {
    format!("{:.2}", a / b)
}

fn backend_tables() {
    let mut cases = Case::all();
    for n in [1_000, 10_000] {
        if !cases.contains(&Case::Chain(n)) {
            cases.push(Case::Chain(n));
        }
    }
    println!(
        "| model | interp [ns/rhs] | steps [ns/rhs] | generated [ns/rhs] | hand [ns/rhs] | interp/hand | steps/hand | generated/hand |"
    );
    println!("|---|---:|---:|---:|---:|---:|---:|---:|");
    for &case in &cases {
        let sys = case.system();
        let interp = ns_per_rhs(case, &mut interpreter(&sys));
        let steps = ns_per_rhs(case, &mut stepper(&sys));
        let generated = generated_code(case).map(|mut g| ns_per_rhs(case, g.as_mut()));
        let hand = ns_per_rhs(case, hand_written(case).as_mut());
        let g = generated.map_or("not built".to_string(), |g| format!("{g:.1}"));
        let gr = generated.map_or("—".to_string(), |g| ratio(g, hand));
        println!(
            "| {} | {interp:.1} | {steps:.1} | {g} | {hand:.1} | {} | {} | {gr} |",
            case.name(),
            ratio(interp, hand),
            ratio(steps, hand)
        );
    }
    println!();
    println!("| model | build, native [ms] | build, steps [ms] | native code |");
    println!("|---|---:|---:|---|");
    for &case in &cases {
        let sys = case.system();
        let (native, _) = min_median(|| {
            let started = Instant::now();
            black_box(interpreter(&sys));
            started.elapsed()
        });
        let (steps, _) = min_median(|| {
            let started = Instant::now();
            black_box(stepper(&sys));
            started.elapsed()
        });
        let engine = format!("{:?}", interpreter(&sys).engine());
        println!(
            "| {} | {} | {} | {engine} |",
            case.name(),
            ms(native),
            ms(steps)
        );
    }
    println!();
    println!(
        "| model (experiment's solver) | steps | rhs evals | interp min / median [ms] | steps min / median [ms] | generated min / median [ms] | hand min / median [ms] | interp/hand | steps/hand | generated/hand |"
    );
    println!("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    for &case in &cases {
        let sys = case.system();
        let (i_min, i_med, stats) = simulation(case, &mut || Box::new(interpreter(&sys)));
        let (s_min, s_med, _) = simulation(case, &mut || Box::new(stepper(&sys)));
        let generated = generated_code(case)
            .is_some()
            .then(|| simulation(case, &mut || generated_code(case).expect("checked above")));
        let (h_min, h_med, _) = simulation(case, &mut || hand_written(case));
        let (g_cell, g_ratio) = match &generated {
            Some((min, med, _)) => (
                format!("{} / {}", ms(*min), ms(*med)),
                ratio(min.as_secs_f64(), h_min.as_secs_f64()),
            ),
            None => ("not built".to_string(), "—".to_string()),
        };
        let solver = options(&sys, None).solver.name();
        println!(
            "| {} ({solver}) | {} | {} | {} / {} | {} / {} | {g_cell} | {} / {} | {} | {} | {g_ratio} |",
            case.name(),
            stats.steps,
            stats.rhs_evals,
            ms(i_min),
            ms(i_med),
            ms(s_min),
            ms(s_med),
            ms(h_min),
            ms(h_med),
            ratio(i_min.as_secs_f64(), h_min.as_secs_f64()),
            ratio(s_min.as_secs_f64(), h_min.as_secs_f64()),
        );
    }
}
