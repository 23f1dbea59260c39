//! Steps one environment of a task, for profilers: zero actions, or Gaussian
//! ones of a given standard deviation (as a PPO policy's exploration).
//!
//! `cargo run --release -p env-core --example profile_env -- straight 500 [action_std]`
use env_core::env::{Env, EnvConfig, StepRecord, ACTION_DIM};
use env_core::task::TaskKind;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

fn main() {
    let mut args = std::env::args().skip(1);
    let task = args.next().unwrap_or_else(|| "straight".into());
    let steps: usize = args
        .next()
        .map_or(500, |s| s.parse().expect("a step count"));
    let action_std: f32 = args
        .next()
        .map_or(0.0, |s| s.parse().expect("an action std"));
    let kind = TaskKind::from_name(&task).unwrap_or_else(|e| panic!("{e}"));
    let mut env = Env::new(EnvConfig::builtin(kind), 0).expect("a valid config");
    let mut step = StepRecord::new(env.obs_layout().dim());
    let noise = Normal::new(0.0, action_std).expect("a finite, non-negative std");
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let mut resets = 0;
    for _ in 0..steps {
        let action: [f32; ACTION_DIM] = std::array::from_fn(|_| noise.sample(&mut rng));
        let outcome = env.step(&action, step.buffers()).expect("valid actions");
        resets += usize::from(outcome.terminated || outcome.truncated);
    }
    println!(
        "after {steps} steps ({resets} episode ends): pose {:?}",
        step.pose
    );
}
