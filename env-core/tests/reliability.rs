//! Reliability: bad input at every door of the core, physics faults, caught
//! panics, determinism across thread counts, and property tests that throw
//! random configs and actions at the vector env (docs/RELIABILITY.md).
//!
//! The property tests keep their case counts small: they run in the debug
//! build (physics dependencies are optimised) in a few seconds.

use env_core::env::{Env, EnvConfig, StepRecord, ACTION_DIM, MAX_BODY_SPEED_M_S};
use env_core::task::{TaskConfig, TaskKind};
use env_core::vec_env::VecEnv;
use env_core::{CoreError, RobotConfig};
use proptest::prelude::*;
use toml::{Table, Value};

/// Reset noise and observation noise: trajectories then depend on the seed.
fn noisy(task: TaskKind) -> EnvConfig {
    let mut config = EnvConfig::builtin(task);
    config.task.reset.joint_noise_rad = 0.02;
    config.task.reset.yaw_noise_rad = 0.05;
    config.task.observation.joint_angle_noise_rad = 0.01;
    config
}

/// Deterministic pseudo-random actions in [-scale, scale] (a 64-bit LCG).
fn actions(num_envs: usize, step: usize, scale: f32) -> Vec<f32> {
    let mut state = (step as u64 + 1).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    (0..num_envs * ACTION_DIM)
        .map(|_| {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            scale * (((state >> 40) as f32 / (1u64 << 24) as f32) * 2.0 - 1.0)
        })
        .collect()
}

/// Every f32 the vector env wrote in its last step or reset.
fn all_outputs(venv: &VecEnv) -> Vec<f32> {
    let b = venv.buffers();
    [
        &b.obs,
        &b.rewards,
        &b.terms,
        &b.metrics,
        &b.pose,
        &b.foot_forces,
        &b.terminal_obs,
        &b.episode_return,
    ]
    .iter()
    .flat_map(|v| v.iter().copied())
    .collect()
}

fn assert_finite(venv: &VecEnv, context: &str) {
    let bad: Vec<_> = all_outputs(venv)
        .into_iter()
        .enumerate()
        .filter(|(_, v)| !v.is_finite())
        .collect();
    assert!(bad.is_empty(), "{context}: non-finite outputs {bad:?}");
}

/// Bit patterns of everything a step wrote, for bit-identical comparisons.
fn bits(venv: &VecEnv) -> Vec<u32> {
    let b = venv.buffers();
    let flags = b
        .terminated
        .iter()
        .chain(&b.truncated)
        .chain(&b.physics_error)
        .map(|&f| u32::from(f));
    all_outputs(venv)
        .iter()
        .map(|v| v.to_bits())
        .chain(flags)
        .chain(b.episode_length.iter().copied())
        .collect()
}

// ---- configuration files: every key of robot.toml and the task files ----

fn repo_file(path: &str) -> String {
    // A task file as merged on its base: every key of the task, complete.
    if let Some(task) = path.strip_prefix("merged ") {
        let task = TaskKind::from_name(task).unwrap();
        return toml::to_string(&TaskConfig::builtin(task)).unwrap();
    }
    let full = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join(path);
    std::fs::read_to_string(full).unwrap()
}

/// Every leaf of `table` as (dotted path, the table path to its parent, name).
fn leaves(table: &Table, prefix: &str, out: &mut Vec<String>) {
    for (name, value) in table {
        let path = if prefix.is_empty() {
            name.clone()
        } else {
            format!("{prefix}.{name}")
        };
        match value {
            Value::Table(inner) => leaves(inner, &path, out),
            // Arrays of tables (mounts, phases): the leaves of their first entry.
            Value::Array(items) if matches!(items.first(), Some(Value::Table(_))) => {
                if let Some(Value::Table(inner)) = items.first() {
                    leaves(inner, &format!("{path}[0]"), out);
                }
            }
            _ => out.push(path),
        }
    }
}

