//! Lowering an `ode::System` to register code ([`Lowered`]).
//!
//! One analysis pass over the DAG folds constants (and `if`s of constant conditions),
//! marks param-only ("invariant") nodes and picks multiplications to fuse into the
//! addition that consumes them. Then each program (rhs, roots, outputs, Jacobian) is
//! emitted with only the steps and nodes it needs; invariant nodes they read are
//! hoisted into the setup program, which runs once per run.

use std::cell::RefCell;
use std::collections::HashMap;

use super::program::{Block, Cmp, Instr, Lowered, Reg, RegKind};
use crate::ode::{self, BinOp, Node, NodeId, Step, UnOp};

/// Which operand of an addition/subtraction is a fused multiplication.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Fusion {
    Left,
    Right,
}

struct Lowerer<'a> {
    sys: &'a ode::System,
    /// The node that stands for each node (an `if` with a constant condition stands
    /// for its chosen branch).
    alias: Vec<usize>,
    folded: Vec<Option<f64>>,
    /// Reads no time, state, variable or mode.
    invariant: Vec<bool>,
    fusion: Vec<Option<Fusion>>,
    /// Absorbed into its only consumer.
    fused: Vec<bool>,
    reg_of: Vec<Option<Reg>>,
    regs: Vec<RegKind>,
    consts: HashMap<u64, Reg>,
    param_regs: Vec<Reg>,
    state_regs: Vec<Reg>,
    var_regs: Vec<Reg>,
    mode_regs: Vec<Reg>,
    time: Reg,
    n_derived: u32,
    blocks: Vec<Block>,
    /// Per node, the walk of [`Lowerer::closure`] that last visited it: one table for
    /// every walk (a fresh one each was quadratic: 6.9 G instructions of zeroing at
    /// 10^4 chain cells, one walk per step).
    visited: RefCell<(Vec<u32>, u32)>,
}

/// Lower a whole system. Panics only on a malformed `ode::System` (a compiler bug).
pub fn lower(sys: &ode::System) -> Lowered {
    let mut l = Lowerer::new(sys);
    l.analyze();
    let rhs_roots: Vec<NodeId> = sys.derivatives.clone();
    let (rhs, derivatives) = l.runtime_program(&rhs_roots);
    let root_nodes: Vec<NodeId> = sys.relations.iter().flat_map(|r| [r.lhs, r.rhs]).collect();
    let (mut roots, pairs) = l.runtime_program(&root_nodes);
    let mut guards = Vec::new();
    for pair in pairs.chunks(2) {
        let g = l.new_reg(RegKind::Temp(u32::MAX));
        roots.push(Instr::Sub {
            d: g,
            a: pair[0],
            b: pair[1],
        });
        guards.push(g);
    }
    let output_nodes = output_nodes(sys);
    let (outputs, output_values) = l.runtime_program(&output_nodes);
    let jac_nodes: Vec<NodeId> = sys.jacobian.iter().flatten().map(|e| e.value).collect();
    let (jacobian, jacobian_values) = l.runtime_program(&jac_nodes);
    let (params, setup, init, event_times) = l.setup_program();
    Lowered {
        time: l.time,
        states: l.state_regs.clone(),
        modes: l.mode_regs.clone(),
        regs: l.regs,
        params,
        setup,
        init,
        event_times,
        rhs,
        derivatives,
        roots,
        guards,
        outputs,
        output_values,
        jacobian,
        jacobian_values,
        blocks: l.blocks,
        n_derived: l.n_derived as usize,
        newton_sizes: sys
            .steps
            .iter()
            .filter_map(|s| match s {
                Step::Newton { vars, .. } => Some(vars.len()),
                Step::Assign { .. } => None,
            })
            .collect(),
    }
}

