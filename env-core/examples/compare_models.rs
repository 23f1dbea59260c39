//! Side-by-side comparison of physics step sizes on the paper's walks:
//! what each reproduces (Table 2) and what it costs, as a markdown table.
//!
//! ```text
//! cargo run --release -p env-core --example compare_models -- [--repeats 5]
//! ```
//! Each variant walks 24 s straight, turns 12 s and stands 10 s; the timing is
//! the median over `--repeats` runs of the straight walk, variants interleaved
//! so that a noisy machine slows them alike.

use std::time::Instant;

use env_core::gait::GaitKind;
use env_core::{RobotConfig, Walk};

struct Variant {
    name: &'static str,
    dt_s: f64,
    substeps: usize,
}

const VARIANTS: [Variant; 4] = [
    Variant {
        name: "20 ms x 1 (default)",
        dt_s: 0.02,
        substeps: 1,
    },
    Variant {
        name: "20 ms x 2",
        dt_s: 0.02,
        substeps: 2,
    },
    Variant {
        name: "10 ms x 1",
        dt_s: 0.01,
        substeps: 1,
    },
    Variant {
        name: "10 ms x 4",
        dt_s: 0.01,
        substeps: 4,
    },
];

fn config_of(variant: &Variant) -> RobotConfig {
    let mut config = RobotConfig::default();
    config.physics.dt_s = variant.dt_s;
    config.physics.substeps = variant.substeps;
    config
}

fn run(config: &RobotConfig, kind: GaitKind) -> (Walk, f64) {
    let mut walk = Walk::on_flat_ground(config, kind).expect("a valid config");
    let start = Instant::now();
    walk.run_for(kind.paper_duration_s());
    (walk, start.elapsed().as_secs_f64())
}

fn median(mut xs: Vec<f64>) -> f64 {
    xs.sort_by(f64::total_cmp);
    xs[xs.len() / 2]
}

fn main() {
    let repeats: usize = match std::env::args().skip_while(|a| a != "--repeats").nth(1) {
        Some(v) => v.parse().expect("--repeats takes a count"),
        None => 5,
    };
    let mut seconds = vec![Vec::new(); VARIANTS.len()];
    for _ in 0..repeats {
        for (i, variant) in VARIANTS.iter().enumerate() {
            seconds[i].push(run(&config_of(variant), GaitKind::Straight).1);
        }
    }
    let deg = 180.0 / std::f64::consts::PI;
    println!("| physics step x substeps | straight x / mm | drift y / mm | max abs roll, pitch / deg | turn yaw / deg | turn centre moved / mm | stand sag / mm | step / us | real-time factor |");
    println!("|---|---|---|---|---|---|---|---|---|");
    for (i, variant) in VARIANTS.iter().enumerate() {
        let config = config_of(variant);
        let straight = run(&config, GaitKind::Straight).0.summary();
        let turn = run(&config, GaitKind::Turn).0.summary();
        let stand = run(&config, GaitKind::Stand).0;
        let sag = stand.start().position_m[2] - stand.hexapod().body_state().position_m[2];
        let wall = median(seconds[i].clone());
        let steps = 24.0 / variant.dt_s;
        let attitude = |r: [f64; 2]| r[0].abs().max(r[1].abs()) * deg;
        println!(
            "| {} | {:.1} | {:.1} | {:.2}, {:.2} | {:.1} | {:.1} | {:.1} | {:.0} | {:.0} |",
            variant.name,
            straight.displacement_m[0] * 1e3,
            straight.displacement_m[1] * 1e3,
            attitude(straight.roll_range_rad),
            attitude(straight.pitch_range_rad),
            turn.yaw_change_rad * deg,
            turn.displacement_m[0].hypot(turn.displacement_m[1]) * 1e3,
            sag * 1e3,
            wall / steps * 1e6,
            24.0 / wall,
        );
    }
}
