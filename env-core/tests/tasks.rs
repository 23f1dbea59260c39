//! The tasks with the analytic gait (zero residual): Table 2 reproduced
//! through the environment, phase by phase.

use env_core::env::{
    Env, EnvConfig, StepBuffers, StepOutcome, ACTION_DIM, NUM_METRICS, NUM_TERMS, POSE_DIM,
};
use env_core::task::{TaskKind, METRICS};

const DEG: f64 = std::f64::consts::PI / 180.0;

/// Per-step record of a zero-action episode.
struct Record {
    metrics: Vec<[f32; NUM_METRICS]>,
    poses: Vec<[f32; POSE_DIM]>,
    outcomes: Vec<StepOutcome>,
}

fn run_zero_action(config: EnvConfig) -> Record {
    let mut env = Env::new(config, 0).unwrap();
    let dim = env.obs_layout().dim();
    let (mut obs, mut terms) = (vec![0.0; dim], [0.0; NUM_TERMS]);
    let (mut metrics, mut pose) = ([0.0; NUM_METRICS], [0.0; POSE_DIM]);
    let mut record = Record {
        metrics: vec![],
        poses: vec![],
        outcomes: vec![],
    };
    loop {
        let out = StepBuffers {
            obs: &mut obs,
            terms: &mut terms,
            metrics: &mut metrics,
            pose: &mut pose,
            foot_forces: &mut [0.0; 6],
        };
        let outcome = env.step(&[0.0; ACTION_DIM], out).unwrap();
        record.metrics.push(metrics);
        record.poses.push(pose);
        record.outcomes.push(outcome);
        if outcome.terminated || outcome.truncated {
            return record;
        }
    }
}

fn metric(name: &str) -> usize {
    METRICS.iter().position(|m| *m == name).unwrap()
}

/// The step at simulated time `t` s (25 Hz control).
fn at(record: &Record, t: f64) -> usize {
    ((t * 25.0).round() as usize - 1).min(record.outcomes.len() - 1)
}

#[test]
fn course_covers_the_three_phases_of_table_2() {
    let r = run_zero_action(EnvConfig::builtin(TaskKind::Course));
    let last = r.outcomes.last().unwrap();
    assert!(
        last.truncated && !last.terminated,
        "ran the 80 s without falling: {last:?}"
    );
    let end_of_straight = r.poses[at(&r, 24.0)];
    let end_of_turn = r.poses[at(&r, 36.0)];
    let end = r.poses[at(&r, 80.0)];
    let m = r.metrics[at(&r, 80.0)];
    eprintln!("course: after 24 s {end_of_straight:?}, after 36 s {end_of_turn:?}, end {end:?}, metrics {m:?}");
    // Phase 1: about 1200 mm straight (the gait's kinematics give 1140 mm).
    assert!(
        (1.08..=1.32).contains(&(end_of_straight[0] as f64)),
        "x after 24 s: {}",
        end_of_straight[0]
    );
    assert!(end_of_straight[1].abs() < 0.06);
    // Phase 2: +90 degrees of yaw.
    let yaw = r.metrics[at(&r, 36.0)][metric("yaw")] as f64;
    assert!(
        (yaw / DEG - 90.0).abs() <= 10.0,
        "yaw after the turn: {:.1} deg",
        yaw / DEG
    );
    // Phase 3: the top of the stepped section (8 x 20 mm).
    assert!(
        (m[metric("height_gained")] - 0.16).abs() < 1e-3,
        "height gained {}",
        m[metric("height_gained")]
    );
    assert_eq!(m[metric("success")], 1.0);
    assert_eq!(m[metric("phase")], 2.0);
}

#[test]
fn stairs_with_20_mm_rises_are_climbed_without_falling() {
    let config = EnvConfig::builtin(TaskKind::Stairs);
    let r = run_zero_action(config);
    let last = r.outcomes.last().unwrap();
    let m = r.metrics.last().unwrap();
    eprintln!(
        "stairs: end pose {:?}, metrics {m:?}",
        r.poses.last().unwrap()
    );
    assert!(last.truncated && !last.terminated, "{last:?}");
    assert!(
        (m[metric("height_gained")] - 0.16).abs() < 1e-3,
        "climbed all 8 steps: {m:?}"
    );
    assert_eq!(m[metric("success")], 1.0);
}

#[test]
fn straight_task_reproduces_the_walk() {
    let r = run_zero_action(EnvConfig::builtin(TaskKind::Straight));
    let m = r.metrics.last().unwrap();
    let x = r.poses.last().unwrap()[0];
    assert!((1.08..=1.32).contains(&(x as f64)), "x {x}");
    assert_eq!(m[metric("success")], 1.0);
    assert_eq!(r.outcomes.len(), 600, "24 s at 25 Hz");
}

#[test]
fn turn_task_turns_90_degrees_left() {
    let r = run_zero_action(EnvConfig::builtin(TaskKind::Turn));
    let m = r.metrics.last().unwrap();
    let yaw = m[metric("yaw")] as f64 / DEG;
    assert!((yaw - 90.0).abs() <= 10.0, "yaw {yaw:.1}");
    assert!(m[metric("deviation")] < 0.06);
    assert_eq!(m[metric("success")], 1.0);
}
