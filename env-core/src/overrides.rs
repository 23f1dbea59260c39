//! Config overrides by key: how `HexapodEnv(task="stairs", step_rise_m=0.03)`
//! changes one number of the shipped configuration.
//!
//! A key is either a full dotted path (`task.terrain.step_rise_m`,
//! `robot.servo.stiffness_nm_per_rad`) or a field name that occurs once
//! (`step_rise_m`). The changed configuration goes through the same serde
//! parsing and validation as a config file, so a wrong type or an
//! out-of-range value is rejected with the field's name.

use toml::{Table, Value};

use crate::config::RobotConfig;
use crate::env::EnvConfig;
use crate::error::{CoreError, Result};
use crate::task::TaskConfig;

/// Keys that cannot be overridden: the task is chosen by name, not by key.
const FIXED_KEYS: [&str; 1] = ["task.task"];

/// Optional fields, absent from a config that does not set them (TOML has no
/// null), by their leaf name: a key for each table of the config that has a
/// sibling `step_rise_m`, i.e. each stairs.
const OPTIONAL_STAIRS_KEYS: [&str; 1] = ["rise_range_m"];

impl EnvConfig {
    /// Every key [`EnvConfig::with_overrides`] accepts, as full dotted paths, sorted.
    pub fn override_keys(&self) -> Vec<String> {
        let mut keys = Vec::new();
        collect_leaves(&self.as_table(), "", &mut keys);
        let optional: Vec<String> = keys
            .iter()
            .filter_map(|k| k.strip_suffix(".step_rise_m"))
            .flat_map(|stairs| OPTIONAL_STAIRS_KEYS.map(|leaf| format!("{stairs}.{leaf}")))
            .collect();
        keys.extend(optional);
        keys.retain(|k| !FIXED_KEYS.contains(&k.as_str()));
        keys.sort();
        keys.dedup(); // an optional field that is set is a leaf already
        keys
    }

    /// A copy with `overrides` applied, parsed and validated.
    ///
    /// Errors: an unknown or ambiguous key ([`CoreError::UnknownKey`], listing
    /// the valid keys), a value of the wrong type (a [`CoreError::Config`]
    /// whose field is the override's full key, e.g. "overrides:
    /// task.terrain.step_rise_m: invalid type: string \"high\", expected f64
    /// (got \"high\")") or out of range ([`CoreError::Config`] naming the field).
    pub fn with_overrides(&self, overrides: &[(String, Value)]) -> Result<EnvConfig> {
        if overrides.is_empty() {
            return Ok(self.clone());
        }
        let keys = self.override_keys();
        let base = self.as_table();
        let mut table = base.clone();
        let mut paths = Vec::with_capacity(overrides.len());
        for (key, value) in overrides {
            let path = resolve(key, &keys)?;
            set_path(&mut table, &path, value.clone());
            paths.push(path);
        }
        let config = match EnvConfig::from_table(&table) {
            Ok(config) => config,
            Err(err) => return Err(name_the_key(&base, overrides, &paths).unwrap_or(err)),
        };
        config.validate().map_err(|e| e.in_file("overrides"))?;
        Ok(config)
    }

    fn from_table(table: &Table) -> Result<EnvConfig> {
        let robot: RobotConfig = deserialize(table, "robot")?;
        let task: TaskConfig = deserialize(table, "task")?;
        Ok(EnvConfig { robot, task })
    }

    fn as_table(&self) -> Table {
        let mut table = Table::new();
        table.insert("robot".into(), to_value(&self.robot));
        table.insert("task".into(), to_value(&self.task));
        table
    }
}

