//! Which capsule instance a diagnostic was raised in, told at the user's declarations.
//!
//! Every instance of a capsule shares the capsule's text, so a span inside it (`I rotor`
//! in `<stdlib>/mech.bg`) does not say which instance is meant. Each instance keeps the
//! span of its capsule's text (`body`) and of its own declaration (`span`); a
//! diagnostic gets one secondary label per instantiation site, innermost first, so the
//! last one is in the model's own file.

use bgc_parser::{Diagnostic, Label, Span};

use super::{BondGraph, InstanceId};

/// Instantiation sites labelled before the rest of a deep chain is shortened: the
/// innermost and the outermost half of these are kept, the middle is counted in a note.
const MAX_SITES: usize = 8;

impl BondGraph {
    /// `diag` with a label "in instance `path` declared here" at every declaration on
    /// the way from the model to the instance whose capsule text holds its primary
    /// span, innermost first. The instance is looked for outwards from each of `near`
    /// (the instances of the elements the diagnostic is about); a diagnostic whose span
    /// lies in the model itself, or in no capsule of those instances, is returned as it
    /// is. Applying it twice adds nothing the second time.
    pub fn in_instance(
        &self,
        mut diag: Diagnostic,
        near: impl IntoIterator<Item = Option<InstanceId>>,
    ) -> Diagnostic {
        self.place(&mut diag, near);
        diag
    }

    /// [`BondGraph::in_instance`] in place.
    pub fn place(&self, diag: &mut Diagnostic, near: impl IntoIterator<Item = Option<InstanceId>>) {
        let span = diag.primary.span;
        let Some(holder) = near
            .into_iter()
            .find_map(|start| self.instance_holding(span, start))
        else {
            return;
        };
        let chain = self.instantiation_chain(holder);
        let (inner, outer) = if chain.len() > MAX_SITES {
            (MAX_SITES / 2, MAX_SITES - MAX_SITES / 2)
        } else {
            (chain.len(), 0)
        };
        let kept = chain[..inner].iter().chain(&chain[chain.len() - outer..]);
        for &id in kept {
            let instance = &self.instances[id.index()];
            let message = format!("in instance `{}` declared here", instance.path);
            let known = diag
                .secondary
                .iter()
                .any(|label| label.span == instance.span && label.message == message);
            if !known {
                diag.secondary.push(Label {
                    span: instance.span,
                    message,
                });
            }
        }
        if outer > 0 {
            let note = format!(
                "{} instantiation sites between `{}` and `{}` are not shown",
                chain.len() - MAX_SITES,
                self.instances[chain[inner - 1].index()].path,
                self.instances[chain[chain.len() - outer].index()].path,
            );
            if !diag.notes.contains(&note) {
                diag.notes.push(note);
            }
        }
    }

    /// The innermost of `start` and its enclosing instances whose capsule text holds
    /// `span`.
    fn instance_holding(&self, span: Span, start: Option<InstanceId>) -> Option<InstanceId> {
        let mut current = start;
        while let Some(id) = current {
            let instance = &self.instances[id.index()];
            if contains(instance.body, span) {
                return Some(id);
            }
            current = instance.parent;
        }
        None
    }

    /// `id`, its parent, and so on up to the instance the model declares.
    fn instantiation_chain(&self, id: InstanceId) -> Vec<InstanceId> {
        let mut chain = vec![id];
        while let Some(parent) = self.instances[chain[chain.len() - 1].index()].parent {
            chain.push(parent);
        }
        chain
    }
}

fn contains(outer: Span, inner: Span) -> bool {
    outer.file == inner.file && outer.start <= inner.start && inner.end <= outer.end
}
