//! `DiskWorld`: the compiler's [`World`] backed by the file system and the embedded
//! standard library, following the import search order of LANGUAGE.md §1.
//!
//! Search order for `use a::b::X` imported by file F:
//! 1. `a/b.bg` relative to F's folder (for an embedded stdlib file: inside the stdlib);
//! 2. each `--lib DIR`, in command-line order, then each folder of `BGC_PATH`;
//! 3. for modules under `stdlib::`, the standard library: the `--stdlib DIR` folder when
//!    given, else the copy compiled into the binary.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use bgc_compiler::{ImportError, World};
use bgc_parser::{FileId, Source};

/// Where a loaded file lives; also the identity used to hand out one id per file.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
enum Origin {
    /// A file on disk, by canonical path (so `./a.bg` and `a.bg` are one file).
    Disk(PathBuf),
    /// A file of the embedded standard library, by its path inside `stdlib/`.
    Embedded(String),
}

/// Why the main file could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum MainFileError {
    /// A usage error (exit 2): the path names nothing readable as a file.
    #[error("cannot find `{path}`: {reason}")]
    NotFound { path: String, reason: String },
    /// A model error (exit 1): the file exists but its content cannot be used.
    #[error("cannot read `{path}`: {reason}")]
    Unreadable { path: String, reason: String },
}

#[derive(Debug)]
pub struct DiskWorld {
    sources: Vec<Source>,
    origins: Vec<Origin>,
    ids: HashMap<Origin, FileId>,
    /// `--lib` folders, then `BGC_PATH` folders.
    lib_dirs: Vec<PathBuf>,
    /// `--stdlib DIR`: replaces the embedded standard library.
    stdlib_dir: Option<PathBuf>,
}

impl DiskWorld {
    /// `lib_dirs` must already be in search order (`--lib` folders, then `BGC_PATH`).
    pub fn new(lib_dirs: Vec<PathBuf>, stdlib_dir: Option<PathBuf>) -> DiskWorld {
        DiskWorld {
            sources: Vec::new(),
            origins: Vec::new(),
            ids: HashMap::new(),
            lib_dirs,
            stdlib_dir,
        }
    }

    /// Load the file named on the command line.
    pub fn load_main(&mut self, path: &Path) -> Result<FileId, MainFileError> {
        let shown = path.display().to_string();
        if !path.is_file() {
            let reason = if path.exists() {
                "not a file"
            } else {
                "no such file"
            };
            return Err(MainFileError::NotFound {
                path: shown,
                reason: reason.to_string(),
            });
        }
        self.load_disk(path, shown.clone())
            .map_err(|reason| MainFileError::Unreadable {
                path: shown,
                reason,
            })
    }

    /// Every file loaded so far, in id order.
    pub fn sources(&self) -> &[Source] {
        &self.sources
    }

    /// Load (or find again) a disk file; `Err` is the reason it cannot be read.
    fn load_disk(&mut self, path: &Path, shown: String) -> Result<FileId, String> {
        let canonical = path.canonicalize().map_err(|e| e.to_string())?;
        let origin = Origin::Disk(canonical);
        if let Some(&id) = self.ids.get(&origin) {
            return Ok(id);
        }
        let bytes = std::fs::read(path).map_err(|e| e.to_string())?;
        let text = String::from_utf8(bytes).map_err(|e| {
            format!(
                "the file is not valid UTF-8 (bad byte at offset {})",
                e.utf8_error().valid_up_to()
            )
        })?;
        Ok(self.insert(origin, shown, text))
    }

    fn load_embedded(&mut self, rel: &str) -> Option<FileId> {
        let origin = Origin::Embedded(rel.to_string());
        if let Some(&id) = self.ids.get(&origin) {
            return Some(id);
        }
        let text = bgc_compiler::stdlib::file(rel)?;
        Some(self.insert(origin, format!("<stdlib>/{rel}"), text.to_string()))
    }

    fn insert(&mut self, origin: Origin, name: String, text: String) -> FileId {
        let id = FileId(u32::try_from(self.sources.len()).expect("fewer than 2^32 files"));
        self.sources.push(Source { id, name, text });
        self.origins.push(origin.clone());
        self.ids.insert(origin, id);
        id
    }

