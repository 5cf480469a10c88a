//! Pipeline benchmarks.
fn main() {}