/// The table at dotted `path` (`mounts[0].yaw_rad` indexes an array of tables).
fn leaf_parent<'a>(table: &'a mut Table, path: &str) -> (&'a mut Table, String) {
    let (parents, leaf) = path.rsplit_once('.').unwrap_or(("", path));
    let mut node = table;
    for part in parents.split('.').filter(|p| !p.is_empty()) {
        let (name, index) = match part.split_once('[') {
            Some((name, rest)) => (
                name,
                Some(rest.trim_end_matches(']').parse::<usize>().unwrap()),
            ),
            None => (part, None),
        };
        let value = node.get_mut(name).unwrap();
        node = match (value, index) {
            (Value::Table(t), None) => t,
            (Value::Array(items), Some(i)) => match &mut items[i] {
                Value::Table(t) => t,
                _ => unreachable!(),
            },
            _ => unreachable!("{path}"),
        };
    }
    (node, leaf.to_owned())
}

/// A value of a different type from `value` (a string for numbers, a number for strings).
fn wrong_type(value: &Value) -> Value {
    match value {
        Value::String(_) => Value::Float(1.5),
        Value::Array(_) => Value::String("oops".into()),
        _ => Value::String("oops".into()),
    }
}

type Parser = fn(&str) -> Result<(), CoreError>;

fn parse_robot(text: &str) -> Result<(), CoreError> {
    RobotConfig::from_toml_str(text, "robot.toml").map(|_| ())
}

fn parse_task(text: &str) -> Result<(), CoreError> {
    TaskConfig::from_toml_str(text, "task.toml").map(|_| ())
}

fn config_files() -> Vec<(String, Parser)> {
    let mut files: Vec<(String, Parser)> = vec![("configs/robot.toml".into(), parse_robot)];
    for task in TaskKind::ALL {
        files.push((format!("configs/tasks/{}.toml", task.name()), parse_task));
        files.push((format!("merged {}", task.name()), parse_task));
    }
    files
}

#[test]
fn every_key_of_every_config_file_rejects_a_wrong_type_naming_the_key() {
    for (file, parse) in config_files() {
        let base: Table = toml::from_str(&repo_file(&file)).unwrap();
        let mut paths = Vec::new();
        leaves(&base, "", &mut paths);
        // A task file holds its differences from base.toml only; merged, every key.
        let least = if file.starts_with("configs/tasks/") {
            5
        } else {
            10
        };
        assert!(paths.len() > least, "{file}: {paths:?}");
        for path in paths {
            let mut table = base.clone();
            let (parent, leaf) = leaf_parent(&mut table, &path);
            let bad = wrong_type(&parent[&leaf]);
            parent.insert(leaf.clone(), bad);
            let err = parse(&toml::to_string(&table).unwrap()).unwrap_err();
            let message = err.to_string();
            assert!(
                matches!(err, CoreError::Parse { .. }),
                "{file} {path}: {message}"
            );
            assert!(message.contains(&leaf), "{file} {path}: {message}");
        }
    }
}

#[test]
fn an_unknown_key_in_any_table_of_any_config_file_is_named() {
    for (file, parse) in config_files() {
        let base: Table = toml::from_str(&repo_file(&file)).unwrap();
        let mut paths = Vec::new();
        leaves(&base, "", &mut paths);
        // One unknown key beside every leaf: covers every table.
        for path in paths {
            let mut table = base.clone();
            let (parent, _) = leaf_parent(&mut table, &path);
            parent.insert("surprise_key".into(), Value::Float(1.0));
            let message = parse(&toml::to_string(&table).unwrap())
                .unwrap_err()
                .to_string();
            assert!(
                message.contains("unknown field `surprise_key`"),
                "{file} beside {path}: {message}"
            );
        }
    }
}

#[test]
fn empty_truncated_and_malformed_files_are_parse_errors_naming_the_file() {
    for (file, parse) in config_files() {
        let text = repo_file(&file);
        let truncated = &text[..text.len() / 2];
        for bad in [
            "",
            "\u{feff}",
            "= 1",
            "[leg",
            "a = [1, 2",
            "x = \"\n",
            truncated,
        ] {
            let err = parse(bad).unwrap_err();
            assert!(
                matches!(err, CoreError::Parse { .. }),
                "{file} {bad:?}: {err}"
            );
        }
        // Binary garbage is not UTF-8: the loader says so instead of panicking.
        let path =
            std::env::temp_dir().join(format!("hexapod-garbage-{}.toml", std::process::id()));
        std::fs::write(&path, [0xff, 0xfe, 0x00, 0x9f]).unwrap();
        let err = RobotConfig::load(&path).unwrap_err();
        assert!(matches!(err, CoreError::Io { .. }), "{err}");
        std::fs::remove_file(&path).unwrap();
    }
}

