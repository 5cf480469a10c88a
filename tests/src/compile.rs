//! The compiler pipeline as the tests drive it: from text (an in-memory world) or from
//! a file on disk (the CLI's own world and renderer), without spawning a process.

use std::path::Path;

use bgc_cli::pipeline::{self, Session};
use bgc_cli::render;
use bgc_cli::world::DiskWorld;
use bgc_compiler::{MemoryWorld, causality, equations, frontend, ode};
use bgc_parser::{Diagnostic, has_errors};

/// What compiling one text produced: the equations when there were no errors, and
/// every diagnostic of every stage that ran.
#[derive(Debug)]
pub struct Compiled {
    pub system: Option<ode::System>,
    pub diags: Vec<Diagnostic>,
}

/// parse → resolve/flatten → causality → equations for a main file `text` (imports:
/// the embedded standard library only).
pub fn compile_text(text: &str) -> Compiled {
    let mut world = MemoryWorld::new();
    let main = world.add_file("main.bg", text);
    let (graph, mut diags) = frontend::lower(&mut world, main, None);
    let Some(graph) = graph else {
        return Compiled {
            system: None,
            diags,
        };
    };
    let (assignment, more) = causality::assign(&graph);
    diags.extend(more);
    let Some(assignment) = assignment.filter(|_| !has_errors(&diags)) else {
        return Compiled {
            system: None,
            diags,
        };
    };
    let (system, more) = equations::generate(&graph, &assignment);
    diags.extend(more);
    Compiled {
        system: system.filter(|_| !has_errors(&diags)),
        diags,
    }
}

/// What `bgc check FILE` would print, without colour, and the diagnostics behind it.
#[derive(Debug)]
pub struct Checked {
    pub diags: Vec<Diagnostic>,
    /// Rendered diagnostics followed by the summary line, as on stderr.
    pub rendered: String,
}

/// `bgc check` through the CLI library: a `DiskWorld` (no `--lib`, built-in stdlib),
/// every stage, the CLI's renderer. `path` is shown in the output as given.
pub fn check_file(path: &Path) -> Checked {
    let mut world = DiskWorld::new(Vec::new(), None);
    let main = match world.load_main(path) {
        Ok(main) => main,
        Err(err) => {
            return Checked {
                diags: Vec::new(),
                rendered: format!("error: {err}\n"),
            };
        }
    };
    let mut session = Session {
        world,
        main,
        file: path.display().to_string(),
        diags: Vec::new(),
    };
    // The CLI's own chain for `bgc check`.
    pipeline::check_from(&mut session, None);
    let (shown, mistake) = pipeline::split_flag_mistake(&session.diags);
    let mut rendered = render::to_string(session.world.sources(), &shown);
    if let Some(mistake) = mistake {
        rendered.push_str(&format!("error: {mistake}\n"));
    }
    if let Some(line) = render::summary(&session.file, &shown) {
        rendered.push_str(&line);
        rendered.push('\n');
    }
    // Imported files are shown by absolute path; goldens must not depend on where the
    // repository lives.
    if let Ok(here) = std::env::current_dir().and_then(|d| d.canonicalize()) {
        rendered = rendered.replace(&format!("{}/", here.display()), "");
    }
    Checked {
        diags: session.diags,
        rendered,
    }
}
