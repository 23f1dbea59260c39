//! `task.randomization.physics_dt_s`: the physics step drawn per episode. An
//! episode at a drawn step is, bit for bit, the episode of a config built at
//! that step (at the same control period); a saved state carries its step;
//! steps that do not divide the control period are refused by name.

use env_core::env::{Env, EnvConfig, StepRecord};
use env_core::CoreError;

const STEPS: [f64; 3] = [0.005, 0.01, 0.02];

/// `task`'s shipped config drawing its physics step from [`STEPS`].
fn drawing(task: &str) -> EnvConfig {
    let mut config = EnvConfig::from_task(task).unwrap();
    config.task.randomization.physics_dt_s = STEPS.to_vec();
    config
}

/// `task`'s shipped config at the fixed physics step `dt_s`, same control period.
fn fixed_at(task: &str, dt_s: f64) -> EnvConfig {
    let mut config = EnvConfig::from_task(task).unwrap();
    let period_s = config.control_dt_s();
    config.robot.physics.dt_s = dt_s;
    config.task.action_repeat = (period_s / dt_s).round() as usize;
    config
}

/// The observations and rewards of `n` steps under a fixed, non-zero action, as bits.
fn trajectory(env: &mut Env, n: usize) -> Vec<u32> {
    let mut record = StepRecord::new(env.obs_layout().dim());
    let action = vec![0.2; env.action_dim()];
    let mut bits = Vec::new();
    for _ in 0..n {
        let outcome = env.step(&action, record.buffers()).unwrap();
        bits.extend(record.obs.iter().map(|v| v.to_bits()));
        bits.push(outcome.reward.to_bits());
    }
    bits
}

#[test]
fn an_episode_at_a_drawn_step_is_the_episode_configured_at_that_step() {
    // straight_random draws friction, mass, motors, a command and pushes
    // first: the step's draw comes after them all, so the rest of the episode
    // is drawn as at a fixed step.
    let task = "straight_random";
    let mut seen = Vec::new();
    for seed in 0..12 {
        let mut env = Env::new(drawing(task), seed).unwrap();
        let dt_s = env.physics_dt_s();
        assert!(STEPS.contains(&dt_s), "seed {seed}: drew {dt_s}");
        let mut reference = Env::new(fixed_at(task, dt_s), seed).unwrap();
        assert_eq!(
            trajectory(&mut env, 40),
            trajectory(&mut reference, 40),
            "seed {seed} at {dt_s} s"
        );
        seen.push(dt_s);
    }
    for dt_s in STEPS {
        assert!(
            seen.contains(&dt_s),
            "{dt_s} s never drawn in 12 seeds: {seen:?}"
        );
    }
    // The control period stays, so the episode's length in steps does too.
    let env = Env::new(drawing(task), 0).unwrap();
    let shipped = EnvConfig::from_task(task).unwrap();
    assert_eq!(
        env.config().max_episode_steps(),
        shipped.max_episode_steps()
    );
}

#[test]
fn without_choices_nothing_is_drawn() {
    // The shipped tasks draw nothing: every episode at the robot's step, and
    // the generator's stream as before (a test that trajectories of the shipped
    // configs are unchanged is the walking reproduction itself).
    let config = EnvConfig::from_task("course_random").unwrap();
    assert!(config.task.randomization.physics_dt_s.is_empty());
    let mut env = Env::new(config.clone(), 0).unwrap();
    let mut obs = vec![0.0; env.obs_layout().dim()];
    for seed in 0..4 {
        env.reset(Some(seed), &mut obs);
        assert_eq!(env.physics_dt_s(), config.robot.physics.dt_s);
    }
}

#[test]
fn a_saved_state_carries_its_drawn_step() {
    let task = "straight_random";
    let config = drawing(task);
    let seeds: Vec<(u64, f64)> = (0..12)
        .map(|seed| (seed, Env::new(config.clone(), seed).unwrap().physics_dt_s()))
        .collect();
    let (fine_seed, _) = *seeds.iter().find(|&&(_, dt)| dt == 0.005).unwrap();
    let (coarse_seed, _) = *seeds.iter().find(|&&(_, dt)| dt == 0.02).unwrap();
    let mut env = Env::new(config.clone(), fine_seed).unwrap();
    trajectory(&mut env, 10);
    let state = env.snapshot();
    let first = trajectory(&mut env, 20);
    let mut other = Env::new(config, coarse_seed).unwrap();
    other.restore(&state).unwrap();
    assert_eq!(other.physics_dt_s(), 0.005);
    assert_eq!(trajectory(&mut other, 20), first);
}

#[test]
fn a_step_that_does_not_divide_the_control_period_is_refused_by_name() {
    for (steps, expected) in [
        (vec![0.003], "does not divide the control period 0.04 s"),
        (vec![0.01, 0.03], "must be in [0.0001, 0.02] (got 0.03)"),
        (vec![f64::NAN], "must be in [0.0001, 0.02] (got NaN)"),
    ] {
        let mut config = EnvConfig::from_task("straight").unwrap();
        config.task.randomization.physics_dt_s = steps.clone();
        let Err(error @ CoreError::Config { .. }) = Env::new(config, 0) else {
            panic!("{steps:?} accepted");
        };
        let message = error.to_string();
        assert!(
            message.contains("randomization.physics_dt_s") && message.contains(expected),
            "{steps:?}: {message}"
        );
    }
}