/// Out-of-range values through the override door: each is a config error
/// naming the right field, with what is allowed and what was given.
#[test]
fn sizes_frictions_and_stances_out_of_range_name_their_field() {
    let cases: [(&str, Value, &str, &str); 12] = [
        (
            "robot.leg.l2_m",
            Value::Float(-0.01),
            "leg.l2_m",
            "must be > 0 m (got -0.01)",
        ),
        (
            "robot.leg.l3_m",
            Value::Float(0.0),
            "leg.l3_m",
            "must be > 0 m (got 0)",
        ),
        (
            "robot.body.size_m",
            Value::try_from([0.3, 0.0, 0.05]).unwrap(),
            "body.size_m.y",
            "must be > 0 m",
        ),
        (
            "robot.links.foot_radius_m",
            Value::Float(-1.0),
            "links.foot_radius_m",
            "must be > 0 m",
        ),
        (
            "task.terrain.step_count",
            Value::Integer(0),
            "terrain.step_count",
            "must be in [1, 100]",
        ),
        (
            "robot.contact.static_friction",
            Value::Float(2.5),
            "contact.static_friction",
            "must be in [0, 2] (got 2.5)",
        ),
        (
            "robot.contact.static_friction",
            Value::Float(-0.1),
            "contact.static_friction",
            "must be in [0, 2]",
        ),
        (
            "robot.contact.kinetic_friction",
            Value::Float(0.9),
            "contact.kinetic_friction",
            "must be in [0, 0.7]",
        ),
        (
            "robot.gait.straight.foot_nominal_m",
            Value::try_from([0.3, 0.0, -0.077]).unwrap(),
            "gait.straight.foot_nominal_m",
            "outside the leg's workspace",
        ),
        (
            "robot.physics.dt_s",
            Value::Float(0.5),
            "physics.dt_s",
            "(got 0.5)",
        ),
        (
            "robot.links.coxa_mass_kg",
            Value::Float(1e-9),
            "links.coxa_mass_kg",
            "too little inertia",
        ),
        (
            "task.duration_s",
            Value::Float(f64::NAN),
            "duration_s",
            "got NaN",
        ),
    ];
    let stairs = EnvConfig::builtin(TaskKind::Stairs);
    for (key, value, field, reason) in cases {
        let err = stairs
            .with_overrides(&[(key.to_owned(), value.clone())])
            .unwrap_err();
        assert_eq!(err.field(), Some(field), "{key} = {value}: {err}");
        assert!(err.to_string().contains(reason), "{key} = {value}: {err}");
    }
}

/// Every override key, with values of the wrong type, non-finite, zero,
/// negative or absurd: the result is a named error or an env that steps
/// with finite outputs. Never a panic.
#[test]
fn every_override_key_with_bad_values_is_rejected_or_runs_finite() {
    let mut accepted = 0;
    let mut rejected = 0;
    for task in [TaskKind::Stairs, TaskKind::Course] {
        let base = EnvConfig::builtin(task);
        for key in base.override_keys() {
            let values = [
                Value::String("oops".into()),
                Value::Float(f64::NAN),
                Value::Float(f64::INFINITY),
                Value::Float(-1.0),
                Value::Float(0.0),
                Value::Float(1e12),
            ];
            for value in values {
                match base.with_overrides(&[(key.clone(), value.clone())]) {
                    Err(err) => {
                        rejected += 1;
                        let message = err.to_string();
                        assert!(
                            err.field().is_some() || matches!(err, CoreError::Parse { .. }),
                            "{key} = {value}: {message}"
                        );
                        if matches!(value, Value::String(_)) && err.field().is_some() {
                            assert!(message.contains(&key), "{key} = {value}: {message}");
                        }
                    }
                    Ok(config) => {
                        accepted += 1;
                        let mut config = config;
                        // Keep the episode short: a huge action_repeat would take long.
                        config.task.action_repeat = config.task.action_repeat.min(4);
                        let mut venv = match VecEnv::new(config, 1, 1, 0) {
                            Ok(venv) => venv,
                            Err(err) => panic!("{key} = {value}: validated but not built: {err}"),
                        };
                        for k in 0..3 {
                            venv.step(&actions(1, k, 1.0)).unwrap();
                            assert_finite(&venv, &format!("{key} = {value}"));
                        }
                    }
                }
            }
        }
    }
    assert!(
        accepted > 20 && rejected > 100,
        "{accepted} accepted, {rejected} rejected"
    );
}

