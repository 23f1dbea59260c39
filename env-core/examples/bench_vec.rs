//! Env-steps per second of the vector env alone, for `baselines/bench/faces.py`:
//! `num_envs` environments on `threads` threads, zero actions (the paper's gait),
//! `steps` batch steps after `warmup` steps, timed once.
//!
//! `cargo run --release -p env-core --example bench_vec -- straight 64 2 200 20`
//! prints two lines: `peak_rss_kb <number>` (the process's resident-set high-water
//! mark, VmHWM, Linux only: 0 elsewhere), then `env_steps_per_s <number>`.
use std::time::Instant;

use env_core::env::{EnvConfig, ACTION_DIM};
use env_core::task::TaskKind;
use env_core::vec_env::VecEnv;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let arg = |i: usize, default: usize| {
        args.get(i)
            .map_or(default, |s| s.parse().expect("a whole number"))
    };
    let task = args.first().map_or("straight", String::as_str);
    let (num_envs, threads, steps, warmup) = (arg(1, 64), arg(2, 2), arg(3, 200), arg(4, 20));
    let kind = TaskKind::from_name(task).unwrap_or_else(|e| panic!("{e}"));
    let mut venv = VecEnv::new(EnvConfig::builtin(kind), num_envs, threads, 0).expect("valid");
    let actions = vec![0.0; num_envs * ACTION_DIM];
    for _ in 0..warmup {
        venv.step(&actions).expect("valid actions");
    }
    let start = Instant::now();
    for _ in 0..steps {
        venv.step(&actions).expect("valid actions");
    }
    let seconds = start.elapsed().as_secs_f64();
    println!("peak_rss_kb {}", peak_rss_kb());
    println!("env_steps_per_s {}", (num_envs * steps) as f64 / seconds);
}

/// VmHWM of `/proc/self/status` in KB; 0 where there is none.
fn peak_rss_kb() -> u64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    status
        .lines()
        .find_map(|line| line.strip_prefix("VmHWM:"))
        .and_then(|rest| rest.split_whitespace().next()?.parse().ok())
        .unwrap_or(0)
}
