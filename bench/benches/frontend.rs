//! Front-end benchmarks on the N-cell chain (N = 10² … 10⁵): parse + resolve +
//! flatten, causality + equation generation on the flat graph, and the whole way from
//! text to equations. Growth should be linear; the goal is 10⁵ cells from text to
//! equations in under 1 s.

use bgc_bench::chain_model;
use bgc_compiler::{MemoryWorld, causality, equations, frontend};
use divan::{Bencher, black_box};

fn main() {
    divan::main();
}

const CELLS: [usize; 4] = [100, 1_000, 10_000, 100_000];

/// Every stage allocates afresh, so one call per sample; ten samples bound the run.
#[divan::bench(args = CELLS, sample_count = 10, sample_size = 1)]
fn parse_resolve_flatten(bencher: Bencher, n: usize) {
    let text = chain_model(n);
    bencher.bench_local(|| {
        let mut world = MemoryWorld::new();
        let main = world.add_file("main.bg", black_box(&text));
        frontend::lower(&mut world, main, None)
    });
}

#[divan::bench(args = CELLS, sample_count = 10, sample_size = 1)]
fn causality_and_equations(bencher: Bencher, n: usize) {
    let mut world = MemoryWorld::new();
    let main = world.add_file("main.bg", &chain_model(n));
    let (graph, _) = frontend::lower(&mut world, main, None);
    let graph = graph.expect("the chain compiles");
    bencher.bench_local(|| {
        let (assignment, _) = causality::assign(black_box(&graph));
        let assignment = assignment.expect("the chain has a causal assignment");
        equations::generate(&graph, &assignment)
    });
}

#[divan::bench(args = CELLS, sample_count = 10, sample_size = 1)]
fn text_to_equations(bencher: Bencher, n: usize) {
    let text = chain_model(n);
    bencher.bench_local(|| bgc_bench::compile(black_box(&text)));
}
