//! Steps one environment of a task with zero actions, for profilers.
//!
//! `cargo run --release -p env-core --example profile_env -- straight 500`
use env_core::env::{Env, EnvConfig, StepBuffers, ACTION_DIM, NUM_METRICS, NUM_TERMS, POSE_DIM};
use env_core::task::TaskKind;

fn main() {
    let mut args = std::env::args().skip(1);
    let task = args.next().unwrap_or_else(|| "straight".into());
    let steps: usize = args
        .next()
        .map_or(500, |s| s.parse().expect("a step count"));
    let kind = TaskKind::from_name(&task).unwrap_or_else(|e| panic!("{e}"));
    let mut env = Env::new(EnvConfig::builtin(kind), 0).expect("a valid config");
    let mut obs = vec![0.0; env.obs_layout().dim()];
    let (mut terms, mut metrics) = ([0.0; NUM_TERMS], [0.0; NUM_METRICS]);
    let (mut pose, mut forces) = ([0.0; POSE_DIM], [0.0; 6]);
    for _ in 0..steps {
        let out = StepBuffers {
            obs: &mut obs,
            terms: &mut terms,
            metrics: &mut metrics,
            pose: &mut pose,
            foot_forces: &mut forces,
        };
        env.step(&[0.0; ACTION_DIM], out).expect("valid actions");
    }
    println!("after {steps} steps: pose {pose:?}");
}
