//! Saved states: continuation bit for bit (every task, at the start, mid-episode,
//! the step before a fall, across an autoreset; same env, another instance,
//! another index of a vector env), refusals that leave the env as it was, and
//! random corruptions that are refused rather than crash.

use env_core::env::{Env, EnvConfig, StepOutcome, StepRecord, STATE_FORMAT_VERSION};
use env_core::task::task_names;
use env_core::terrain::TerrainConfig;
use env_core::vec_env::{AutoresetMode, VecEnv};
use env_core::{CoreError, StateProblem};
use proptest::prelude::*;

/// Deterministic pseudo-random actions in [-`scale`, `scale`] for step `step`.
fn action(dim: usize, step: usize, scale: f32) -> Vec<f32> {
    (0..dim)
        .map(|i| (((i * 7919 + step * 104_729) % 2001) as f32 / 1000.0) - 1.0)
        .map(|a| scale * a)
        .collect()
}

/// Everything one step reports, as bits (NaN-safe, -0 != 0).
fn bits(record: &StepRecord, outcome: &StepOutcome) -> Vec<u32> {
    let floats = record
        .obs
        .iter()
        .chain(&record.terms)
        .chain(&record.metrics)
        .chain(&record.pose)
        .chain(&record.foot_forces)
        .chain([&outcome.reward]);
    floats
        .map(|v| v.to_bits())
        .chain([
            outcome.terminated as u32,
            outcome.truncated as u32,
            outcome.physics_error as u32,
            outcome.action_clipped,
        ])
        .collect()
}

/// `m` steps from the env's current state with the actions of steps `from..from + m`.
fn run(env: &mut Env, from: usize, m: usize, scale: f32) -> Vec<Vec<u32>> {
    let mut record = StepRecord::new(env.obs_layout().dim());
    (from..from + m)
        .map(|k| {
            let outcome = env
                .step(&action(env.action_dim(), k, scale), record.buffers())
                .unwrap();
            bits(&record, &outcome)
        })
        .collect()
}

fn config(task: &str) -> EnvConfig {
    EnvConfig::from_task(task).unwrap()
}

/// Snapshot at step `k`, run `m` steps, restore (into the same env and into a
/// fresh one of another seed), run them again: the same bits.
fn assert_continues(task: &str, k: usize, m: usize, scale: f32) {
    assert_config_continues(task, config(task), k, m, scale);
}

fn assert_config_continues(task: &str, config: EnvConfig, k: usize, m: usize, scale: f32) {
    let mut env = Env::new(config.clone(), 11).unwrap();
    run(&mut env, 0, k, scale);
    let state = env.snapshot();
    let first = run(&mut env, k, m, scale);
    env.restore(&state).unwrap();
    assert_eq!(env.episode_steps(), k, "{task}: step count restored");
    let again = run(&mut env, k, m, scale);
    assert_eq!(first, again, "{task}: same env, k = {k}");
    let mut other = Env::new(config, 99).unwrap();
    run(&mut other, 0, 3, scale);
    other.restore(&state).unwrap();
    assert_eq!(
        other.start_time_s(),
        env.start_time_s(),
        "{task}: plan time restored"
    );
    let elsewhere = run(&mut other, k, m, scale);
    assert_eq!(first, elsewhere, "{task}: another env, k = {k}");
    // Not vacuous: the continuation moved the robot and paid something.
    assert_ne!(first[0], first[m - 1], "{task}: the steps differ");
}

#[test]
fn every_task_continues_bit_for_bit_from_the_start() {
    for task in task_names() {
        assert_continues(task, 0, 30, 0.3);
    }
}

#[test]
fn every_task_continues_bit_for_bit_mid_episode() {
    // 60 + 40 steps cover straight_random's push at 3 s (step 75) and its
    // modulation's lag; course_random's geometry is drawn per episode.
    for task in task_names() {
        assert_continues(task, 60, 40, 0.3);
    }
}

