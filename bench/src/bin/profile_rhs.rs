//! A small driver for profiling one model's right-hand side: evaluates `rhs` N times
//! through `bgc_runtime::System` at the benchmark's sample state, so instruction
//! counts (valgrind) can be taken per evaluation, and prints min-of-5 ns per call.
//!
//! `cargo run --release -p bgc-bench --bin profile_rhs -- MODEL [interp|steps|hand|generated] [N]`
//! with MODEL one of quarter_car, bicycle, hydraulic_chambers, chain_<cells>. Under
//! callgrind, run it with two values of N and divide the difference of the totals by
//! the difference of the N (setup cancels out); `N = 0` skips the timing too.

use std::hint::black_box;
use std::process::ExitCode;
use std::time::Instant;

use bgc_bench::{Case, generated, hand, interpreter, stepper};
use bgc_runtime::System;

fn case(name: &str) -> Option<Case> {
    Some(match name {
        "quarter_car" => Case::QuarterCar,
        "bicycle" => Case::Bicycle,
        "hydraulic_chambers" => Case::HydraulicChambers,
        _ => Case::Chain(name.strip_prefix("chain_")?.parse().ok()?),
    })
}

fn system(case: Case, backend: &str) -> Option<Box<dyn System>> {
    Some(match (backend, case) {
        ("interp", _) => Box::new(interpreter(&case.system())),
        ("steps", _) => Box::new(stepper(&case.system())),
        ("hand", Case::QuarterCar) => Box::new(hand::QuarterCar::new()),
        ("hand", Case::Bicycle) => Box::new(hand::Bicycle::new()),
        ("hand", Case::HydraulicChambers) => Box::new(hand::HydraulicChambers::new()),
        ("hand", Case::Chain(n)) => Box::new(hand::Chain::new(n)),
        ("generated", Case::QuarterCar) => Box::new(generated::quarter_car::Model::new()),
        ("generated", Case::Bicycle) => Box::new(generated::bicycle::Model::new()),
        ("generated", Case::HydraulicChambers) => {
            Box::new(generated::hydraulic_chambers::Model::new())
        }
        ("generated", Case::Chain(10)) => Box::new(generated::chain_10::Model::new()),
        ("generated", Case::Chain(100)) => Box::new(generated::chain_100::Model::new()),
        #[cfg(big_chains)]
        ("generated", Case::Chain(1000)) => Box::new(generated::chain_1000::Model::new()),
        #[cfg(big_chains)]
        ("generated", Case::Chain(10_000)) => Box::new(generated::chain_10000::Model::new()),
        _ => return None,
    })
}

/// `n` evaluations; kept out of line so a profile shows it as one entry.
#[inline(never)]
fn evaluate(sys: &mut dyn System, t: f64, x: &[f64], dx: &mut [f64], n: u64) {
    for _ in 0..n {
        sys.rhs(black_box(t), black_box(x), dx);
        black_box(&mut *dx);
    }
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let usage = "usage: profile_rhs MODEL [interp|steps|hand|generated] [N]";
    let Some(case) = args.first().and_then(|m| case(m)) else {
        eprintln!("{usage}");
        return ExitCode::from(2);
    };
    let backend = args.get(1).map_or("interp", String::as_str);
    let n: u64 = match args.get(2).map(|s| s.parse()) {
        None => 1_000_000,
        Some(Ok(n)) => n,
        Some(Err(_)) => {
            eprintln!("{usage}");
            return ExitCode::from(2);
        }
    };
    let Some(mut sys) = system(case, backend) else {
        eprintln!("no {backend} backend for {}", case.name());
        return ExitCode::from(2);
    };
    let (t, x) = case.sample(1);
    sys.init_modes(t, &x);
    let mut dx = vec![0.0; sys.n_states()];
    evaluate(sys.as_mut(), t, &x, &mut dx, n);
    if n > 0 && std::env::var_os("PROFILE_RHS_NO_TIMING").is_none() {
        let best = (0..5)
            .map(|_| {
                let started = Instant::now();
                evaluate(sys.as_mut(), t, &x, &mut dx, n);
                started.elapsed().as_secs_f64() * 1e9 / n as f64
            })
            .fold(f64::INFINITY, f64::min);
        println!(
            "{} {backend}: {best:.1} ns/rhs (min of 5 x {n})",
            case.name()
        );
    }
    let checksum: f64 = dx.iter().sum();
    println!("checksum {checksum:e}");
    ExitCode::SUCCESS
}
