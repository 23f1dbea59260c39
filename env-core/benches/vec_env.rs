//! Criterion benches of the vector env: batch steps for N in {1, 16, 64, 256}
//! environments on 1 and 2 threads, and the cost of one reset.
//!
//! `cargo bench -p env-core --bench vec_env`
//!
//! Throughput is reported per environment step (criterion's "elements"): the
//! real-time factor is env-steps/s x the control period (0.04 s).

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use env_core::env::{Env, EnvConfig, ACTION_DIM};
use env_core::task::TaskKind;
use env_core::vec_env::VecEnv;

/// Batch steps of the straight task with zero actions (the analytic gait),
/// measured mid-episode.
fn batch_step(c: &mut Criterion) {
    let mut group = c.benchmark_group("vec_step");
    group
        .sample_size(20)
        .measurement_time(Duration::from_secs(6));
    for threads in [1, 2] {
        for num_envs in [1, 16, 64, 256] {
            let config = EnvConfig::builtin(TaskKind::Straight);
            let mut venv = VecEnv::new(config, num_envs, threads, 0).expect("valid config");
            let actions = vec![0.0_f32; num_envs * ACTION_DIM];
            for _ in 0..25 {
                venv.step(&actions).expect("valid actions");
            }
            group.throughput(Throughput::Elements(num_envs as u64));
            let id = BenchmarkId::new(format!("{threads}_threads"), num_envs);
            group.bench_function(id, |b| b.iter(|| venv.step(black_box(&actions)).unwrap()));
        }
    }
    group.finish();
}

/// One environment reset: a clone of the prepared template, plus the first observation.
fn reset(c: &mut Criterion) {
    let mut env = Env::new(EnvConfig::builtin(TaskKind::Stairs), 0).expect("valid config");
    let mut obs = vec![0.0; env.obs_layout().dim()];
    c.bench_function("env_reset", |b| {
        b.iter(|| env.reset(None, black_box(&mut obs)))
    });
}

criterion_group!(benches, batch_step, reset);
criterion_main!(benches);