#[test]
fn a_start_along_the_plan_continues_bit_for_bit() {
    // The other env's seed draws another start time: the state must carry it
    // (its truncation and the plan's phases run from it).
    for task in ["course_random", "straight_random"] {
        let mut config = config(task);
        config.task.start.along_plan = true;
        assert_config_continues(task, config, 20, 30, 0.3);
    }
}

#[test]
fn a_drawn_servo_latency_continues_bit_for_bit() {
    // The other env's seed draws another latency: the state must carry it.
    let mut config = config("stairs");
    config.task.randomization.action_latency_s = [0.0, 0.04];
    assert_config_continues("stairs", config, 20, 30, 0.3);
}

#[test]
fn modulation_per_step_continues_bit_for_bit_across_a_lift_off() {
    // Tripod B lifts off at 2 s (step 50): a state saved mid-step must carry
    // the modulation each tripod walks and which of them is in the air.
    let mut config = config("straight_random");
    config.task.action.modulation.per_step = true;
    for k in [30, 49, 50] {
        assert_config_continues("straight_random", config.clone(), k, 40, 0.3);
    }
}

/// The seeded env's first terminated step under actions of `scale`.
fn first_termination(config: &EnvConfig, scale: f32) -> usize {
    let mut env = Env::new(config.clone(), 3).unwrap();
    let mut record = StepRecord::new(env.obs_layout().dim());
    for k in 0..env.config().max_episode_steps() {
        let outcome = env
            .step(&action(env.action_dim(), k, scale), record.buffers())
            .unwrap();
        if outcome.terminated {
            return k;
        }
    }
    panic!("no termination");
}

/// Snapshot one step before the termination at step `end`, restore into
/// another env: that step terminates there too, with the same bits.
fn assert_same_termination(config: EnvConfig, scale: f32) {
    let end = first_termination(&config, scale);
    let mut env = Env::new(config.clone(), 3).unwrap();
    let mut record = StepRecord::new(env.obs_layout().dim());
    for k in 0..end {
        env.step(&action(env.action_dim(), k, scale), record.buffers())
            .unwrap();
    }
    let state = env.snapshot();
    let first = run(&mut env, end, 1, scale);
    let terminated = first[0][first[0].len() - 4];
    assert_eq!(terminated, 1, "the step after the snapshot terminates");
    let mut other = Env::new(config, 5).unwrap();
    other.restore(&state).unwrap();
    assert_eq!(first, run(&mut other, end, 1, scale));
}

#[test]
fn the_step_before_a_fall_continues_into_the_same_fall() {
    // A tilt limit of 0.1 rad: the flailing robot "falls" within seconds.
    let mut config = config("straight");
    config.task.termination.max_tilt_rad = 0.1;
    assert_same_termination(config, 1.0);
}

#[test]
fn the_step_before_the_stairs_success_continues_into_the_same_success() {
    // The gait climbs the 20 mm stairs and the episode ends held on the top.
    assert_same_termination(config("stairs"), 0.0);
}

/// Everything a vector env's step wrote for environment `i`, as bits (the
/// ended episode's last observation, return and length only where one ended:
/// elsewhere those rows hold an earlier episode's).
fn row_bits(venv: &VecEnv, i: usize) -> Vec<u32> {
    let b = venv.buffers();
    let n = venv.num_envs();
    let rows = |v: &[f32]| v[i * v.len() / n..(i + 1) * v.len() / n].to_vec();
    let ended = b.terminated[i] || b.truncated[i];
    let mut floats = [
        rows(&b.obs),
        rows(&b.terms),
        rows(&b.metrics),
        rows(&b.pose),
        rows(&b.foot_forces),
        vec![b.rewards[i]],
    ]
    .concat();
    if ended {
        floats.extend(rows(&b.terminal_obs));
        floats.push(b.episode_return[i]);
    }
    let flags = [
        b.terminated[i],
        b.truncated[i],
        b.started[i],
        b.physics_error[i],
    ];
    floats
        .iter()
        .map(|v| v.to_bits())
        .chain(flags.map(u32::from))
        .chain(ended.then_some(b.episode_length[i]))
        .collect()
}

