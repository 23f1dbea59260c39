//! Criterion benches of the software renderer: one 640 x 480 frame (the
//! default camera) of the standing robot on flat ground and on the stairs, on
//! the calling thread; and the smaller frames of a typical video.
//!
//! `cargo bench -p env-core --bench render`
//!
//! The budget is 15 ms per 640 x 480 frame on one core.

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use env_core::env::{Env, EnvConfig};
use env_core::render::{CameraConfig, Renderer};
use env_core::task::TaskKind;

fn frame(c: &mut Criterion) {
    let mut group = c.benchmark_group("render");
    group
        .sample_size(50)
        .measurement_time(Duration::from_secs(5));
    let sizes = [(640, 480), (480, 480), (320, 240)];
    for task in [TaskKind::Straight, TaskKind::Stairs] {
        let config = EnvConfig::builtin(task);
        let env = Env::new(config.clone(), 0).expect("valid config");
        for (width_px, height_px) in sizes {
            if task == TaskKind::Stairs && width_px != 640 {
                continue;
            }
            let camera = CameraConfig {
                width_px,
                height_px,
                ..CameraConfig::default()
            };
            let mut renderer = Renderer::new(camera, &config.robot).expect("valid camera");
            let mut out = vec![0; renderer.frame_len()];
            let id = BenchmarkId::new(task.name(), format!("{width_px}x{height_px}"));
            group.bench_function(id, |b| {
                b.iter(|| {
                    renderer
                        .render_into(env.hexapod(), env.terrain(), black_box(&mut out))
                        .unwrap()
                })
            });
        }
    }
    group.finish();
}

criterion_group!(benches, frame);
criterion_main!(benches);
