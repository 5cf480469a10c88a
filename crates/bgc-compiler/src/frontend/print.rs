//! A compact, stable text form of the flat graph, for golden tests and `--emit graph`.

use std::fmt::Write;

use crate::graph::{BinOp, BondGraph, Expr, SignalKind, UnOp, Var};

/// One line per param, element, bond and signal, in id order.
pub fn print_graph(graph: &BondGraph) -> String {
    let mut out = String::new();
    let p = Printer { graph };
    writeln!(out, "model {}", graph.name).unwrap();
    for param in &graph.params {
        let tag = if param.overridable {
            " (overridable)"
        } else {
            ""
        };
        writeln!(out, "param {} = {}{tag}", param.name, p.expr(&param.value)).unwrap();
    }
    for instance in &graph.instances {
        writeln!(out, "instance {}: {}", instance.path, instance.capsule).unwrap();
    }
    for (i, element) in graph.elements.iter().enumerate() {
        let ports: Vec<String> = element.ports.iter().map(|b| format!("b{}", b.0)).collect();
        write!(
            out,
            "element #{i} {} {} [{}]",
            element.kind.as_str(),
            element.name,
            ports.join(" ")
        )
        .unwrap();
        for law in &element.laws {
            write!(out, " {} = {};", var_name(law.lhs), p.expr(&law.rhs)).unwrap();
        }
        if let Some(modulus) = &element.modulus {
            write!(out, " modulus {};", p.expr(modulus)).unwrap();
        }
        if let Some(initial) = &element.initial {
            write!(out, " initial {};", p.expr(initial)).unwrap();
        }
        out.push('\n');
    }
    for (i, bond) in graph.bonds.iter().enumerate() {
        let name = bond
            .name
            .as_ref()
            .map(|n| format!(" ({n})"))
            .unwrap_or_default();
        writeln!(
            out,
            "bond b{i}{name}: {} -> {}",
            p.end(bond.from),
            p.end(bond.to)
        )
        .unwrap();
    }
    for signal in &graph.signals {
        let kind = match signal.kind {
            SignalKind::Input => "input",
            SignalKind::Output => "output",
        };
        writeln!(out, "{kind} {} = {}", signal.name, p.expr(&signal.value)).unwrap();
    }
    if !graph.outputs.is_empty() {
        let names: Vec<&str> = graph
            .outputs
            .iter()
            .map(|s| graph.signals[s.index()].name.as_str())
            .collect();
        writeln!(out, "outputs {}", names.join(", ")).unwrap();
    }
    let x = &graph.experiment;
    let settings: Vec<String> = [
        ("start", &x.start),
        ("stop", &x.stop),
        ("interval", &x.interval),
        ("rtol", &x.rtol),
        ("atol", &x.atol),
        ("max_step", &x.max_step),
    ]
    .iter()
    .filter_map(|(name, value)| value.as_ref().map(|v| format!("{name}={}", p.expr(v))))
    .chain(x.solver.iter().map(|s| format!("solver={s}")))
    .collect();
    if !settings.is_empty() {
        writeln!(out, "experiment {}", settings.join(" ")).unwrap();
    }
    out
}

fn var_name(var: Var) -> &'static str {
    match var {
        Var::E => "e",
        Var::F => "f",
        Var::P => "p",
        Var::Q => "q",
    }
}

struct Printer<'g> {
    graph: &'g BondGraph,
}

fn precedence(op: BinOp) -> u8 {
    match op {
        BinOp::Or => 1,
        BinOp::And => 2,
        BinOp::Lt | BinOp::Le | BinOp::Gt | BinOp::Ge | BinOp::Eq | BinOp::Ne => 3,
        BinOp::Add | BinOp::Sub => 4,
        BinOp::Mul | BinOp::Div => 5,
        BinOp::Pow => 7,
    }
}

fn op_str(op: BinOp) -> &'static str {
    match op {
        BinOp::Add => "+",
        BinOp::Sub => "-",
        BinOp::Mul => "*",
        BinOp::Div => "/",
        BinOp::Pow => "^",
        BinOp::Lt => "<",
        BinOp::Le => "<=",
        BinOp::Gt => ">",
        BinOp::Ge => ">=",
        BinOp::Eq => "==",
        BinOp::Ne => "!=",
        BinOp::And => "and",
        BinOp::Or => "or",
    }
}

impl Printer<'_> {
    fn end(&self, end: crate::graph::End) -> String {
        let name = &self.graph.elements[end.element.index()].name;
        if end.port == 0 {
            name.to_string()
        } else {
            format!("{name}.{}", end.port)
        }
    }

    fn expr(&self, expr: &Expr) -> String {
        self.prec(expr, 0)
    }

    /// Print `expr`, parenthesized if it binds looser than `outer`.
    fn prec(&self, expr: &Expr, outer: u8) -> String {
        match expr {
            Expr::Const(v) => format!("{v}"),
            Expr::Time => "t".into(),
            Expr::Param(id) => self
                .graph
                .params
                .get(id.index())
                .map_or(format!("param#{}", id.0), |p| p.name.clone()),
            Expr::Signal(id) => self.graph.signals[id.index()].name.clone(),
            Expr::Effort(b) => format!("e[b{}]", b.0),
            Expr::Flow(b) => format!("f[b{}]", b.0),
            Expr::State(el) => format!("x[{}]", self.graph.elements[el.index()].name),
            Expr::Unary(op, a) => {
                let inner = self.prec(a, 6);
                let text = match op {
                    UnOp::Neg => format!("-{inner}"),
                    UnOp::Not => format!("not {inner}"),
                };
                if outer > 6 { format!("({text})") } else { text }
            }
            Expr::Binary(op, a, b) => {
                let p = precedence(*op);
                // Left-associative except `^`: the right operand of `a - (b - c)` keeps
                // its parentheses.
                let (lp, rp) = if *op == BinOp::Pow {
                    (p + 1, p)
                } else {
                    (p, p + 1)
                };
                let text = format!("{} {} {}", self.prec(a, lp), op_str(*op), self.prec(b, rp));
                if p < outer { format!("({text})") } else { text }
            }
            Expr::Call(func, args) => {
                let args: Vec<String> = args.iter().map(|a| self.expr(a)).collect();
                format!("{}({})", func.name(), args.join(", "))
            }
            Expr::If(c, a, b) => {
                let text = format!(
                    "if {} then {} else {}",
                    self.expr(c),
                    self.expr(a),
                    self.expr(b)
                );
                if outer > 0 { format!("({text})") } else { text }
            }
            Expr::NoEvent(a) => format!("noevent({})", self.expr(a)),
        }
    }
}
