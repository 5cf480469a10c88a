//! `bgc sim --backend compiled`: generate the model's Rust crate, build it once per
//! content hash under a cache folder, run the binary and hand back its CSV and summary.
//!
//! The cache key is an FNV-1a hash (stable across Rust versions, unlike std's
//! `DefaultHasher`) of the generated files, the bgc version and the rustc version. All
//! builds share one target folder inside the cache, so `bgc-runtime` compiles once.

use std::path::{Path, PathBuf};
use std::process::Command;

use bgc_compiler::codegen::{self, RuntimeDep};
use bgc_compiler::ode;

/// What the generated binary produced.
#[derive(Clone, Debug)]
pub struct CompiledRun {
    /// The CSV it wrote (`t,<outputs…>` and the rows computed, even after a failure).
    pub csv: String,
    /// Its first stderr line: the same summary `bgc sim` prints.
    pub summary: String,
    /// Everything it wrote to stderr.
    pub stderr: String,
    /// Its exit code: 0 success, 2 usage error, 3 simulation failure.
    pub exit_code: i32,
    /// The built binary, for reruns.
    pub binary: PathBuf,
}

#[derive(Debug, thiserror::Error)]
pub enum CompiledError {
    #[error(
        "the compiled backend needs `cargo`, which is not on the PATH; install Rust (https://rustup.rs) or use `--backend interp`"
    )]
    CargoMissing,
    #[error("the generated crate in {} failed to build:\n{stderr}", dir.display())]
    Build { dir: PathBuf, stderr: String },
    #[error("the compiled model was killed by a signal:\n{stderr}")]
    Killed { stderr: String },
    #[error("{what}: {source}")]
    Io {
        what: String,
        source: std::io::Error,
    },
}

fn io(what: impl Into<String>) -> impl FnOnce(std::io::Error) -> CompiledError {
    let what = what.into();
    move |source| CompiledError::Io { what, source }
}

/// Generate, build (if not cached) and run `sys` with `bgc sim`-style `sim_args`
/// (`--t-end`, `--param N=V`, …; any `-o` is replaced by a temporary file).
pub fn run_compiled(
    sys: &ode::System,
    sim_args: &[String],
    cache_dir: &Path,
    workspace_runtime: &Path,
) -> Result<CompiledRun, CompiledError> {
    let cargo_ok = Command::new("cargo")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    if !cargo_ok {
        return Err(CompiledError::CargoMissing);
    }
    // The generated crate lives elsewhere, so a relative path would not resolve.
    let runtime = std::fs::canonicalize(workspace_runtime)
        .unwrap_or_else(|_| workspace_runtime.to_path_buf());
    std::fs::create_dir_all(cache_dir)
        .map_err(io(format!("cannot create {}", cache_dir.display())))?;
    let binary = build(sys, cache_dir, &runtime)?;
    let out = tempfile::Builder::new()
        .prefix("run-")
        .suffix(".csv")
        .tempfile_in(cache_dir)
        .map_err(io(format!(
            "cannot create a temporary file in {}",
            cache_dir.display()
        )))?;
    let output = Command::new(&binary)
        .args(sim_args)
        .arg("-o")
        .arg(out.path())
        .output()
        .map_err(io(format!("cannot run {}", binary.display())))?;
    let stderr = String::from_utf8_lossy(&output.stderr).into_owned();
    let Some(exit_code) = output.status.code() else {
        return Err(CompiledError::Killed { stderr });
    };
    // A usage error exits before writing anything.
    let csv = std::fs::read_to_string(out.path()).unwrap_or_default();
    let summary = stderr.lines().next().unwrap_or_default().to_string();
    Ok(CompiledRun {
        csv,
        summary,
        stderr,
        exit_code,
        binary,
    })
}

/// The release binary for `sys`, building it unless this exact crate was built before.
fn build(
    sys: &ode::System,
    cache_dir: &Path,
    workspace_runtime: &Path,
) -> Result<PathBuf, CompiledError> {
    let placeholder = codegen::Options {
        runtime: RuntimeDep::Path(workspace_runtime.to_path_buf()),
        crate_name: "m".into(),
    };
    let mut hash = Fnv::new();
    for (path, text) in &codegen::emit(sys, &placeholder).files {
        hash.write(path.to_string_lossy().as_bytes());
        hash.write(text.as_bytes());
    }
    hash.write(env!("CARGO_PKG_VERSION").as_bytes());
    hash.write(&rustc_version());
    let key = format!("{:016x}", hash.0);
    // The package (and so the binary) is named by the hash, so builds of different
    // models in the shared target folder never overwrite each other.
    let name = format!("bgc-model-{key}");
    let opts = codegen::Options {
        runtime: RuntimeDep::Path(workspace_runtime.to_path_buf()),
        crate_name: name.clone(),
    };
    let dir = cache_dir.join(&key);
    let target = cache_dir.join("target");
    let binary = target
        .join("release")
        .join(format!("{name}{}", std::env::consts::EXE_SUFFIX));
    if dir.join("Cargo.toml").is_file() && binary.is_file() {
        return Ok(binary);
    }
    for (path, text) in &codegen::emit(sys, &opts).files {
        let path = dir.join(path);
        if let Some(parent) = path.parent() {
            std::fs::create_dir_all(parent)
                .map_err(io(format!("cannot create {}", parent.display())))?;
        }
        std::fs::write(&path, text).map_err(io(format!("cannot write {}", path.display())))?;
    }
    let output = Command::new("cargo")
        .args(["build", "--release", "--quiet", "--manifest-path"])
        .arg(dir.join("Cargo.toml"))
        .env("CARGO_TARGET_DIR", &target)
        .output()
        .map_err(io("cannot run cargo"))?;
    if !output.status.success() {
        let stderr = String::from_utf8_lossy(&output.stderr).into_owned();
        return Err(CompiledError::Build { dir, stderr });
    }
    Ok(binary)
}

