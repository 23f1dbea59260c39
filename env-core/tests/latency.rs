//! `task.randomization.action_latency_s`: a servo latency drawn per episode.
//! At a latency of the whole control period each action reaches the servos one
//! control step late, so the body moves as it would under the same actions
//! shifted by one step; nothing is drawn without a latency; a latency longer
//! than the control period, or a range upside down, is refused by name.

use env_core::env::{Env, EnvConfig, StepRecord};
use env_core::CoreError;

/// The stairs' shipped config with the latency range `range`, s.
fn with_latency(range: [f64; 2]) -> EnvConfig {
    let mut config = EnvConfig::from_task("stairs").unwrap();
    config.task.randomization.action_latency_s = range;
    config
}

/// A deterministic, varied action for control step `k` (18 joint residuals).
fn action(k: usize) -> Vec<f32> {
    (0..18)
        .map(|i| (((i * 37 + k * 101) % 200) as f32 / 100.0 - 1.0) * 0.8)
        .collect()
}

/// The body's pose after each of `actions`, as bits.
fn poses(config: EnvConfig, actions: &[Vec<f32>]) -> Vec<[u32; 6]> {
    let mut env = Env::new(config, 3).unwrap();
    let mut record = StepRecord::new(env.obs_layout().dim());
    actions
        .iter()
        .map(|a| {
            let outcome = env.step(a, record.buffers()).unwrap();
            assert!(!outcome.terminated && !outcome.truncated, "{outcome:?}");
            record.pose.map(f32::to_bits)
        })
        .collect()
}

#[test]
fn a_latency_of_one_control_period_moves_the_body_one_step_late() {
    let period_s = EnvConfig::from_task("stairs").unwrap().control_dt_s();
    let actions: Vec<Vec<f32>> = (0..40).map(action).collect();
    let late = poses(with_latency([period_s, period_s]), &actions);
    // The same actions one step later, the first step the zero action (a reset's
    // previous action).
    let shifted: Vec<Vec<f32>> = std::iter::once(vec![0.0; 18])
        .chain(actions[..actions.len() - 1].iter().cloned())
        .collect();
    let on_time = poses(with_latency([0.0, 0.0]), &shifted);
    assert_eq!(late, on_time);
    // And the latency changes the walk: without it, the same actions go elsewhere.
    assert_ne!(late, poses(with_latency([0.0, 0.0]), &actions));
}

#[test]
fn a_latency_of_one_physics_step_lies_between_none_and_a_whole_period() {
    let config = EnvConfig::from_task("stairs").unwrap();
    let (dt_s, period_s) = (config.robot.physics.dt_s, config.control_dt_s());
    assert!(period_s > 1.5 * dt_s, "two physics steps a control step");
    let actions: Vec<Vec<f32>> = (0..40).map(action).collect();
    let runs = [0.0, dt_s, period_s].map(|l| poses(with_latency([l, l]), &actions));
    assert_ne!(runs[1], runs[0]);
    assert_ne!(runs[1], runs[2]);
}

#[test]
fn without_a_latency_nothing_is_drawn() {
    // [0, 0] is the default: the episodes are those of the config without the key,
    // and the same random stream (the next episode's draws) follows.
    let actions: Vec<Vec<f32>> = (0..30).map(action).collect();
    let default = EnvConfig::from_task("stairs").unwrap();
    assert_eq!(default.task.randomization.action_latency_s, [0.0, 0.0]);
    let mut env = Env::new(default.clone(), 5).unwrap();
    let mut other = Env::new(with_latency([0.0, 0.0]), 5).unwrap();
    let mut obs = vec![0.0; env.obs_layout().dim()];
    let mut other_obs = obs.clone();
    for _ in 0..3 {
        env.reset(None, &mut obs);
        other.reset(None, &mut other_obs);
        assert_eq!(obs, other_obs);
    }
    assert_eq!(
        poses(default, &actions),
        poses(with_latency([0.0, 0.0]), &actions)
    );
}

#[test]
fn a_latency_past_the_control_period_or_upside_down_is_refused_by_name() {
    for (range, says) in [
        ([0.0, 0.05], "longer than the control period"),
        ([0.02, 0.01], "must be in"),
        ([-0.01, 0.0], "must be in"),
    ] {
        let error = with_latency(range).validate().unwrap_err();
        let text = error.to_string();
        assert!(matches!(error, CoreError::Config { .. }), "{text}");
        assert!(text.contains("randomization.action_latency_s"), "{text}");
        assert!(text.contains(says), "{range:?}: {text}");
    }
}
