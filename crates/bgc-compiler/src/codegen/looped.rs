//! Printing a run of repeated blocks ([`repeat::Run`]) as one `for` loop: the body is
//! one block with its indices written in terms of the loop counter `lj`; values the
//! next block or the code after the loop reads go through carried variables
//! `lc<loop>_<line>_<which>`, the others stay locals `lv<line>_<which>` of one
//! iteration. Each line keeps its operation and operand values, so the loop
//! computes exactly what the straight-line code did.

use super::code::Printer;
use super::code::store_text;
use super::mangle::comment;
use super::order::{Line, dest, operands};
use super::repeat::{Operand, Run};
use crate::interp::program::{Instr, Reg, RegKind};

impl Printer<'_> {
    /// Print `run` of `lines` (the program's lines, `code` its instructions) as a
    /// loop storing into `out`.
    pub fn run_loop(&mut self, code: &[Instr], lines: &[Line], run: &Run, out: &str, split: bool) {
        let id = self.loops;
        self.loops += 1;
        let first = self.describe(code, lines, run, 0, out);
        let last = self.describe(code, lines, run, run.blocks - 1, out);
        self.line(&format!(
            "// {} blocks of {} lines: {first} to {last}",
            run.blocks, run.period
        ));
        let carried = |at: (usize, usize)| format!("lc{id}_{}_{}", at.0, at.1);
        for &(at, init) in &run.carried {
            let value = init.map_or("0.0_f64".to_string(), |r| self.reg(r));
            self.line(&format!("let mut {} = {value};", carried(at)));
        }
        self.line(&format!("for lj in 0..{}_usize {{", run.blocks));
        self.indent += 1;
        for q in 0..run.period {
            for text in self.body_line(code, lines[run.start + q], run, q, out, split) {
                self.line(&text);
            }
        }
        for &(at, _) in &run.carried {
            self.line(&format!("{} = lv{}_{};", carried(at), at.0, at.1));
        }
        self.indent -= 1;
        self.line("}");
        for &(r, at) in &run.exported {
            self.alias.insert(r, carried(at));
        }
    }

    /// The statements of line `q` of the body of the loop printed last.
    fn body_line(
        &self,
        code: &[Instr],
        line: Line,
        run: &Run,
        q: usize,
        out: &str,
        split: bool,
    ) -> Vec<String> {
        let id = self.loops - 1;
        let ops = &run.operands[q];
        let name = |k: usize, _: Reg| self.operand(ops[k], id);
        match line {
            Line::Instr(i) => {
                let (_, e) = self.expr_named(code[i], &name);
                vec![format!("let lv{q}_0 = {e};")]
            }
            Line::Pair(i, j) => {
                let (_, first) = self.expr_named(code[i], &name);
                let skip = operands(code[i]).into_iter().flatten().count();
                let (_, second) = self.expr_named(code[j], &|k, r| name(k + skip, r));
                // Every iteration stores its pair into block 0's two slots: the
                // stores only seed SLP's `divpd` and are never read, and a slot per
                // block was a stream of 8 bytes a cell to memory (callgrind, whole
                // chain_1000 run: 48.95 -> 48.62 M instructions, still one `divpd`).
                let (slot, _) = run.index[q].expect("a pair has a slot");
                vec![
                    format!("let lv{q}_0 = {first};"),
                    format!("let lv{q}_1 = {second};"),
                    format!("self.pairs[{slot}] = lv{q}_0;"),
                    format!("self.pairs[{}] = lv{q}_1;", slot + 1),
                ]
            }
            Line::Store(_) => {
                let (k0, stride) = run.index[q].expect("a store has an index");
                let value = self.operand(ops[0], id);
                let at = index(k0, stride);
                // Not through the odd view: that pointer is opaque to LLVM, so the
                // loop vectorizer would need a run-time overlap check against it
                // (chain_1000 RHS 17,040 instructions with it, 11,558 without).
                // Inside a loop the stores do not seed SLP's cross-cell packing.
                vec![store_text(out, &at, false, &value, split)]
            }
        }
    }

    /// The Rust text of an operand inside loop `id`'s body.
    fn operand(&self, op: Operand, id: usize) -> String {
        match op {
            Operand::Local(q, u) => format!("lv{q}_{u}"),
            Operand::Carry(q, u) => format!("lc{id}_{q}_{u}"),
            Operand::Same(r) => self.reg(r),
            Operand::Indexed { first, stride } => {
                let (array, i) = match self.lowered.regs[first as usize] {
                    RegKind::Param(i) => ("p", i),
                    RegKind::Derived(i) => ("d", i),
                    RegKind::State(i) => ("x", i),
                    RegKind::Mode(i) => ("m", i),
                    _ => unreachable!("only array elements are indexed"),
                };
                format!("{array}[{}]", index(i as usize, stride))
            }
        }
    }

    /// Block `j` of `run` for a reader: the element paths of the first and last
    /// variable it computes, or the results it stores.
    fn describe(&self, code: &[Instr], lines: &[Line], run: &Run, j: usize, out: &str) -> String {
        let block = &lines[run.start + j * run.period..][..run.period];
        let vars: Vec<&str> = (block.iter())
            .flat_map(|line| match *line {
                Line::Instr(i) => vec![i],
                Line::Pair(i, k) => vec![i, k],
                Line::Store(_) => vec![],
            })
            .filter_map(|i| match self.lowered.regs[dest(code[i]) as usize] {
                RegKind::Var(v) => Some(self.names[v as usize].as_str()),
                _ => None,
            })
            .map(|name| name.rsplit_once('.').map_or(name, |(path, _)| path))
            .collect();
        let stores: Vec<usize> = (block.iter())
            .filter_map(|line| match *line {
                Line::Store(k) => Some(k),
                _ => None,
            })
            .collect();
        match (vars.first(), vars.last(), stores.first(), stores.last()) {
            (Some(a), Some(b), _, _) if a == b => comment(a),
            (Some(a), Some(b), _, _) => comment(&format!("{a} … {b}")),
            (_, _, Some(a), Some(b)) => format!("{out}[{a}] … {out}[{b}]"),
            _ => "no results".to_string(),
        }
    }
}

/// `base + stride * lj` as Rust.
fn index(base: usize, stride: i64) -> String {
    match stride {
        0 => base.to_string(),
        s if s < 0 => format!("{base} - {} * lj", -s),
        s if base == 0 => format!("{s} * lj"),
        s => format!("{base} + {s} * lj"),
    }
}
