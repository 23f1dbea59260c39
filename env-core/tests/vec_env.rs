//! The vector env: determinism, thread independence, autoreset, faults, bad input.

use env_core::env::{EnvConfig, ACTION_DIM, NUM_METRICS, POSE_DIM};
use env_core::robot::mount::NUM_LEGS;
use env_core::task::{TaskConfig, TaskKind, METRICS};
use env_core::vec_env::{AutoresetMode, VecEnv};
use env_core::CoreError;

fn noisy_straight() -> EnvConfig {
    let mut config = EnvConfig::builtin(TaskKind::Straight);
    config.task.reset.joint_noise_rad = 0.02;
    config.task.observation.joint_angle_noise_rad = 0.01;
    config
}

/// Deterministic pseudo-random actions in [-1, 1] (no RNG crate needed in tests).
fn actions(num_envs: usize, step: usize) -> Vec<f32> {
    (0..num_envs * ACTION_DIM)
        .map(|i| (((i * 7919 + step * 104_729) % 2001) as f32 / 1000.0) - 1.0)
        .map(|a| 0.3 * a)
        .collect()
}

/// Observations and rewards of `steps` batch steps.
fn stream(
    config: EnvConfig,
    num_envs: usize,
    threads: usize,
    seed: u64,
    steps: usize,
) -> Vec<Vec<f32>> {
    let mut venv = VecEnv::new(config, num_envs, threads, seed).unwrap();
    let mut out = vec![venv.buffers().obs.clone()];
    for k in 0..steps {
        venv.step(&actions(num_envs, k)).unwrap();
        let b = venv.buffers();
        out.push(
            b.obs
                .iter()
                .chain(&b.rewards)
                .chain(&b.terms)
                .copied()
                .collect(),
        );
    }
    out
}

#[test]
fn same_seed_gives_bit_identical_streams() {
    let a = stream(noisy_straight(), 3, 2, 7, 40);
    let b = stream(noisy_straight(), 3, 2, 7, 40);
    assert!(a.iter().zip(&b).all(|(x, y)| x
        .iter()
        .map(|v| v.to_bits())
        .eq(y.iter().map(|v| v.to_bits()))));
}

#[test]
fn one_and_two_threads_give_bit_identical_streams() {
    let one = stream(noisy_straight(), 4, 1, 3, 40);
    let two = stream(noisy_straight(), 4, 2, 3, 40);
    assert!(one.iter().zip(&two).all(|(x, y)| x
        .iter()
        .map(|v| v.to_bits())
        .eq(y.iter().map(|v| v.to_bits()))));
}

#[test]
fn different_seeds_differ_when_noise_is_on() {
    let a = stream(noisy_straight(), 2, 1, 1, 5);
    let b = stream(noisy_straight(), 2, 1, 2, 5);
    assert_ne!(a, b);
    // Within one batch, environment i is seeded with seed + i: the rows differ too.
    let dim = VecEnv::new(noisy_straight(), 1, 1, 0).unwrap().obs_dim();
    assert_ne!(a[0][..dim], a[0][dim..2 * dim]);
}

fn short_episodes(duration_s: f64) -> EnvConfig {
    let mut config = EnvConfig::paper_reproduction(TaskKind::Straight);
    config.task.duration_s = duration_s;
    config
}

#[test]
fn autoreset_returns_the_terminal_observation_separately() {
    let config = short_episodes(0.4); // 10 control steps
    let mut venv = VecEnv::new(config.clone(), 2, 2, 0).unwrap();
    let first_obs = venv.buffers().obs.clone();
    let dim = venv.obs_dim();
    let zeros = vec![0.0; 2 * ACTION_DIM];
    let mut rewards = [0.0_f32; 2];
    let mut last_obs = Vec::new();
    for k in 1..=10 {
        last_obs = venv.buffers().obs.clone();
        venv.step(&zeros).unwrap();
        let b = venv.buffers();
        rewards[0] += b.rewards[0];
        rewards[1] += b.rewards[1];
        assert_eq!(b.truncated, [k == 10; 2], "step {k}");
    }
    let b = venv.buffers();
    assert!(!b.terminated[0]);
    // The next observation is a fresh episode's: without noise, the start again.
    assert_eq!(b.obs, first_obs);
    // The terminal observation is the episode's last, not the new first one.
    assert_ne!(b.terminal_obs[..dim], first_obs[..dim]);
    assert_ne!(b.terminal_obs[..dim], last_obs[..dim]);
    assert_eq!(b.episode_length, [10, 10]);
    assert!(
        (b.episode_return[0] - rewards[0]).abs() < 1e-5,
        "{} vs {}",
        b.episode_return[0],
        rewards[0]
    );
    // The ended episode's metrics are reported, the counters restart.
    let distance = METRICS.iter().position(|m| *m == "distance").unwrap();
    assert!(b.metrics[distance] > 0.0);
    assert_eq!(venv.envs()[0].episode_steps(), 0);
    venv.step(&zeros).unwrap();
    assert_eq!(venv.envs()[0].episode_steps(), 1);
    assert!(!venv.buffers().truncated[0]);
}