// ---- actions ----

#[test]
fn out_of_bounds_actions_are_clipped_and_counted() {
    let config = EnvConfig::builtin(TaskKind::Straight);
    let mut wild = VecEnv::new(config.clone(), 2, 1, 0).unwrap();
    let mut clipped = VecEnv::new(config, 2, 1, 0).unwrap();
    let mut a = actions(2, 0, 0.5);
    // Env 0: three entries far out of bounds; env 1: exactly on the bounds.
    a[0] = 1e30;
    a[5] = -7.0;
    a[17] = 1.0001;
    a[ACTION_DIM] = 1.0;
    a[ACTION_DIM + 1] = -1.0;
    let c: Vec<f32> = a.iter().map(|x| x.clamp(-1.0, 1.0)).collect();
    wild.step(&a).unwrap();
    clipped.step(&c).unwrap();
    assert_eq!(wild.buffers().action_clipped, [3, 0]);
    assert_eq!(clipped.buffers().action_clipped, [0, 0]);
    assert_eq!(bits(&wild), bits(&clipped), "clipping is all that happens");
    wild.step(&actions(2, 1, 1.0)).unwrap();
    assert_eq!(wild.buffers().action_clipped, [0, 0], "a count per step");
}

#[test]
fn non_finite_actions_name_the_environment_and_entry_once() {
    let mut venv = VecEnv::new(EnvConfig::builtin(TaskKind::Straight), 3, 1, 0).unwrap();
    let mut a = vec![0.0; 3 * ACTION_DIM];
    a[2 * ACTION_DIM + 7] = f32::NEG_INFINITY;
    assert_eq!(
        venv.step(&a).unwrap_err().to_string(),
        "action: environment 2: entry 7 is -inf (actions must be finite)"
    );
    let mut record = StepRecord::new(venv.obs_dim());
    let mut env = Env::new(EnvConfig::builtin(TaskKind::Straight), 0).unwrap();
    let err = env
        .step(&[f32::NAN; ACTION_DIM], record.buffers())
        .unwrap_err();
    assert_eq!(
        err.to_string(),
        "action: entry 0 is NaN (actions must be finite)"
    );
    assert_eq!(env.episode_steps(), 0);
}

// ---- physics faults and panics ----

#[test]
fn an_unphysical_but_finite_state_is_a_physics_fault_of_that_env_only() {
    let config = noisy(TaskKind::Straight);
    let mut kicked = VecEnv::new(config.clone(), 3, 2, 5).unwrap();
    let mut clean = VecEnv::new(config.clone(), 3, 2, 5).unwrap();
    for k in 0..3 {
        kicked.step(&actions(3, k, 1.0)).unwrap();
        clean.step(&actions(3, k, 1.0)).unwrap();
    }
    let mut envs: Vec<Env> = kicked.envs().to_vec();
    // Through a single Env: a finite velocity far beyond the robot's is a fault.
    let mut record = StepRecord::new(kicked.obs_dim());
    envs[0].kick_for_testing([2.0 * MAX_BODY_SPEED_M_S, 0.0, 0.0]);
    let outcome = envs[0].step(&actions(1, 9, 1.0), record.buffers()).unwrap();
    assert!(
        outcome.physics_error && outcome.truncated && !outcome.terminated,
        "{outcome:?}"
    );
    assert!(record.obs.iter().all(|v| v.is_finite()));
    // A fast but physical velocity is not.
    envs[1].kick_for_testing([2.0, 0.0, 0.0]);
    let outcome = envs[1].step(&actions(1, 9, 1.0), record.buffers()).unwrap();
    assert!(!outcome.physics_error, "{outcome:?}");

    // Through the vector env: NaN in env 1, counted; envs 0 and 2 untouched.
    kicked.corrupt_state_for_testing(1);
    kicked.step(&actions(3, 3, 1.0)).unwrap();
    clean.step(&actions(3, 3, 1.0)).unwrap();
    assert_eq!(kicked.buffers().physics_error, [false, true, false]);
    assert_eq!(kicked.physics_error_counts(), [0, 1, 0]);
    assert_eq!(clean.physics_error_counts(), [0, 0, 0]);
    assert_finite(&kicked, "after the fault");
    let dim = kicked.obs_dim();
    for i in [0, 2] {
        let rows = i * dim..(i + 1) * dim;
        assert_eq!(
            kicked.buffers().obs[rows.clone()],
            clean.buffers().obs[rows]
        );
    }
    // Env 1 was reset to a new episode and runs on.
    assert_eq!(kicked.envs()[1].episode_steps(), 0);
    kicked.step(&actions(3, 4, 1.0)).unwrap();
    assert_eq!(kicked.buffers().physics_error, [false; 3]);
}