/// [`row_bits`] of every environment.
fn vec_bits(venv: &VecEnv) -> Vec<u32> {
    (0..venv.num_envs())
        .flat_map(|i| row_bits(venv, i))
        .collect()
}

fn batch(num_envs: usize, dim: usize, step: usize) -> Vec<f32> {
    (0..num_envs)
        .flat_map(|i| action(dim, 31 * i + step, 0.3))
        .collect()
}

/// Episodes of 2 s (50 steps): 40 steps in, the next 30 cross the autoreset.
fn short_episodes(task: &str) -> EnvConfig {
    let mut config = config(task);
    config.task.duration_s = 2.0;
    config
}

#[test]
fn a_vector_env_continues_across_an_autoreset_in_either_mode() {
    for mode in [AutoresetMode::SameStep, AutoresetMode::NextStep] {
        let config = short_episodes("straight_random");
        let mut venv = VecEnv::new(config, 2, 1, 21).unwrap();
        venv.set_autoreset_mode(mode);
        let dim = venv.action_dim();
        for k in 0..40 {
            venv.step(&batch(2, dim, k)).unwrap();
        }
        let states = venv.snapshot(&[0, 1]).unwrap();
        let run = |venv: &mut VecEnv| -> Vec<Vec<u32>> {
            (40..70)
                .map(|k| {
                    venv.step(&batch(2, dim, k)).unwrap();
                    vec_bits(venv)
                })
                .collect()
        };
        let first = run(&mut venv);
        let ended = venv.buffers().episode_length.contains(&50);
        assert!(ended, "{mode:?}: an episode ended within the 30 steps");
        let refs: Vec<&[u8]> = states.iter().map(Vec::as_slice).collect();
        venv.restore(&[0, 1], &refs).unwrap();
        assert_eq!(first, run(&mut venv), "{mode:?}");
    }
}

#[test]
fn a_curriculum_level_set_mid_episode_survives_a_restore_into_another_env() {
    // The state carries that the next level was set by hand: restored elsewhere,
    // the episode's end leaves it as set instead of moving it by the rule.
    let mut config = short_episodes("straight_random");
    config.task.curriculum.enabled = true;
    config.task.curriculum.start_level = 0.3;
    let mut venv = VecEnv::new(config.clone(), 1, 1, 21).unwrap();
    let dim = venv.action_dim();
    for k in 0..10 {
        venv.step(&batch(1, dim, k)).unwrap();
    }
    venv.set_difficulty(&[0.8]).unwrap();
    let state = venv.snapshot(&[0]).unwrap();
    let mut other = VecEnv::new(config, 1, 1, 5).unwrap();
    other.restore(&[0], &[state[0].as_slice()]).unwrap();
    for k in 10.. {
        other.step(&batch(1, dim, k)).unwrap();
        let b = other.buffers();
        if b.terminated[0] || b.truncated[0] {
            // SameStep: the next episode has started, at the level set.
            assert_eq!(other.envs()[0].difficulty(), 0.8, "after {k} steps");
            break;
        }
    }
}

#[test]
fn a_state_saved_just_before_a_nextstep_restart_keeps_it_pending() {
    let mut venv = VecEnv::new(short_episodes("straight"), 1, 1, 4).unwrap();
    venv.set_autoreset_mode(AutoresetMode::NextStep);
    let dim = venv.action_dim();
    for k in 0..50 {
        venv.step(&batch(1, dim, k)).unwrap();
    }
    assert!(
        venv.buffers().truncated[0],
        "the 50th step ends the episode"
    );
    let state = venv.snapshot(&[0]).unwrap();
    venv.step(&batch(1, dim, 50)).unwrap();
    let restarted = vec_bits(&venv);
    assert!(venv.buffers().started[0]);
    let mut other = VecEnv::new(short_episodes("straight"), 1, 1, 77).unwrap();
    other.set_autoreset_mode(AutoresetMode::NextStep);
    other.restore(&[0], &[&state[0]]).unwrap();
    other.step(&batch(1, dim, 50)).unwrap();
    assert_eq!(restarted, vec_bits(&other));
}

