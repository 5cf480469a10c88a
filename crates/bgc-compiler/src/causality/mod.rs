//! Causality assignment (SCAP) on the flat bond graph, and causal-conflict diagnostics.
//!
//! The order follows LANGUAGE.md §9: (1) sources and detectors, whose causality is
//! fixed (Se/MSe/Df impose effort, Sf/MSf/De impose flow); (2) storage elements in
//! integral causality (I receives effort, C receives flow), in declaration order;
//! (3) resistors: first those given a single nonlinear law form, in that form's
//! causality, then the rest; (4) any bond still open, between junctions and two-ports.
//! Propagation through junctions, TF and GY follows every step. A choice whose
//! propagation would end in a conflict is reversed; a storage element that cannot get
//! integral causality ends in derivative causality.
//!
//! Preferred (single-form) resistors come after the storage elements, not with the
//! sources: honouring an R's law form first could push a C or I into derivative
//! causality (Sf, R and C on one 0-junction), which costs far more than inverting the
//! R's law.
//!
//! Derivative causality and algebraic loops are not errors here; [`Report`] lists them
//! for the equations stage, which reports them. Only conflicts are diagnosed.

mod assignment;
pub mod codes;
mod conflict;
#[cfg(test)]
mod conflict_tests;
mod laws;
mod propagate;
mod scap;
#[cfg(test)]
pub(crate) mod test_graph;
#[cfg(test)]
mod tests;
mod topology;

pub use assignment::{Assignment, Side};

use bgc_parser::Diagnostic;

use crate::graph::{BondGraph, BondId, ElementId, ElementKind};

/// What the assignment had to do beyond following preferences, for the equations
/// stage and for notes.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Report {
    /// I and C elements in derivative causality, in declaration order.
    pub derivative: Vec<ElementId>,
    /// Bonds whose causality was chosen rather than forced by propagation: resistor
    /// choices and open junction bonds, in the order chosen. Each closes a zero-order
    /// causal path, i.e. an algebraic loop for the equations stage.
    pub arbitrary: Vec<BondId>,
    /// Resistors given a single law form but used in the other causality (their law
    /// must be inverted), in declaration order.
    pub against_law: Vec<ElementId>,
    /// The bonds at which conflicts happen, in order of the diagnostics.
    pub conflicts: Vec<BondId>,
}

/// Everything causality assignment finds.
#[derive(Clone, Debug)]
pub struct Outcome {
    /// `None` exactly when there is a conflict.
    pub assignment: Option<Assignment>,
    pub report: Report,
    /// One error per independent conflict, in a deterministic order.
    pub diagnostics: Vec<Diagnostic>,
}

/// Assigns a causal stroke to every bond. `None` only when a conflict makes the
/// equations impossible (with one diagnostic per conflict).
pub fn assign(graph: &BondGraph) -> (Option<Assignment>, Vec<Diagnostic>) {
    let outcome = assign_with_report(graph);
    (outcome.assignment, outcome.diagnostics)
}

/// [`assign`], plus which storage elements ended in derivative causality, which
/// bonds were chosen arbitrarily, and where the conflicts are.
pub fn assign_with_report(graph: &BondGraph) -> Outcome {
    let topo = topology::Topology::new(graph);
    let mut run = scap::Scap::new(graph, &topo);
    run.run();
    let diagnostics: Vec<Diagnostic> = run
        .conflicts
        .iter()
        .map(|conflict| conflict::diagnose(graph, &run.cause, conflict))
        .collect();
    let mut report = Report {
        arbitrary: run.arbitrary.clone(),
        ..Report::default()
    };
    for conflict in &run.conflicts {
        for bond in conflict.bonds(graph) {
            if !report.conflicts.contains(&bond) {
                report.conflicts.push(bond);
            }
        }
    }
    let effort_by: Vec<Side> = run
        .effort_by
        .iter()
        .map(|side| side.expect("phase 4 assigns every open bond"))
        .collect();
    let assignment = Assignment { effort_by };
    // On the compact arrays, with the resistors' law forms phase 3 read.
    let imposes_effort = |id: ElementId| {
        let bond = topo.first_port(id)?;
        Some(topo.side(id, bond) == assignment.effort_by[bond.index()])
    };
    for (index, &kind) in topo.kinds.iter().enumerate() {
        let id = ElementId(index as u32);
        match (kind, imposes_effort(id)) {
            (ElementKind::I, Some(true)) | (ElementKind::C, Some(false)) => {
                report.derivative.push(id)
            }
            _ => {}
        }
    }
    for &(id, laws) in &run.resistors {
        if imposes_effort(id).is_some_and(|effort| laws.is_against(effort)) {
            report.against_law.push(id);
        }
    }
    let assignment = diagnostics.is_empty().then_some(assignment);
    Outcome {
        assignment,
        report,
        diagnostics,
    }
}
