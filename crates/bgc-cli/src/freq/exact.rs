//! Exact linearization of an [`ode::System`] at a point: A from the compiler's
//! symbolic Jacobian (run by the interpreter), or by dual numbers when the model has
//! none (algebraic loops); B, C and D by dual numbers along the states and the input
//! parameter. Exact to round-off, so `bgc freq` matches closed forms to ~1e-12.

use bgc_compiler::interp::Program;
use bgc_compiler::{ode, ode_eval};
use bgc_runtime::System as _;
use nalgebra::{DMatrix, DVector};

use super::Linear;
use super::dual::{At, Direction, tangent};

/// The operating point and what to differentiate by.
pub struct Operating<'a> {
    pub system: &'a ode::System,
    /// Parameter overrides (by name), as on the command line.
    pub overrides: &'a [(String, f64)],
    /// The parameter the input `u` is (a hidden hook added to a source, or a model
    /// parameter).
    pub input: &'a str,
    /// Which output is `y`.
    pub output: usize,
    pub t: f64,
    /// The state to linearize around; `None`: the initial state.
    pub x: Option<&'a [f64]>,
}

/// `A, B, C, D` at the point, or a plain message when the overrides are wrong or the
/// input is not a parameter.
pub fn linearize_exact(op: &Operating<'_>) -> Result<Linear, String> {
    let sys = op.system;
    let params = ode_eval::param_values(sys, op.overrides)?;
    let Some(input) = sys.params.iter().position(|p| p.name == op.input) else {
        return Err(format!("no parameter `{}`", op.input));
    };
    // A model without outputs records its states (see `run::output_names`).
    let state_output = sys.outputs.is_empty();
    let n_outputs = if state_output {
        sys.states.len()
    } else {
        sys.outputs.len()
    };
    if op.output >= n_outputs {
        return Err(format!("no output number {}", op.output));
    }
    let x: Vec<f64> = match op.x {
        Some(x) => x.to_vec(),
        None => ode_eval::initial_states(sys, &params),
    };
    let n = x.len();
    let modes = ode_eval::initial_modes(sys, op.t, &x, &params);
    let at = At {
        t: op.t,
        x: &x,
        params: &params,
        modes: &modes,
    };
    let fixed: Vec<bool> = sys
        .params
        .iter()
        .map(|p| op.overrides.iter().any(|(name, _)| *name == p.name))
        .collect();
    let no_params = vec![0.0; sys.params.len()];
    let mut c = DVector::zeros(n);
    let mut a_dual = DMatrix::zeros(n, n);
    for j in 0..n {
        let mut seed = vec![0.0; n];
        seed[j] = 1.0;
        let column = tangent(
            sys,
            &at,
            &Direction {
                states: &seed,
                params: &no_params,
                fixed: &fixed,
            },
        );
        c[j] = if state_output {
            f64::from(j == op.output)
        } else {
            column.outputs[op.output]
        };
        for (i, &d) in column.derivatives.iter().enumerate() {
            a_dual[(i, j)] = d;
        }
    }
    let mut input_seed = no_params.clone();
    input_seed[input] = 1.0;
    let by_input = tangent(
        sys,
        &at,
        &Direction {
            states: &vec![0.0; n],
            params: &input_seed,
            fixed: &fixed,
        },
    );
    let a = symbolic_jacobian(sys, op.overrides, op.t, &x, &modes)?.unwrap_or(a_dual);
    Ok(Linear {
        a,
        b: DVector::from_vec(by_input.derivatives),
        c,
        d: if state_output {
            0.0
        } else {
            by_input.outputs[op.output]
        },
    })
}

/// The compiler's symbolic Jacobian evaluated by the interpreter at (t, x) with the
/// given modes; `None` when the model has none.
fn symbolic_jacobian(
    sys: &ode::System,
    overrides: &[(String, f64)],
    t: f64,
    x: &[f64],
    modes: &[f64],
) -> Result<Option<DMatrix<f64>>, String> {
    let Some(entries) = &sys.jacobian else {
        return Ok(None);
    };
    let mut program = Program::new(sys, overrides).map_err(|e| e.to_string())?;
    // The held floors and ceils at (t, x); then the modes as given.
    program.init_modes(t, x);
    for (i, &m) in modes.iter().take(sys.relations.len()).enumerate() {
        program.set_mode(i, m != 0.0);
    }
    let mut values = vec![0.0; entries.len()];
    program.jacobian(t, x, &mut values);
    let n = x.len();
    let mut a = DMatrix::zeros(n, n);
    for (e, v) in entries.iter().zip(values) {
        a[(e.row as usize, e.col as usize)] = v;
    }
    Ok(Some(a))
}