#[test]
fn a_restore_into_another_index_continues_there_and_leaves_the_others_alone() {
    let config = config("course_random");
    // One thread against two: the results do not depend on it.
    let mut plain = VecEnv::new(config.clone(), 3, 1, 8).unwrap();
    let mut restored = VecEnv::new(config, 3, 2, 8).unwrap();
    let dim = plain.action_dim();
    for k in 0..20 {
        plain.step(&batch(3, dim, k)).unwrap();
        restored.step(&batch(3, dim, k)).unwrap();
    }
    let state = plain.snapshot(&[0]).unwrap();
    restored.restore(&[2], &[&state[0]]).unwrap();
    for k in 20..50 {
        let mut actions = batch(3, dim, k);
        plain.step(&actions).unwrap();
        // Index 2 of `restored` is index 0 of `plain`: it gets that row's action.
        let row0 = actions[..dim].to_vec();
        actions[2 * dim..].copy_from_slice(&row0);
        restored.step(&actions).unwrap();
        assert_eq!(row_bits(&plain, 0), row_bits(&restored, 2), "step {k}");
        assert_eq!(row_bits(&plain, 0), row_bits(&restored, 0), "step {k}");
        assert_eq!(row_bits(&plain, 1), row_bits(&restored, 1), "step {k}");
        assert_ne!(row_bits(&plain, 2), row_bits(&restored, 2), "step {k}");
    }
}

fn problem(result: Result<impl std::fmt::Debug, CoreError>) -> (StateProblem, String) {
    match result {
        Err(CoreError::State { problem, detail }) => (problem, detail),
        other => panic!("expected a refused state, got {other:?}"),
    }
}

#[test]
fn bad_states_are_refused_with_their_reason_and_change_nothing() {
    let mut env = Env::new(config("stairs"), 1).unwrap();
    run(&mut env, 0, 10, 0.3);
    let state = env.snapshot();
    run(&mut env, 10, 5, 0.3);
    let before = env.snapshot();
    let check = |env: &mut Env, bytes: &[u8], want: StateProblem, says: &str| {
        let (got, detail) = problem(env.restore(bytes));
        assert_eq!(got, want, "{detail}");
        assert!(detail.contains(says), "{detail:?} should say {says:?}");
        assert_eq!(env.snapshot(), before, "a refused state changed the env");
    };
    // Another config: another task, and one number changed.
    let straight = Env::new(config("straight"), 1).unwrap().snapshot();
    check(
        &mut env,
        &straight,
        StateProblem::Config,
        "different config (hash",
    );
    let mut rise = config("stairs");
    match &mut rise.task.terrain {
        TerrainConfig::Stairs(stairs) => stairs.step_rise_m = 0.028,
        other => panic!("stairs has stairs, got {other:?}"),
    }
    let other_rise = Env::new(rise, 1).unwrap().snapshot();
    check(&mut env, &other_rise, StateProblem::Config, "this env's is");
    // Another format version.
    let mut format = state.clone();
    format[8..10].copy_from_slice(&(STATE_FORMAT_VERSION + 1).to_le_bytes());
    let says = format!(
        "state format version {}, this build reads {STATE_FORMAT_VERSION}",
        STATE_FORMAT_VERSION + 1
    );
    check(&mut env, &format, StateProblem::FormatVersion, &says);
    // Another package version (same length: the header's layout is kept).
    let mut package = state.clone();
    package[11] = b'9';
    check(
        &mut env,
        &package,
        StateProblem::PackageVersion,
        "saved by hexapod-gym 9",
    );
    // Truncated: in the payload, in the header, empty.
    let says = format!(
        "state truncated: {} bytes, its header says {}",
        1000,
        state.len()
    );
    check(&mut env, &state[..1000], StateProblem::Truncated, &says);
    check(
        &mut env,
        &state[..12],
        StateProblem::Truncated,
        "state truncated: 12 bytes",
    );
    check(
        &mut env,
        &[],
        StateProblem::Truncated,
        "state truncated: 0 bytes",
    );
    // Trailing bytes, a flipped payload bit, not a state.
    let mut longer = state.clone();
    longer.push(0);
    check(
        &mut env,
        &longer,
        StateProblem::Corrupted,
        "state corrupted",
    );
    let mut flipped = state.clone();
    flipped[state.len() / 2] ^= 0x10;
    check(&mut env, &flipped, StateProblem::Corrupted, "checksum");
    check(
        &mut env,
        b"GIF89a, say, or a pickle",
        StateProblem::NotAState,
        "not a hexapod-gym state",
    );
    // The good one still restores.
    env.restore(&state).unwrap();
    assert_eq!(env.episode_steps(), 10);
}

