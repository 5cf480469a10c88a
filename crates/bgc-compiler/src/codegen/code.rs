//! Printing lowered instructions as Rust statements, one per instruction, in the
//! interpreter's order and with its operations, so results are bit-identical.

use std::fmt::Write;

use super::mangle::float_literal;
use crate::interp::program::{Instr, Lowered, Reg, RegKind};
use crate::ode::Func;

/// From this many results on, a program's stores are kept from pairing up in SLP
/// vectors ([`Printer::store`]).
const SPLIT_STORES: usize = 16;

/// The generated source's names for registers.
pub struct Printer<'a> {
    pub lowered: &'a Lowered,
    /// Mangled names of the algebraic variables, by index.
    pub vars: Vec<String>,
    /// The text printed so far.
    pub out: String,
    pub indent: usize,
}

impl Printer<'_> {
    pub fn line(&mut self, text: &str) {
        for _ in 0..self.indent {
            self.out.push_str("    ");
        }
        self.out.push_str(text);
        self.out.push('\n');
    }

    /// The expression reading register `r`.
    pub fn reg(&self, r: Reg) -> String {
        match self.lowered.regs[r as usize] {
            RegKind::Const(v) => float_literal(v),
            RegKind::Param(i) => format!("p[{i}]"),
            RegKind::Derived(k) => format!("d[{k}]"),
            RegKind::Time => "t".to_string(),
            RegKind::State(i) => format!("x[{i}]"),
            RegKind::Var(i) => self.vars[i as usize].clone(),
            RegKind::Mode(i) => format!("m[{i}]"),
            RegKind::Temp(_) => format!("r{r}"),
        }
    }

    /// Print a straight-line program and the stores of its `results` into `out`. With
    /// [`SPLIT_STORES`] results or more, in demand order: each result's instructions
    /// (those not printed yet) just before its store, as a hand-written loop
    /// interleaves them, which keeps few values live once SLP no longer packs them.
    /// Operations and operands are unchanged, so the values are bit-identical to the
    /// interpreter's; only independent instructions move. Programs with Newton blocks
    /// keep their order (blocks have state and report the first failure).
    pub fn stream(&mut self, code: &[Instr], out: &str, results: &[Reg]) {
        let split = results.len() >= SPLIT_STORES;
        // Small programs keep the lowering's order: with SLP free to pack them it
        // measured faster (bicycle ~1.14x of hand, ~1.21x in demand order).
        let order = if !split || code.iter().any(|i| matches!(i, Instr::Newton { .. })) {
            None
        } else {
            Some(demand_order(code, results, self.lowered.regs.len()))
        };
        let Some(order) = order else {
            self.code(code, false);
            for (k, &r) in results.iter().enumerate() {
                self.store(out, k, r, split);
            }
            return;
        };
        for item in order {
            match item {
                Item::Instr(i) => self.code(&code[i..=i], false),
                Item::Store(k) => self.store(out, k, results[k], split),
            }
        }
    }

    /// `out[k] = r`; in programs of [`SPLIT_STORES`] results or more, every other
    /// value goes through `black_box`. LLVM's SLP vectorizer seeds from adjacent
    /// stores and packs whatever they store into one vector: in a chain that is one
    /// cell's force beside the next cell's velocity, whose trees then feed each other
    /// lane to lane, a serial dependency through every cell (the generated chain_100
    /// ran 5x slower than the hand-written loop). With no two adjacent stores both
    /// transparent there is no such seed, at one stack round trip per odd result. In
    /// small systems the packing pays (hydraulic_chambers, bicycle: 0.85x and 1.2x of
    /// hand with it, 1.05x and 1.5x without), so they keep it. (A volatile store would
    /// be free, but needs `unsafe`, which crates including the generated code forbid.)
    fn store(&mut self, out: &str, k: usize, r: Reg, split: bool) {
        let value = self.reg(r);
        if split && k % 2 == 1 {
            self.line(&format!("{out}[{k}] = std::hint::black_box({value});"));
        } else {
            self.line(&format!("{out}[{k}] = {value};"));
        }
    }

    /// Print `code`; in a Newton block's closure (`inner`) temporaries are assigned to
    /// variables declared before it, so code after the block can read them.
    pub fn code(&mut self, code: &[Instr], inner: bool) {
        for ins in code {
            if let Instr::Newton { block } = *ins {
                self.block(block);
                continue;
            }
            let (d, e) = self.expr(*ins);
            let target = self.reg(d);
            let stmt = match self.lowered.regs[d as usize] {
                RegKind::Temp(_) if inner => format!("{target} = {e};"),
                RegKind::Temp(_) | RegKind::Var(_) => format!("let {target} = {e};"),
                _ => format!("{target} = {e};"),
            };
            self.line(&stmt);
        }
    }

    fn block(&mut self, b: u32) {
        let block = &self.lowered.blocks[b as usize];
        let mut decl = String::new();
        for ins in &block.inner {
            let (d, _) = self.expr(*ins);
            let _ = write!(decl, "let mut {} = 0.0_f64; ", self.reg(d));
        }
        self.line(&format!("// algebraic loop (Newton block {b})"));
        if !decl.is_empty() {
            self.line(decl.trim_end());
        }
        let w = block.step;
        self.line(&format!("let result = nw[{w}].solve(|nv, res, jac| {{"));
        self.indent += 1;
        for (k, &v) in block.vars.iter().enumerate() {
            self.line(&format!("let {} = nv[{k}];", self.reg(v)));
        }
        self.code(&block.inner, true);
        for (k, &r) in block.residuals.iter().enumerate() {
            self.line(&format!("res[{k}] = {};", self.reg(r)));
        }
        for (k, &r) in block.jacobian.iter().enumerate() {
            self.line(&format!("jac[{k}] = {};", self.reg(r)));
        }
        self.indent -= 1;
        self.line("});");
        self.line("if let Err(e) = result {");
        self.line(&format!("    failure.get_or_insert(({w}, e));"));
        self.line("}");
        for (k, &v) in block.vars.iter().enumerate() {
            self.line(&format!("let {} = nw[{w}].solution()[{k}];", self.reg(v)));
        }
    }

    /// The destination and the Rust expression of one instruction.
    fn expr(&self, ins: Instr) -> (Reg, String) {
        let r = |x: Reg| self.reg(x);
        let truth = |cond: String| format!("if {cond} {{ 1.0_f64 }} else {{ 0.0_f64 }}");
        match ins {
            Instr::Copy { d, a } => (d, r(a)),
            Instr::Neg { d, a } => (d, format!("-{}", r(a))),
            Instr::Not { d, a } => (d, truth(format!("{} == 0.0", r(a)))),
            Instr::Add { d, a, b } => (d, format!("{} + {}", r(a), r(b))),
            Instr::Sub { d, a, b } => (d, format!("{} - {}", r(a), r(b))),
            Instr::Mul { d, a, b } => (d, format!("{} * {}", r(a), r(b))),
            Instr::Div { d, a, b } => (d, format!("{} / {}", r(a), r(b))),
            Instr::Pow { d, a, b } => {
                // LLVM rewrites `powf` by some constants (0.5 becomes `sqrt`), which
                // rounds differently from the interpreter's libm `pow`: hide them.
                let exponent = match self.lowered.regs[b as usize] {
                    RegKind::Const(_) => format!("std::hint::black_box({})", r(b)),
                    _ => r(b),
                };
                (d, format!("{}.powf({exponent})", r(a)))
            }
            Instr::Square { d, a } => (d, format!("{} * {}", r(a), r(a))),
            Instr::MulAdd { d, a, b, c } => (d, format!("{} * {} + {}", r(a), r(b), r(c))),
            Instr::MulSub { d, a, b, c } => (d, format!("{} * {} - {}", r(a), r(b), r(c))),
            Instr::NegMulAdd { d, a, b, c } => (d, format!("{} - {} * {}", r(c), r(a), r(b))),
            Instr::Cmp { op, d, a, b } => (d, truth(format!("{} {} {}", r(a), op.symbol(), r(b)))),
            Instr::And { d, a, b } => (d, truth(format!("{} != 0.0 && {} != 0.0", r(a), r(b)))),
            Instr::Or { d, a, b } => (d, truth(format!("{} != 0.0 || {} != 0.0", r(a), r(b)))),
            Instr::Call1 { f, d, a } => (d, call1(f, &r(a))),
            Instr::Call2 { f, d, a, b } => (d, format!("{}.{}({})", r(a), method(f), r(b))),
            Instr::Select { d, c, a, b } => (
                d,
                format!("if {} != 0.0 {{ {} }} else {{ {} }}", r(c), r(a), r(b)),
            ),
            Instr::Newton { .. } => panic!("a Newton instruction has no expression"),
        }
    }
}