/// One episode's observations, from its first to its last (the terminal one).
type Episode = Vec<Vec<f32>>;

/// The episodes each environment finished in `steps` zero-action steps.
fn episodes(venv: &mut VecEnv, steps: usize) -> Vec<Vec<Episode>> {
    let (n, dim) = (venv.num_envs(), venv.obs_dim());
    let row = |v: &[f32], i: usize| v[i * dim..(i + 1) * dim].to_vec();
    let first = venv.buffers().obs.clone();
    let mut current: Vec<Episode> = (0..n).map(|i| vec![row(&first, i)]).collect();
    let mut done: Vec<Vec<Episode>> = vec![Vec::new(); n];
    let next_step = venv.autoreset_mode() == AutoresetMode::NextStep;
    let mut restarting = vec![false; n];
    for _ in 0..steps {
        venv.step(&vec![0.0; n * ACTION_DIM]).unwrap();
        let b = venv.buffers();
        for i in 0..n {
            if std::mem::take(&mut restarting[i]) {
                assert_eq!(
                    (b.rewards[i], b.terminated[i], b.truncated[i]),
                    (0.0, false, false)
                );
                current[i] = vec![row(&b.obs, i)];
            } else if b.terminated[i] || b.truncated[i] {
                let last = row(&b.terminal_obs, i);
                if next_step {
                    assert_eq!(row(&b.obs, i), last, "NextStep keeps the last observation");
                    restarting[i] = true;
                }
                current[i].push(last);
                done[i].push(std::mem::take(&mut current[i]));
                current[i] = vec![row(&b.obs, i)];
            } else {
                current[i].push(row(&b.obs, i));
            }
        }
    }
    done
}

#[test]
fn next_step_autoreset_gives_the_same_episodes_one_step_later() {
    let mut config = short_episodes(0.4); // 10 control steps
    config.task.reset.joint_noise_rad = 0.05; // every episode starts elsewhere
    let mut same = VecEnv::new(config.clone(), 3, 2, 7).unwrap();
    let mut next = VecEnv::new(config, 3, 2, 7).unwrap();
    next.set_autoreset_mode(AutoresetMode::NextStep);
    let (same_episodes, next_episodes) = (episodes(&mut same, 30), episodes(&mut next, 33));
    for (i, (a, b)) in same_episodes.iter().zip(&next_episodes).enumerate() {
        assert_eq!(a.len(), 3, "env {i}: three 10-step episodes");
        assert_eq!(a, b, "env {i}: the same episodes, bit for bit");
        assert_ne!(a[0][0], a[1][0], "env {i}: the episodes start apart");
    }
    // A reset clears a pending restart: the next step is the new episode's first.
    next.step(&[0.0; 3 * ACTION_DIM]).unwrap();
    next.reset(Some(3)).unwrap();
    next.step(&[0.0; 3 * ACTION_DIM]).unwrap();
    assert!(next.envs().iter().all(|env| env.episode_steps() == 1));
}

#[test]
fn next_step_marks_the_step_that_starts_the_next_episode() {
    let zeros = vec![0.0; 2 * ACTION_DIM];
    let mut next = VecEnv::new(short_episodes(0.4), 2, 2, 0).unwrap(); // 10 control steps
    next.set_autoreset_mode(AutoresetMode::NextStep);
    let mut starts = Vec::new();
    for k in 1..=22 {
        next.step(&zeros).unwrap();
        let b = next.buffers();
        assert_eq!(
            b.started[0], b.started[1],
            "step {k}: both envs end together"
        );
        if b.started[0] {
            starts.push(k);
            // The rows are the new episode's start: no reward, its metrics.
            assert_eq!(b.rewards, [0.0; 2]);
            assert_eq!(b.metrics[..NUM_METRICS], *next.envs()[0].metrics());
            assert_eq!(next.envs()[0].episode_steps(), 0);
        }
    }
    assert_eq!(
        starts,
        [11, 22],
        "episodes of 10 steps, each then restarted"
    );
    // SameStep restarts inside the ending step: no step is a start.
    let mut same = VecEnv::new(short_episodes(0.4), 2, 2, 0).unwrap();
    for _ in 0..22 {
        same.step(&zeros).unwrap();
        assert_eq!(same.buffers().started, [false; 2]);
    }
}

