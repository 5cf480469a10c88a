//! Hand-built `ode::System`s for the interpreter and code-generator tests, with a small
//! builder so each system reads like its equations.

#![allow(dead_code)]

use bgc_compiler::ode::{
    self, BinOp, CmpOp, Experiment, Func, JacEntry, Node, NodeId, Output, Param, Relation, State,
    StateKind, Step, UnOp, VarInfo,
};

pub struct Builder {
    pub sys: ode::System,
}

impl Builder {
    pub fn new(name: &str) -> Builder {
        Builder {
            sys: ode::System {
                name: name.to_string(),
                nodes: Vec::new(),
                params: Vec::new(),
                states: Vec::new(),
                vars: Vec::new(),
                steps: Vec::new(),
                derivatives: Vec::new(),
                outputs: Vec::new(),
                relations: Vec::new(),
                helds: Vec::new(),
                jacobian: None,
                experiment: Experiment::default(),
            },
        }
    }

    pub fn node(&mut self, n: Node) -> NodeId {
        self.sys.nodes.push(n);
        NodeId(self.sys.nodes.len() as u32 - 1)
    }

    pub fn c(&mut self, v: f64) -> NodeId {
        self.node(Node::Const(v))
    }

    pub fn time(&mut self) -> NodeId {
        self.node(Node::Time)
    }

    pub fn bin(&mut self, op: BinOp, a: NodeId, b: NodeId) -> NodeId {
        self.node(Node::Binary(op, a, b))
    }

    pub fn add(&mut self, a: NodeId, b: NodeId) -> NodeId {
        self.bin(BinOp::Add, a, b)
    }

    pub fn sub(&mut self, a: NodeId, b: NodeId) -> NodeId {
        self.bin(BinOp::Sub, a, b)
    }

    pub fn mul(&mut self, a: NodeId, b: NodeId) -> NodeId {
        self.bin(BinOp::Mul, a, b)
    }

    pub fn div(&mut self, a: NodeId, b: NodeId) -> NodeId {
        self.bin(BinOp::Div, a, b)
    }

    pub fn neg(&mut self, a: NodeId) -> NodeId {
        self.node(Node::Unary(UnOp::Neg, a))
    }

    pub fn call1(&mut self, f: Func, a: NodeId) -> NodeId {
        self.node(Node::Call1(f, a))
    }

    pub fn call2(&mut self, f: Func, a: NodeId, b: NodeId) -> NodeId {
        self.node(Node::Call2(f, a, b))
    }

    pub fn if_(&mut self, c: NodeId, a: NodeId, b: NodeId) -> NodeId {
        self.node(Node::If(c, a, b))
    }

    /// A param whose value is `value`; returns its `Param` node.
    pub fn param(&mut self, name: &str, value: NodeId, overridable: bool) -> NodeId {
        self.sys.params.push(Param {
            name: name.to_string(),
            value,
            overridable,
        });
        self.node(Node::Param(self.sys.params.len() as u32 - 1))
    }

    /// A top-level param with a constant default.
    pub fn param_c(&mut self, name: &str, value: f64) -> NodeId {
        let v = self.c(value);
        self.param(name, v, true)
    }

    /// A state with initial value `init`; returns its `State` node.
    pub fn state(&mut self, name: &str, init: NodeId) -> NodeId {
        let element = name.rsplit_once('.').map_or(name, |(e, _)| e).to_string();
        let kind = if name.ends_with(".p") {
            StateKind::Momentum
        } else {
            StateKind::Displacement
        };
        self.sys.states.push(State {
            name: name.to_string(),
            element,
            kind,
            init,
        });
        self.node(Node::State(self.sys.states.len() as u32 - 1))
    }

    /// Declare a variable; returns its index and its `Var` node.
    pub fn var(&mut self, name: &str) -> (u32, NodeId) {
        self.sys.vars.push(VarInfo {
            name: name.to_string(),
        });
        let i = self.sys.vars.len() as u32 - 1;
        (i, self.node(Node::Var(i)))
    }

    pub fn assign(&mut self, var: u32, value: NodeId) {
        self.sys.steps.push(Step::Assign { var, value });
    }

    pub fn newton(&mut self, vars: Vec<u32>, residuals: Vec<NodeId>, jacobian: Vec<NodeId>) {
        self.sys.steps.push(Step::Newton {
            vars,
            residuals,
            jacobian,
        });
    }

    pub fn derivative(&mut self, d: NodeId) {
        self.sys.derivatives.push(d);
    }

    pub fn output(&mut self, name: &str, value: NodeId) {
        self.sys.outputs.push(Output {
            name: name.to_string(),
            value,
        });
    }

    /// A relation switching at events; returns its `Mode` node.
    pub fn relation(
        &mut self,
        op: CmpOp,
        lhs: NodeId,
        rhs: NodeId,
        time: Option<NodeId>,
    ) -> NodeId {
        let origin = format!("relation {}", self.sys.relations.len());
        self.sys.relations.push(Relation {
            op,
            lhs,
            rhs,
            time,
            origin,
        });
        self.node(Node::Mode(self.sys.relations.len() as u32 - 1))
    }

