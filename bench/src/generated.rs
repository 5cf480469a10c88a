//! The generated Rust of the benchmarked models, one module each (`quarter_car`,
//! `bicycle`, `hydraulic_chambers`, `chain_10`, `chain_100`, and `chain_1000` and
//! `chain_10000` with `BGC_BENCH_BIG_CHAINS=1`), each holding a `Model:
//! bgc_runtime::System`. Written by `build.rs`; rebuilt whenever the compiler or a
//! model changes.

include!(concat!(env!("OUT_DIR"), "/generated.rs"));