/// One line of a streamed program: an instruction (by index) or a result's store.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Item {
    Instr(usize),
    Store(usize),
}

/// Instructions in the order the results ask for them, each store right after the
/// last instruction its value needs; instructions no result reads come at the end in
/// their own order. `code` has no Newton blocks and writes each register once.
fn demand_order(code: &[Instr], results: &[Reg], n_regs: usize) -> Vec<Item> {
    const NONE: usize = usize::MAX;
    let mut def = vec![NONE; n_regs];
    for (i, ins) in code.iter().enumerate() {
        def[dest(*ins) as usize] = i;
    }
    let mut done = vec![false; code.len()];
    let mut order = Vec::with_capacity(code.len() + results.len());
    // (instruction, operands already pushed): an explicit stack, since a chain's
    // dependencies run as deep as the chain is long.
    let mut stack: Vec<(usize, bool)> = Vec::new();
    for (k, &r) in results.iter().enumerate() {
        if let Some(&i) = def.get(r as usize).filter(|&&i| i != NONE) {
            stack.push((i, false));
        }
        while let Some((i, expanded)) = stack.pop() {
            if done[i] {
                continue;
            }
            if expanded {
                done[i] = true;
                order.push(Item::Instr(i));
                continue;
            }
            stack.push((i, true));
            // Reversed, so the first operand's instructions come first.
            for a in operands(code[i]).into_iter().flatten().rev() {
                let j = def[a as usize];
                if j != NONE && !done[j] {
                    stack.push((j, false));
                }
            }
        }
        order.push(Item::Store(k));
    }
    order.extend((0..code.len()).filter(|&i| !done[i]).map(Item::Instr));
    order
}