/// The recorded values: the outputs, or every state when there are none.
pub fn output_nodes(sys: &ode::System) -> Vec<NodeId> {
    if sys.outputs.is_empty() {
        let first_state = sys.nodes.iter().enumerate().filter_map(|(i, n)| match n {
            Node::State(s) => Some((*s, NodeId(i as u32))),
            _ => None,
        });
        let mut by_state: Vec<Option<NodeId>> = vec![None; sys.states.len()];
        for (s, id) in first_state {
            by_state[s as usize].get_or_insert(id);
        }
        // A state no node reads cannot be recorded through the DAG; the equations
        // stage always creates one `State` node per state, so this is a compiler bug.
        by_state
            .into_iter()
            .enumerate()
            .map(|(i, id)| id.unwrap_or_else(|| panic!("state {i} has no State node")))
            .collect()
    } else {
        sys.outputs.iter().map(|o| o.value).collect()
    }
}

fn children(node: &Node) -> impl Iterator<Item = NodeId> {
    let (a, b, c) = match *node {
        Node::Unary(_, a) | Node::Call1(_, a) => (Some(a), None, None),
        Node::Binary(_, a, b) | Node::Call2(_, a, b) => (Some(a), Some(b), None),
        Node::If(c, a, b) => (Some(c), Some(a), Some(b)),
        _ => (None, None, None),
    };
    a.into_iter().chain(b).chain(c)
}

fn fold_binary(op: BinOp, a: f64, b: f64) -> f64 {
    let truth = |x: bool| if x { 1.0 } else { 0.0 };
    match op {
        BinOp::Add => a + b,
        BinOp::Sub => a - b,
        BinOp::Mul => a * b,
        BinOp::Div => a / b,
        BinOp::Pow => a.powf(b),
        BinOp::Lt => truth(a < b),
        BinOp::Le => truth(a <= b),
        BinOp::Gt => truth(a > b),
        BinOp::Ge => truth(a >= b),
        BinOp::Eq => truth(a == b),
        BinOp::Ne => truth(a != b),
        BinOp::And => truth(a != 0.0 && b != 0.0),
        BinOp::Or => truth(a != 0.0 || b != 0.0),
    }
}

fn fold_unary(op: UnOp, a: f64) -> f64 {
    match op {
        UnOp::Neg => -a,
        UnOp::Not => {
            if a == 0.0 {
                1.0
            } else {
                0.0
            }
        }
    }
}

