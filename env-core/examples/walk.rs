//! Walks the paper's analytic gait on flat ground and prints the body pose.
//!
//! ```text
//! cargo run --release -p env-core --example walk -- --gait straight --seconds 24
//! cargo run --release -p env-core --example walk -- --gait turn --seconds 12
//! ```
//! Options: `--gait straight|turn|stand` (default straight), `--seconds S`
//! (default: the paper's duration, 24 s or 12 s), `--config PATH`
//! (default `configs/robot.toml`).

use std::process::ExitCode;

use env_core::gait::GaitKind;
use env_core::{RobotConfig, Walk};

struct Args {
    gait: GaitKind,
    seconds: Option<f64>,
    config: String,
}

fn parse_args() -> Result<Args, String> {
    let mut args = Args {
        gait: GaitKind::Straight,
        seconds: None,
        config: concat!(env!("CARGO_MANIFEST_DIR"), "/../configs/robot.toml").to_owned(),
    };
    let mut it = std::env::args().skip(1);
    while let Some(flag) = it.next() {
        let mut value = || it.next().ok_or(format!("{flag} needs a value"));
        match flag.as_str() {
            "--gait" => args.gait = value()?.parse()?,
            "--seconds" => {
                let v = value()?;
                let s: f64 = v
                    .parse()
                    .map_err(|_| format!("--seconds: not a number: {v}"))?;
                if !(s.is_finite() && s > 0.0) {
                    return Err(format!("--seconds: must be > 0 (got {v})"));
                }
                args.seconds = Some(s);
            }
            "--config" => args.config = value()?,
            other => {
                return Err(format!(
                    "unknown option {other} (try --gait, --seconds, --config)"
                ))
            }
        }
    }
    Ok(args)
}

fn main() -> ExitCode {
    let args = match parse_args() {
        Ok(a) => a,
        Err(e) => {
            eprintln!("walk: {e}");
            return ExitCode::from(2);
        }
    };
    let config = match RobotConfig::load(&args.config) {
        Ok(c) => c,
        Err(e) => {
            eprintln!("walk: {e}");
            return ExitCode::from(2);
        }
    };
    let seconds = args.seconds.unwrap_or(args.gait.paper_duration_s());
    let mut walk = Walk::on_flat_ground(&config, args.gait).expect("a valid config");
    let d = 180.0 / std::f64::consts::PI;
    println!("    t/s     x/mm     y/mm     z/mm  roll/deg pitch/deg  yaw/deg");
    let steps_per_second = (1.0 / config.physics.dt_s).round() as usize;
    let total = (seconds * steps_per_second as f64).round() as usize;
    let start = std::time::Instant::now();
    let servo = &config.servo;
    let (mut fastest, mut saturated) = (0.0_f64, 0usize);
    for k in 1..=total {
        walk.step();
        let hexapod = walk.hexapod();
        let speeds = hexapod.joint_velocities();
        fastest = speeds.iter().flatten().fold(fastest, |f, w| f.max(w.abs()));
        saturated += hexapod.saturated_servos();
        if k % steps_per_second == 0 || k == total {
            let s = walk.hexapod().body_state();
            let [x, y, z] = s.position_m.map(|v| v * 1e3);
            let [r, p, w] = s.rpy_rad.map(|v| v * d);
            println!(
                "{:7.2} {x:8.1} {y:8.1} {z:8.1} {r:9.2} {p:9.2} {w:8.2}",
                walk.hexapod().time_s()
            );
        }
    }
    let wall = start.elapsed().as_secs_f64();
    let summary = walk.summary();
    println!(
        "final: displacement x {:.1} mm, y {:.1} mm; yaw {:.1} deg; roll {:.2}..{:.2} deg; pitch {:.2}..{:.2} deg (after 1 s); real-time factor {:.0}",
        summary.displacement_m[0] * 1e3,
        summary.displacement_m[1] * 1e3,
        summary.yaw_change_rad * d,
        summary.roll_range_rad[0] * d,
        summary.roll_range_rad[1] * d,
        summary.pitch_range_rad[0] * d,
        summary.pitch_range_rad[1] * d,
        seconds / wall,
    );
    println!(
        "servos: fastest joint {fastest:.2} rad/s (no-load speed {:.1}); drive saturated in {:.2} % of joint-steps",
        servo.speed_limit_rad_s,
        100.0 * saturated as f64 / (18 * total) as f64,
    );
    ExitCode::SUCCESS
}