#[test]
fn a_panic_in_one_env_is_an_error_naming_it_and_the_others_step_on() {
    let config = noisy(TaskKind::Straight);
    let mut venv = VecEnv::new(config.clone(), 4, 2, 3).unwrap();
    let mut twin = VecEnv::new(config, 4, 2, 3).unwrap();
    for k in 0..2 {
        venv.step(&actions(4, k, 1.0)).unwrap();
        twin.step(&actions(4, k, 1.0)).unwrap();
    }
    venv.panic_at_next_step_for_testing(2);
    let err = venv.step(&actions(4, 2, 1.0)).unwrap_err();
    twin.step(&actions(4, 2, 1.0)).unwrap();
    let CoreError::Panic { env, message } = &err else {
        panic!("{err}")
    };
    assert_eq!(*env, 2);
    assert!(
        message.contains("panic_at_next_step_for_testing"),
        "{message}"
    );
    assert!(
        err.to_string()
            .starts_with("environment 2: the simulation panicked"),
        "{err}"
    );
    assert_eq!(venv.panic_counts(), [0, 0, 1, 0]);
    let b = venv.buffers();
    assert_eq!(b.terminated, [false, false, true, false]);
    assert_eq!(b.physics_error, [false, false, true, false]);
    assert_finite(&venv, "after the panic");
    let dim = venv.obs_dim();
    for i in [0, 1, 3] {
        let rows = i * dim..(i + 1) * dim;
        assert_eq!(
            b.obs[rows.clone()],
            twin.buffers().obs[rows],
            "env {i} took the step"
        );
    }
    // Env 2 started a new episode; the whole vector env steps on.
    assert_eq!(venv.envs()[2].episode_steps(), 0);
    for k in 3..6 {
        venv.step(&actions(4, k, 1.0)).unwrap();
        assert_finite(&venv, "steps after the panic");
    }
    assert_eq!(venv.envs()[2].episode_steps(), 3);
}

// ---- determinism ----

/// `steps` batch steps of 6 environments with short episodes (autoresets included).
fn trajectory(threads: usize, steps: usize) -> Vec<Vec<u32>> {
    let mut config = noisy(TaskKind::Stairs);
    config.task.duration_s = 0.4; // 10 steps per episode
    let mut venv = VecEnv::new(config, 6, threads, 42).unwrap();
    let mut out = vec![bits(&venv)];
    for k in 0..steps {
        venv.step(&actions(6, k, 1.0)).unwrap();
        out.push(bits(&venv));
    }
    out
}

#[test]
fn one_two_and_four_threads_give_bit_identical_trajectories() {
    let one = trajectory(1, 25);
    assert_eq!(one, trajectory(1, 25), "runs repeat");
    assert_eq!(one, trajectory(2, 25), "2 threads");
    assert_eq!(one, trajectory(4, 25), "4 threads (on 2 cores)");
    assert_ne!(one[1], one[2], "the trajectory moves");
}

#[test]
fn a_single_env_seeded_seed_plus_i_is_slot_i_of_the_vector_env() {
    let config = noisy(TaskKind::Turn);
    let mut venv = VecEnv::new(config.clone(), 3, 2, 100).unwrap();
    let mut single = Env::new(config, 102).unwrap();
    let dim = venv.obs_dim();
    let mut record = StepRecord::new(dim);
    for k in 0..20 {
        let a = actions(3, k, 1.0);
        venv.step(&a).unwrap();
        let outcome = single.step(&a[2 * ACTION_DIM..], record.buffers()).unwrap();
        let b = venv.buffers();
        let obs: Vec<u32> = record.obs.iter().map(|v| v.to_bits()).collect();
        let slot: Vec<u32> = b.obs[2 * dim..].iter().map(|v| v.to_bits()).collect();
        assert_eq!(obs, slot, "step {k}");
        assert_eq!(outcome.reward.to_bits(), b.rewards[2].to_bits(), "step {k}");
    }
}

