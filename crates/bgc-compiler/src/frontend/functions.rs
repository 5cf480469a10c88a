//! User functions: finding recursion (direct or mutual) before anything is inlined,
//! so inlining always terminates.

use std::collections::HashSet;

use bgc_parser::Diagnostic;
use bgc_parser::ast::{self, ExprKind, Item};

use super::codes;
use super::imports::{ItemRef, Modules};

/// A function: (module, item index).
type FnKey = (usize, usize);

/// The functions a body calls, resolved in the defining module.
fn callees(modules: &Modules, module: usize, expr: &ast::Expr, out: &mut Vec<(usize, usize)>) {
    match &expr.kind {
        ExprKind::Number { .. } | ExprKind::Path(_) => {}
        ExprKind::Unary { operand, .. } => callees(modules, module, operand, out),
        ExprKind::Binary { lhs, rhs, .. } => {
            callees(modules, module, lhs, out);
            callees(modules, module, rhs, out);
        }
        ExprKind::If {
            cond,
            then,
            otherwise,
        } => {
            for e in [cond, then, otherwise] {
                callees(modules, module, e, out);
            }
        }
        ExprKind::Call { func, args } => {
            if let Some(ItemRef::Fn { module, index }) = modules.item(module, &func.name) {
                out.push((module, index));
            }
            for arg in args {
                callees(modules, module, arg, out);
            }
        }
    }
}

/// Every function that is part of a call cycle; each cycle is reported once.
pub fn recursive_functions(
    modules: &Modules,
    diags: &mut Vec<Diagnostic>,
) -> HashSet<(usize, usize)> {
    let mut nodes: Vec<(usize, usize)> = Vec::new();
    for (m, module) in modules.modules.iter().enumerate() {
        if let Some(file) = &module.ast {
            for (i, item) in file.items.iter().enumerate() {
                if matches!(item, Item::Fn(_)) {
                    nodes.push((m, i));
                }
            }
        }
    }
    let mut recursive = HashSet::new();
    // 0 unvisited, 1 on the stack, 2 done; iterative so a long call chain cannot
    // exhaust the stack.
    let mut state: std::collections::HashMap<(usize, usize), u8> = std::collections::HashMap::new();
    for &root in &nodes {
        if state.get(&root).copied().unwrap_or(0) != 0 {
            continue;
        }
        // (function, its callees, the next callee to visit)
        let mut stack: Vec<(FnKey, Vec<FnKey>, usize)> = Vec::new();
        let mut out = Vec::new();
        callees(
            modules,
            root.0,
            &modules.fn_def(root.0, root.1).body,
            &mut out,
        );
        stack.push((root, out, 0));
        state.insert(root, 1);
        while let Some((node, calls, next)) = stack.last_mut() {
            let node = *node;
            if let Some(&callee) = calls.get(*next) {
                *next += 1;
                match state.get(&callee).copied().unwrap_or(0) {
                    0 => {
                        let mut out = Vec::new();
                        callees(
                            modules,
                            callee.0,
                            &modules.fn_def(callee.0, callee.1).body,
                            &mut out,
                        );
                        state.insert(callee, 1);
                        stack.push((callee, out, 0));
                    }
                    1 => {
                        let start = stack.iter().position(|(n, _, _)| *n == callee).unwrap_or(0);
                        let cycle: Vec<(usize, usize)> =
                            stack[start..].iter().map(|(n, _, _)| *n).collect();
                        let mut names: Vec<&str> = cycle
                            .iter()
                            .map(|(m, i)| modules.fn_def(*m, *i).name.name.as_str())
                            .collect();
                        names.push(&modules.fn_def(callee.0, callee.1).name.name);
                        let def = modules.fn_def(node.0, node.1);
                        diags.push(
                            Diagnostic::error(
                                codes::RECURSIVE_FUNCTION,
                                def.name.span,
                                format!("function `{}` is recursive: {}", def.name.name, names.join(" -> ")),
                            )
                            .with_note("functions are inlined where they are called, so they cannot recurse"),
                        );
                        recursive.extend(cycle);
                    }
                    _ => {}
                }
            } else {
                state.insert(node, 2);
                stack.pop();
            }
        }
    }
    recursive
}
