//! The `bgc` binary.

fn main() {}