// ---- property tests ----

/// A value for an override: sane, absurd, non-finite, or of another type.
fn any_value() -> impl Strategy<Value = Value> {
    prop_oneof![
        4 => (-3.0f64..3.0).prop_map(Value::Float),
        2 => prop::sample::select(vec![
            0.0, -0.0, 1e-12, -1e-12, 1e-3, 1e3, 1e12, -1e12, f64::MAX, f64::MIN_POSITIVE,
            f64::NAN, f64::INFINITY, f64::NEG_INFINITY,
        ])
        .prop_map(Value::Float),
        2 => (-5i64..200).prop_map(Value::Integer),
        1 => any::<bool>().prop_map(Value::Boolean),
        1 => "[a-z_]{0,8}".prop_map(Value::String),
        1 => prop::collection::vec(-1.0f64..1.0, 0..4)
            .prop_map(|v| Value::Array(v.into_iter().map(Value::Float).collect())),
    ]
}

/// An action entry: mostly in range, sometimes far out, rarely non-finite.
fn any_action() -> impl Strategy<Value = f32> {
    prop_oneof![
        8 => -1.0f32..1.0,
        2 => prop::sample::select(vec![-1e30f32, -5.0, 5.0, 1e30, f32::MAX, f32::MIN]),
        1 => prop::sample::select(vec![f32::NAN, f32::INFINITY, f32::NEG_INFINITY]),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 24,
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    /// Random overrides of random keys, then random actions: every result is
    /// an error or finite buffers; no panic, no non-finite observation or reward.
    #[test]
    fn random_configs_and_actions_never_panic_or_go_non_finite(
        task in prop::sample::select(TaskKind::ALL.to_vec()),
        picks in prop::collection::vec((any::<prop::sample::Index>(), any_value()), 0..4),
        steps in prop::collection::vec(prop::collection::vec(any_action(), 2 * ACTION_DIM), 1..12),
        seed in any::<u64>(),
        threads in 1usize..3,
    ) {
        let base = EnvConfig::builtin(task);
        let keys = base.override_keys();
        let overrides: Vec<(String, Value)> = picks
            .iter()
            .map(|(i, v)| (keys[i.index(keys.len())].clone(), v.clone()))
            .collect();
        let Ok(mut config) = base.with_overrides(&overrides) else {
            return Ok(()); // rejected with an error (its wording is tested above)
        };
        config.task.action_repeat = config.task.action_repeat.min(4);
        let mut venv = VecEnv::new(config, 2, threads, seed).expect("a validated config builds");
        assert_finite(&venv, "after the first reset");
        for actions in &steps {
            let finite = actions.iter().all(|a| a.is_finite());
            match venv.step(actions) {
                Ok(()) => prop_assert!(finite),
                Err(CoreError::Action(_)) => prop_assert!(!finite),
                Err(other) => prop_assert!(false, "unexpected error {}", other),
            }
            assert_finite(&venv, &format!("{overrides:?}"));
        }
    }

    /// Random TOML documents made from the robot file by dropping, retyping
    /// or adding keys: parsing returns a value or an error, never panics.
    #[test]
    fn mangled_robot_files_parse_or_fail_cleanly(
        edits in prop::collection::vec((any::<prop::sample::Index>(), 0u8..3, any_value()), 1..4),
    ) {
        let mut table: Table = toml::from_str(&repo_file("configs/robot.toml")).unwrap();
        let mut paths = Vec::new();
        leaves(&table, "", &mut paths);
        for (index, kind, value) in edits {
            let path = &paths[index.index(paths.len())];
            let (parent, leaf) = leaf_parent(&mut table, path);
            match kind {
                0 => { parent.remove(&leaf); }
                1 => { parent.insert(leaf, value); }
                _ => { parent.insert(format!("{leaf}_extra"), value); }
            }
        }
        // NaN is not valid TOML text for some writers: skip what cannot be written.
        if let Ok(text) = toml::to_string(&table) {
            if let Err(err) = RobotConfig::from_toml_str(&text, "robot.toml") {
                prop_assert!(!err.to_string().is_empty());
            }
        }
    }
}
