//! The module graph of `env-core` has no cycle and no upward import.
//!
//! Every top-level module of `src/` has a layer (`LAYERS`, bottom first); a
//! module may use `crate::` paths of lower layers and of itself only. The test
//! reads the library's code (comments and `#[cfg(test)]` items aside: unit
//! tests may use any layer, e.g. the shipped robot config), collects each
//! module's `crate::<module>` references and fails on an upward one or on a
//! cycle, naming the file and the line. A new module must be given a layer here.

use std::collections::{BTreeMap, BTreeSet};
use std::fs;
use std::path::{Path, PathBuf};

/// The layers, bottom first. Each line may use only the lines above it.
const LAYERS: &[&str] = &[
    "error",        // the one error type
    "validate",     // range checks with field-named errors
    "robot",        // leg kinematics (eq. 1-4) and mounts: pure geometry
    "gait",         // the gaits (eq. 5-8) as pure functions of time
    "robot_config", // RobotConfig: robot + gait numbers, checked against both
    "terrain",      // terrains as rapier colliders, their TOML
    "physics",      // the rapier3d multibody of the robot
    "task",         // task configs, rewards, metrics, observation layout
    "walk",         // the paper's experiment on flat ground
    "render",       // software rendering of the robot on its terrain
    "env",          // one environment
    "vec_env",      // many environments on a rayon pool
    "overrides",    // configs changed key by key (uses env's EnvConfig)
];

fn src_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src")
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// The top-level module a file of `src/` belongs to (`None` for `lib.rs`).
fn top_module(path: &Path) -> Option<String> {
    let rel = path.strip_prefix(src_dir()).unwrap();
    let first = rel.components().next()?.as_os_str().to_str()?.to_owned();
    match first.strip_suffix(".rs") {
        Some("lib") => None,
        Some(stem) => Some(stem.to_owned()),
        None => Some(first),
    }
}

/// The file's library code, line by line (numbered from 1): comments removed,
/// `#[cfg(test)]` items (a `mod tests;` line or a braced block) skipped.
fn library_lines(text: &str) -> Vec<(usize, String)> {
    let mut out = Vec::new();
    let mut lines = text.lines().enumerate();
    while let Some((i, line)) = lines.next() {
        let code = line.split("//").next().unwrap_or("");
        if code.trim() == "#[cfg(test)]" {
            // Skip the next item: one line, or up to its matching brace.
            let mut depth = 0i64;
            for (_, next) in lines.by_ref() {
                let next = next.split("//").next().unwrap_or("");
                depth += next.matches('{').count() as i64 - next.matches('}').count() as i64;
                if depth <= 0 && (next.trim_end().ends_with(';') || next.contains('}')) {
                    break;
                }
            }
            continue;
        }
        out.push((i + 1, code.to_owned()));
    }
    out
}

/// Every top-level module named by a `crate::` path on a line of code,
/// `use crate::{a::X, b}` groups included.
fn crate_refs(code: &str) -> Vec<String> {
    let mut refs = Vec::new();
    let ident = |s: &str| -> String {
        s.trim_start()
            .chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_')
            .collect()
    };
    for (at, _) in code.match_indices("crate::") {
        let rest = &code[at + "crate::".len()..];
        if let Some(group) = rest.strip_prefix('{') {
            let group = group.split('}').next().unwrap_or("");
            refs.extend(group.split(',').map(ident).filter(|s| !s.is_empty()));
        } else {
            let name = ident(rest);
            if !name.is_empty() {
                refs.push(name);
            }
        }
    }
    refs
}

struct Import {
    from: String,
    to: String,
    file: PathBuf,
    line: usize,
}

fn imports() -> Vec<Import> {
    let mut files = Vec::new();
    rust_files(&src_dir(), &mut files);
    files.sort();
    let mut out = Vec::new();
    for file in files {
        let Some(from) = top_module(&file) else {
            continue;
        };
        // Unit-test files (`mod tests;` under `#[cfg(test)]`) are tests.
        if file.file_stem().is_some_and(|s| s == "tests") {
            continue;
        }
        let text = fs::read_to_string(&file).unwrap();
        for (line, code) in library_lines(&text) {
            for to in crate_refs(&code) {
                // Re-exports at the crate root (`crate::RobotConfig`) live in lib.rs.
                if to.chars().next().is_some_and(|c| c.is_uppercase()) {
                    continue;
                }
                if to != from {
                    out.push(Import {
                        from: from.clone(),
                        to,
                        file: file.clone(),
                        line,
                    });
                }
            }
        }
    }
    out
}

fn layer(module: &str) -> usize {
    LAYERS
        .iter()
        .position(|&m| m == module)
        .unwrap_or_else(|| panic!("module `{module}` has no layer: add it to LAYERS"))
}

#[test]
fn every_module_has_a_layer() {
    let lib = fs::read_to_string(src_dir().join("lib.rs")).unwrap();
    for line in lib.lines() {
        let line = line.trim();
        let decl = line.strip_prefix("pub mod ").or(line.strip_prefix("mod "));
        if let Some(name) = decl.and_then(|d| d.strip_suffix(';')) {
            layer(name);
        }
    }
}

#[test]
fn no_module_imports_a_higher_layer() {
    let imports = imports();
    // The scan sees the graph: a few arrows that must be there.
    for (from, to) in [
        ("physics", "robot_config"),
        ("env", "physics"),
        ("robot_config", "gait"),
    ] {
        assert!(
            imports.iter().any(|i| i.from == from && i.to == to),
            "the scan missed {from} -> {to}"
        );
    }
    let upward: Vec<String> = imports
        .iter()
        .filter(|i| layer(&i.to) > layer(&i.from))
        .map(|i| {
            format!(
                "{}:{}: `{}` (layer {}) uses `{}` (layer {})",
                i.file.strip_prefix(src_dir()).unwrap().display(),
                i.line,
                i.from,
                layer(&i.from),
                i.to,
                layer(&i.to)
            )
        })
        .collect();
    assert!(
        upward.is_empty(),
        "upward imports (LAYERS in tests/module_graph.rs):\n{}",
        upward.join("\n")
    );
}

#[test]
fn the_module_graph_has_no_cycle() {
    let mut graph: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for i in imports() {
        graph.entry(i.from).or_default().insert(i.to);
    }
    // Depth-first search; a node met again on the current path closes a cycle.
    fn visit(
        node: &str,
        graph: &BTreeMap<String, BTreeSet<String>>,
        path: &mut Vec<String>,
        done: &mut BTreeSet<String>,
    ) {
        if let Some(at) = path.iter().position(|n| n == node) {
            let mut cycle = path[at..].to_vec();
            cycle.push(node.to_owned());
            panic!("import cycle: {}", cycle.join(" -> "));
        }
        if done.contains(node) {
            return;
        }
        path.push(node.to_owned());
        for next in graph.get(node).into_iter().flatten() {
            visit(next, graph, path, done);
        }
        path.pop();
        done.insert(node.to_owned());
    }
    let mut done = BTreeSet::new();
    for node in graph.keys() {
        visit(node, &graph, &mut Vec::new(), &mut done);
    }
}
