//! Printing lowered instructions as Rust statements, one per instruction, in the
//! interpreter's order and with its operations, so results are bit-identical.

use std::collections::HashMap;
use std::fmt::Write;

use super::lazy::{self, Arms};
use super::mangle::float_literal;
use super::order::{Item, Line, demand_order, dest, operands, plan};
use super::repeat;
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
    /// The algebraic variables' names in the model, for comments.
    pub names: Vec<String>,
    /// The text printed so far.
    pub out: String,
    pub indent: usize,
    /// Names of registers a loop left in its carried variables ([`repeat`]).
    pub alias: HashMap<Reg, String>,
    /// Loops printed so far, which number their carried variables.
    pub loops: usize,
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
        if let Some(name) = self.alias.get(&r) {
            return name.clone();
        }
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
    /// Instructions only one arm of a select reads are computed in that arm
    /// ([`lazy`]).
    /// Operations and operands are unchanged, so the values are bit-identical to the
    /// interpreter's; only independent instructions move. Programs with Newton blocks
    /// keep their order (blocks have state and report the first failure).
    pub fn stream(&mut self, code: &[Instr], out: &str, results: &[Reg]) {
        let split = splits(results);
        let Some((lines, arms, runs)) = layout(self.lowered, code, results) else {
            self.code(code, false);
            for (k, &r) in results.iter().enumerate() {
                self.store(out, k, r, split);
            }
            return;
        };
        let mut runs = runs.iter().peekable();
        let mut slot = 0;
        let mut n = 0;
        while n < lines.len() {
            if let Some(run) = runs.next_if(|run| run.start == n) {
                self.run_loop(code, &lines, run, out, split);
                let end = n + run.period * run.blocks;
                let pairs = (lines[n..end].iter()).filter(|l| matches!(l, Line::Pair(..)));
                slot += 2 * pairs.count();
                n = end;
                continue;
            }
            let line = lines[n];
            n += 1;
            match line {
                Line::Instr(i) => self.lazy_instr(code, i, &arms),
                Line::Pair(i, j) => {
                    self.code(&[code[i], code[j]], false);
                    for (k, ins) in [(slot, code[i]), (slot + 1, code[j])] {
                        let q = self.reg(dest(ins));
                        self.line(&format!("self.pairs[{k}] = {q};"));
                    }
                    slot += 2;
                }
                Line::Store(k) => self.store(out, k, results[k], split),
            }
        }
    }

    /// Instruction `i`; a select with arms as an `if` whose branches compute them.
    fn lazy_instr(&mut self, code: &[Instr], i: usize, arms: &Arms) {
        let (Instr::Select { d, c, a, b }, Some([then_arm, else_arm])) =
            (code[i], arms.arms.get(&i))
        else {
            return self.code(&code[i..=i], false);
        };
        let target = self.reg(d);
        let prefix = match self.lowered.regs[d as usize] {
            RegKind::Temp(_) | RegKind::Var(_) => "let ",
            _ => "",
        };
        self.line(&format!("{prefix}{target} = if {} != 0.0 {{", self.reg(c)));
        self.arm(code, then_arm, a, arms);
        self.line("} else {");
        self.arm(code, else_arm, b, arms);
        self.line("};");
    }

    fn arm(&mut self, code: &[Instr], list: &[usize], value: Reg, arms: &Arms) {
        self.indent += 1;
        for &j in list {
            self.lazy_instr(code, j, arms);
        }
        let value = self.reg(value);
        self.line(&value);
        self.indent -= 1;
    }

    /// `out[k] = r`. In programs of [`SPLIT_STORES`] results or more (see
    /// [`splits`]), `out` is a slice of cells and odd results go through `{out}_odd`,
    /// the same cells behind a pointer passed through `black_box` once, so LLVM
    /// cannot tell that an odd store lies next to an even one. Its SLP vectorizer
    /// seeds from adjacent stores and packs whatever they store into one vector: in
    /// a chain that is one cell's force beside the next cell's velocity, whose trees
    /// then feed each other lane to lane, a serial dependency through every cell (the
    /// generated chain_100 ran 5x slower than the hand-written loop). In small
    /// systems the packing pays (hydraulic_chambers, bicycle: 0.85x and 1.2x of hand
    /// with it, 1.05x and 1.5x without), so they keep it. (A `black_box` per odd value
    /// did the same at a stack round trip each; a volatile store would be free, but
    /// needs `unsafe`, which crates including the generated code forbid.)
    fn store(&mut self, out: &str, k: usize, r: Reg, split: bool) {
        let value = self.reg(r);
        self.line(&store_text(out, &k.to_string(), k % 2 == 1, &value, split));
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
        self.expr_named(ins, &|_, r| self.reg(r))
    }

    /// [`Printer::expr`] with operand `k` (in [`operands`] order) of register `r`
    /// printed as `name(k, r)`.
    pub fn expr_named(&self, ins: Instr, name: &dyn Fn(usize, Reg) -> String) -> (Reg, String) {
        let o: Vec<String> = (operands(ins).into_iter().flatten().enumerate())
            .map(|(k, r)| name(k, r))
            .collect();
        // Operands `a`, `b`, `c` are `o[0]`, `o[1]`, `o[2]`; a select's `c, a, b`.
        let truth = |cond: String| format!("if {cond} {{ 1.0_f64 }} else {{ 0.0_f64 }}");
        let (a, b) = (|| o[0].clone(), || o[1].clone());
        let e = match ins {
            Instr::Copy { .. } => a(),
            Instr::Neg { .. } => format!("-{}", a()),
            Instr::Not { .. } => truth(format!("{} == 0.0", a())),
            Instr::Add { .. } => format!("{} + {}", a(), b()),
            Instr::Sub { .. } => format!("{} - {}", a(), b()),
            Instr::Mul { .. } => format!("{} * {}", a(), b()),
            Instr::Div { .. } => format!("{} / {}", a(), b()),
            Instr::Pow { b: exp, .. } => {
                // LLVM rewrites `powf` by some constants (0.5 becomes `sqrt`), which
                // rounds differently from the interpreter's libm `pow`: hide them.
                let exponent = match self.lowered.regs[exp as usize] {
                    RegKind::Const(_) => format!("std::hint::black_box({})", b()),
                    _ => b(),
                };
                format!("{}.powf({exponent})", a())
            }
            Instr::Square { .. } => format!("{} * {}", a(), a()),
            Instr::MulAdd { .. } => format!("{} * {} + {}", a(), b(), o[2]),
            Instr::MulSub { .. } => format!("{} * {} - {}", a(), b(), o[2]),
            Instr::NegMulAdd { .. } => format!("{} - {} * {}", o[2], a(), b()),
            Instr::Cmp { op, .. } => truth(format!("{} {} {}", a(), op.symbol(), b())),
            Instr::And { .. } => truth(format!("{} != 0.0 && {} != 0.0", a(), b())),
            Instr::Or { .. } => truth(format!("{} != 0.0 || {} != 0.0", a(), b())),
            Instr::Call1 { f, .. } => call1(f, &a()),
            Instr::Call2 { f, .. } => format!("{}.{}({})", a(), method(f), b()),
            Instr::Select { .. } => format!("if {} != 0.0 {{ {} }} else {{ {} }}", a(), b(), o[2]),
            Instr::Newton { .. } => panic!("a Newton instruction has no expression"),
        };
        (dest(ins), e)
    }
}