/// The register an instruction writes (not for `Newton`, a compiler bug here).
fn dest(ins: Instr) -> Reg {
    match ins {
        Instr::Copy { d, .. }
        | Instr::Neg { d, .. }
        | Instr::Not { d, .. }
        | Instr::Add { d, .. }
        | Instr::Sub { d, .. }
        | Instr::Mul { d, .. }
        | Instr::Div { d, .. }
        | Instr::Pow { d, .. }
        | Instr::Square { d, .. }
        | Instr::MulAdd { d, .. }
        | Instr::MulSub { d, .. }
        | Instr::NegMulAdd { d, .. }
        | Instr::Cmp { d, .. }
        | Instr::And { d, .. }
        | Instr::Or { d, .. }
        | Instr::Call1 { d, .. }
        | Instr::Call2 { d, .. }
        | Instr::Select { d, .. } => d,
        Instr::Newton { .. } => panic!("a Newton instruction has no destination"),
    }
}

/// The registers an instruction reads.
fn operands(ins: Instr) -> [Option<Reg>; 3] {
    match ins {
        Instr::Copy { a, .. }
        | Instr::Neg { a, .. }
        | Instr::Not { a, .. }
        | Instr::Square { a, .. }
        | Instr::Call1 { a, .. } => [Some(a), None, None],
        Instr::Add { a, b, .. }
        | Instr::Sub { a, b, .. }
        | Instr::Mul { a, b, .. }
        | Instr::Div { a, b, .. }
        | Instr::Pow { a, b, .. }
        | Instr::Cmp { a, b, .. }
        | Instr::And { a, b, .. }
        | Instr::Or { a, b, .. }
        | Instr::Call2 { a, b, .. } => [Some(a), Some(b), None],
        Instr::MulAdd { a, b, c, .. }
        | Instr::MulSub { a, b, c, .. }
        | Instr::NegMulAdd { a, b, c, .. } => [Some(a), Some(b), Some(c)],
        Instr::Select { c, a, b, .. } => [Some(c), Some(a), Some(b)],
        Instr::Newton { .. } => [None, None, None],
    }
}

/// The `f64` method `graph::Func::eval` uses for `f`.
fn method(f: Func) -> &'static str {
    match f {
        Func::Log => "ln",
        other => other.name(),
    }
}

fn call1(f: Func, a: &str) -> String {
    match f {
        Func::Sign => format!("sign({a})"),
        _ => format!("{a}.{}()", method(f)),
    }
}