    /// Try one disk candidate: `Ok(None)` when there is no file there.
    fn try_disk(
        &mut self,
        candidate: &Path,
        tried: &mut Vec<String>,
    ) -> Result<Option<FileId>, ImportError> {
        let shown = shown_path(candidate);
        tried.push(shown.clone());
        if !candidate.is_file() {
            return Ok(None);
        }
        match self.load_disk(candidate, shown.clone()) {
            Ok(id) => Ok(Some(id)),
            Err(reason) => Err(ImportError::Unreadable {
                path: shown,
                reason,
            }),
        }
    }

    fn try_embedded(&mut self, rel: &str, tried: &mut Vec<String>) -> Option<FileId> {
        tried.push(format!("<stdlib>/{rel} (built in)"));
        self.load_embedded(rel)
    }
}

/// `["a", "b"]` → `a/b.bg`.
fn module_path(module: &[String]) -> String {
    format!("{}.bg", module.join("/"))
}

impl World for DiskWorld {
    fn source(&self, id: FileId) -> &Source {
        &self.sources[id.0 as usize]
    }

    fn import(&mut self, from: FileId, module: &[String]) -> Result<FileId, ImportError> {
        let rel = module_path(module);
        let mut tried = Vec::new();

        // 1. Beside the importing file.
        match self.origins[from.0 as usize].clone() {
            Origin::Disk(path) => {
                let folder = path.parent().map(Path::to_path_buf).unwrap_or_default();
                if let Some(id) = self.try_disk(&folder.join(&rel), &mut tried)? {
                    return Ok(id);
                }
            }
            Origin::Embedded(own) => {
                let folder = own.rsplit_once('/').map_or("", |(dir, _)| dir);
                let sibling = if folder.is_empty() {
                    rel.clone()
                } else {
                    format!("{folder}/{rel}")
                };
                if let Some(id) = self.try_embedded(&sibling, &mut tried) {
                    return Ok(id);
                }
            }
        }

        // 2. Library folders.
        for dir in self.lib_dirs.clone() {
            if let Some(id) = self.try_disk(&dir.join(&rel), &mut tried)? {
                return Ok(id);
            }
        }

        // 3. The standard library.
        if let Some((first, rest)) = module.split_first()
            && first == "stdlib"
            && !rest.is_empty()
        {
            let inside = module_path(rest);
            match self.stdlib_dir.clone() {
                Some(dir) => {
                    if let Some(id) = self.try_disk(&dir.join(&inside), &mut tried)? {
                        return Ok(id);
                    }
                }
                None => {
                    if let Some(id) = self.try_embedded(&inside, &mut tried) {
                        return Ok(id);
                    }
                }
            }
        }
        Err(ImportError::NotFound { tried })
    }
}

/// `BGC_PATH`'s folders (colon-separated; empty entries skipped).
pub fn bgc_path_dirs(value: Option<&str>) -> Vec<PathBuf> {
    value
        .unwrap_or("")
        .split(':')
        .filter(|s| !s.is_empty())
        .map(PathBuf::from)
        .collect()
}

