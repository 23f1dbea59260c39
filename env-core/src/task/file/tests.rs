//! Tests of task files: the shipped ones, user copies, `extends`, errors.

use std::path::{Path, PathBuf};

use super::*;
use crate::task::RewardWeights;

#[test]
fn every_shipped_task_loads() {
    for task in TaskKind::ALL {
        let config = TaskConfig::builtin(task);
        assert_eq!(config.task, task);
        assert!(
            !config.randomization.is_active(),
            "{task:?}: randomisation is off by default"
        );
    }
}

#[test]
fn durations_are_the_papers() {
    let durations: Vec<f64> = TaskKind::ALL
        .iter()
        .map(|&t| TaskConfig::builtin(t).duration_s)
        .collect();
    assert_eq!(durations, [24.0, 12.0, 44.0, 80.0]);
}

#[test]
fn unknown_task_names_the_valid_ones() {
    let err = TaskKind::from_name("jump").unwrap_err().to_string();
    assert!(err.contains("straight, turn, stairs, course"), "{err}");
}

fn straight_text() -> &'static str {
    builtin_text("straight").unwrap()
}

#[test]
fn unknown_key_is_rejected() {
    let text = straight_text().replace("[reward]", "[reward]\nsprint = 1.0");
    let err = TaskConfig::from_toml_str(&text, "straight.toml").unwrap_err();
    assert!(err.to_string().contains("sprint"), "{err}");
}

#[test]
fn negative_weight_is_rejected() {
    let text = straight_text().replace("[reward]\n", "[reward]\nenergy = -0.005\n");
    let err = TaskConfig::from_toml_str(&text, "straight.toml").unwrap_err();
    assert_eq!(err.field(), Some("reward.energy"), "{err}");
}

#[test]
fn reversed_randomisation_range_is_rejected() {
    let text = format!(
        "{}\n[randomization]\nfriction_scale = [1.2, 0.8]\n",
        straight_text()
    );
    let err = TaskConfig::from_toml_str(&text, "straight.toml").unwrap_err();
    assert_eq!(err.field(), Some("randomization.friction_scale"), "{err}");
}

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("env-core-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn shipped_files_on_disk_are_the_compiled_in_ones() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../configs/tasks");
    for (name, text) in BUILTIN {
        let path = dir.join(format!("{name}.toml"));
        assert_eq!(std::fs::read_to_string(&path).unwrap(), text, "{name}");
        if name != "base" {
            assert_eq!(
                TaskConfig::from_file(&path).unwrap(),
                TaskConfig::builtin_named(name).unwrap()
            );
        }
    }
    assert_eq!(task_names().len(), BUILTIN.len() - 1);
    for task in TaskKind::ALL {
        assert_eq!(
            TaskConfig::builtin(task),
            TaskConfig::builtin_named(task.name()).unwrap()
        );
    }
    let err = TaskConfig::builtin_named("base").unwrap_err().to_string();
    assert!(err.contains("straight_random"), "{err}");
}

#[test]
fn a_modified_copy_in_a_temp_dir_loads_with_the_changed_weight() {
    let dir = temp_dir("copy");
    let text = builtin_text("straight")
        .unwrap()
        .replace("termination = 60.0", "termination = 12.5");
    let path = dir.join("my_task.toml");
    std::fs::write(
        &path,
        format!("{text}\n[observation]\nheight_scan = true\n"),
    )
    .unwrap();
    let config = TaskConfig::from_file(&path).unwrap();
    let shipped = TaskConfig::builtin(TaskKind::Straight);
    assert_eq!(config.reward.termination, 12.5);
    assert!(config.observation.height_scan);
    assert_eq!(
        config.reward,
        RewardWeights {
            termination: 12.5,
            ..shipped.reward.clone()
        }
    );
    assert_eq!(config.phases, shipped.phases);
}

#[test]
fn a_file_extends_a_named_task_or_a_relative_path() {
    let dir = temp_dir("extends");
    std::fs::write(
        dir.join("mine.toml"),
        "extends = \"stairs\"\n[reward]\nheight = 3.0\n",
    )
    .unwrap();
    std::fs::write(
        dir.join("flat.toml"),
        "extends = \"mine.toml\"\n[terrain]\nkind = \"flat\"\n",
    )
    .unwrap();
    let mine = TaskConfig::from_file(dir.join("mine.toml")).unwrap();
    assert_eq!(mine.task, TaskKind::Stairs);
    assert_eq!(mine.reward.height, 3.0);
    let flat = TaskConfig::from_file(dir.join("flat.toml")).unwrap();
    assert_eq!(
        flat.terrain,
        crate::terrain::TerrainConfig::Flat,
        "a new kind replaces the table"
    );
    assert_eq!(flat.reward.height, 3.0);
}

#[test]
fn an_unknown_key_in_a_user_file_names_the_file_and_the_key() {
    let dir = temp_dir("unknown");
    let path = dir.join("typo.toml");
    std::fs::write(&path, "extends = \"turn\"\n[reward]\nheadng = 2.0\n").unwrap();
    let err = TaskConfig::from_file(&path).unwrap_err();
    let msg = err.to_string();
    assert!(
        msg.starts_with(&format!("{}: reward.headng: unknown field", path.display())),
        "{msg}"
    );
    assert!(matches!(err, CoreError::Parse { .. }), "{err}");
    std::fs::write(&path, "extends = \"turn\"\nspeed = 2.0\n").unwrap();
    let err = TaskConfig::from_file(&path).unwrap_err().to_string();
    assert!(
        err.starts_with(&format!("{}: speed: unknown field", path.display())),
        "{err}"
    );
}

#[test]
fn a_bad_extends_and_a_cycle_are_errors() {
    let dir = temp_dir("cycle");
    let path = dir.join("loop.toml");
    std::fs::write(&path, "extends = \"loop.toml\"\n").unwrap();
    let err = TaskConfig::from_file(&path).unwrap_err().to_string();
    assert!(
        err.contains("loop.toml: extends: more than 8 files"),
        "{err}"
    );
    std::fs::write(&path, "extends = \"jump\"\n").unwrap();
    let err = TaskConfig::from_file(&path).unwrap_err().to_string();
    assert!(
        err.contains("base, straight, turn, stairs, course"),
        "{err}"
    );
    let err = TaskConfig::from_file(dir.join("missing.toml")).unwrap_err();
    assert!(matches!(err, CoreError::Io { .. }), "{err}");
}
