//! The paper's walking figures (Table 2), reproduced by the analytic gait on
//! flat ground in the rapier model. Each test runs the whole phase.

use env_core::gait::GaitKind;
use env_core::{RobotConfig, Walk};

const DEG: f64 = std::f64::consts::PI / 180.0;

fn walk(kind: GaitKind) -> Walk {
    let config = RobotConfig::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../configs/robot.toml"
    ))
    .expect("shipped config is valid");
    Walk::on_flat_ground(&config, kind).expect("a valid config")
}

fn max_abs(range: [f64; 2]) -> f64 {
    range[0].abs().max(range[1].abs())
}

/// Table 2 phase 1: 1200 mm in 24 s (the gait's kinematics give 12 x 95 = 1140 mm).
#[test]
fn straight_gait_walks_the_paper_distance_in_24_s() {
    let mut w = walk(GaitKind::Straight);
    w.run_for(24.0);
    let s = w.summary();
    let [dx, dy, _] = s.displacement_m.map(|v| v * 1e3);
    eprintln!("straight 24 s: {s:?}");
    assert!((1080.0..=1320.0).contains(&dx), "forward {dx:.1} mm");
    assert!(dy.abs() < 60.0, "lateral drift {dy:.1} mm");
    let widest = s.max_lateral_m * 1e3;
    assert!(widest < 60.0, "lateral drift reached {widest:.1} mm");
    assert!(
        max_abs(s.roll_range_rad) < 4.0 * DEG,
        "roll {:?}",
        s.roll_range_rad
    );
    assert!(
        max_abs(s.pitch_range_rad) < 4.0 * DEG,
        "pitch {:?}",
        s.pitch_range_rad
    );
}

/// Table 2 phase 2: an in-place 90 degree left turn in 12 s.
#[test]
fn turning_gait_turns_left_90_degrees_in_12_s() {
    let mut w = walk(GaitKind::Turn);
    w.run_for(12.0);
    let s = w.summary();
    eprintln!("turn 12 s: {s:?}");
    let yaw = s.yaw_change_rad / DEG;
    assert!((80.0..=100.0).contains(&yaw), "yaw {yaw:.1} deg");
    let farthest = s.max_offset_m * 1e3;
    assert!(
        farthest < 60.0,
        "body centre moved up to {farthest:.1} mm away"
    );
}

/// The nominal stance holds still: no sag beyond 2 mm, no jitter.
#[test]
fn nominal_stance_stands_still_for_10_s() {
    let mut w = walk(GaitKind::Stand);
    let z_built = w.start().position_m[2];
    w.run_for(1.0);
    let mut z_min = f64::INFINITY;
    let mut z_max = f64::NEG_INFINITY;
    let mut fastest = 0.0_f64;
    let steps = (9.0 / w.hexapod().dt_s()).round() as usize;
    for _ in 0..steps {
        w.step();
        let s = w.hexapod().body_state();
        z_min = z_min.min(s.position_m[2]);
        z_max = z_max.max(s.position_m[2]);
        let [vx, vy, vz] = s.linvel_m_s;
        fastest = fastest.max((vx * vx + vy * vy + vz * vz).sqrt());
    }
    eprintln!(
        "stand: built at {:.2} mm, settled {:.2}..{:.2} mm, fastest {:.4} mm/s",
        z_built * 1e3,
        z_min * 1e3,
        z_max * 1e3,
        fastest * 1e3
    );
    assert!(
        (z_built - z_min) * 1e3 < 2.0,
        "sagged {:.2} mm",
        (z_built - z_min) * 1e3
    );
    assert!(
        (z_max - z_min) * 1e3 < 2.0,
        "height drifted {:.2} mm",
        (z_max - z_min) * 1e3
    );
    assert!(fastest * 1e3 < 1.0, "body speed {:.3} mm/s", fastest * 1e3);
}

/// The simulation is deterministic: two identical walks agree bit for bit.
#[test]
fn identical_walks_are_bitwise_equal() {
    let mut a = walk(GaitKind::Straight);
    let mut b = walk(GaitKind::Straight);
    a.run_for(3.0);
    b.run_for(3.0);
    assert_eq!(a.hexapod().body_state(), b.hexapod().body_state());
    assert_eq!(a.hexapod().joint_angles(), b.hexapod().joint_angles());
}
