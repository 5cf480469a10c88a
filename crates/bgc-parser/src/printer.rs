//! A compact, stable, indented S-expression printout of an [`ast::File`], for golden
//! files and `bgc compile --emit ast`.
//!
//! Items and statements each take a line; their parts (doc, arguments, laws,
//! settings) are indented below them; expressions print on one line in prefix form:
//! `(+ a (* b c))`, `(neg x)`, `(if c a b)`, `(call sin x)`, `250.0[kg]`,
//! `16.0[kN m^-1]`. Spans are not printed.

use std::fmt::Write as _;

use crate::ast::{
    BinOp, BondChain, Decl, Expr, ExprKind, File, Ident, Item, PortRef, SettingValue, Stmt, UnOp,
    Unit,
};

/// Prints `file` as an indented S-expression, one item or statement per line.
pub fn print_ast(file: &File) -> String {
    let mut root = Block::new("file");
    root.children = file.items.iter().map(item).collect();
    let mut out = String::new();
    root.render(0, &mut out);
    out.push('\n');
    out
}

/// A head line with indented children: `(head\n  (child)\n  (child))`.
struct Block {
    head: String,
    children: Vec<Block>,
}

impl Block {
    fn new(head: impl Into<String>) -> Block {
        Block {
            head: head.into(),
            children: Vec::new(),
        }
    }

    fn with_doc(mut self, doc: Option<&String>) -> Block {
        if let Some(doc) = doc {
            self.children.insert(0, Block::new(format!("doc {doc:?}")));
        }
        self
    }

    fn render(&self, indent: usize, out: &mut String) {
        out.push('(');
        out.push_str(&self.head);
        for child in &self.children {
            out.push('\n');
            out.extend(std::iter::repeat_n(' ', indent + 2));
            child.render(indent + 2, out);
        }
        out.push(')');
    }
}

fn item(item: &Item) -> Block {
    match item {
        Item::Use(u) => Block::new(format!(
            "use {} {{{}}}",
            join(&u.module, "::"),
            join(&u.names, " ")
        )),
        Item::Fn(f) => Block::new(format!(
            "fn {} ({}) {}",
            f.name.name,
            join(&f.params, " "),
            expr(&f.body)
        ))
        .with_doc(f.doc.as_ref()),
        Item::Component(c) => {
            let keyword = if c.is_capsule { "capsule" } else { "model" };
            let mut block = Block::new(format!("{keyword} {}", c.name.name));
            block.children = c.body.iter().map(stmt).collect();
            block.with_doc(c.doc.as_ref())
        }
    }
}

fn stmt(stmt: &Stmt) -> Block {
    match stmt {
        Stmt::Port { doc, names, .. } => {
            Block::new(format!("port {}", join(names, " "))).with_doc(doc.as_ref())
        }
        Stmt::Param {
            doc, name, value, ..
        } => named("param", name, value.as_deref()).with_doc(doc.as_ref()),
        Stmt::Input {
            doc, name, default, ..
        } => named("input", name, default.as_deref()).with_doc(doc.as_ref()),
        Stmt::Output {
            doc, name, value, ..
        } => named("output", name, Some(value)).with_doc(doc.as_ref()),
        Stmt::Experiment { settings, .. } => {
            let mut block = Block::new("experiment");
            for setting in settings {
                let value = match &setting.value {
                    SettingValue::Expr(e) => expr(e),
                    SettingValue::Str { value, .. } => format!("{value:?}"),
                };
                block
                    .children
                    .push(Block::new(format!("{} {value}", setting.name.name)));
            }
            block
        }
        Stmt::Decl(d) => decl(d),
        Stmt::Bonds(b) => bonds(b),
    }
}

fn named(keyword: &str, name: &Ident, value: Option<&Expr>) -> Block {
    match value {
        Some(value) => Block::new(format!("{keyword} {} {}", name.name, expr(value))),
        None => Block::new(format!("{keyword} {}", name.name)),
    }
}

fn decl(d: &Decl) -> Block {
    let mut block = Block::new(format!("decl {} {}", d.kind.name, d.name.name));
    for arg in &d.args {
        block.children.push(Block::new(format!(
            "arg {} {}",
            arg.name.name,
            expr(&arg.value)
        )));
    }
    for law in d.laws() {
        block.children.push(Block::new(format!(
            "law {} {}",
            law.lhs.name,
            expr(&law.rhs)
        )));
    }
    block.with_doc(d.doc())
}

fn bonds(b: &BondChain) -> Block {
    let ends: Vec<String> = b.ends.iter().map(port_ref).collect();
    let chain = ends.join(" -> ");
    match &b.name {
        Some(name) => Block::new(format!("bonds {}: {chain}", name.name)),
        None => Block::new(format!("bonds {chain}")),
    }
}

fn port_ref(p: &PortRef) -> String {
    join(&p.segments, ".")
}

fn join(idents: &[Ident], sep: &str) -> String {
    let names: Vec<&str> = idents.iter().map(|i| i.name.as_str()).collect();
    names.join(sep)
}

/// One expression in prefix form, on one line.
pub(crate) fn expr(e: &Expr) -> String {
    let mut out = String::new();
    write_expr(e, &mut out);
    out
}

fn write_expr(e: &Expr, out: &mut String) {
    match &e.kind {
        ExprKind::Number { value, unit } => {
            let _ = write!(out, "{value:?}");
            if let Some(unit) = unit {
                write_unit(unit, out);
            }
        }
        ExprKind::Path(segments) => out.push_str(&join(segments, ".")),
        ExprKind::Unary { op, operand } => {
            out.push_str(match op {
                UnOp::Neg => "(neg ",
                UnOp::Not => "(not ",
            });
            write_expr(operand, out);
            out.push(')');
        }
        ExprKind::Binary { op, lhs, rhs } => {
            let _ = write!(out, "({} ", bin_op(*op));
            write_expr(lhs, out);
            out.push(' ');
            write_expr(rhs, out);
            out.push(')');
        }
        ExprKind::Call { func, args } => {
            let _ = write!(out, "(call {}", func.name);
            for arg in args {
                out.push(' ');
                write_expr(arg, out);
            }
            out.push(')');
        }
        ExprKind::If {
            cond,
            then,
            otherwise,
        } => {
            out.push_str("(if ");
            write_expr(cond, out);
            out.push(' ');
            write_expr(then, out);
            out.push(' ');
            write_expr(otherwise, out);
            out.push(')');
        }
    }
}

fn write_unit(unit: &Unit, out: &mut String) {
    out.push('[');
    for (i, factor) in unit.factors.iter().enumerate() {
        if i > 0 {
            out.push(' ');
        }
        out.push_str(&factor.name.name);
        if factor.power != 1 {
            let _ = write!(out, "^{}", factor.power);
        }
    }
    out.push(']');
}

fn bin_op(op: BinOp) -> &'static str {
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