/// The serde error of the first override that fails on its own, as a
/// [`CoreError::Config`] naming its full key (None if each parses alone).
fn name_the_key(
    base: &Table,
    overrides: &[(String, Value)],
    paths: &[String],
) -> Option<CoreError> {
    overrides.iter().zip(paths).find_map(|((_, value), path)| {
        let mut table = base.clone();
        set_path(&mut table, path, value.clone());
        let err = EnvConfig::from_table(&table).err()?;
        let message = match err {
            CoreError::Parse { message, .. } => message,
            other => other.to_string(),
        };
        // The parser's message starts with the part ("robot: ", "task: ").
        let message = message
            .split_once(": ")
            .map_or(message.as_str(), |(_, m)| m);
        // The terrain's messages name their key too ("terrain.step_rise_m: ..."): once is enough.
        let message = match message.split_once(": ") {
            Some((head, rest)) if path.ends_with(head) => rest,
            _ => message,
        };
        Some(
            CoreError::config(path.as_str(), format!("{message} (got {value})"))
                .in_file("overrides"),
        )
    })
}

fn to_value(value: &impl serde::Serialize) -> Value {
    Value::try_from(value).expect("configs serialise to TOML")
}

fn deserialize<T: serde::de::DeserializeOwned>(table: &Table, part: &str) -> Result<T> {
    let value = table.get(part).cloned().expect("both parts are present");
    value
        .try_into()
        .map_err(|e: toml::de::Error| CoreError::Parse {
            source_name: "overrides".into(),
            message: format!("{part}: {}", e.message()),
        })
}

/// Every leaf (a value that is not a table) below `table`, as dotted paths.
fn collect_leaves(table: &Table, prefix: &str, out: &mut Vec<String>) {
    for (name, value) in table {
        let path = if prefix.is_empty() {
            name.clone()
        } else {
            format!("{prefix}.{name}")
        };
        match value {
            Value::Table(inner) => collect_leaves(inner, &path, out),
            _ => out.push(path),
        }
    }
}

/// The key a typo most likely meant, as it would be typed: a field name that
/// occurs once if `key` has no dot, else a full path; None when nothing is
/// within two edits (a third of the key's length for long keys).
fn closest_key(key: &str, keys: &[String]) -> Option<String> {
    let field = |path: &str| path.rsplit('.').next().unwrap_or(path).to_owned();
    let unique_field = |name: &str| keys.iter().filter(|k| field(k) == name).count() == 1;
    let candidates: Vec<String> = if key.contains('.') {
        keys.to_vec()
    } else {
        let mut fields: Vec<String> = keys.iter().map(|k| field(k)).collect();
        fields.sort();
        fields.dedup();
        fields.retain(|name| unique_field(name));
        fields
    };
    let limit = (key.len() / 3).max(2);
    candidates
        .into_iter()
        .map(|candidate| (strsim::levenshtein(key, &candidate), candidate))
        .filter(|(distance, _)| *distance <= limit)
        .min()
        .map(|(_, candidate)| candidate)
}

