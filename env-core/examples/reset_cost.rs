//! What a reset costs with and without `start.along_plan` (and without its
//! settle: the placement alone), and what replaying
//! the gait from t = 0 to the same plan time would cost instead.
//!
//! ```text
//! cargo run --release -p env-core --example reset_cost -- [task] [resets]
//! ```
//! Defaults: `course_random`, 200 resets per setting. Each reset is timed on
//! its own; the medians (and their ratio) are printed, interleaved setting by
//! setting so that a busy machine slows both alike.

use std::time::Instant;

use env_core::env::{Env, EnvConfig, StepRecord};

fn median_us(mut samples: Vec<f64>) -> f64 {
    samples.sort_by(f64::total_cmp);
    samples[samples.len() / 2]
}

fn main() {
    let mut args = std::env::args().skip(1);
    let task = args.next().unwrap_or_else(|| "course_random".into());
    let resets: usize = args
        .next()
        .map_or(200, |n| n.parse().expect("resets: a count"));
    let off = EnvConfig::from_task(&task).expect("a task");
    let mut on = off.clone();
    on.task.start.along_plan = true;
    let mut unsettled = on.clone();
    unsettled.task.start.settle_s = 0.0;
    let mut envs = [off, on, unsettled].map(|c| Env::new(c, 0).unwrap());
    let mut obs = vec![0.0; envs[0].obs_layout().dim()];
    let mut times = [vec![], vec![], vec![]];
    let mut start_s = vec![];
    for k in 0..resets {
        for (env, samples) in envs.iter_mut().zip(&mut times) {
            let began = Instant::now();
            env.reset(Some(k as u64), &mut obs);
            samples.push(began.elapsed().as_secs_f64() * 1e6);
        }
        start_s.push(envs[1].start_time_s());
    }
    // Replaying the gait to the same plan time: one control step's cost times
    // the mean start's steps.
    let env = &mut envs[0];
    env.reset(Some(0), &mut obs);
    let mut record = StepRecord::new(env.obs_layout().dim());
    let action = vec![0.0; env.action_dim()];
    let steps = 250;
    let began = Instant::now();
    for _ in 0..steps {
        env.step(&action, record.buffers()).unwrap();
    }
    let step_us = began.elapsed().as_secs_f64() * 1e6 / steps as f64;
    let mean_t0 = start_s.iter().sum::<f64>() / start_s.len() as f64;
    let replay_us = step_us * mean_t0 / env.config().control_dt_s();
    let [off_us, on_us, placed_us] = times.map(median_us);
    println!("{task}: {resets} resets each");
    println!("  option off (t = 0):        median {off_us:9.1} us");
    println!(
        "  start.along_plan:          median {on_us:9.1} us  ({:.1} x), mean t0 {mean_t0:.1} s",
        on_us / off_us
    );
    println!(
        "  ... with settle_s = 0:     median {placed_us:9.1} us  ({:.1} x): the placement alone",
        placed_us / off_us
    );
    println!(
        "  replaying the gait to t0:  about {replay_us:9.0} us  ({:.0} x; {step_us:.0} us a control step)",
        replay_us / off_us
    );
}