fn rustc_version() -> Vec<u8> {
    let rustc = std::env::var_os("RUSTC").unwrap_or_else(|| "rustc".into());
    Command::new(rustc)
        .arg("--version")
        .output()
        .map(|o| o.stdout)
        .unwrap_or_default()
}

/// 64-bit FNV-1a: tiny, and its value never changes between Rust releases.
struct Fnv(u64);

impl Fnv {
    fn new() -> Fnv {
        Fnv(0xcbf2_9ce4_8422_2325)
    }

    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 ^= u64::from(b);
            self.0 = self.0.wrapping_mul(0x0100_0000_01b3);
        }
        // A separator, so ("ab", "c") and ("a", "bc") hash differently.
        self.0 ^= 0xff;
        self.0 = self.0.wrapping_mul(0x0100_0000_01b3);
    }
}

#[cfg(test)]
mod tests {
    use super::Fnv;

    #[test]
    fn fnv_1a_matches_the_reference_vectors() {
        // FNV-1a 64 of "a" is 0xaf63dc4c8601ec8c (reference test vector); our write
        // adds a separator, so check the raw loop on its own first.
        let mut h = Fnv::new();
        h.0 ^= u64::from(b'a');
        h.0 = h.0.wrapping_mul(0x0100_0000_01b3);
        assert_eq!(h.0, 0xaf63_dc4c_8601_ec8c);
        let (mut ab_c, mut a_bc) = (Fnv::new(), Fnv::new());
        ab_c.write(b"ab");
        ab_c.write(b"c");
        a_bc.write(b"a");
        a_bc.write(b"bc");
        assert_ne!(ab_c.0, a_bc.0);
    }
}

#[cfg(test)]
mod run_tests {
    use super::*;
    use bgc_compiler::ode::{Experiment, Node, NodeId, Output, State, StateKind, System, UnOp};

    /// ẋ = −x, x(0) = 1, recorded as `x`: x(1) = e⁻¹.
    fn decay() -> System {
        System {
            name: "Decay".into(),
            nodes: vec![
                Node::Const(1.0),
                Node::State(0),
                Node::Unary(UnOp::Neg, NodeId(1)),
            ],
            params: vec![],
            states: vec![State {
                name: "c.q".into(),
                element: "c".into(),
                kind: StateKind::Displacement,
                init: NodeId(0),
            }],
            vars: vec![],
            steps: vec![],
            derivatives: vec![NodeId(2)],
            outputs: vec![Output {
                name: "x".into(),
                value: NodeId(1),
            }],
            relations: vec![],
            helds: vec![],
            jacobian: None,
            experiment: Experiment {
                stop: Some(NodeId(0)),
                ..Experiment::default()
            },
        }
    }

    #[test]
    fn builds_once_and_runs_the_model() {
        let cache = std::env::temp_dir().join("bgc-compiled-backend-test");
        let runtime = Path::new(env!("CARGO_MANIFEST_DIR")).join("../bgc-runtime");
        let args: Vec<String> = ["--rtol", "1e-10", "--atol", "1e-12"]
            .map(String::from)
            .to_vec();
        let run = match run_compiled(&decay(), &args, &cache, &runtime) {
            Err(CompiledError::CargoMissing) => {
                println!("skipped: cargo is not on the PATH");
                return;
            }
            other => other.unwrap(),
        };
        assert_eq!(run.exit_code, 0, "{}", run.stderr);
        assert!(
            run.summary.contains("steps") && run.summary.ends_with("solver dopri5"),
            "{}",
            run.summary
        );
        let last = run.csv.lines().last().unwrap();
        let (t, x) = last.split_once(',').unwrap();
        assert_eq!(t, "1");
        assert!(
            (x.parse::<f64>().unwrap() - (-1.0_f64).exp()).abs() < 1e-8,
            "{last}"
        );
        assert!(run.csv.starts_with("t,x\n"));
        let built = std::fs::metadata(&run.binary).unwrap().modified().unwrap();
        let again = run_compiled(&decay(), &args, &cache, &runtime).unwrap();
        assert_eq!(
            std::fs::metadata(&again.binary)
                .unwrap()
                .modified()
                .unwrap(),
            built,
            "rebuilt a cached model"
        );
    }
}
