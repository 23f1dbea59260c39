//! How quickly a servo answers a set-point step at each physics step and rapier
//! substeps: a lifted leg's hip joint commanded `jump` rad away, the share of the
//! jump covered every 20 ms for 160 ms. rapier's (semi-implicit) integrator answers
//! sooner at a coarser step, which a policy trained at one step can lean on
//! (`task.randomization.action_latency_s`). Substeps converge the spring's answer as
//! a finer step does, but not the set-point's slew or the drive's saturation, which
//! are decided once per physics step.
//!
//! `cargo run --release -p env-core --example servo_step_response`
use env_core::gait::{AnalyticGait, GaitKind};
use env_core::physics::Hexapod;
use env_core::terrain::flat_ground;
use env_core::RobotConfig;

/// Leg 2 (0-based 1): its hip, the root joint.
const LEG: usize = 1;
const SAMPLE_S: f64 = 0.02;
const DURATION_S: f64 = 0.16;
/// Physics steps (s) and substeps: the default, its substeps, and the finer steps.
const STEPS: [(f64, usize); 6] = [
    (0.02, 1),
    (0.02, 2),
    (0.02, 4),
    (0.01, 1),
    (0.01, 2),
    (0.005, 1),
];

/// The share of `jump` the hip has turned at every `SAMPLE_S`, at physics step `dt_s`
/// with `substeps` of rapier's.
fn step_response(dt_s: f64, substeps: usize, jump: f64) -> Vec<f64> {
    let mut config = RobotConfig::default();
    config.physics.dt_s = dt_s;
    config.physics.substeps = substeps;
    let stance = AnalyticGait::new(GaitKind::Stand, &config)
        .joint_targets(0.0)
        .angles;
    let mut hexapod = Hexapod::new(&config, flat_ground(0.7), 0.0, &stance).expect("a valid robot");
    let mut command = stance;
    command[LEG][1] += 0.5; // the femur up: the foot clear of the ground
    for _ in 0..(1.0 / dt_s).round() as usize {
        hexapod.step(&command);
    }
    let start = hexapod.joint_angles()[LEG][0];
    command[LEG][0] = start + jump;
    let per_sample = (SAMPLE_S / dt_s).round() as usize;
    let samples = (DURATION_S / SAMPLE_S).round() as usize;
    (0..samples)
        .map(|_| {
            for _ in 0..per_sample {
                hexapod.step(&command);
            }
            (hexapod.joint_angles()[LEG][0] - start) / jump
        })
        .collect()
}

fn main() {
    println!("| jump / rad | physics step | share of the jump at 20, 40, ..., 160 ms |");
    println!("|---|---|---|");
    for jump in [0.03, 0.08, 0.3] {
        for (dt_s, substeps) in STEPS {
            let shares: Vec<String> = step_response(dt_s, substeps, jump)
                .iter()
                .map(|s| format!("{s:.2}"))
                .collect();
            println!(
                "| {jump} | {} ms x {substeps} | {} |",
                dt_s * 1000.0,
                shares.join(", ")
            );
        }
    }
}
