//! The equations stage: a causal bond graph to the `ode::System` IR.
//!
//! 1. `storage::classify`: which storage elements hold states, which are dependent;
//! 2. `element_laws::define_all`: every bond variable and signal gets its defining
//!    expression, in the causal form its element's strokes give (R laws inverted
//!    symbolically where needed, else solved implicitly);
//! 3. `storage::define_time_derivatives`: the time derivatives dependent storage needs;
//! 4. `order`: strongly connected components in causal order; loops are torn and
//!    solved symbolically when affine, else become Newton blocks (`loops`);
//! 5. `assemble::assemble`: the final DAG, variables, relations, outputs, Jacobian.

mod assemble;
mod codes;
mod constants;
mod context;
mod dag;
mod derive;
mod element_laws;
mod events;
mod intern;
mod invert;
mod jacobian;
mod loops;
mod memo;
mod rebuild;
mod sort;
mod storage;
#[cfg(test)]
mod tests;

use bgc_parser::{Diagnostic, has_errors};

use crate::causality::Assignment;
use crate::graph::BondGraph;
use crate::ode;
use context::Ctx;
use loops::Block;

pub use codes::*;
pub use dag::fold;

/// Generate the equations of a causal bond graph. The diagnostics hold notes and
/// warnings for what was done (loops solved, laws inverted numerically, dependent
/// storage eliminated) and errors only where no solution exists; the system is `None`
/// exactly when there is an error.
pub fn generate(
    graph: &BondGraph,
    assignment: &Assignment,
) -> (Option<ode::System>, Vec<Diagnostic>) {
    assert_eq!(
        assignment.effort_by.len(),
        graph.bonds.len(),
        "assignment does not match the graph"
    );
    let mut ctx = Ctx::new(graph, assignment);
    storage::classify(&mut ctx);
    element_laws::define_all(&mut ctx);
    if !has_errors(&ctx.diags) {
        storage::define_time_derivatives(&mut ctx);
    }
    if has_errors(&ctx.diags) {
        return (None, ctx.diags);
    }
    let (blocks, deps) = order(&mut ctx);
    if has_errors(&ctx.diags) {
        return (None, ctx.diags);
    }
    let system = assemble::assemble(&mut ctx, &blocks, &deps);
    if has_errors(&ctx.diags) {
        return (None, ctx.diags);
    }
    (Some(system), ctx.diags)
}

/// The unknowns in causal order, loops resolved, and the dependency rows of the
/// assignments outside loops (see [`Deps`]).
#[inline(never)]
fn order(ctx: &mut Ctx<'_>) -> (Vec<Block>, Deps) {
    let deps = sort::dependencies(ctx);
    let undefined = ctx.unknowns.iter().position(|u| u.def.is_none());
    if let Some(u) = undefined {
        let name = ctx.name(u as u32);
        ctx.diags.push(Diagnostic::error(
            codes::UNDEFINED_QUANTITY,
            ctx.graph.span,
            format!("no element defines `{name}` under this causality"),
        ));
        return (Vec::new(), Deps::default());
    }
    let mut blocks = Vec::with_capacity(ctx.unknowns.len());
    let mut current = vec![true; ctx.unknowns.len()];
    sort::for_each_component(&deps, |members| {
        let first = members[0];
        if members.len() == 1
            && !sort::is_self_loop(&deps, first as usize)
            && matches!(
                ctx.unknowns[first as usize].def,
                Some(context::Def::Explicit(_))
            )
        {
            blocks.push(Block::Assign(first));
        } else {
            // Solving the loop may redefine its members.
            for &m in members {
                current[m as usize] = false;
            }
            blocks.extend(loops::solve_loop(ctx, &deps, members));
        }
    });
    let deps = Deps {
        rows: Some(deps),
        current,
    };
    (blocks, deps)
}

/// The unknowns each definition reads, as `sort::dependencies` found them, kept for
/// `assemble` to count uses without walking every definition again; `current[u]` is
/// false where the row may no longer match the definition (loop members).
#[derive(Default)]
pub(crate) struct Deps {
    rows: Option<sort::Rows>,
    current: Vec<bool>,
}

impl Deps {
    /// The distinct unknowns `u`'s definition reads, when still known.
    fn row(&self, u: u32) -> Option<&[u32]> {
        let rows = self.rows.as_ref()?;
        self.current
            .get(u as usize)
            .copied()
            .unwrap_or(false)
            .then(|| rows.row(u as usize))
    }
}