impl<'a> Lowerer<'a> {
    fn new(sys: &'a ode::System) -> Lowerer<'a> {
        let n = sys.nodes.len();
        let mut l = Lowerer {
            sys,
            alias: (0..n).collect(),
            folded: vec![None; n],
            invariant: vec![false; n],
            fusion: vec![None; n],
            fused: vec![false; n],
            reg_of: vec![None; n],
            regs: Vec::new(),
            consts: HashMap::new(),
            param_regs: Vec::new(),
            state_regs: Vec::new(),
            var_regs: Vec::new(),
            mode_regs: Vec::new(),
            time: 0,
            n_derived: 0,
            blocks: Vec::new(),
            visited: RefCell::new((vec![0; n], 0)),
        };
        l.time = l.new_reg(RegKind::Time);
        l.param_regs = (0..sys.params.len() as u32)
            .map(|i| l.new_reg(RegKind::Param(i)))
            .collect();
        l.state_regs = (0..sys.states.len() as u32)
            .map(|i| l.new_reg(RegKind::State(i)))
            .collect();
        l.var_regs = (0..sys.vars.len() as u32)
            .map(|i| l.new_reg(RegKind::Var(i)))
            .collect();
        // Past the relations' modes, the held floors and ceils (`ode::Held`).
        l.mode_regs = (0..(sys.relations.len() + sys.helds.len()) as u32)
            .map(|i| l.new_reg(RegKind::Mode(i)))
            .collect();
        l
    }

    fn new_reg(&mut self, kind: RegKind) -> Reg {
        self.regs.push(kind);
        (self.regs.len() - 1) as Reg
    }

    fn const_reg(&mut self, v: f64) -> Reg {
        if let Some(&r) = self.consts.get(&v.to_bits()) {
            return r;
        }
        let r = self.new_reg(RegKind::Const(v));
        self.consts.insert(v.to_bits(), r);
        r
    }

    /// Fold constants, find invariant nodes, count uses and choose fusions.
    fn analyze(&mut self) {
        let nodes = &self.sys.nodes;
        for (i, node) in nodes.iter().enumerate() {
            for c in children(node) {
                assert!(
                    c.index() < i,
                    "ode node {i} reads a later node {}",
                    c.index()
                );
            }
            let al = |n: NodeId| self.alias[n.index()];
            let (folded, invariant) = match *node {
                Node::Const(v) => (Some(v), true),
                Node::Param(_) => (None, true),
                Node::Time | Node::State(_) | Node::Var(_) | Node::Mode(_) | Node::Held(_) => {
                    (None, false)
                }
                Node::Unary(op, a) => (
                    self.folded[al(a)].map(|x| fold_unary(op, x)),
                    self.invariant[al(a)],
                ),
                Node::Call1(f, a) => (
                    self.folded[al(a)].map(|x| f.eval(&[x])),
                    self.invariant[al(a)],
                ),
                Node::Binary(_, a, b) | Node::Call2(_, a, b) => {
                    let (a, b) = (al(a), al(b));
                    let folded = match (self.folded[a], self.folded[b], *node) {
                        (Some(x), Some(y), Node::Binary(op, ..)) => Some(fold_binary(op, x, y)),
                        (Some(x), Some(y), Node::Call2(f, ..)) => Some(f.eval(&[x, y])),
                        _ => None,
                    };
                    (folded, self.invariant[a] && self.invariant[b])
                }
                Node::If(c, a, b) => {
                    let (c, a, b) = (al(c), al(a), al(b));
                    if let Some(cv) = self.folded[c] {
                        let chosen = if cv != 0.0 { a } else { b };
                        self.alias[i] = chosen;
                        (self.folded[chosen], self.invariant[chosen])
                    } else {
                        (
                            None,
                            self.invariant[c] && self.invariant[a] && self.invariant[b],
                        )
                    }
                }
            };
            self.folded[i] = folded;
            self.invariant[i] = invariant;
        }
        self.choose_fusions();
    }

    fn choose_fusions(&mut self) {
        let sys = self.sys;
        let mut uses = vec![0u32; sys.nodes.len()];
        for node in &sys.nodes {
            for c in children(node) {
                uses[self.alias[c.index()]] += 1;
            }
        }
        for root in all_roots(sys) {
            uses[self.alias[root.index()]] += 2;
        }
        for (i, node) in sys.nodes.iter().enumerate() {
            let Node::Binary(BinOp::Add | BinOp::Sub, a, b) = *node else {
                continue;
            };
            if self.folded[i].is_some() {
                continue;
            }
            let fusable = |m: usize| {
                matches!(sys.nodes[m], Node::Binary(BinOp::Mul, ..))
                    && self.folded[m].is_none()
                    && uses[m] == 1
                    && self.invariant[m] == self.invariant[i]
            };
            let (a, b) = (self.alias[a.index()], self.alias[b.index()]);
            if fusable(a) {
                self.fusion[i] = Some(Fusion::Left);
                self.fused[a] = true;
            } else if fusable(b) {
                self.fusion[i] = Some(Fusion::Right);
                self.fused[b] = true;
            }
        }
    }

    /// The register of a leaf or folded node, if it is one.
    fn leaf_reg(&mut self, n: usize) -> Option<Reg> {
        if let Some(v) = self.folded[n] {
            return Some(self.const_reg(v));
        }
        match self.sys.nodes[n] {
            Node::Time => Some(self.time),
            Node::Param(i) => Some(self.param_regs[i as usize]),
            Node::State(i) => Some(self.state_regs[i as usize]),
            Node::Var(i) => Some(self.var_regs[i as usize]),
            Node::Mode(i) => Some(self.mode_regs[i as usize]),
            Node::Held(i) => Some(self.mode_regs[self.sys.relations.len() + i as usize]),
            _ => None,
        }
    }

    /// The register an operand is read from. In runtime programs an invariant node is
    /// read from its hoisted (`Derived`) register, allocated here on first use.
    fn operand(&mut self, n: NodeId) -> Reg {
        let n = self.alias[n.index()];
        if let Some(r) = self.leaf_reg(n) {
            return r;
        }
        if let Some(r) = self.reg_of[n] {
            return r;
        }
        assert!(
            self.invariant[n],
            "ode node {n} read before it was computed"
        );
        let r = self.new_reg(RegKind::Derived(self.n_derived));
        self.n_derived += 1;
        self.reg_of[n] = Some(r);
        r
    }

    /// Nodes to compute for `roots`, ascending (children first), skipping leaves,
    /// folded and already computed nodes, and in runtime programs invariant ones.
    /// Also returns the variables read.
    fn closure(&self, roots: &[NodeId], emitted: &[bool], runtime: bool) -> (Vec<usize>, Vec<u32>) {
        let mut visited = self.visited.borrow_mut();
        let (seen, walk) = &mut *visited;
        *walk += 1;
        let walk = *walk;
        let mut stack: Vec<usize> = roots.iter().map(|r| self.alias[r.index()]).collect();
        let (mut out, mut vars) = (Vec::new(), Vec::new());
        while let Some(n) = stack.pop() {
            if std::mem::replace(&mut seen[n], walk) == walk
                || self.folded[n].is_some()
                || emitted[n]
            {
                continue;
            }
            let node = &self.sys.nodes[n];
            match node {
                Node::Var(v) => vars.push(*v),
                Node::Const(_)
                | Node::Time
                | Node::Param(_)
                | Node::State(_)
                | Node::Mode(_)
                | Node::Held(_) => {}
                _ if runtime && self.invariant[n] => {}
                _ => {
                    out.push(n);
                    stack.extend(children(node).map(|c| self.alias[c.index()]));
                }
            }
        }
        out.sort_unstable();
        (out, vars)
    }

    /// Emit `nodes` (ascending) into `code`, marking them computed.
    fn emit(&mut self, nodes: &[usize], emitted: &mut [bool], code: &mut Vec<Instr>) {
        for &n in nodes {
            emitted[n] = true;
            if self.fused[n] {
                continue;
            }
            let d = match self.reg_of[n] {
                Some(r) => r,
                None => {
                    let r = self.new_reg(RegKind::Temp(n as u32));
                    self.reg_of[n] = Some(r);
                    r
                }
            };
            let instr = self.instr(n, d);
            code.push(instr);
        }
    }
}

/// Every node the system reads directly (each counts as a use that fusion must keep).
fn all_roots(sys: &ode::System) -> Vec<NodeId> {
    let mut roots: Vec<NodeId> = sys.params.iter().map(|p| p.value).collect();
    roots.extend(sys.states.iter().map(|s| s.init));
    roots.extend(sys.derivatives.iter().copied());
    roots.extend(sys.outputs.iter().map(|o| o.value));
    for r in &sys.relations {
        roots.extend([r.lhs, r.rhs]);
        roots.extend(r.time);
    }
    roots.extend(sys.jacobian.iter().flatten().map(|e| e.value));
    for step in &sys.steps {
        match step {
            Step::Assign { value, .. } => roots.push(*value),
            Step::Newton {
                residuals,
                jacobian,
                ..
            } => {
                roots.extend(residuals.iter().chain(jacobian).copied());
            }
        }
    }
    roots
}

impl Cmp {
    pub(super) fn of(op: BinOp) -> Option<Cmp> {
        Some(match op {
            BinOp::Lt => Cmp::Lt,
            BinOp::Le => Cmp::Le,
            BinOp::Gt => Cmp::Gt,
            BinOp::Ge => Cmp::Ge,
            BinOp::Eq => Cmp::Eq,
            BinOp::Ne => Cmp::Ne,
            _ => return None,
        })
    }
}

mod programs;
