//! An in-memory [`World`] for tests and tools: module texts in a map, the standard
//! library served from [`crate::stdlib::FILES`].

use std::collections::HashMap;

use bgc_parser::{FileId, Source};

use crate::stdlib;
use crate::world::{ImportError, World};

/// Files by module path (`"parts"`, `"a::b"`). Unlike the disk world, module paths are
/// not relative to the importing file: every file sees the same flat map, which is
/// all tests need. `stdlib::…` modules come from the embedded library unless a module
/// of that path was added.
#[derive(Debug, Default)]
pub struct MemoryWorld {
    sources: Vec<Source>,
    texts: HashMap<String, String>,
    loaded: HashMap<String, FileId>,
}

impl MemoryWorld {
    pub fn new() -> MemoryWorld {
        MemoryWorld::default()
    }

    /// Add a file that is not imported by module path (usually the main file).
    pub fn add_file(&mut self, name: &str, text: &str) -> FileId {
        let id = FileId(self.sources.len() as u32);
        self.sources.push(Source {
            id,
            name: name.to_string(),
            text: text.to_string(),
        });
        id
    }

    /// Make `use <path>::X` find `text` (`path` as in `"a::b"`).
    pub fn add_module(&mut self, path: &str, text: &str) {
        self.texts.insert(path.to_string(), text.to_string());
    }

    fn module_text(&self, path: &str, module: &[String]) -> Option<String> {
        if let Some(text) = self.texts.get(path) {
            return Some(text.clone());
        }
        match module {
            [first, rest @ ..] if first == "stdlib" && !rest.is_empty() => {
                stdlib::file(&format!("{}.bg", rest.join("/"))).map(str::to_string)
            }
            _ => None,
        }
    }
}

impl World for MemoryWorld {
    fn source(&self, id: FileId) -> &Source {
        &self.sources[id.0 as usize]
    }

    fn import(&mut self, _from: FileId, module: &[String]) -> Result<FileId, ImportError> {
        let path = module.join("::");
        if let Some(id) = self.loaded.get(&path) {
            return Ok(*id);
        }
        let Some(text) = self.module_text(&path, module) else {
            return Err(ImportError::NotFound {
                tried: vec![format!("{}.bg", module.join("/"))],
            });
        };
        let id = self.add_file(&format!("{}.bg", module.join("/")), &text);
        self.loaded.insert(path, id);
        Ok(id)
    }
}
