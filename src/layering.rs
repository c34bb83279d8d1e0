//! The module DAG drawn in `ARCHITECTURE.md` is the one the code has: every root module uses exactly the modules
//! its line names (`crate::…` outside comments and `#[cfg(test)]` code), and each of those is drawn on a lower line.

#![allow(clippy::unwrap_used, reason = "unit test: a panic is the failure report")]

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The drawing: each module's line number and the modules it says it uses.
fn drawn_layers(architecture: &str) -> BTreeMap<String, (usize, BTreeSet<String>)> {
    let start = architecture.find("The root modules form a DAG").expect("the DAG section of ARCHITECTURE.md");
    let block = &architecture[start..];
    let block = &block[block.find("```text").expect("a ```text drawing") + "```text".len()..];
    let block = &block[..block.find("```").expect("the end of the drawing")];
    let mut layers = BTreeMap::new();
    for (line, text) in block.lines().filter(|l| !l.trim().is_empty()).enumerate() {
        let (module, uses) = text.split_once("──>").unwrap_or_else(|| panic!("line without ──>: {text:?}"));
        let uses = uses.split(',').map(str::trim).filter(|u| !u.is_empty()).map(str::to_owned).collect();
        layers.insert(module.trim().to_owned(), (line, uses));
    }
    layers
}

/// The text of a source file without its comments and its `#[cfg(test)]` part.
fn code_of(path: &Path) -> String {
    let text = std::fs::read_to_string(path).unwrap();
    let text = text.split("#[cfg(test)]").next().unwrap_or_default();
    text.lines().filter(|l| !l.trim_start().starts_with("//")).collect::<Vec<_>>().join("\n")
}

/// The files of root module `module`: `src/{module}.rs` and everything under `src/{module}/`.
fn files_of(src: &Path, module: &str) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = vec![src.join(format!("{module}.rs"))].into_iter().filter(|p| p.exists()).collect();
    let mut dirs = vec![src.join(module)];
    while let Some(dir) = dirs.pop() {
        let Ok(entries) = std::fs::read_dir(&dir) else { continue };
        for entry in entries {
            let path = entry.unwrap().path();
            if path.is_dir() {
                dirs.push(path);
            } else if path.extension().is_some_and(|e| e == "rs") {
                files.push(path);
            }
        }
    }
    files
}

/// The root modules `module`'s code uses.
fn used_by(src: &Path, module: &str) -> BTreeSet<String> {
    let mut used = BTreeSet::new();
    for file in files_of(src, module) {
        let code = code_of(&file);
        for (i, _) in code.match_indices("crate::") {
            let rest = &code[i + "crate::".len()..];
            let name: String = rest.chars().take_while(|c| c.is_ascii_alphanumeric() || *c == '_').collect();
            if !name.is_empty() && name != module {
                used.insert(name);
            }
        }
    }
    used
}

#[test]
fn the_drawn_module_dag_is_the_code_s() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let layers = drawn_layers(&std::fs::read_to_string(root.join("ARCHITECTURE.md")).unwrap());
    let src = root.join("src");
    let lib = std::fs::read_to_string(src.join("lib.rs")).unwrap();
    let modules: BTreeSet<String> = lib
        .lines()
        .filter_map(|l| l.strip_prefix("pub mod ").and_then(|m| m.strip_suffix(';')))
        .map(str::to_owned)
        .collect();
    let drawn: BTreeSet<String> = layers.keys().cloned().collect();
    assert_eq!(drawn, modules, "ARCHITECTURE.md draws other modules than src/lib.rs declares");
    for (module, (line, uses)) in &layers {
        let used = used_by(&src, module);
        assert_eq!(&used, uses, "{module}: the code uses {used:?}, ARCHITECTURE.md draws {uses:?}");
        for dep in uses {
            let (dep_line, _) = &layers[dep];
            assert!(dep_line > line, "{module} uses {dep}, which is drawn above it");
        }
    }
}
