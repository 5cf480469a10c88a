//! Parses the N-cell chain of `tests/src/chain.rs` (the text issue #2 measures) and
//! prints the best of a few runs: `cargo run --release -p bgc-parser --example
//! parse_chain -- [N] [RUNS]` (default 100000, 3). Also the driver for callgrind.

use std::time::{Duration, Instant};

use bgc_parser::{FileId, Source, parse};

/// mimalloc rather than the system allocator: the front end allocates many small
/// objects per element (see the workspace Cargo.toml for the measurement).
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

/// The chain's text; the tests crate depends on this one, so the file is included.
#[path = "../../../tests/src/chain.rs"]
mod chain;

/// CPU time of the whole process so far (all threads), from `/proc/self/stat` ticks.
fn process_cpu() -> Option<Duration> {
    let text = std::fs::read_to_string("/proc/self/stat").ok()?;
    let rest = text.rsplit_once(')')?.1;
    let mut fields = rest.split_whitespace().skip(11);
    let utime: u64 = fields.next()?.parse().ok()?;
    let stime: u64 = fields.next()?.parse().ok()?;
    Some(Duration::from_millis((utime + stime) * 10))
}

fn main() {
    let mut args = std::env::args().skip(1);
    let n: usize = args.next().and_then(|a| a.parse().ok()).unwrap_or(100_000);
    let runs: usize = args.next().and_then(|a| a.parse().ok()).unwrap_or(3);
    let source = Source {
        id: FileId(0),
        name: "chain.bg".to_string(),
        text: chain::chain_model(n),
    };
    let mut best_wall = Duration::MAX;
    let mut best_cpu = Duration::MAX;
    for _ in 0..runs {
        let cpu = process_cpu();
        let start = Instant::now();
        // Dropping the AST is part of what a caller pays (as in `pipeline_scale`).
        let parsed = parse(&source).is_ok();
        let wall = start.elapsed();
        let cpu = process_cpu().zip(cpu).map(|(end, start)| end - start);
        if !parsed {
            println!("the chain does not parse");
            return;
        }
        best_wall = best_wall.min(wall);
        best_cpu = best_cpu.min(cpu.unwrap_or(Duration::MAX));
    }
    println!(
        "N = {n}: {} bytes, best of {runs}: {:.1} ms wall, {:.1} ms CPU (all threads, 10 ms ticks)",
        source.text.len(),
        best_wall.as_secs_f64() * 1e3,
        best_cpu.as_secs_f64() * 1e3
    );
}
