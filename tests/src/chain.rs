//! The N-cell mass–spring–damper chain as `.bg` text: the one definition shared by the
//! integration tests (re-exported as `bgc_tests::chain_model`), the benchmark harness
//! and its build script, and the compiler's `pipeline_scale` example, which include
//! this file by `#[path]` because they cannot depend on the tests crate.

use std::fmt::Write as _;

/// A `.bg` model of `n` mass–spring–damper cells in a chain, fixed to the ground at
/// one end and pushed by a constant force at the other: `2n` states.
///
/// Cell `i` is a mass on 1-junction `v{i}`, joined to the previous velocity node by a
/// 0-junction `s{i}` whose relative-velocity 1-junction `r{i}` carries a spring and a
/// damper in parallel.
pub fn chain_model(n: usize) -> String {
    let mut s = String::with_capacity(200 * n + 200);
    s.push_str("model Chain {\n    param m = 1 [kg];\n    param k = 100 [N/m];\n    param c = 0.5 [N*s/m];\n");
    s.push_str("    Sf ground (f = 0);\n    Se push (e = 1 [N]);\n");
    for i in 1..=n {
        let prev = if i == 1 {
            "ground".to_string()
        } else {
            format!("v{}", i - 1)
        };
        let _ = writeln!(
            s,
            "    1 v{i}; I m{i} (m = m); 0 s{i}; 1 r{i}; C k{i} (k = k); R c{i} (r = c);\n    {prev} -> s{i} -> v{i}; v{i} -> m{i}; s{i} -> r{i}; r{i} -> k{i}; r{i} -> c{i};"
        );
    }
    let _ = writeln!(s, "    push -> v{n};");
    let _ = writeln!(s, "    output x_end = k{n}.q;\n    output v_end = m{n}.f;");
    s.push_str("    experiment { stop = 1 [s]; }\n}\n");
    s
}
