//! Task files, read at run time: a base plus each task's differences, merged key by key.
//!
//! A task file may name the file it builds on with `extends = "<name or path>"`:
//! - a built-in name, `base`, `straight`, `turn`, `stairs`, `course`,
//!   `straight_random` or `course_random`: the
//!   shipped files of `configs/tasks/`, compiled in (so a wheel needs no
//!   `configs/` directory, and a copied task file still finds its base);
//! - a path ending in `.toml`, relative to the directory of the file naming it
//!   (to the current directory for text without a file).
//!
//! The file's keys then replace the named file's, key by key: tables merge
//! recursively; any other value (an array, `[[phases]]` included) is replaced
//! whole; a table whose `kind` differs from the base's (`[terrain]`) is replaced
//! whole. A file without `extends` is complete on its own. The merged table is
//! then read strictly: an unknown key, a wrong type or a missing key is an
//! error naming the file and the dotted key (`my_task.toml: reward.sprint:
//! unknown field ...`), and the values are validated as every task config is.

use std::path::{Path, PathBuf};

use super::{TaskConfig, TaskKind};
use crate::error::{CoreError, Result};

/// The shipped task files, by the name `extends` gives them.
const BUILTIN: [(&str, &str); 7] = [
    ("base", include_str!("../../../configs/tasks/base.toml")),
    (
        "straight",
        include_str!("../../../configs/tasks/straight.toml"),
    ),
    ("turn", include_str!("../../../configs/tasks/turn.toml")),
    ("stairs", include_str!("../../../configs/tasks/stairs.toml")),
    ("course", include_str!("../../../configs/tasks/course.toml")),
    (
        "straight_random",
        include_str!("../../../configs/tasks/straight_random.toml"),
    ),
    (
        "course_random",
        include_str!("../../../configs/tasks/course_random.toml"),
    ),
];

/// The names of the shipped tasks: the four of Table 2, then their harder
/// variants (every shipped file but `base`).
pub fn task_names() -> Vec<&'static str> {
    BUILTIN
        .iter()
        .map(|(name, _)| *name)
        .filter(|name| *name != "base")
        .collect()
}

/// The key that names the file a task file builds on.
const EXTENDS: &str = "extends";

/// How many files an `extends` chain may hold (a longer one is a cycle).
const MAX_DEPTH: usize = 8;

impl TaskConfig {
    /// The shipped config of `task` (`configs/tasks/<task>.toml` on its base, compiled in).
    pub fn builtin(task: TaskKind) -> Self {
        let name = task.name();
        Self::from_toml_str(
            builtin_text(name).expect("every task is shipped"),
            &source(name),
        )
        .expect("shipped task configs are valid (tested)")
    }

    /// The shipped task file `name` ([`task_names`]); an unknown name is an
    /// error listing them.
    pub fn builtin_named(name: &str) -> Result<Self> {
        match builtin_text(name).filter(|_| name != "base") {
            Some(text) => Self::from_toml_str(text, &source(name)),
            None => Err(CoreError::config(
                "task",
                format!(
                    "unknown task {name:?} (expected one of: {}, or a path ending in .toml)",
                    task_names().join(", ")
                ),
            )),
        }
    }

    /// Reads, merges (see the module docs) and validates the task file at `path`.
    ///
    /// Errors name the file and the key: [`CoreError::Io`] for a file that
    /// cannot be read, [`CoreError::Parse`] for TOML that does not parse or
    /// does not make a task (a bad `extends`, an unknown key, a wrong type: its
    /// message starts with the dotted key), and a [`CoreError::File`] around the
    /// field's [`CoreError::Config`] for a value out of range.
    pub fn from_file(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let text = read(path)?;
        let name = path.display().to_string();
        let table = resolve(&text, &name, path.parent(), 0)?;
        from_table(table, &name)
    }

    /// Parses, merges and validates a TOML document; `source_name` prefixes every
    /// error. A relative `extends` path is taken from the current directory.
    pub fn from_toml_str(text: &str, source_name: &str) -> Result<Self> {
        let table = resolve(text, source_name, None, 0)?;
        from_table(table, source_name)
    }
}

/// The text of a shipped task file by name (`base` included).
pub fn builtin_text(name: &str) -> Option<&'static str> {
    BUILTIN.iter().find(|(n, _)| *n == name).map(|(_, t)| *t)
}

fn source(name: &str) -> String {
    format!("configs/tasks/{name}.toml")
}