/// `out[index] = value` as Rust, through the odd view if `odd` and `split`
/// ([`Printer::store`]).
pub fn store_text(out: &str, index: &str, odd: bool, value: &str, split: bool) -> String {
    if !split {
        format!("{out}[{index}] = {value};")
    } else if odd {
        format!("{out}_odd[{index}].set({value});")
    } else {
        format!("{out}[{index}].set({value});")
    }
}

/// Whether a program storing `results` splits its stores ([`Printer::store`]).
pub fn splits(results: &[Reg]) -> bool {
    results.len() >= SPLIT_STORES
}

/// The lines of a program without Newton blocks (`None` for one with them, printed
/// in the lowering's order), its select arms and the runs of lines printed as loops.
/// Small programs keep the lowering's order: with SLP free to pack them it measured
/// faster (bicycle ~1.14x of hand, ~1.21x in demand order); large ones, whose stores
/// are split, print in demand order with their divisions paired ([`plan`]) — unless
/// unpaired they repeat enough to loop: a pair ties two cells into one iteration,
/// where a loop of one cell is one LLVM's loop vectorizer runs two cells at a time,
/// as it does the hand-written chain (callgrind, chain_1000 RHS: 13,539 instructions
/// paired, 11,558 unpaired; hand 11,573).
fn layout(lowered: &Lowered, code: &[Instr], results: &[Reg]) -> Option<Layout> {
    if code.iter().any(|i| matches!(i, Instr::Newton { .. })) {
        return None;
    }
    let n_regs = lowered.regs.len();
    let split = splits(results);
    let arms = lazy::arms(code, results, n_regs);
    let order: Vec<Item> = if split {
        demand_order(code, results, n_regs)
    } else {
        let instrs = lazy::calls_first(code, &arms, n_regs).into_iter();
        (instrs.map(Item::Instr))
            .chain((0..results.len()).map(Item::Store))
            .collect()
    };
    let skip: Vec<bool> = arms.owner.iter().map(Option::is_some).collect();
    let find = |lines: &[Line]| repeat::find(lowered, code, lines, &arms, results, split);
    if split {
        let lines = plan(code, &order, &skip, n_regs, false);
        let runs = find(&lines);
        if !runs.is_empty() {
            return Some((lines, arms, runs));
        }
    }
    let lines = plan(code, &order, &skip, n_regs, split);
    let runs = find(&lines);
    Some((lines, arms, runs))
}

/// A program's lines, select arms and loops ([`layout`]).
type Layout = (Vec<Line>, Arms, Vec<repeat::Run>);

/// The number of `pairs` slots a program's printed divisions use.
pub fn pair_slots(lowered: &Lowered, code: &[Instr], results: &[Reg]) -> usize {
    layout(lowered, code, results).map_or(0, |(lines, _, _)| {
        2 * lines.iter().filter(|l| matches!(l, Line::Pair(..))).count()
    })
}

/// The `f64` method `graph::Func::eval` uses for `f`.
pub(super) fn method(f: Func) -> &'static str {
    match f {
        Func::Log => "ln",
        other => other.name(),
    }
}

pub(super) fn call1(f: Func, a: &str) -> String {
    match f {
        Func::Sign => format!("sign({a})"),
        _ => format!("{a}.{}()", method(f)),
    }
}
