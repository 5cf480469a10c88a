//! Fuzz target: the bytes choose a generated bond graph that is compiled and run
//! briefly by the interpreter with a byte-chosen solver (the body, `interp`, is in
//! tests/src/fuzz_bodies.rs, which the CI smoke run `tests/suite/fuzz_smoke.rs` also
//! drives).
#![no_main]

#[path = "../../tests/src/generator.rs"]
#[allow(dead_code)]
mod generator;

#[path = "../../tests/src/fuzz_bodies.rs"]
#[allow(dead_code)]
mod fuzz_bodies;

libfuzzer_sys::fuzz_target!(|data: &[u8]| fuzz_bodies::interp(data));