fn read(path: &Path) -> Result<String> {
    std::fs::read_to_string(path).map_err(|e| CoreError::Io {
        path: path.to_owned(),
        message: e.to_string(),
    })
}

/// The document's table with its `extends` chain merged in.
fn resolve(text: &str, source_name: &str, dir: Option<&Path>, depth: usize) -> Result<toml::Table> {
    let mut table: toml::Table = text
        .parse()
        .map_err(|e: toml::de::Error| CoreError::Parse {
            source_name: source_name.to_owned(),
            message: e.to_string(),
        })?;
    let Some(extends) = table.remove(EXTENDS) else {
        return Ok(table);
    };
    let in_file = |reason: String| CoreError::Parse {
        source_name: source_name.to_owned(),
        message: format!("{EXTENDS}: {reason}"),
    };
    if depth + 1 >= MAX_DEPTH {
        return Err(in_file(format!(
            "more than {MAX_DEPTH} files extend one another (a cycle?)"
        )));
    }
    let names: Vec<&str> = BUILTIN.iter().map(|(n, _)| *n).collect();
    let expected = || {
        format!(
            "expected a built-in task file ({}) or a path ending in .toml",
            names.join(", ")
        )
    };
    let toml::Value::String(target) = extends else {
        return Err(in_file(format!("{} (got {extends})", expected())));
    };
    let mut base = if let Some(text) = builtin_text(&target) {
        resolve(text, &source(&target), None, depth + 1)?
    } else if target.ends_with(".toml") {
        let path: PathBuf = dir.map_or_else(|| PathBuf::from(&target), |d| d.join(&target));
        let text = read(&path).map_err(|e| in_file(e.to_string()))?;
        let name = path.display().to_string();
        resolve(&text, &name, path.parent(), depth + 1)?
    } else {
        return Err(in_file(format!("{} (got {target:?})", expected())));
    };
    merge(&mut base, table);
    Ok(base)
}

/// `over`'s keys into `base`: tables merge, other values replace; a table whose
/// `kind` changes is replaced whole.
fn merge(base: &mut toml::Table, over: toml::Table) {
    for (key, value) in over {
        match (base.get_mut(&key), value) {
            (Some(toml::Value::Table(old)), toml::Value::Table(new))
                if old.get("kind") == new.get("kind") || new.get("kind").is_none() =>
            {
                merge(old, new);
            }
            (_, value) => {
                base.insert(key, value);
            }
        }
    }
}

/// The merged table as a [`TaskConfig`], validated; errors name the dotted key.
fn from_table(table: toml::Table, source_name: &str) -> Result<TaskConfig> {
    // Read through the table's text: the parser's error then points at the key.
    let text = toml::to_string(&table).map_err(|e| CoreError::Parse {
        source_name: source_name.to_owned(),
        message: e.to_string(),
    })?;
    let config: TaskConfig = toml::from_str(&text).map_err(|e| {
        let message = e.message().trim_end();
        let message = match e.span().and_then(|span| key_path(&text, span.start)) {
            Some(key) => format!("{key}: {message}"),
            None => message.to_owned(),
        };
        CoreError::Parse {
            source_name: source_name.to_owned(),
            message,
        }
    })?;
    config.validate().map_err(|e| e.in_file(source_name))?;
    Ok(config)
}

/// The dotted key on the line holding byte `at` of a TOML document written by
/// `toml::to_string`: `reward.sprint` for `sprint = 1.0` under `[reward]`, the
/// table's name for a header line, `phases` for `[[phases]]`.
fn key_path(text: &str, at: usize) -> Option<String> {
    let start = text.get(..at)?.rfind('\n').map_or(0, |i| i + 1);
    let end = text[start..].find('\n').map_or(text.len(), |i| start + i);
    let line = text[start..end].trim();
    let header = |l: &str| -> Option<String> {
        let l = l.trim();
        let name = l.strip_prefix("[[").and_then(|l| l.strip_suffix("]]"));
        let name = name.or_else(|| l.strip_prefix('[').and_then(|l| l.strip_suffix(']')))?;
        Some(name.trim().to_owned())
    };
    if let Some(table) = header(line) {
        return Some(table);
    }
    let key = line.split('=').next()?.trim().trim_matches('"');
    if key.is_empty() {
        return None;
    }
    Some(match text[..start].lines().rev().find_map(header) {
        Some(table) => format!("{table}.{key}"),
        None => key.to_owned(),
    })
}

#[cfg(test)]
mod tests;