/// How an imported file is named in messages: relative to the current folder when it
/// lies below it (and that is not the root), as the main file is named as the user
/// typed it (imports are found from the importing file's canonical folder, so they
/// would all read as absolute paths); else as it is.
fn shown_path(path: &Path) -> String {
    let relative = std::env::current_dir()
        .and_then(|cwd| cwd.canonicalize())
        .ok()
        // From the root folder a relative name reads worse than the absolute one.
        .filter(|cwd| cwd.parent().is_some())
        .and_then(|cwd| Some(path.strip_prefix(cwd).ok()?.display().to_string()));
    relative.unwrap_or_else(|| path.display().to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write(dir: &Path, rel: &str, text: &str) -> PathBuf {
        let path = dir.join(rel);
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(&path, text).unwrap();
        path
    }

    fn module(path: &str) -> Vec<String> {
        path.split("::").map(str::to_string).collect()
    }

    #[test]
    fn relative_file_wins_over_lib_and_stdlib() {
        let tmp = tempfile::tempdir().unwrap();
        let main = write(tmp.path(), "proj/main.bg", "");
        write(tmp.path(), "proj/parts.bg", "// relative");
        write(tmp.path(), "lib/parts.bg", "// lib");
        let mut world = DiskWorld::new(vec![tmp.path().join("lib")], None);
        let id = world.load_main(&main).unwrap();
        let got = world.import(id, &module("parts")).unwrap();
        assert_eq!(world.source(got).text, "// relative");
    }

    #[test]
    fn lib_dirs_are_searched_in_order_before_the_stdlib() {
        let tmp = tempfile::tempdir().unwrap();
        let main = write(tmp.path(), "proj/main.bg", "");
        write(tmp.path(), "lib2/stdlib/road.bg", "// lib2 road");
        write(tmp.path(), "lib1/other.bg", "// lib1 other");
        let libs = vec![tmp.path().join("lib1"), tmp.path().join("lib2")];
        let mut world = DiskWorld::new(libs, None);
        let id = world.load_main(&main).unwrap();
        let road = world.import(id, &module("stdlib::road")).unwrap();
        assert_eq!(world.source(road).text, "// lib2 road");
        let other = world.import(id, &module("other")).unwrap();
        assert_eq!(world.source(other).text, "// lib1 other");
    }

    #[test]
    fn embedded_stdlib_and_its_override() {
        let tmp = tempfile::tempdir().unwrap();
        let main = write(tmp.path(), "main.bg", "");
        let mut world = DiskWorld::new(Vec::new(), None);
        let id = world.load_main(&main).unwrap();
        let vehicle = world.import(id, &module("stdlib::vehicle")).unwrap();
        assert_eq!(
            world.source(vehicle).text,
            bgc_compiler::stdlib::file("vehicle.bg").unwrap()
        );
        assert_eq!(world.source(vehicle).name, "<stdlib>/vehicle.bg");

        write(tmp.path(), "mystd/vehicle.bg", "// mine");
        let mut world = DiskWorld::new(Vec::new(), Some(tmp.path().join("mystd")));
        let id = world.load_main(&main).unwrap();
        let vehicle = world.import(id, &module("stdlib::vehicle")).unwrap();
        assert_eq!(world.source(vehicle).text, "// mine");
    }

    #[test]
    fn same_file_gets_same_id_and_not_found_lists_every_place() {
        let tmp = tempfile::tempdir().unwrap();
        let main = write(tmp.path(), "main.bg", "");
        write(tmp.path(), "a.bg", "");
        let mut world = DiskWorld::new(vec![tmp.path().join("lib")], None);
        let id = world.load_main(&main).unwrap();
        let first = world.import(id, &module("a")).unwrap();
        let again = world.import(first, &module("a")).unwrap();
        assert_eq!(first, again);
        assert_eq!(world.sources().len(), 2);

        let Err(ImportError::NotFound { tried }) = world.import(id, &module("stdlib::nope")) else {
            panic!("expected NotFound");
        };
        assert_eq!(tried.len(), 3, "{tried:?}");
        assert!(tried[0].ends_with("stdlib/nope.bg"));
        assert!(tried[1].contains("lib"));
        assert_eq!(tried[2], "<stdlib>/nope.bg (built in)");
    }

    #[test]
    fn non_utf8_files_are_unreadable() {
        let tmp = tempfile::tempdir().unwrap();
        let main = tmp.path().join("main.bg");
        std::fs::write(&main, b"model M {}\n").unwrap();
        std::fs::write(tmp.path().join("bad.bg"), b"\xff\xfe model").unwrap();
        let mut world = DiskWorld::new(Vec::new(), None);
        let id = world.load_main(&main).unwrap();
        assert!(matches!(
            world.import(id, &module("bad")),
            Err(ImportError::Unreadable { .. })
        ));
        let mut fresh = DiskWorld::new(Vec::new(), None);
        assert!(matches!(
            fresh.load_main(&tmp.path().join("bad.bg")),
            Err(MainFileError::Unreadable { .. })
        ));
        assert!(matches!(
            fresh.load_main(&tmp.path().join("missing.bg")),
            Err(MainFileError::NotFound { .. })
        ));
    }

    #[test]
    fn bgc_path_splits_on_colons() {
        assert_eq!(
            bgc_path_dirs(Some("/a::/b")),
            vec![PathBuf::from("/a"), PathBuf::from("/b")]
        );
        assert!(bgc_path_dirs(None).is_empty());
    }
}