#[test]
fn reset_each_reseeds_each_environment_with_its_own_seed() {
    let first_obs = |seed| {
        VecEnv::new(noisy_straight(), 1, 1, seed)
            .unwrap()
            .buffers()
            .obs
            .clone()
    };
    let mut venv = VecEnv::new(noisy_straight(), 3, 2, 0).unwrap();
    let dim = venv.obs_dim();
    venv.step(&actions(3, 0)).unwrap();
    assert!(
        venv.reset_each(&[Some(40), None]).is_err(),
        "two seeds for three envs"
    );
    assert!(
        venv.envs().iter().all(|env| env.episode_steps() == 1),
        "nothing was reset"
    );
    venv.reset_each(&[Some(40), None, Some(7)]).unwrap();
    let obs = &venv.buffers().obs;
    assert_eq!(obs[..dim], first_obs(40)[..]);
    assert_eq!(obs[2 * dim..], first_obs(7)[..]);
    // No seed: environment 1 draws its next start from its own stream (seed 1's).
    assert_ne!(obs[dim..2 * dim], first_obs(1)[..]);
    assert!(venv.envs().iter().all(|env| env.episode_steps() == 0));
    // A list of no seeds resets every environment, right after construction too.
    let mut built = VecEnv::new(noisy_straight(), 2, 1, 0).unwrap();
    let first = built.buffers().obs.clone();
    built.reset_each(&[None, None]).unwrap();
    assert_ne!(built.buffers().obs, first);
}

#[test]
fn the_first_reset_without_a_seed_keeps_the_episodes_construction_started() {
    let mut venv = VecEnv::new(noisy_straight(), 2, 1, 5).unwrap();
    let built = venv.buffers().obs.clone();
    venv.reset(None).unwrap();
    assert_eq!(
        venv.buffers().obs,
        built,
        "construction was the first reset"
    );
    venv.reset(None).unwrap();
    assert_ne!(venv.buffers().obs, built, "the second draws new starts");
    // After a step too, a reset without a seed starts new episodes.
    let mut stepped = VecEnv::new(noisy_straight(), 2, 1, 5).unwrap();
    stepped.step(&actions(2, 0)).unwrap();
    stepped.reset(None).unwrap();
    assert_ne!(stepped.buffers().obs, built);
}

#[test]
fn terminal_observation_matches_a_single_env_run() {
    // The terminal observation is what the episode's last step observed:
    // run one more env alone for the same steps and compare.
    let config = short_episodes(0.4);
    let mut batch = VecEnv::new(config.clone(), 1, 1, 5).unwrap();
    let mut alone = VecEnv::new(config, 1, 1, 5).unwrap();
    let zeros = vec![0.0; ACTION_DIM];
    for _ in 0..9 {
        batch.step(&zeros).unwrap();
        alone.step(&zeros).unwrap();
    }
    let before_end = alone.buffers().obs.clone();
    batch.step(&zeros).unwrap();
    assert_ne!(
        batch.buffers().terminal_obs,
        before_end,
        "the last step moved the robot"
    );
    let mut long = VecEnv::new(short_episodes(10.0), 1, 1, 5).unwrap();
    for _ in 0..10 {
        long.step(&zeros).unwrap();
    }
    assert_eq!(batch.buffers().terminal_obs, long.buffers().obs);
}

