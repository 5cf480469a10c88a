//! Phase one of flattening: walk the model and, recursively, every capsule instance,
//! declaring names, creating elements, params, signals and instances, and queueing
//! every expression for phase two (`exprs`), which runs once all names exist.

use std::collections::{HashMap, HashSet};

use bgc_parser::ast::{self, Stmt};
use bgc_parser::{Diagnostic, Span};

use super::codes;
use super::imports::{ItemRef, Modules};
use super::names::{did_you_mean, or_list};
use super::scope::{Declared, Entry, Link, NameMap, PortSlot, Scope, ScopeId, compact};
use super::size::{CapsuleRef, INSTANCE_COST, MAX_ELEMENTS, Sizes};
use crate::graph::{
    BondGraph, Element, ElementKind, Expr, Instance, InstanceId, Param, ParamId, Ports, Signal,
    SignalId, SignalKind,
};

/// Capsules nested deeper than this are refused with a diagnostic, which keeps the
/// recursive walk far from the end of the stack.
pub const MAX_NESTING: usize = 256;

/// An expression waiting for phase two, with the scope it is read in.
#[derive(Debug)]
pub enum Pending<'a> {
    Param {
        id: ParamId,
        value: &'a ast::Expr,
        scope: ScopeId,
    },
    Signal {
        id: SignalId,
        value: &'a ast::Expr,
        scope: ScopeId,
    },
}

/// The instance declaration being expanded, seen from inside the capsule.
#[derive(Clone, Copy, Debug)]
pub struct Call<'a> {
    pub parent: ScopeId,
    pub decl: &'a ast::Decl,
}

/// All state of one flattening run.
#[derive(Debug)]
pub struct Flattener<'a> {
    pub modules: &'a Modules,
    pub diags: Vec<Diagnostic>,
    pub graph: BondGraph,
    pub scopes: Vec<Scope<'a>>,
    pub links: Vec<Link>,
    pub ports: Vec<PortSlot>,
    /// Per element: its declaration and the scope it was declared in.
    pub element_decls: Vec<(&'a ast::Decl, ScopeId)>,
    pub pending: Vec<Pending<'a>>,
    /// The model's experiment block, if any.
    pub experiment: Option<&'a [ast::Setting]>,
    /// Elements at a bond whose other end was wrong: their bond counts are not
    /// checked, since the count error would only repeat the first one.
    pub excused: HashSet<crate::graph::ElementId>,
    /// Functions in a call cycle (already reported): calls to them stay silent.
    pub recursive_fns: HashSet<(usize, usize)>,
    /// Capsules on the current instantiation path (module, item index).
    active: Vec<(usize, usize)>,
    /// Predicted element counts per capsule.
    sizes: Sizes,
    /// An instance was refused for crossing [`MAX_ELEMENTS`] (reported once).
    refused_large: bool,
    /// Kind names already reported unknown (R015), by span: a capsule body is
    /// flattened once per instance, and its text's mistake is reported once.
    unknown_kinds: HashSet<Span>,
}

/// The built-in kind spelled `name`, if it is one.
/// By bytes: a name's bytes need no UTF-8 check (see `ast::Name::as_bytes`).
pub fn builtin_kind(name: &(impl AsRef<[u8]> + ?Sized)) -> Option<ElementKind> {
    use ElementKind::*;
    let kind = match name.as_ref() {
        b"0" => Zero,
        b"1" => One,
        b"I" => I,
        b"C" => C,
        b"R" => R,
        b"Se" => Se,
        b"Sf" => Sf,
        b"TF" => TF,
        b"GY" => GY,
        b"MSe" => MSe,
        b"MSf" => MSf,
        b"MR" => MR,
        b"MTF" => MTF,
        b"MGY" => MGY,
        b"De" => De,
        b"Df" => Df,
        _ => return None,
    };
    Some(kind)
}

const BUILTIN_KINDS: &[&str] = &[
    "0", "1", "I", "C", "R", "Se", "Sf", "TF", "GY", "MSe", "MSf", "MR", "MTF", "MGY", "De", "Df",
];

