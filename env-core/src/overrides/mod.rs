//! Config overrides by key: how `HexapodEnv(task="stairs",
//! **{"task.terrain.step_rise_m": 0.03})` changes one number of the shipped
//! configuration.
//!
//! A key is a full dotted path (`task.terrain.step_rise_m`,
//! `robot.servo.stiffness_nm_per_rad`), or one of the [`SHORTHANDS`]: the
//! common knobs, which every Python face also takes as a keyword argument.
//! A bare field name is not a key: `height` could be a reward weight or an
//! image's height, so the error names the full paths it could mean. A path
//! to a table takes a table of some of its leaves
//! (`"task.reward" = {lateral = 2.0}`). The changed configuration goes
//! through the same serde parsing and validation as a config file, so a
//! wrong type or an out-of-range value is rejected with the field's name.

use toml::{Table, Value};

use crate::env::EnvConfig;
use crate::error::{CoreError, Result};
use crate::robot_config::RobotConfig;
use crate::task::TaskConfig;

/// The common knobs by name, each standing for one or more full paths. The
/// names follow Gymnasium's MuJoCo environments (Ant's `reset_noise_scale`,
/// `include_cfrc_ext_in_observation`), and every face takes them as explicit
/// keyword arguments.
pub const SHORTHANDS: [(&str, &[&str]); 6] = [
    ("duration_s", &["task.duration_s"]),
    ("action_mode", &["task.action.mode"]),
    (
        "reset_noise_scale",
        &["task.reset.joint_noise_rad", "task.reset.yaw_noise_rad"],
    ),
    ("reward_weights", &["task.reward"]),
    (
        "include_height_scan_in_observation",
        &["task.observation.height_scan"],
    ),
    (
        "include_route_offset_in_observation",
        &["task.observation.route_offset"],
    ),
];

/// Keys that cannot be overridden: the task is chosen by name, not by key.
const FIXED_KEYS: [&str; 1] = ["task.task"];

/// Optional fields, absent from a config that does not set them (TOML has no
/// null), by their leaf name: a key for each table of the config that has a
/// sibling `step_rise_m`, i.e. each stairs.
const OPTIONAL_STAIRS_KEYS: [&str; 3] = ["rise_range_m", "step_count_range", "step_tread_range_m"];

/// Optional fields of the course's terrain, by their leaf name: a key for each
/// table with a sibling `straight_length_m`.
const OPTIONAL_COURSE_KEYS: [&str; 2] = ["straight_length_range_m", "corner_angle_range_rad"];

/// Optional fields outside the stairs, by their full path.
const OPTIONAL_KEYS: [&str; 1] = ["task.command.forward_speed_m_s"];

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
        let course: Vec<String> = keys
            .iter()
            .filter_map(|k| k.strip_suffix(".straight_length_m"))
            .flat_map(|c| OPTIONAL_COURSE_KEYS.map(|leaf| format!("{c}.{leaf}")))
            .collect();
        keys.extend(course);
        keys.extend(OPTIONAL_KEYS.map(String::from));
        keys.retain(|k| !FIXED_KEYS.contains(&k.as_str()));
        keys.sort();
        keys.dedup(); // an optional field that is set is a leaf already
        keys
    }

    /// A copy with `overrides` applied, parsed and validated.
    ///
    /// Errors: an unknown key, or a bare field name ([`CoreError::UnknownKey`],
    /// naming the full paths it could mean and listing the valid keys); a leaf
    /// set twice, say by `reset_noise_scale` and `task.reset.yaw_noise_rad`
    /// ([`CoreError::Config`] naming both); a value of the wrong type (a
    /// [`CoreError::Config`] whose field is the override's full key, e.g.
    /// "overrides: task.terrain.step_rise_m: invalid type: string \"high\",
    /// expected f64 (got \"high\")") or out of range ([`CoreError::Config`]
    /// naming the field).
    pub fn with_overrides(&self, overrides: &[(String, Value)]) -> Result<EnvConfig> {
        if overrides.is_empty() {
            return Ok(self.clone());
        }
        let keys = self.override_keys();
        let assignments = assignments(overrides, &keys)?;
        let base = self.as_table();
        let mut table = base.clone();
        for assignment in &assignments {
            set_path(&mut table, &assignment.path, assignment.value.clone());
        }
        let config = match EnvConfig::from_table(&table) {
            Ok(config) => config,
            Err(err) => return Err(name_the_key(&base, &assignments).unwrap_or(err)),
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

/// One leaf an override sets: `key` as given, the leaf's full `path`, its value.
struct Assignment<'a> {
    key: &'a str,
    path: String,
    value: Value,
}

/// The leaves `overrides` set, each at most once.
fn assignments<'a>(
    overrides: &'a [(String, Value)],
    keys: &[String],
) -> Result<Vec<Assignment<'a>>> {
    let mut out: Vec<Assignment<'a>> = Vec::new();
    for (key, value) in overrides {
        for path in resolve(key, keys)? {
            push_leaves(key, path, value, keys, &mut out)?;
        }
    }
    for (i, later) in out.iter().enumerate() {
        if let Some(earlier) = out[..i].iter().find(|a| a.path == later.path) {
            let reason = format!("is set twice, by {:?} and {:?}", earlier.key, later.key);
            return Err(CoreError::config(later.path.as_str(), reason).in_file("overrides"));
        }
    }
    Ok(out)
}