#[test]
fn a_vector_env_refuses_bad_requests_before_touching_any_environment() {
    let mut venv = VecEnv::new(config("straight"), 3, 1, 0).unwrap();
    let dim = venv.action_dim();
    venv.step(&batch(3, dim, 0)).unwrap();
    let states = venv.snapshot(&[0, 1, 2]).unwrap();
    venv.step(&batch(3, dim, 1)).unwrap();
    let before = venv.snapshot(&[0, 1, 2]).unwrap();
    let bad = &states[1][..100];
    let (p, detail) = problem(venv.restore(&[0, 1], &[&states[0], bad]));
    assert_eq!(p, StateProblem::Truncated);
    assert!(
        detail.starts_with("state 1 (for environment 1): state truncated"),
        "{detail}"
    );
    let (p, _) = problem(venv.restore(&[0, 0], &[&states[0], &states[1]]));
    assert_eq!(p, StateProblem::Indices);
    let (p, detail) = problem(venv.restore(&[3], &[&states[0]]));
    assert_eq!(
        (p, detail.as_str()),
        (
            StateProblem::Indices,
            "environment 3 out of range: this vector env has 3"
        )
    );
    let (p, _) = problem(venv.restore(&[0, 1], &[&states[0]]));
    assert_eq!(p, StateProblem::Indices);
    let (p, _) = problem(venv.snapshot(&[5]));
    assert_eq!(p, StateProblem::Indices);
    assert_eq!(venv.snapshot(&[0, 1, 2]).unwrap(), before);
}

#[test]
fn snapshots_of_equal_states_are_equal_bytes() {
    let mut a = Env::new(config("course_random"), 5).unwrap();
    let mut b = Env::new(config("course_random"), 5).unwrap();
    run(&mut a, 0, 7, 0.3);
    run(&mut b, 0, 7, 0.3);
    assert_eq!(a.snapshot(), b.snapshot());
    run(&mut b, 7, 1, 0.3);
    assert_ne!(a.snapshot(), b.snapshot());
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    /// A random byte changed, or the state cut short, is an error or a valid
    /// state of this config: never a panic, never another config.
    #[test]
    fn mutated_states_are_refused_or_valid(at in 0usize..100_000, xor in 1u8..=255, cut in any::<bool>()) {
        thread_local! {
            static FIXTURE: (Env, Vec<u8>) = {
                let mut env = Env::new(config("straight_random"), 2).unwrap();
                run(&mut env, 0, 5, 0.3);
                let state = env.snapshot();
                (env, state)
            };
        }
        FIXTURE.with(|(env, state)| {
            let mut env = env.clone();
            let at = at % state.len();
            let mut bytes = state.clone();
            if cut {
                bytes.truncate(at);
            } else {
                bytes[at] ^= xor;
            }
            let hash = env.config_hash();
            match env.restore(&bytes) {
                Err(CoreError::State { .. }) => {}
                Err(other) => panic!("not a state error: {other}"),
                Ok(_) => {
                    prop_assert_eq!(env.config_hash(), hash);
                    run(&mut env, 5, 2, 0.3);
                }
            }
            Ok(())
        })?;
    }
}
