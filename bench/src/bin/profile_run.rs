//! A profiling driver for the runtime's per-step overhead: runs whole simulations of a
//! hand-written model (`bicycle` or `quarter_car`) through `bgc_runtime::simulate`, with
//! the model's own experiment settings, and prints the stats and the min-of-N times.
//!
//! `cargo run --release -p bgc-bench --bin profile_run [bicycle|quarter_car] [N] [K]`:
//! N rounds of K runs each. Printed: the fastest single run's wall time, and the least
//! CPU time per run over the rounds (the thread's CPU clock in /proc ticks only every
//! few ms, so it is read per round; make a round last 100 ms or more). Under
//! `valgrind --tool=callgrind` use N = K = 1: the count is then one whole run plus
//! compiling the model's text for its options (run N = 0 to measure that part alone).

use std::time::{Duration, Instant};

use bgc_bench::{Case, hand, options};
use bgc_runtime::{Options, System, Trace, simulate};

fn main() {
    let mut args = std::env::args().skip(1);
    let model = args.next().unwrap_or_else(|| "bicycle".to_string());
    let runs: usize = match args.next().map(|n| n.parse()) {
        None => 10,
        Some(Ok(n)) => n,
        Some(Err(err)) => {
            eprintln!("profile_run: N must be a count: {err}");
            std::process::exit(2);
        }
    };
    let (case, make): (Case, fn() -> Box<dyn System>) = match model.as_str() {
        "bicycle" => (Case::Bicycle, || Box::new(hand::Bicycle::new())),
        "quarter_car" => (Case::QuarterCar, || Box::new(hand::QuarterCar::new())),
        other => {
            eprintln!("profile_run: unknown model {other:?} (bicycle, quarter_car)");
            std::process::exit(2);
        }
    };
    let per_round: u32 = match args.next().map(|n| n.parse()) {
        None => 1,
        Some(Ok(n)) if n > 0 => n,
        Some(_) => {
            eprintln!("profile_run: K must be a positive count");
            std::process::exit(2);
        }
    };
    let opts = options(&case.system(), None);
    let mut wall = Vec::with_capacity(runs);
    let mut cpu = Vec::with_capacity(runs);
    let mut last = None;
    for _ in 0..runs {
        let c0 = thread_cpu();
        for _ in 0..per_round {
            let (w, trace) = timed(&opts, make);
            wall.push(w);
            last = Some(trace);
        }
        cpu.push(thread_cpu().saturating_sub(c0) / per_round);
    }
    let Some(trace) = last else {
        return;
    };
    if let Err(err) = &trace.status {
        eprintln!("profile_run: {model} failed: {err}");
        std::process::exit(1);
    }
    let s = &trace.stats;
    println!(
        "{model}: steps {} rejected {} rhs {} events {} rows {}",
        s.steps,
        s.rejected,
        s.rhs_evals,
        s.events,
        trace.len()
    );
    let min = |v: &[Duration]| v.iter().min().copied().unwrap_or_default();
    println!(
        "{runs} x {per_round} runs: min wall {:.3} ms, min cpu/run {:.3} ms",
        min(&wall).as_secs_f64() * 1e3,
        min(&cpu).as_secs_f64() * 1e3
    );
}

/// One whole run: (wall time, trace).
fn timed(opts: &Options, make: fn() -> Box<dyn System>) -> (Duration, Trace) {
    let mut sys = make();
    let started = Instant::now();
    let trace = simulate(sys.as_mut(), opts, &mut |_| {});
    (started.elapsed(), trace)
}

/// This thread's CPU time from /proc (Linux; zero elsewhere). `schedstat`'s first
/// field is in nanoseconds but only brought up to date at scheduler ticks.
fn thread_cpu() -> Duration {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next()?.parse().ok())
        .map_or(Duration::ZERO, Duration::from_nanos)
}
