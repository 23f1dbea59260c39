//! The servos' work on the paper's straight walk at finer and finer physics
//! steps: which measure of it converges as the step shrinks.
//!
//! ```text
//! cargo run --release -p env-core --example energy_convergence
//! ```
//! For each step the gait walks Table 2's 24 s straight on flat ground, and the
//! work is summed four ways, per metre walked:
//! - `|tau w|`: sum |torque x joint speed| dt over physics steps, the task's
//!   energy term (`Hexapod::mechanical_power_w`);
//! - `positive`: the same with only the power that drives the joint (tau w > 0);
//! - `net`: the signed sum, what the servos put into the robot;
//! - `per 40 ms`: over each 40 ms control period, |mean torque x angle moved|
//!   per joint: the work at the rate the policy acts, blind to motion that
//!   reverses within a period.
//!
//! The last columns split `|tau w|` by joint (coxa, femur, tibia).

use env_core::gait::GaitKind;
use env_core::{RobotConfig, Walk};

const CONTROL_PERIOD_S: f64 = 0.04;
const DURATION_S: f64 = 24.0;

#[derive(Default)]
struct Work {
    positive_j: f64,
    net_j: f64,
    per_period_j: f64,
    /// sum |tau w| dt by joint (coxa, femur, tibia); their sum is the task's energy.
    by_joint_j: [f64; 3],
}

fn walk_at(dt_s: f64) -> (Work, f64) {
    let mut config = RobotConfig::default();
    config.physics.dt_s = dt_s;
    let mut walk = Walk::on_flat_ground(&config, GaitKind::Straight).expect("a valid config");
    let steps_per_period = (CONTROL_PERIOD_S / dt_s).round() as usize;
    let periods = (DURATION_S / CONTROL_PERIOD_S).round() as usize;
    let mut work = Work::default();
    for _ in 0..periods {
        let angles_before = walk.hexapod().joint_angles();
        let mut torque_sum = [[0.0; 3]; 6];
        for _ in 0..steps_per_period {
            walk.step();
            let torques = walk.hexapod().joint_torques_nm();
            let speeds = walk.hexapod().joint_velocities();
            for leg in 0..6 {
                for joint in 0..3 {
                    let power = torques[leg][joint] * speeds[leg][joint];
                    work.positive_j += power.max(0.0) * dt_s;
                    work.net_j += power * dt_s;
                    work.by_joint_j[joint] += power.abs() * dt_s;
                    torque_sum[leg][joint] += torques[leg][joint];
                }
            }
        }
        let angles_after = walk.hexapod().joint_angles();
        for leg in 0..6 {
            for joint in 0..3 {
                let mean_torque = torque_sum[leg][joint] / steps_per_period as f64;
                let moved = angles_after[leg][joint] - angles_before[leg][joint];
                work.per_period_j += (mean_torque * moved).abs();
            }
        }
    }
    (work, walk.summary().displacement_m[0])
}

fn main() {
    println!("| physics step / ms | walked / m | abs tau w / (J/m) | positive | net | per 40 ms | coxa | femur | tibia |");
    println!("|---|---|---|---|---|---|---|---|---|");
    for dt_s in [0.02, 0.01, 0.005, 0.002, 0.001] {
        let (work, distance_m) = walk_at(dt_s);
        let per_m = |j: f64| j / distance_m;
        println!(
            "| {} | {:.3} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} |",
            dt_s * 1000.0,
            distance_m,
            per_m(work.by_joint_j.iter().sum()),
            per_m(work.positive_j),
            per_m(work.net_j),
            per_m(work.per_period_j),
            per_m(work.by_joint_j[0]),
            per_m(work.by_joint_j[1]),
            per_m(work.by_joint_j[2]),
        );
    }
}
