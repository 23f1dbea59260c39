//! The paper's gait (zero action) on `course_random`'s held-out seeds: success,
//! falls, and why the other episodes fail.
//!
//! ```text
//! cargo run --release -p env-core --example course_random_gait -- --seeds 10000 100
//! ```
//! Per episode it prints the draw (corner, angle, steps, rise x tread) and the
//! outcome; then the counts. A failure is a fall, ending short of the top (on
//! the route), or ending off the route (over 0.2 m from it); its cause, where
//! one is seen: the corner missed (the body over 0.2 m from the drawn corner
//! after the 24 s straight), else off heading (over 5 deg from the drawn
//! heading after the 12 s turn).

use std::process::ExitCode;

use env_core::env::{Env, EnvConfig, StepRecord, MAX_ACTION_DIM};
use env_core::task::METRICS;
use rayon::prelude::*;

/// The tolerances of the failure causes: corner miss in m, heading in rad.
const CORNER_TOLERANCE_M: f64 = 0.2;
const HEADING_TOLERANCE_RAD: f64 = 5.0 * std::f64::consts::PI / 180.0;

struct Episode {
    seed: u64,
    draw: String,
    outcome: String,
    /// Where it ended: time in s, and (along, across) in m in the stairs' frame.
    end: String,
}

fn metric(name: &str) -> usize {
    METRICS.iter().position(|m| *m == name).unwrap()
}

fn run(config: &EnvConfig, seed: u64) -> Episode {
    let mut env = Env::new(config.clone(), seed).unwrap();
    let route = env.tracker().route().points().to_vec();
    let heading = env.tracker().headings()[1];
    let (origin, angle, tread, count) = env.terrain().stairs_layout().unwrap();
    let rise = env.terrain().step_rise_m().unwrap();
    let draw = format!(
        "corner {:.3} m, angle {:.1} deg, {count} x {:.1} mm x {:.0} mm",
        route[1][0],
        angle.to_degrees(),
        rise * 1e3,
        tread * 1e3
    );
    let action = vec![0.0; env.action_dim().min(MAX_ACTION_DIM)];
    let mut step = StepRecord::new(env.obs_layout().dim());
    let (mut corner_miss, mut heading_miss) = (0.0, 0.0);
    let (yaw, success, deviation) = (metric("yaw"), metric("success"), metric("deviation"));
    loop {
        let out = env.step(&action, step.buffers()).unwrap();
        let t = env.episode_steps();
        if t == 600 {
            let [x, y] = [step.pose[0] as f64, step.pose[1] as f64];
            corner_miss = (x - route[1][0]).hypot(y - route[1][1]);
        }
        if t == 900 {
            heading_miss = (step.metrics[yaw] as f64 - heading).abs();
        }
        if out.terminated || out.truncated {
            let cause = if corner_miss > CORNER_TOLERANCE_M {
                ", corner missed"
            } else if heading_miss > HEADING_TOLERANCE_RAD {
                ", off heading"
            } else {
                ""
            };
            let outcome = if step.metrics[success] > 0.5 {
                "success".to_owned()
            } else if out.terminated {
                format!("fall{cause}")
            } else if step.metrics[deviation] <= 0.2 {
                format!("short of the top{cause}")
            } else {
                format!("off the route{cause}")
            };
            let (dx, dy) = (
                step.pose[0] as f64 - origin[0],
                step.pose[1] as f64 - origin[1],
            );
            let (sin, cos) = angle.sin_cos();
            let end = format!(
                "t {:.1} s, along {:.2} m, across {:.2} m",
                t as f64 * env.config().control_dt_s(),
                cos * dx + sin * dy,
                -sin * dx + cos * dy
            );
            return Episode {
                seed,
                draw,
                outcome,
                end,
            };
        }
    }
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (first, n) = match args.as_slice() {
        [flag, first, n] if flag == "--seeds" => match (first.parse(), n.parse()) {
            (Ok(f), Ok(n)) => (f, n),
            _ => {
                eprintln!("course_random_gait: --seeds FIRST COUNT takes two integers");
                return ExitCode::from(2);
            }
        },
        [] => (10_000u64, 100u64),
        _ => {
            eprintln!("usage: course_random_gait [--seeds FIRST COUNT]");
            return ExitCode::from(2);
        }
    };
    let config = EnvConfig::from_task("course_random").unwrap();
    let episodes: Vec<Episode> = (first..first + n)
        .into_par_iter()
        .map(|s| run(&config, s))
        .collect();
    let mut counts: Vec<(&str, usize)> = Vec::new();
    for e in &episodes {
        println!("seed {}: {} -> {} ({})", e.seed, e.draw, e.outcome, e.end);
        match counts.iter_mut().find(|(o, _)| *o == e.outcome) {
            Some((_, c)) => *c += 1,
            None => counts.push((e.outcome.as_str(), 1)),
        }
    }
    counts.sort_by_key(|&(_, count)| std::cmp::Reverse(count));
    println!("{n} episodes (seeds {first}-{}):", first + n - 1);
    for (outcome, count) in counts {
        println!("  {outcome}: {count}");
    }
    ExitCode::SUCCESS
}
