//! Criterion benches of the physics: one step of a walking robot, and the
//! paper's whole 24 s straight walk (its real-time factor = 24 s / time).
//!
//! `cargo bench -p env-core --bench physics`

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion};
use env_core::gait::GaitKind;
use env_core::{RobotConfig, Walk};

fn config() -> RobotConfig {
    RobotConfig::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../configs/robot.toml"
    ))
    .expect("configs/robot.toml is valid")
}

/// One physics step of the straight gait, measured mid-walk (feet loaded, some in swing).
fn physics_step(c: &mut Criterion) {
    let config = config();
    let mut walk = Walk::on_flat_ground(&config, GaitKind::Straight).expect("a valid config");
    walk.run_for(2.0);
    c.bench_function("physics_step_straight", |b| b.iter(|| walk.step()));
}

/// The whole Table 2 phase 1: 24 s of straight walking, robot built included.
fn straight_walk_24s(c: &mut Criterion) {
    let config = config();
    let mut group = c.benchmark_group("walk");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(20));
    group.bench_function("straight_24s", |b| {
        b.iter(|| {
            let mut walk =
                Walk::on_flat_ground(&config, GaitKind::Straight).expect("a valid config");
            walk.run_for(24.0);
            black_box(walk.summary())
        })
    });
    group.finish();
}

criterion_group!(benches, physics_step, straight_walk_24s);
criterion_main!(benches);
