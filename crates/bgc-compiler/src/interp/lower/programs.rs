//! Emitting the programs: runtime programs (steps, Newton blocks, results) and setup
//! (params, hoisted values, initial states, event times).

use super::{Fusion, Lowerer};
use crate::interp::program::{Block, Cmp, Instr, ParamCode, Reg, RegKind};
use crate::ode::{BinOp, Node, NodeId, Step, UnOp};

/// The nodes a step reads directly.
fn step_roots(step: &Step) -> Vec<NodeId> {
    match step {
        Step::Assign { value, .. } => vec![*value],
        Step::Newton {
            residuals,
            jacobian,
            ..
        } => residuals.iter().chain(jacobian).copied().collect(),
    }
}

impl Lowerer<'_> {
    /// A program computing `roots` at (t, x, modes), with the registers of the results.
    pub(super) fn runtime_program(&mut self, roots: &[NodeId]) -> (Vec<Instr>, Vec<Reg>) {
        let sys = self.sys;
        let needed = self.needed_steps(roots);
        let mut emitted = vec![false; sys.nodes.len()];
        let mut code = Vec::new();
        let mut newton_index = 0;
        for (step, &needed) in sys.steps.iter().zip(&needed) {
            match step {
                Step::Assign { var, value } if needed => {
                    self.assign(*var, *value, &mut emitted, &mut code)
                }
                Step::Newton {
                    vars,
                    residuals,
                    jacobian,
                } if needed => {
                    let parts = (vars.as_slice(), residuals.as_slice(), jacobian.as_slice());
                    self.newton(newton_index, parts, &mut emitted, &mut code)
                }
                _ => {}
            }
            newton_index += matches!(step, Step::Newton { .. }) as u32;
        }
        let (nodes, _) = self.closure(roots, &emitted, true);
        self.emit(&nodes, &mut emitted, &mut code);
        let results = roots.iter().map(|&r| self.operand(r)).collect();
        (code, results)
    }

    /// The steps whose variables `roots` read, directly or through other steps.
    fn needed_steps(&self, roots: &[NodeId]) -> Vec<bool> {
        let sys = self.sys;
        let mut var_step = vec![usize::MAX; sys.vars.len()];
        for (s, step) in sys.steps.iter().enumerate() {
            match step {
                Step::Assign { var, .. } => var_step[*var as usize] = s,
                Step::Newton { vars, .. } => vars.iter().for_each(|v| var_step[*v as usize] = s),
            }
        }
        let none = vec![false; sys.nodes.len()];
        let mut needed = vec![false; sys.steps.len()];
        let mark = |vars: Vec<u32>, needed: &mut Vec<bool>| {
            for v in vars {
                let s = var_step[v as usize];
                assert!(
                    s != usize::MAX,
                    "variable {v} is read but no step defines it"
                );
                needed[s] = true;
            }
        };
        mark(self.closure(roots, &none, true).1, &mut needed);
        for s in (0..sys.steps.len()).rev() {
            if needed[s] {
                mark(
                    self.closure(&step_roots(&sys.steps[s]), &none, true).1,
                    &mut needed,
                );
            }
        }
        needed
    }

    fn is_leaf(&self, n: usize) -> bool {
        self.folded[n].is_some()
            || matches!(
                self.sys.nodes[n],
                Node::Const(_)
                    | Node::Time
                    | Node::Param(_)
                    | Node::State(_)
                    | Node::Var(_)
                    | Node::Mode(_)
                    | Node::Held(_)
            )
    }

    fn assign(&mut self, var: u32, value: NodeId, emitted: &mut [bool], code: &mut Vec<Instr>) {
        let target = self.var_regs[var as usize];
        let v = self.alias[value.index()];
        // Compute the value straight into the variable's register when nothing else
        // has claimed the node, saving a copy.
        if !self.is_leaf(v) && !self.invariant[v] && !emitted[v] && self.reg_of[v].is_none() {
            self.reg_of[v] = Some(target);
        }
        let (nodes, _) = self.closure(&[value], emitted, true);
        self.emit(&nodes, emitted, code);
        let src = self.operand(value);
        if src != target {
            code.push(Instr::Copy { d: target, a: src });
        }
    }

    fn newton(
        &mut self,
        step: u32,
        (vars, residuals, jacobian): (&[u32], &[NodeId], &[NodeId]),
        emitted: &mut [bool],
        code: &mut Vec<Instr>,
    ) {
        assert_eq!(
            residuals.len(),
            vars.len(),
            "a Newton block needs one residual per variable"
        );
        assert_eq!(
            jacobian.len(),
            vars.len() * vars.len(),
            "a Newton block's Jacobian is n × n"
        );
        let roots: Vec<NodeId> = residuals.iter().chain(jacobian).copied().collect();
        let (nodes, _) = self.closure(&roots, emitted, true);
        let mut depends = vec![false; self.sys.nodes.len()];
        for &n in &nodes {
            depends[n] = super::children(&self.sys.nodes[n]).any(|c| {
                let c = self.alias[c.index()];
                depends[c] || matches!(self.sys.nodes[c], Node::Var(v) if vars.contains(&v))
            });
        }
        let (inner_nodes, outer_nodes): (Vec<usize>, Vec<usize>) =
            nodes.iter().partition(|&&n| depends[n]);
        self.emit(&outer_nodes, emitted, code);
        let mut inner = Vec::new();
        self.emit(&inner_nodes, emitted, &mut inner);
        let block = Block {
            step,
            vars: vars.iter().map(|&v| self.var_regs[v as usize]).collect(),
            inner,
            residuals: residuals.iter().map(|&r| self.operand(r)).collect(),
            jacobian: jacobian.iter().map(|&r| self.operand(r)).collect(),
        };
        code.push(Instr::Newton {
            block: self.blocks.len() as u32,
        });
        self.blocks.push(block);
    }

    /// Params (each its own segment), then hoisted values, initial states and event
    /// times.
    #[allow(clippy::type_complexity)]
    pub(super) fn setup_program(
        &mut self,
    ) -> (Vec<ParamCode>, Vec<Instr>, Vec<Reg>, Vec<Option<Reg>>) {
        let sys = self.sys;
        let mut emitted = vec![false; sys.nodes.len()];
        let mut params = Vec::new();
        for (i, p) in sys.params.iter().enumerate() {
            let reg = self.param_regs[i];
            let mut code = Vec::new();
            // An overridden param's segment is skipped, so what it computes must not be
            // counted on by later code.
            let mut isolated = emitted.clone();
            let em = if p.overridable {
                &mut isolated
            } else {
                &mut emitted
            };
            let (nodes, _) = self.closure(&[p.value], em, false);
            self.emit(&nodes, em, &mut code);
            let src = self.operand(p.value);
            code.push(Instr::Copy { d: reg, a: src });
            params.push(ParamCode {
                reg,
                code,
                overridable: p.overridable,
            });
        }
        let mut roots: Vec<NodeId> = (0..sys.nodes.len())
            .filter(|&n| {
                matches!(
                    self.reg_of[n].map(|r| self.regs[r as usize]),
                    Some(RegKind::Derived(_))
                )
            })
            .map(|n| NodeId(n as u32))
            .collect();
        roots.extend(sys.states.iter().map(|s| s.init));
        roots.extend(sys.relations.iter().filter_map(|r| r.time));
        let (nodes, _) = self.closure(&roots, &emitted, false);
        let mut setup = Vec::new();
        self.emit(&nodes, &mut emitted, &mut setup);
        let init = sys
            .states
            .iter()
            .map(|s| self.persistent(s.init, &mut setup))
            .collect();
        let times = sys
            .relations
            .iter()
            .map(|r| r.time.map(|n| self.persistent(n, &mut setup)))
            .collect();
        (params, setup, init, times)
    }

    /// A register that keeps `n`'s value for the whole run (a temporary is copied into
    /// a `Derived` slot).
    fn persistent(&mut self, n: NodeId, setup: &mut Vec<Instr>) -> Reg {
        let r = self.operand(n);
        if let RegKind::Temp(_) = self.regs[r as usize] {
            let d = self.new_reg(RegKind::Derived(self.n_derived));
            self.n_derived += 1;
            setup.push(Instr::Copy { d, a: r });
            d
        } else {
            r
        }
    }

    pub(super) fn instr(&mut self, n: usize, d: Reg) -> Instr {
        match self.sys.nodes[n] {
            Node::Unary(UnOp::Neg, a) => Instr::Neg {
                d,
                a: self.operand(a),
            },
            Node::Unary(UnOp::Not, a) => Instr::Not {
                d,
                a: self.operand(a),
            },
            Node::Binary(op, a, b) => self.binary(n, op, a, b, d),
            Node::Call1(f, a) => {
                assert_eq!(f.arity(), 1, "Call1 of {}", f.name());
                Instr::Call1 {
                    f,
                    d,
                    a: self.operand(a),
                }
            }
            Node::Call2(f, a, b) => {
                assert_eq!(f.arity(), 2, "Call2 of {}", f.name());
                Instr::Call2 {
                    f,
                    d,
                    a: self.operand(a),
                    b: self.operand(b),
                }
            }
            Node::If(c, a, b) => Instr::Select {
                d,
                c: self.operand(c),
                a: self.operand(a),
                b: self.operand(b),
            },
            _ => panic!("leaf node {n} emitted as an instruction"),
        }
    }

    fn binary(&mut self, n: usize, op: BinOp, a: NodeId, b: NodeId, d: Reg) -> Instr {
        if let Some(side) = self.fusion[n] {
            let (m, c) = if side == Fusion::Left { (a, b) } else { (b, a) };
            let Node::Binary(BinOp::Mul, ma, mb) = self.sys.nodes[self.alias[m.index()]] else {
                panic!("fused node {} is not a multiplication", m.index())
            };
            let (a, b, c) = (self.operand(ma), self.operand(mb), self.operand(c));
            return match (op, side) {
                (BinOp::Sub, Fusion::Left) => Instr::MulSub { d, a, b, c },
                (BinOp::Sub, Fusion::Right) => Instr::NegMulAdd { d, a, b, c },
                _ => Instr::MulAdd { d, a, b, c },
            };
        }
        if op == BinOp::Pow && self.folded[self.alias[b.index()]] == Some(2.0) {
            return Instr::Square {
                d,
                a: self.operand(a),
            };
        }
        let (a, b) = (self.operand(a), self.operand(b));
        if let Some(op) = Cmp::of(op) {
            return Instr::Cmp { op, d, a, b };
        }
        match op {
            BinOp::Add => Instr::Add { d, a, b },
            BinOp::Sub => Instr::Sub { d, a, b },
            BinOp::Mul => Instr::Mul { d, a, b },
            BinOp::Div => Instr::Div { d, a, b },
            BinOp::Pow => Instr::Pow { d, a, b },
            BinOp::And => Instr::And { d, a, b },
            _ => Instr::Or { d, a, b },
        }
    }
}
