//! The override rules: full paths, shorthands, tables, and the errors.

use super::*;
use crate::task::TaskKind;

fn stairs() -> EnvConfig {
    EnvConfig::builtin(TaskKind::Stairs)
}

fn set(key: &str, value: Value) -> Result<EnvConfig> {
    stairs().with_overrides(&[(key.to_owned(), value)])
}

fn rise(config: &EnvConfig) -> f64 {
    let crate::terrain::TerrainConfig::Stairs(s) = &config.task.terrain else {
        panic!("stairs task has stairs")
    };
    s.step_rise_m
}

#[test]
fn a_full_path_sets_its_leaf() {
    let config = set("task.terrain.step_rise_m", Value::Float(0.03)).unwrap();
    assert_eq!(rise(&config), 0.03);
}

#[test]
fn full_paths_and_integers_for_floats_work() {
    let config = set("robot.servo.stiffness_nm_per_rad", Value::Integer(30)).unwrap();
    assert_eq!(config.robot.servo.stiffness_nm_per_rad, 30.0);
}

#[test]
fn a_bare_field_name_names_the_full_path() {
    let err = set("step_rise_m", Value::Float(0.03)).unwrap_err();
    assert!(matches!(err, CoreError::UnknownKey { .. }), "{err}");
    assert!(
        err.to_string().starts_with(
            "\"step_rise_m\" is not a config key: keys are full dotted paths \
             (\"task.terrain.step_rise_m\"); valid keys:"
        ),
        "{err}"
    );
    // A part of a path is not a key either.
    let err = set("terrain.step_rise_m", Value::Float(0.03)).unwrap_err();
    assert!(
        err.to_string().contains("(\"task.terrain.step_rise_m\")"),
        "{err}"
    );
}

#[test]
fn a_bare_name_with_two_meanings_names_both() {
    // The reward weight and the robot's standing height: `height` is neither.
    let keys = [
        "task.reward.height".to_owned(),
        "robot.stand.height".to_owned(),
    ];
    let err = resolve("height", &keys).unwrap_err();
    assert!(
        err.to_string()
            .contains("could mean \"task.reward.height\" or \"robot.stand.height\"; valid keys:"),
        "{err}"
    );
    assert_eq!(
        resolve("robot.stand.height", &keys).unwrap(),
        ["robot.stand.height"]
    );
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
fn a_typo_gets_the_nearest_key_in_full() {
    let message = |key: &str| set(key, Value::Float(1.0)).unwrap_err().to_string();
    let typo = message("durationn_s");
    assert!(
        typo.starts_with(
            "\"durationn_s\" is not a config key (did you mean \"duration_s\"?); valid keys:"
        ),
        "{typo}"
    );
    let bare = message("step_rse_m");
    assert!(
        bare.contains("(did you mean \"task.terrain.step_rise_m\"?)"),
        "{bare}"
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
fn shorthands_set_their_paths() {
    let overrides = [
        ("duration_s", Value::Float(2.0)),
        ("action_mode", Value::String("foot_residual".into())),
        ("reset_noise_scale", Value::Float(0.07)),
        ("include_height_scan_in_observation", Value::Boolean(true)),
        ("include_route_offset_in_observation", Value::Boolean(true)),
        (
            "reward_weights",
            toml::toml! { lateral = 2.0 heading = 3 }.into(),
        ),
    ]
    .map(|(key, value)| (key.to_owned(), value));
    let config = stairs().with_overrides(&overrides).unwrap();
    let task = &config.task;
    assert_eq!(task.duration_s, 2.0);
    assert_eq!(task.action.mode, crate::task::ActionMode::FootResidual);
    assert_eq!(
        (task.reset.joint_noise_rad, task.reset.yaw_noise_rad),
        (0.07, 0.07)
    );
    assert!(task.observation.height_scan && task.observation.route_offset);
    assert_eq!((task.reward.lateral, task.reward.heading), (2.0, 3.0));
    // The other weights keep the task's values.
    assert_eq!(task.reward.progress, stairs().task.reward.progress);
    // Each shorthand's paths are keys of every task.
    for task in crate::task::TaskKind::ALL {
        let keys = EnvConfig::builtin(task).override_keys();
        for (name, paths) in SHORTHANDS {
            for path in paths {
                assert!(
                    !children(path, &keys).is_empty() || keys.contains(&(*path).to_owned()),
                    "{name}: {path} is not a key of {task:?}"
                );
            }
        }
    }
}

#[test]
fn a_table_path_takes_a_table_of_its_leaves() {
    let reward = [(
        "task.reward".to_owned(),
        toml::toml! { energy = 0.01 }.into(),
    )];
    let config = stairs().with_overrides(&reward).unwrap();
    assert_eq!(config.task.reward.energy, 0.01);
    let err = set("reward_weights", toml::toml! { energie = 0.01 }.into()).unwrap_err();
    assert!(
        err.to_string().starts_with(
            "\"reward_weights.energie\" is not a config key (task.reward has action, action_rate,"
        ),
        "{err}"
    );
    let err = set("reward_weights", Value::Float(1.0)).unwrap_err();
    assert_eq!(err.field(), Some("task.reward"), "{err}");
    assert!(
        err.to_string()
            .contains("give a table of some of them (got 1.0)"),
        "{err}"
    );
}

#[test]
fn a_leaf_set_twice_names_both_keys() {
    let overrides = [
        ("reset_noise_scale", Value::Float(0.1)),
        ("task.reset.yaw_noise_rad", Value::Float(0.0)),
    ]
    .map(|(key, value)| (key.to_owned(), value));
    let err = stairs().with_overrides(&overrides).unwrap_err();
    assert_eq!(err.field(), Some("task.reset.yaw_noise_rad"), "{err}");
    assert!(
        err.to_string()
            .contains("is set twice, by \"reset_noise_scale\" and \"task.reset.yaw_noise_rad\""),
        "{err}"
    );
}

#[test]
fn wrong_types_and_ranges_are_rejected_naming_the_field() {
    let err = set("task.terrain.step_rise_m", Value::String("high".into())).unwrap_err();
    assert_eq!(err.field(), Some("task.terrain.step_rise_m"), "{err}");
    assert_eq!(
        err.to_string(),
        "overrides: task.terrain.step_rise_m: invalid type: string \"high\", expected f64 \
         (got \"high\")"
    );
    let err = set("task.terrain.step_rise_m", Value::Float(-0.01)).unwrap_err();
    assert_eq!(err.field(), Some("terrain.step_rise_m"), "{err}");
}

#[test]
fn an_optional_field_can_be_set() {
    let key = "task.terrain.rise_range_m";
    let config = set(key, Value::try_from([0.02, 0.03]).unwrap()).unwrap();
    let crate::terrain::TerrainConfig::Stairs(s) = &config.task.terrain else {
        panic!("stairs task has stairs")
    };
    assert_eq!(s.rise_range_m, Some([0.02, 0.03]));
    let course = EnvConfig::builtin(TaskKind::Course);
    let course_key = "task.terrain.stairs.rise_range_m".to_owned();
    assert!(course.override_keys().contains(&course_key));
    let err = set(key, Value::try_from([0.03, 0.02]).unwrap()).unwrap_err();
    assert_eq!(err.field(), Some("terrain.rise_range_m"), "{err}");
}

#[test]
fn the_task_kind_is_not_a_key() {
    assert!(!stairs().override_keys().iter().any(|k| k == "task.task"));
    assert!(set("task.task", Value::String("turn".into())).is_err());
}