    pub fn jacobian_entry(&mut self, row: u32, col: u32, value: NodeId) {
        self.sys
            .jacobian
            .get_or_insert_with(Vec::new)
            .push(JacEntry { row, col, value });
    }

    pub fn finish(self) -> ode::System {
        assert_eq!(self.sys.derivatives.len(), self.sys.states.len());
        self.sys
    }
}

/// A damped oscillator `m ẍ + c ẋ + k x = 0` as a bond graph gives it: states p (of
/// the mass) and q (of the spring); params m, k, zeta and the derived c = 2ζ√(km).
/// ṗ = −k q − c p/m, q̇ = p/m. Outputs: x = q, v = p/m.
pub fn oscillator() -> ode::System {
    let mut b = Builder::new("Oscillator");
    let m = b.param_c("m", 2.0);
    let k = b.param_c("k", 8.0);
    let zeta = b.param_c("zeta", 0.1);
    let two = b.c(2.0);
    let km = b.mul(k, m);
    let root = b.call1(Func::Sqrt, km);
    let tz = b.mul(two, zeta);
    let cv = b.mul(tz, root);
    let c = b.param("c", cv, false);
    let one = b.c(1.0);
    let q0 = b.param("q0", one, true);
    let zero = b.c(0.0);
    let p = b.state("mass.p", zero);
    let q = b.state("spring.q", q0);
    let (vf, vnode) = b.var("mass.f");
    let f = b.div(p, m);
    b.assign(vf, f);
    let (ve, enode) = b.var("spring.e");
    let e = b.mul(k, q);
    b.assign(ve, e);
    let damping = b.mul(c, vnode);
    let ne = b.neg(enode);
    let dp = b.sub(ne, damping);
    b.derivative(dp);
    b.derivative(vnode);
    b.output("x", q);
    b.output("v", vnode);
    // d ṗ/dp = −c/m, d ṗ/dq = −k, d q̇/dp = 1/m.
    let cm = b.div(c, m);
    let ncm = b.neg(cm);
    let nk = b.neg(k);
    let im = b.div(one, m);
    b.jacobian_entry(0, 0, ncm);
    b.jacobian_entry(0, 1, nk);
    b.jacobian_entry(1, 0, im);
    b.sys.experiment.stop = Some(b.c(3.0));
    b.finish()
}

/// ẋ = −v where v solves v + v³ = x (a scalar algebraic loop); x(0) = 2 so v(0) = 1.
pub fn cubic_loop() -> ode::System {
    let mut b = Builder::new("CubicLoop");
    let two = b.c(2.0);
    let x = b.state("x.q", two);
    let (v, vn) = b.var("loop.v");
    let three = b.c(3.0);
    let cube = b.bin(BinOp::Pow, vn, three);
    let sum = b.add(vn, cube);
    let residual = b.sub(sum, x);
    let one = b.c(1.0);
    let sq = b.bin(BinOp::Pow, vn, two);
    let three_sq = b.mul(three, sq);
    let dr = b.add(one, three_sq);
    b.newton(vec![v], vec![residual], vec![dr]);
    let dx = b.neg(vn);
    b.derivative(dx);
    b.output("v", vn);
    b.finish()
}

/// A 2×2 loop: u + v = x, u − v = 1 (so u = (x+1)/2, v = (x−1)/2); ẋ = −u·v; x(0) = 3.
pub fn linear_loop() -> ode::System {
    let mut b = Builder::new("LinearLoop");
    let three = b.c(3.0);
    let x = b.state("x.q", three);
    let (u, un) = b.var("u");
    let (v, vn) = b.var("v");
    let one = b.c(1.0);
    let minus_one = b.c(-1.0);
    let s = b.add(un, vn);
    let r1 = b.sub(s, x);
    let d = b.sub(un, vn);
    let r2 = b.sub(d, one);
    b.newton(vec![u, v], vec![r1, r2], vec![one, one, one, minus_one]);
    let uv = b.mul(un, vn);
    let dx = b.neg(uv);
    b.derivative(dx);
    b.output("u", un);
    b.output("v", vn);
    b.finish()
}

/// A switch and a time event: ẋ = −1 while x > 0.5, else −3; from t ≥ t_on (a param,
/// 0.75) ẋ gains +4. From x(0) = 1: x(0.5) = 0.5, x(0.75) = −0.25, x(1) = 0.
pub fn switched() -> ode::System {
    let mut b = Builder::new("Switched");
    let t_on = b.param_c("t_on", 0.75);
    let one = b.c(1.0);
    let x = b.state("x.q", one);
    let half = b.c(0.5);
    let above = b.relation(CmpOp::Gt, x, half, None);
    let t = b.time();
    let late = b.relation(CmpOp::Ge, t, t_on, Some(t_on));
    let minus_one = b.c(-1.0);
    let minus_three = b.c(-3.0);
    let slope = b.if_(above, minus_one, minus_three);
    let four = b.c(4.0);
    let kick = b.mul(four, late);
    let dx = b.add(slope, kick);
    b.derivative(dx);
    b.finish()
}