/// `value` at `path`: one leaf, or a table's entries below a path to a table.
fn push_leaves<'a>(
    key: &'a str,
    path: String,
    value: &Value,
    keys: &[String],
    out: &mut Vec<Assignment<'a>>,
) -> Result<()> {
    if keys.contains(&path) {
        out.push(Assignment {
            key,
            path,
            value: value.clone(),
        });
        return Ok(());
    }
    let below = children(&path, keys);
    let Value::Table(entries) = value else {
        let reason = format!(
            "is a table ({}): give a table of some of them (got {value})",
            below.join(", ")
        );
        return Err(CoreError::config(path, reason).in_file("overrides"));
    };
    for (name, inner) in entries {
        if !below.contains(name) {
            return Err(CoreError::UnknownKey {
                key: format!("{key}.{name}"),
                reason: format!("is not a config key ({path} has {})", below.join(", ")),
                valid: keys.to_vec(),
            });
        }
        push_leaves(key, format!("{path}.{name}"), inner, keys, out)?;
    }
    Ok(())
}

/// The names directly below the table at `path`, in order, once each.
fn children(path: &str, keys: &[String]) -> Vec<String> {
    let prefix = format!("{path}.");
    let mut names: Vec<String> = Vec::new();
    for rest in keys.iter().filter_map(|k| k.strip_prefix(&prefix)) {
        let name = rest.split('.').next().unwrap_or(rest).to_owned();
        if !names.contains(&name) {
            names.push(name);
        }
    }
    names
}

/// The serde error of the first override that fails on its own, as a
/// [`CoreError::Config`] naming its full key (None if each parses alone).
fn name_the_key(base: &Table, assignments: &[Assignment<'_>]) -> Option<CoreError> {
    assignments
        .iter()
        .find_map(|Assignment { path, value, .. }| {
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

/// The key a typo most likely meant: the full path whose last part, or the
/// shorthand, is nearest to `key` (compared whole when `key` has a dot);
/// None when nothing is within two edits (a third of the key's length for
/// long keys).
fn closest_key(key: &str, keys: &[String]) -> Option<String> {
    let dotted = key.contains('.');
    let shorthands = SHORTHANDS.iter().map(|(name, _)| (*name, *name));
    let paths = keys.iter().map(|path| {
        let leaf = path.rsplit('.').next().unwrap_or(path);
        (if dotted { path.as_str() } else { leaf }, path.as_str())
    });
    let limit = (key.len() / 3).max(2);
    shorthands
        .chain(paths)
        .map(|(compared, suggested)| (strsim::levenshtein(key, compared), suggested))
        .filter(|(distance, _)| *distance <= limit)
        .min_by_key(|(distance, _)| *distance)
        .map(|(_, suggested)| suggested.to_owned())
}

/// The full paths `key` names: itself (a leaf or a table of the config), or
/// a shorthand's paths.
fn resolve(key: &str, keys: &[String]) -> Result<Vec<String>> {
    let table = format!("{key}.");
    if keys.iter().any(|k| k == key || k.starts_with(&table)) {
        return Ok(vec![key.to_owned()]);
    }
    if let Some((_, paths)) = SHORTHANDS.iter().find(|(name, _)| *name == key) {
        return Ok(paths.iter().map(|p| (*p).to_owned()).collect());
    }
    let suffix = format!(".{key}");
    let meant: Vec<String> = keys
        .iter()
        .filter(|k| k.ends_with(&suffix))
        .map(|k| format!("{k:?}"))
        .collect();
    let reason = match meant.as_slice() {
        [] => match closest_key(key, keys) {
            Some(near) => format!("is not a config key (did you mean {near:?}?)"),
            None => "is not a config key".into(),
        },
        [one] => format!("is not a config key: keys are full dotted paths ({one})"),
        many => format!(
            "is not a config key: keys are full dotted paths, and it could mean {}",
            many.join(" or ")
        ),
    };
    Err(CoreError::UnknownKey {
        key: key.to_owned(),
        reason,
        valid: keys.to_vec(),
    })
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
mod tests;