#[test]
fn a_physics_fault_ends_only_its_episode() {
    let config = EnvConfig::builtin(TaskKind::Straight);
    let mut faulty = VecEnv::new(config.clone(), 3, 2, 11).unwrap();
    let mut clean = VecEnv::new(config, 3, 2, 11).unwrap();
    for k in 0..5 {
        faulty.step(&actions(3, k)).unwrap();
        clean.step(&actions(3, k)).unwrap();
    }
    let sound_pose = faulty.buffers().pose[POSE_DIM..2 * POSE_DIM].to_vec();
    let sound_forces = faulty.buffers().foot_forces[NUM_LEGS..2 * NUM_LEGS].to_vec();
    assert!(sound_pose[2] > 0.05, "a standing body: {sound_pose:?}");
    faulty.corrupt_state_for_testing(1);
    faulty.step(&actions(3, 5)).unwrap();
    clean.step(&actions(3, 5)).unwrap();
    let (f, c) = (faulty.buffers(), clean.buffers());
    assert_eq!(f.physics_error, [false, true, false]);
    // Truncated, not terminated: the simulator failed, not the robot.
    assert_eq!(f.truncated, [false, true, false]);
    assert_eq!(f.terminated, [false, false, false]);
    // The faulted step reports the last sound pose and forces, not zeros.
    assert_eq!(f.pose[POSE_DIM..2 * POSE_DIM], sound_pose[..]);
    assert_eq!(f.foot_forces[NUM_LEGS..2 * NUM_LEGS], sound_forces[..]);
    let dim = faulty.obs_dim();
    for i in [0, 2] {
        assert_eq!(
            f.obs[i * dim..(i + 1) * dim],
            c.obs[i * dim..(i + 1) * dim],
            "env {i} untouched"
        );
        assert_eq!(f.rewards[i], c.rewards[i]);
    }
    let all = [
        &f.obs,
        &f.terminal_obs,
        &f.rewards,
        &f.terms,
        &f.metrics,
        &f.pose,
    ];
    assert!(
        all.iter().all(|v| v.iter().all(|x| x.is_finite())),
        "no NaN leaks into the buffers"
    );
    // The faulty environment was reset and runs on.
    faulty.step(&actions(3, 6)).unwrap();
    assert!(!faulty.buffers().physics_error[1]);
    assert_eq!(faulty.envs()[1].episode_steps(), 1);
}

#[test]
fn bad_actions_are_rejected_and_change_nothing() {
    let config = EnvConfig::builtin(TaskKind::Straight);
    let mut venv = VecEnv::new(config.clone(), 2, 1, 0).unwrap();
    let mut reference = VecEnv::new(config, 2, 1, 0).unwrap();
    let before = venv.buffers().obs.clone();
    let short = vec![0.0; 2 * ACTION_DIM - 1];
    let err = venv.step(&short).unwrap_err();
    assert!(
        err.to_string()
            .contains("expected 2 x 18 = 36 values, got 35"),
        "{err}"
    );
    let mut nan = vec![0.0; 2 * ACTION_DIM];
    nan[ACTION_DIM + 4] = f32::NAN;
    let err = venv.step(&nan).unwrap_err();
    assert!(
        err.to_string()
            .contains("action: environment 1: entry 4 is NaN"),
        "{err}"
    );
    nan[ACTION_DIM + 4] = f32::INFINITY;
    assert!(matches!(venv.step(&nan), Err(CoreError::Action(_))));
    assert_eq!(venv.buffers().obs, before);
    assert_eq!(venv.envs()[0].episode_steps(), 0);
    // The env then steps exactly as one that never saw the bad input.
    venv.step(&actions(2, 0)).unwrap();
    reference.step(&actions(2, 0)).unwrap();
    assert_eq!(venv.buffers().obs, reference.buffers().obs);
}

#[test]
fn out_of_bounds_actions_are_clipped() {
    let config = EnvConfig::builtin(TaskKind::Straight);
    let mut big = VecEnv::new(config.clone(), 1, 1, 0).unwrap();
    let mut one = VecEnv::new(config, 1, 1, 0).unwrap();
    big.step(&[5.0; ACTION_DIM]).unwrap();
    one.step(&[1.0; ACTION_DIM]).unwrap();
    assert_eq!(big.buffers().obs, one.buffers().obs);
}

#[test]
fn unknown_task_and_bad_terrain_are_config_errors() {
    assert!(TaskKind::from_name("hop")
        .unwrap_err()
        .to_string()
        .contains("unknown task \"hop\""));
    let mut config = EnvConfig::builtin(TaskKind::Stairs);
    let text = toml::to_string(&config.task)
        .unwrap()
        .replace("step_rise_m = 0.02", "step_rise_m = -0.02");
    let err = TaskConfig::from_toml_str(&text, "stairs.toml").unwrap_err();
    assert!(err.to_string().contains("terrain.step_rise_m"), "{err}");
    config.task.action_repeat = 0;
    assert!(VecEnv::new(config, 1, 1, 0).is_err());
}

#[test]
fn metrics_have_their_documented_names() {
    assert_eq!(METRICS.len(), NUM_METRICS);
    assert!(METRICS.contains(&"success") && METRICS.contains(&"distance"));
}