impl<'a> Flattener<'a> {
    pub fn new(modules: &'a Modules, name: &str, span: Span) -> Flattener<'a> {
        let graph = BondGraph {
            name: name.to_string(),
            params: Vec::new(),
            elements: Vec::new(),
            bonds: Vec::new(),
            signals: Vec::new(),
            outputs: Vec::new(),
            instances: Vec::new(),
            experiment: Default::default(),
            span,
        };
        Flattener {
            modules,
            diags: Vec::new(),
            graph,
            scopes: Vec::new(),
            links: Vec::new(),
            ports: Vec::new(),
            element_decls: Vec::new(),
            pending: Vec::new(),
            experiment: None,
            recursive_fns: HashSet::new(),
            excused: HashSet::new(),
            active: Vec::new(),
            sizes: Sizes::default(),
            refused_large: false,
            unknown_kinds: HashSet::new(),
        }
    }

    /// Expand `component` (the model when `call` is `None`) into the graph; returns
    /// its scope. Children are expanded before this component's bonds are joined, so
    /// their ports' directions are known by then.
    pub fn instantiate(
        &mut self,
        module: usize,
        component: &'a ast::Component,
        prefix: String,
        instance: Option<InstanceId>,
        call: Option<Call<'a>>,
    ) -> ScopeId {
        let scope = self.scopes.len();
        let first_diag = self.diags.len();
        let (names, ends, bond_stmts) = self.reserve_for(component);
        self.scopes.push(Scope {
            prefix,
            module,
            component,
            instance,
            names: NameMap::with_capacity_and_hasher(names, Default::default()),
            ports: Vec::new(),
        });
        let mut args = self.instance_args(call);
        let mut children = Vec::new();
        let mut chains = Vec::with_capacity(bond_stmts);
        // The entry each bond end's first name has when its statement is read: the
        // names a bond joins are mostly declared just before it, so their table slots
        // are still in cache then, and not after the whole body (a miss each in a
        // model of 10^5 cells). `None` is looked up again once every name exists.
        let mut early: Vec<Option<Entry>> = Vec::with_capacity(ends);
        for stmt in &component.body {
            match stmt {
                Stmt::Port { names, span, .. } => self.declare_ports(scope, names, *span),
                Stmt::Param {
                    doc,
                    name,
                    value,
                    span,
                } => {
                    let id = ParamId(self.graph.params.len() as u32);
                    self.graph.params.push(Param {
                        name: self.scopes[scope].path(&name.name),
                        value: Expr::Const(f64::NAN),
                        overridable: call.is_none(),
                        doc: doc.clone(),
                        span: *span,
                        instance: self.scopes[scope].instance,
                    });
                    self.declare(scope, name, Entry::Param(id));
                    if let Some(value) = self.value_source(
                        scope,
                        call,
                        &mut args,
                        name,
                        value.as_deref(),
                        "parameter",
                    ) {
                        self.pending.push(Pending::Param {
                            id,
                            value: value.0,
                            scope: value.1,
                        });
                    }
                }
                Stmt::Input {
                    doc,
                    name,
                    default,
                    span,
                } => {
                    let id = self.add_signal(scope, name, SignalKind::Input, doc, *span);
                    self.declare(scope, name, Entry::Input(id));
                    if let Some(value) =
                        self.value_source(scope, call, &mut args, name, default.as_deref(), "input")
                    {
                        self.pending.push(Pending::Signal {
                            id,
                            value: value.0,
                            scope: value.1,
                        });
                    }
                }
                Stmt::Output {
                    doc,
                    name,
                    value,
                    span,
                } => {
                    let id = self.add_signal(scope, name, SignalKind::Output, doc, *span);
                    self.declare(scope, name, Entry::Output(id));
                    self.pending.push(Pending::Signal { id, value, scope });
                    if !component.is_capsule {
                        if name.name == "t" {
                            self.diags.push(
                                Diagnostic::error(
                                    codes::TIME_COLUMN_OUTPUT,
                                    name.span,
                                    "an output named `t` would repeat the time column `t`",
                                )
                                .with_hint("name it after what it measures"),
                            );
                        }
                        self.graph.outputs.push(id);
                    }
                }
                Stmt::Experiment { settings, span } => {
                    self.take_experiment(component, call, settings, *span)
                }
                Stmt::Decl(decl) => {
                    if let Some(child) = self.declare_decl(scope, decl) {
                        children.push(child);
                    }
                }
                Stmt::Bonds(chain) => {
                    let first_link = self.links.len();
                    for pair in chain.ends.windows(2) {
                        self.links.push(Link {
                            bond: None,
                            span: pair[0].span().to(pair[1].span()),
                        });
                    }
                    if let Some(name) = &chain.name {
                        self.declare(scope, name, Entry::Bond(compact(first_link)));
                    }
                    let first_end = early.len();
                    let names = &self.scopes[scope];
                    early.extend(
                        chain
                            .ends
                            .iter()
                            .map(|end| names.get(&end.segments[0].name)),
                    );
                    // As `u32`: 16 bytes a chain instead of 24 (5 * 10^5 chains).
                    chains.push((chain, compact(first_link), compact(first_end)));
                }
            }
        }
        if call.is_some() {
            self.report_unknown_args(&args, component);
        }
        for (chain, first_link, first_end) in chains {
            let (first_link, first_end) = (first_link as usize, first_end as usize);
            let early = &early[first_end..first_end + chain.ends.len()];
            self.connect_chain(scope, chain, first_link, early);
        }
        self.check_own_ports(scope);
        for child in children {
            self.check_child_ports(child);
        }
        self.place_since(first_diag, instance);
        scope
    }

    /// Label the diagnostics from `first` on with the instantiation sites of the
    /// instance they were raised in, looked for outwards from `instance` (see
    /// [`BondGraph::in_instance`]). One an inner instance labelled already gains
    /// nothing.
    pub fn place_since(&mut self, first: usize, instance: Option<InstanceId>) {
        if instance.is_none() {
            return;
        }
        for diag in &mut self.diags[first..] {
            self.graph.place(diag, [instance]);
        }
    }

    /// Expand capsule `index` of `module` on its own, as if instantiated once with its
    /// defaults, each port standing for an open connection: a port's merged bond ends
    /// at a junction of its own, so the elements inside count that bond as a model's
    /// instance would. Returns its scope.
    pub fn instantiate_alone(&mut self, module: usize, index: usize) -> ScopeId {
        let component = self.modules.component(module, index);
        self.active.push((module, index));
        let scope = self.instantiate(module, component, String::new(), None, None);
        self.active.pop();
        for port in self.scopes[scope].ports.clone() {
            let slot = &self.ports[port];
            let (Some(inner), Some(direction), Some(span)) =
                (slot.inner, slot.direction, slot.inside_bond)
            else {
                continue;
            };
            let open = crate::graph::End {
                element: crate::graph::ElementId(self.graph.elements.len() as u32),
                port: 0,
            };
            self.graph.elements.push(Element {
                name: slot.path.clone().into_boxed_str(),
                kind: ElementKind::Zero,
                laws: Box::default(),
                modulus: None,
                initial: None,
                ports: Ports::new(),
                instance: None,
                doc: None,
                span: slot.span,
            });
            let (from, to) = match direction {
                super::scope::Direction::Enter => (open, inner),
                super::scope::Direction::Leave => (inner, open),
            };
            let links = slot.links.clone();
            self.create_bond(from, to, span, None, links);
        }
        scope
    }

    /// Reserve room for the component's own elements and links, so that a model of
    /// 10^5 cells does not copy its tables over and over while growing them; returns
    /// how many names its scope will hold, how many bond ends it writes and in how
    /// many statements.
    fn reserve_for(&mut self, component: &ast::Component) -> (usize, usize, usize) {
        let (mut names, mut elements, mut links, mut ends, mut chains) = (0, 0, 0, 0, 0);
        for stmt in &component.body {
            match stmt {
                Stmt::Decl(_) => {
                    names += 1;
                    elements += 1;
                }
                Stmt::Bonds(chain) => {
                    names += usize::from(chain.name.is_some());
                    links += chain.ends.len().saturating_sub(1);
                    ends += chain.ends.len();
                    chains += 1;
                }
                Stmt::Port { names: ports, .. } => names += ports.len(),
                Stmt::Param { .. } | Stmt::Input { .. } | Stmt::Output { .. } => names += 1,
                Stmt::Experiment { .. } => {}
            }
        }
        self.graph.elements.reserve(elements);
        self.element_decls.reserve(elements);
        self.links.reserve(links);
        self.graph.bonds.reserve(links);
        (names, ends, chains)
    }

    fn add_signal(
        &mut self,
        scope: ScopeId,
        name: &ast::Ident,
        kind: SignalKind,
        doc: &Option<String>,
        span: Span,
    ) -> SignalId {
        let id = SignalId(self.graph.signals.len() as u32);
        self.graph.signals.push(Signal {
            name: self.scopes[scope].path(&name.name),
            kind,
            value: Expr::Const(f64::NAN),
            doc: doc.clone(),
            span,
            instance: self.scopes[scope].instance,
        });
        id
    }

    /// Enter `name` into the scope's namespace; a clash is reported at the second one,
    /// and `false` says the declaration is unreachable by name.
    /// One hash per name (the entry API): a large model declares hundreds of thousands.
    pub fn declare(&mut self, scope: ScopeId, name: &'a ast::Ident, entry: Entry) -> bool {
        let first = match self.scopes[scope].names.entry(Declared(name)) {
            std::collections::hash_map::Entry::Vacant(vacant) => {
                vacant.insert(entry);
                if name.name == "t" || name.name == "pi" {
                    self.warn_hidden_builtin(name);
                }
                return true;
            }
            std::collections::hash_map::Entry::Occupied(occupied) => occupied.key().0.span,
        };
        self.diags.push(
            Diagnostic::error(
                codes::DUPLICATE_NAME,
                name.span,
                format!("`{}` is declared more than once", name.name),
            )
            .with_secondary(first, "first declared here")
            .with_note("elements, junctions, named bonds, ports, params, inputs and outputs share one namespace"),
        );
        false
    }

    /// A name `t` or `pi` is an ordinary name, and the nearest declaration wins, so
    /// every `t` of this model or capsule now reads it instead of time.
    fn warn_hidden_builtin(&mut self, name: &ast::Ident) {
        let what = if name.name == "t" { "time" } else { "π" };
        self.diags.push(
            Diagnostic::warning(
                codes::HIDES_BUILTIN,
                name.span,
                format!(
                    "`{0}` declared here hides {what}: `{0}` in this scope reads it instead",
                    name.name
                ),
            )
            .with_hint("choose another name"),
        );
    }

    fn declare_ports(&mut self, scope: ScopeId, names: &'a [ast::Ident], span: Span) {
        if !self.scopes[scope].component.is_capsule {
            self.diags.push(
                Diagnostic::error(codes::PORT_IN_MODEL, span, "a model has no power ports")
                    .with_hint("declare it as a `capsule` to give it ports"),
            );
            // Declared as broken, so bonds to them stay silent instead of "unknown name".
            for name in names {
                self.declare(scope, name, Entry::Broken);
            }
            return;
        }
        for name in names {
            let id = self.ports.len();
            self.ports.push(PortSlot {
                path: self.scopes[scope].path(&name.name),
                span: name.span,
                direction: None,
                inner: None,
                inside_bond: None,
                links: Vec::new(),
                outside_bond: None,
            });
            // A repeated port cannot be bonded by name: leaving it off the list keeps
            // "no inside bond" from repeating the clash.
            if self.declare(scope, name, Entry::Port(compact(id))) {
                self.scopes[scope].ports.push(id);
            }
        }
    }

    /// The instance's arguments by name (a repeated one is reported).
    fn instance_args(&mut self, call: Option<Call<'a>>) -> HashMap<&'a str, &'a ast::Arg> {
        let mut args: HashMap<&'a str, &'a ast::Arg> = HashMap::new();
        let Some(call) = call else { return args };
        for arg in &call.decl.args {
            if let Some(first) = args.get(arg.name.name.as_str()) {
                self.diags.push(
                    Diagnostic::error(
                        codes::DUPLICATE_ARGUMENT,
                        arg.name.span,
                        format!("argument `{}` is given twice", arg.name.name),
                    )
                    .with_secondary(first.name.span, "first given here"),
                );
                continue;
            }
            args.insert(&arg.name.name, arg);
        }
        args
    }

    /// Where a param's or input's value comes from: the instance argument (read in
    /// the parent's scope) or the default (read in the capsule's own scope).
    fn value_source(
        &mut self,
        scope: ScopeId,
        call: Option<Call<'a>>,
        args: &mut HashMap<&'a str, &'a ast::Arg>,
        name: &ast::Ident,
        default: Option<&'a ast::Expr>,
        what: &str,
    ) -> Option<(&'a ast::Expr, ScopeId)> {
        if let Some(call) = call
            && let Some(arg) = args.remove(name.name.as_str())
        {
            return Some((&arg.value, call.parent));
        }
        if let Some(default) = default {
            return Some((default, scope));
        }
        let component = self.scopes[scope].component;
        if call.is_none() && component.is_capsule {
            // A capsule checked on its own: the value an instance would have to give
            // is unknown, and nothing the front end checks depends on it.
            return None;
        }
        let diag = match call {
            Some(call) => Diagnostic::error(
                codes::MISSING_VALUE,
                call.decl.name.span,
                format!(
                    "{what} `{}` of `{}` has no default, and `{}` does not set it",
                    name.name, component.name.name, call.decl.name.name
                ),
            )
            .with_secondary(name.span, "declared here without a default")
            .with_hint(format!(
                "add it to the arguments: `{} {} ({} = …)`",
                component.name.name, call.decl.name.name, name.name
            )),
            None => Diagnostic::error(
                codes::MISSING_VALUE,
                name.span,
                format!("{what} `{}` has no value", name.name),
            )
            .with_hint(format!("give it one: `{} = …`", name.name)),
        };
        self.diags.push(diag);
        None
    }

    fn report_unknown_args(
        &mut self,
        args: &HashMap<&'a str, &'a ast::Arg>,
        component: &ast::Component,
    ) {
        let mut settable: Vec<&str> = Vec::new();
        for stmt in &component.body {
            match stmt {
                Stmt::Param { name, .. } | Stmt::Input { name, .. } => settable.push(&name.name),
                _ => {}
            }
        }
        let mut unknown: Vec<&&ast::Arg> = args.values().collect();
        unknown.sort_by_key(|arg| arg.span.start);
        for arg in unknown {
            let mut diag = Diagnostic::error(
                codes::UNKNOWN_ARGUMENT,
                arg.name.span,
                format!(
                    "capsule `{}` has no parameter or input `{}`",
                    component.name.name, arg.name.name
                ),
            );
            diag = if settable.is_empty() {
                diag.with_note(format!("`{}` takes no arguments", component.name.name))
            } else {
                diag.with_hint(
                    match did_you_mean(&arg.name.name, settable.iter().copied()) {
                        Some(hint) => hint,
                        None => format!("expected {}", or_list(&settable)),
                    },
                )
            };
            self.diags.push(diag);
        }
    }

    fn take_experiment(
        &mut self,
        component: &ast::Component,
        call: Option<Call<'a>>,
        settings: &'a [ast::Setting],
        span: Span,
    ) {
        if call.is_some() || component.is_capsule {
            self.diags.push(Diagnostic::error(
                codes::WRONG_ITEM_KIND,
                span,
                "an experiment block belongs in a model, not in a capsule",
            ));
            return;
        }
        if self.experiment.is_some() {
            self.diags.push(Diagnostic::error(
                codes::DUPLICATE_EXPERIMENT,
                span,
                "a model has at most one experiment block",
            ));
            return;
        }
        self.experiment = Some(settings);
    }

    /// Declare an element or expand a capsule instance; returns the child scope.
    fn declare_decl(&mut self, scope: ScopeId, decl: &'a ast::Decl) -> Option<ScopeId> {
        if let Some(kind) = builtin_kind(&decl.kind.name) {
            let id = crate::graph::ElementId(self.graph.elements.len() as u32);
            self.graph.elements.push(Element {
                name: self.scopes[scope].element_name(&decl.name.name),
                kind,
                laws: Box::default(),
                modulus: None,
                initial: None,
                ports: Ports::new(),
                instance: self.scopes[scope].instance,
                doc: decl.doc().cloned().map(Box::new),
                span: decl.name.span,
            });
            self.element_decls.push((decl, scope));
            if !self.declare(scope, &decl.name, Entry::Element(id)) {
                // No bond can name it: its bond count would only repeat the clash.
                self.excused.insert(id);
            }
            return None;
        }
        let entry = self.expand_instance(scope, decl);
        let reachable = self.declare(scope, &decl.name, entry);
        match entry {
            Entry::Instance(child) if reachable => Some(child as usize),
            Entry::Instance(child) => {
                self.excuse_ports(child as usize);
                None
            }
            _ => None,
        }
    }

    /// The elements inside `child`'s ports lose their outside bond with the port (it
    /// was reported): their bond counts are not checked.
    fn excuse_ports(&mut self, child: ScopeId) {
        for &port in &self.scopes[child].ports {
            if let Some(inner) = self.ports[port].inner {
                self.excused.insert(inner.element);
            }
        }
    }

    fn expand_instance(&mut self, scope: ScopeId, decl: &'a ast::Decl) -> Entry {
        let kind = &decl.kind;
        let module = self.scopes[scope].module;
        let (cmodule, index) = match self.modules.item(module, &kind.name) {
            Some(ItemRef::Component { module, index }) => (module, index),
            Some(ItemRef::Broken) => return Entry::Broken,
            Some(ItemRef::Fn { .. }) => {
                self.diags.push(Diagnostic::error(
                    codes::WRONG_ITEM_KIND,
                    kind.span,
                    format!(
                        "`{}` is a function, not an element kind or capsule",
                        kind.name
                    ),
                ));
                return Entry::Broken;
            }
            None => {
                if !self.unknown_kinds.insert(kind.span) {
                    return Entry::Broken;
                }
                let capsules: Vec<&str> = self.modules.modules[module]
                    .items
                    .iter()
                    .filter(|(_, (item, _))| matches!(item, ItemRef::Component { .. }))
                    .map(|(name, _)| name.as_str())
                    .collect();
                let mut diag = Diagnostic::error(
                    codes::UNKNOWN_KIND,
                    kind.span,
                    format!("unknown element kind or capsule `{}`", kind.name),
                );
                diag =
                    match did_you_mean(&kind.name, BUILTIN_KINDS.iter().copied().chain(capsules)) {
                        Some(hint) => diag.with_hint(hint),
                        None => diag
                            .with_note(format!("built-in kinds are {}", BUILTIN_KINDS.join(" "))),
                    };
                self.diags.push(diag);
                return Entry::Broken;
            }
        };
        let component = self.modules.component(cmodule, index);
        if !component.is_capsule {
            self.diags.push(
                Diagnostic::error(
                    codes::WRONG_ITEM_KIND,
                    kind.span,
                    format!(
                        "`{}` is a model; only capsules can be instantiated",
                        kind.name
                    ),
                )
                .with_hint("declare it with `capsule` instead of `model`"),
            );
            return Entry::Broken;
        }
        if let Some(position) = self
            .active
            .iter()
            .position(|active| *active == (cmodule, index))
        {
            let mut chain: Vec<&str> = self.active[position..]
                .iter()
                .map(|(m, i)| self.modules.component(*m, *i).name.name.as_str())
                .collect();
            chain.push(&component.name.name);
            self.diags.push(Diagnostic::error(
                codes::SELF_INSTANTIATION,
                kind.span,
                format!(
                    "capsule `{}` instantiates itself: {}",
                    component.name.name,
                    chain.join(" -> ")
                ),
            ));
            return Entry::Broken;
        }
        if self.active.len() >= MAX_NESTING {
            self.diags.push(Diagnostic::error(
                codes::NESTING_TOO_DEEP,
                kind.span,
                format!("capsules are nested more than {MAX_NESTING} levels deep"),
            ));
            return Entry::Broken;
        }
        if self.too_large(scope, decl, (cmodule, index)) {
            return Entry::Broken;
        }
        if let Some(law) = decl.laws().first() {
            self.diags.push(Diagnostic::error(
                codes::INVALID_LAW,
                law.span,
                format!(
                    "a capsule instance takes no laws; `{}` defines its own",
                    kind.name
                ),
            ));
        }
        let path = self.scopes[scope].path(&decl.name.name);
        let instance = InstanceId(self.graph.instances.len() as u32);
        self.graph.instances.push(Instance {
            path: path.clone(),
            capsule: component.name.name.to_string(),
            parent: self.scopes[scope].instance,
            span: decl.name.span,
            body: component.span,
        });
        self.active.push((cmodule, index));
        let child = self.instantiate(
            cmodule,
            component,
            format!("{path}."),
            Some(instance),
            Some(Call {
                parent: scope,
                decl,
            }),
        );
        self.active.pop();
        Entry::Instance(compact(child))
    }

    /// Would this instance take the model past [`MAX_ELEMENTS`]? The first one that
    /// does is reported (R043); later ones are refused silently, since each would
    /// repeat the same message.
    fn too_large(&mut self, scope: ScopeId, decl: &ast::Decl, capsule: CapsuleRef) -> bool {
        let size = self.sizes.of(self.modules, capsule);
        let before = (self.graph.elements.len() as u64)
            .saturating_add((self.graph.instances.len() as u64).saturating_mul(INSTANCE_COST));
        if before.saturating_add(size) <= MAX_ELEMENTS {
            return false;
        }
        if self.refused_large {
            return true;
        }
        self.refused_large = true;
        let name = |c: CapsuleRef| self.modules.component(c.0, c.1).name.name.as_str();
        let mut path = format!("`{}`", name(capsule));
        let bulk = self.sizes.bulk_path(self.modules, capsule);
        for (i, (child, n)) in bulk.iter().enumerate() {
            // A tree 40 levels deep is read well enough from its ends.
            if i == 4 && bulk.len() > 6 {
                path.push_str(" → …");
            }
            if i >= 4 && i + 2 < bulk.len() {
                continue;
            }
            path.push_str(&format!(" → {n} × `{}`", name(*child)));
        }
        let instance = self.scopes[scope].path(&decl.name.name);
        let mut diag = Diagnostic::error(
            codes::MODEL_TOO_LARGE,
            decl.name.span,
            format!(
                "instance `{instance}` would flatten to a size of {size} (an element counts 1, a capsule instance {INSTANCE_COST}), past the cap of {MAX_ELEMENTS}"
            ),
        )
        .with_note(format!(
            "capsule path of the bulk of them: {path}"
        ));
        if before > 0 {
            diag = diag.with_note(format!("the model has a size of {before} before it"));
        }
        self.diags.push(diag.with_hint(
            "each instance copies its capsule's elements; check for a capsule that holds several instances of the one below it",
        ));
        true
    }

    /// Every port of a capsule has exactly one inside bond.
    fn check_own_ports(&mut self, scope: ScopeId) {
        for &port in &self.scopes[scope].ports {
            let slot = &self.ports[port];
            if slot.inside_bond.is_none() {
                let name = slot
                    .path
                    .rsplit('.')
                    .next()
                    .unwrap_or(&slot.path)
                    .to_string();
                self.diags.push(
                    Diagnostic::error(codes::PORT_INSIDE_BONDS, slot.span, format!("port `{name}` has no inside bond"))
                        .with_hint(format!("bond it to an element: `{name} -> x` (power enters) or `x -> {name}` (power leaves)")),
                );
            }
        }
    }

    /// Every port of a child instance is bonded from outside.
    fn check_child_ports(&mut self, child: ScopeId) {
        let Some(call_span) = self.scopes[child]
            .instance
            .map(|i| self.graph.instances[i.index()].span)
        else {
            return;
        };
        for &port in &self.scopes[child].ports {
            let slot = &self.ports[port];
            if slot.outside_bond.is_none() && slot.direction.is_some() {
                if let Some(inner) = slot.inner {
                    self.excused.insert(inner.element);
                }
                let written = slot.as_written();
                let spelling = match slot.direction {
                    Some(super::scope::Direction::Enter) => format!("x -> {written}"),
                    _ => format!("{written} -> x"),
                };
                self.diags.push(
                    Diagnostic::error(
                        codes::PORT_OUTSIDE_BONDS,
                        call_span,
                        format!("port `{written}`{} is not bonded", slot.nested_instance()),
                    )
                    .with_hint(format!("bond it: `{spelling}`")),
                );
            }
        }
    }
}
