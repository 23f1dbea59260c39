//! Criterion benches of saved states (`env/snapshot.rs`) beside the steps they
//! are weighed against, in one run: one physics step of the walking robot, one
//! control step of the env (`action_repeat` physics steps), a snapshot, a
//! restore. Prints each shipped task's bytes per state first.
//!
//! `cargo bench -p env-core --bench snapshot`

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, BatchSize, Criterion};
use env_core::env::{Env, EnvConfig, StepRecord};
use env_core::gait::GaitKind;
use env_core::task::task_names;
use env_core::{RobotConfig, Walk};

/// An env of `task` 100 control steps (4 s) into its episode under the gait.
fn env_mid_episode(task: &str) -> Env {
    let mut env = Env::new(EnvConfig::from_task(task).expect("a shipped task"), 0).expect("valid");
    let mut record = StepRecord::new(env.obs_layout().dim());
    let zero = vec![0.0; env.action_dim()];
    for _ in 0..100 {
        env.step(&zero, record.buffers()).expect("a valid action");
    }
    env
}

fn snapshot(c: &mut Criterion) {
    for task in task_names() {
        let bytes = env_mid_episode(task).snapshot().len();
        eprintln!("state bytes, {task}: {bytes}");
    }
    let mut group = c.benchmark_group("snapshot");
    let mut walk =
        Walk::on_flat_ground(&RobotConfig::default(), GaitKind::Straight).expect("valid");
    walk.run_for(2.0);
    group.bench_function("physics_step_straight", |b| b.iter(|| walk.step()));
    for task in ["straight", "stairs"] {
        let mut env = env_mid_episode(task);
        let state = env.snapshot();
        let zero = vec![0.0; env.action_dim()];
        let mut record = StepRecord::new(env.obs_layout().dim());
        group.bench_function(format!("control_step_{task}"), |b| {
            b.iter_batched(
                || env.clone(),
                |mut e| e.step(&zero, record.buffers()).map(|o| o.reward),
                BatchSize::SmallInput,
            )
        });
        group.bench_function(format!("snapshot_{task}"), |b| {
            b.iter(|| black_box(env.snapshot()))
        });
        group.bench_function(format!("restore_{task}"), |b| {
            b.iter(|| env.restore(black_box(&state)).map(|k| k.reset_pending))
        });
    }
    group.finish();
}

criterion_group!(benches, snapshot);
criterion_main!(benches);
