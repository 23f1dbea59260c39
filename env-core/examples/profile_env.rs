//! Steps one environment of a task with zero actions, for profilers.
//!
//! `cargo run --release -p env-core --example profile_env -- straight 500`
use env_core::env::{Env, EnvConfig, StepRecord, ACTION_DIM};
use env_core::task::TaskKind;

fn main() {
    let mut args = std::env::args().skip(1);
    let task = args.next().unwrap_or_else(|| "straight".into());
    let steps: usize = args
        .next()
        .map_or(500, |s| s.parse().expect("a step count"));
    let kind = TaskKind::from_name(&task).unwrap_or_else(|e| panic!("{e}"));
    let mut env = Env::new(EnvConfig::builtin(kind), 0).expect("a valid config");
    let mut step = StepRecord::new(env.obs_layout().dim());
    for _ in 0..steps {
        env.step(&[0.0; ACTION_DIM], step.buffers())
            .expect("valid actions");
    }
    println!("after {steps} steps: pose {:?}", step.pose);
}
