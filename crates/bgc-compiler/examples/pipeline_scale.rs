//! Times each stage of text → equations for a generated N-cell mass–spring–damper
//! chain and prints a table: `cargo run --release -p bgc-compiler --example
//! pipeline_scale -- 10000 100000` (default N = 1000, 10000, 100000).
//!
//! Wall time comes from `Instant`; CPU time from the thread's scheduler statistics
//! (`/proc/thread-self/schedstat`, nanoseconds on the CPU), which is what matters on
//! a loaded machine where wall time includes waiting for a core. Large files are
//! parsed on several threads, so the CPU time of all threads (`/proc/self/stat`, 10 ms
//! ticks) is shown too.

use std::time::{Duration, Instant};

use bgc_compiler::MemoryWorld;
use bgc_parser::{FileId, Source};

/// The chain's text (`bgc_tests::chain_model`; the tests crate depends on this one, so
/// the file is included rather than the crate).
#[path = "../../../tests/src/chain.rs"]
mod chain;

use chain::chain_model;

/// mimalloc rather than the system allocator: the front end allocates many small
/// objects per element (see the workspace Cargo.toml for the measurement).
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

/// CPU time of this thread so far, when the kernel tells it.
fn thread_cpu() -> Option<Duration> {
    let text = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    let nanos = text.split_whitespace().next()?.parse().ok()?;
    Some(Duration::from_nanos(nanos))
}

/// CPU time of the whole process so far (every thread, finished ones included), in
/// the kernel's clock ticks of 10 ms: the parser parses large files on several threads.
fn process_cpu() -> Option<Duration> {
    let text = std::fs::read_to_string("/proc/self/stat").ok()?;
    // Fields after the parenthesised command name; utime and stime are 14th and 15th.
    let rest = text.rsplit_once(')')?.1;
    let mut fields = rest.split_whitespace().skip(11);
    let utime: u64 = fields.next()?.parse().ok()?;
    let stime: u64 = fields.next()?.parse().ok()?;
    Some(Duration::from_millis((utime + stime) * 10))
}

/// Wall and CPU time of one stage.
struct Stage {
    name: &'static str,
    wall: Duration,
    cpu: Option<Duration>,
    all_cpu: Option<Duration>,
}

fn timed<T>(name: &'static str, stages: &mut Vec<Stage>, run: impl FnOnce() -> T) -> T {
    let cpu_start = thread_cpu();
    let all_start = process_cpu();
    let start = Instant::now();
    let value = run();
    let wall = start.elapsed();
    let cpu = thread_cpu().zip(cpu_start).map(|(end, start)| end - start);
    let all_cpu = process_cpu().zip(all_start).map(|(end, start)| end - start);
    stages.push(Stage {
        name,
        wall,
        cpu,
        all_cpu,
    });
    value
}

fn run(n: usize) -> Vec<Stage> {
    let text = chain_model(n);
    let mut stages = Vec::new();
    let source = Source {
        id: FileId(0),
        name: "chain.bg".to_string(),
        text: text.clone(),
    };
    let parsed = timed("parse (alone)", &mut stages, || {
        bgc_parser::parse(&source).is_ok()
    });
    assert!(parsed, "the generated chain parses");
    let mut world = MemoryWorld::new();
    let main = world.add_file("chain.bg", &text);
    let (graph, diags) = timed("frontend::lower (parse+flatten)", &mut stages, || {
        bgc_compiler::frontend::lower(&mut world, main, None)
    });
    let graph = graph.unwrap_or_else(|| panic!("the chain lowers: {diags:?}"));
    let (assignment, diags) = timed("causality::assign", &mut stages, || {
        bgc_compiler::causality::assign(&graph)
    });
    let assignment = assignment.unwrap_or_else(|| panic!("the chain is causal: {diags:?}"));
    let (system, diags) = timed("equations::generate", &mut stages, || {
        bgc_compiler::equations::generate(&graph, &assignment)
    });
    let system = system.unwrap_or_else(|| panic!("the chain has equations: {diags:?}"));
    println!(
        "N = {n}: {} elements, {} bonds, {} nodes, {} vars, {} states, {} Jacobian entries",
        graph.elements.len(),
        graph.bonds.len(),
        system.nodes.len(),
        system.vars.len(),
        system.states.len(),
        system.jacobian.as_ref().map_or(0, Vec::len)
    );
    // Dropping big graphs is not free; keep it out of the last stage's time.
    drop((system, assignment, graph));
    stages
}

fn print_table(n: usize, stages: &[Stage]) {
    let ms = |d: Duration| d.as_secs_f64() * 1e3;
    let show = |d: Option<Duration>| d.map_or_else(|| "-".to_string(), |d| format!("{:.1}", ms(d)));
    println!(
        "{:<34} {:>12} {:>12} {:>14}",
        "stage", "wall ms", "cpu ms", "all threads ms"
    );
    for stage in stages {
        println!(
            "{:<34} {:>12.1} {:>12} {:>14}",
            stage.name,
            ms(stage.wall),
            show(stage.cpu),
            show(stage.all_cpu)
        );
    }
    // The pipeline is lower + assign + generate (lower parses on its own).
    let pipeline = &stages[1..];
    let wall: Duration = pipeline.iter().map(|s| s.wall).sum();
    let cpu: Option<Duration> = pipeline.iter().map(|s| s.cpu).sum();
    let cpu = cpu.map_or_else(|| "-".to_string(), |d| format!("{:.1}", ms(d)));
    println!(
        "{:<34} {:>12.1} {:>12}",
        format!("total text→equations, N={n}"),
        ms(wall),
        cpu
    );
    println!();
}

fn main() {
    let sizes: Vec<usize> = std::env::args()
        .skip(1)
        .filter_map(|arg| arg.parse().ok())
        .collect();
    let sizes = if sizes.is_empty() {
        vec![1_000, 10_000, 100_000]
    } else {
        sizes
    };
    for n in sizes {
        let stages = run(n);
        print_table(n, &stages);
    }
}