/// The full path `key` names: itself, or the one path ending in `.key`.
fn resolve(key: &str, keys: &[String]) -> Result<String> {
    if keys.iter().any(|k| k == key) {
        return Ok(key.to_owned());
    }
    let suffix = format!(".{key}");
    let matches: Vec<&String> = keys.iter().filter(|k| k.ends_with(&suffix)).collect();
    match matches.as_slice() {
        [one] => Ok((*one).clone()),
        [] => Err(CoreError::UnknownKey {
            key: key.to_owned(),
            reason: match closest_key(key, keys) {
                Some(near) => format!("is not a config key (did you mean {near:?}?)"),
                None => "is not a config key".into(),
            },
            valid: keys.to_vec(),
        }),
        many => Err(CoreError::UnknownKey {
            key: key.to_owned(),
            reason: format!(
                "is ambiguous: use one of {}",
                many.iter()
                    .map(|k| k.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
            valid: keys.to_vec(),
        }),
    }
}

/// Sets the leaf at dotted `path`; an integer given for a float becomes a float.
fn set_path(table: &mut Table, path: &str, value: Value) {
    let (parents, leaf) = path.rsplit_once('.').unwrap_or(("", path));
    let mut node = table;
    for name in parents.split('.').filter(|n| !n.is_empty()) {
        node = match node.get_mut(name) {
            Some(Value::Table(inner)) => inner,
            _ => unreachable!("resolved paths run through tables"),
        };
    }
    let value = match (node.get(leaf), value) {
        (Some(Value::Float(_)), Value::Integer(i)) => Value::Float(i as f64),
        (_, value) => value,
    };
    node.insert(leaf.to_owned(), value);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::task::TaskKind;

    fn stairs() -> EnvConfig {
        EnvConfig::builtin(TaskKind::Stairs)
    }

    fn set(key: &str, value: Value) -> Result<EnvConfig> {
        stairs().with_overrides(&[(key.to_owned(), value)])
    }

    #[test]
    fn a_unique_field_name_is_enough() {
        let config = set("step_rise_m", Value::Float(0.03)).unwrap();
        let crate::terrain::TerrainConfig::Stairs(s) = &config.task.terrain else {
            panic!("stairs task has stairs")
        };
        assert_eq!(s.step_rise_m, 0.03);
    }

    #[test]
    fn full_paths_and_integers_for_floats_work() {
        let config = set("robot.servo.stiffness_nm_per_rad", Value::Integer(30)).unwrap();
        assert_eq!(config.robot.servo.stiffness_nm_per_rad, 30.0);
    }

    #[test]
    fn an_unknown_key_lists_the_valid_ones() {
        let err = set("step_height", Value::Float(0.03)).unwrap_err();
        let CoreError::UnknownKey { key, valid, .. } = &err else {
            panic!("{err}")
        };
        assert_eq!(key, "step_height");
        assert!(valid.iter().any(|k| k == "task.terrain.step_rise_m"));
        assert!(err.to_string().contains("step_height"), "{err}");
    }

    #[test]
    fn a_typo_gets_the_nearest_key_as_it_would_be_typed() {
        let message = |key: &str| set(key, Value::Float(1.0)).unwrap_err().to_string();
        assert!(
            message("durationn_s").starts_with(
                "\"durationn_s\" is not a config key (did you mean \"duration_s\"?); valid keys:"
            ),
            "{}",
            message("durationn_s")
        );
        let dotted = message("task.terrain.step_rse_m");
        assert!(
            dotted.contains("(did you mean \"task.terrain.step_rise_m\"?)"),
            "{dotted}"
        );
        // Nothing near: no guess.
        assert!(message("zzzz").contains("\"zzzz\" is not a config key; valid keys:"));
    }

    #[test]
    fn an_ambiguous_key_names_the_candidates() {
        let keys = ["a.width_m".to_owned(), "b.width_m".to_owned()];
        let err = resolve("width_m", &keys).unwrap_err();
        assert!(err.to_string().contains("a.width_m, b.width_m"), "{err}");
        assert_eq!(resolve("b.width_m", &keys).unwrap(), "b.width_m");
    }

    #[test]
    fn wrong_types_and_ranges_are_rejected_naming_the_field() {
        let err = set("step_rise_m", Value::String("high".into())).unwrap_err();
        assert_eq!(err.field(), Some("task.terrain.step_rise_m"), "{err}");
        assert_eq!(
            err.to_string(),
            "overrides: task.terrain.step_rise_m: invalid type: string \"high\", expected f64 \
             (got \"high\")"
        );
        let err = set("step_rise_m", Value::Float(-0.01)).unwrap_err();
        assert_eq!(err.field(), Some("terrain.step_rise_m"), "{err}");
    }

    #[test]
    fn an_optional_field_can_be_set() {
        let config = set("rise_range_m", Value::try_from([0.02, 0.03]).unwrap()).unwrap();
        let crate::terrain::TerrainConfig::Stairs(s) = &config.task.terrain else {
            panic!("stairs task has stairs")
        };
        assert_eq!(s.rise_range_m, Some([0.02, 0.03]));
        let course = EnvConfig::builtin(TaskKind::Course);
        let key = "task.terrain.stairs.rise_range_m".to_owned();
        assert!(course.override_keys().contains(&key));
        let err = set("rise_range_m", Value::try_from([0.03, 0.02]).unwrap()).unwrap_err();
        assert_eq!(err.field(), Some("terrain.rise_range_m"), "{err}");
    }

    #[test]
    fn the_task_kind_is_not_a_key() {
        assert!(!stairs().override_keys().iter().any(|k| k == "task.task"));
        assert!(set("task.task", Value::String("turn".into())).is_err());
    }
}
