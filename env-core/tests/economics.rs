//! Reward and success agree: under every shipped task's weights and every
//! training config's, what fails the task earns less than the zero action (the
//! paper's gait) on an episode that the gait succeeds in. Where the gait succeeds
//! in none (the 28 mm stairs, whose first riser stops it), it is no reference for
//! what fails: what fails must then earn less than the better of the gait and
//! standing still, the two ways to fail without falling (at a 5 or 10 ms physics
//! step the stopped gait spends work against the riser and earns less than 0).
//!
//! Two kinds of behaviour are measured:
//! - played in the environment: falling at once (a fall threshold above the
//!   standing body, so the first step ends the episode with the task's
//!   penalty) and uniform random actions;
//! - replayed through the task's own tracker, from the gait's episode: the
//!   gait's walk at three times its speed and on past its end (sprinting past
//!   the goal), the gait's walk drifting sideways off the road, and the start
//!   pose held still. These are charged the gait's work per step and nothing
//!   for standing (less than a real robot would spend), so each is an upper
//!   bound on what such a policy could earn.

use std::path::PathBuf;

use env_core::env::{Env, EnvConfig, StepRecord};
use env_core::physics::BodyState;
use env_core::task::{task_names, StepEvidence, TaskTracker, METRICS, REWARD_TERMS};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const SUCCESS: usize = 6;
/// Seeds tried for an episode that the gait succeeds in.
const SEEDS: u64 = 12;

/// One control step of a played episode, as the task's tracker saw it.
#[derive(Clone, Copy)]
struct Step {
    body: BodyState,
    phase: usize,
    work_j: f64,
}

/// A zero-action episode: its steps, return and success, and the tracker
/// and environment as they stood after the reset (the episode's route,
/// command and terrain).
struct GaitEpisode {
    start_tracker: TaskTracker,
    start_body: BodyState,
    env: Env,
    steps: Vec<Step>,
    ret: f64,
    success: bool,
}

/// A task (`straight`), a training config's episodes (`train/<file stem>`: its
/// `[env]`), or those of its last steps (`train/<file stem>+finish`: `[finish.env]`
/// on top).
fn config_named(name: &str) -> EnvConfig {
    if let Some(recipe) = name.strip_prefix("train/") {
        let (stem, finishing) = match recipe.strip_suffix("+finish") {
            Some(stem) => (stem, true),
            None => (recipe, false),
        };
        let path = repo().join(format!("configs/train/{stem}.toml"));
        let table = train_table(&path);
        let task = table["task"].as_str().unwrap();
        let mut tables = vec![table.get("env")];
        if finishing {
            tables.push(table.get("finish").and_then(|f| f.get("env")));
        }
        let overrides: Vec<(String, toml::Value)> = tables
            .into_iter()
            .flatten()
            .filter_map(|e| e.as_table())
            .flat_map(|e| e.iter().map(|(k, v)| (k.clone(), v.clone())))
            .collect();
        EnvConfig::from_task(task)
            .unwrap()
            .with_overrides(&overrides)
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
    } else {
        EnvConfig::from_task(name).unwrap()
    }
}

fn train_table(path: &std::path::Path) -> toml::Table {
    std::fs::read_to_string(path).unwrap().parse().unwrap()
}

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// Every shipped task, every training config (`train/<file stem>`) and every
/// `[finish]` of one (`train/<file stem>+finish`).
fn every_config() -> Vec<String> {
    let mut names: Vec<String> = task_names().iter().map(|s| s.to_string()).collect();
    let mut train: Vec<String> = std::fs::read_dir(repo().join("configs/train"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .flat_map(|p| {
            let name = format!("train/{}", p.file_stem().unwrap().to_string_lossy());
            let finishes = train_table(&p).get("finish").is_some();
            let finish = finishes.then(|| format!("{name}+finish"));
            std::iter::once(name).chain(finish)
        })
        .collect();
    train.sort();
    names.extend(train);
    names
}

fn play_gait(config: &EnvConfig, seed: u64) -> GaitEpisode {
    let mut env = Env::new(config.clone(), seed).unwrap();
    let start_tracker = env.tracker().clone();
    let start_body = env.hexapod().body_state();
    let start_env = env.clone();
    let mut record = StepRecord::new(env.obs_layout().dim());
    let zero = vec![0.0; env.action_dim()];
    let mut steps = vec![];
    let mut ret = 0.0;
    let mut energy_before = 0.0;
    loop {
        let outcome = env.step(&zero, record.buffers()).unwrap();
        ret += outcome.reward as f64;
        let body = env.hexapod().body_state();
        let energy = record.metrics[METRICS.iter().position(|m| *m == "energy").unwrap()] as f64;
        steps.push(Step {
            body,
            phase: record.metrics[METRICS.iter().position(|m| *m == "phase").unwrap()] as usize,
            work_j: energy - energy_before,
        });
        energy_before = energy;
        if outcome.terminated || outcome.truncated {
            return GaitEpisode {
                start_tracker,
                start_body,
                env: start_env,
                steps,
                ret,
                success: record.metrics[SUCCESS] == 1.0,
            };
        }
    }
}

/// The first of [`SEEDS`] seeds whose gait episode succeeds, else seed 0's.
fn succeeding_gait(config: &EnvConfig) -> GaitEpisode {
    let first = play_gait(config, 0);
    if first.success {
        return first;
    }
    (1..SEEDS)
        .map(|seed| play_gait(config, seed))
        .find(|e| e.success)
        .unwrap_or(first)
}

/// The return and success of `bodies` (one per control step, with its work)
/// replayed through the episode's tracker; no fall ends it.
fn replay(gait: &GaitEpisode, config: &EnvConfig, bodies: &[(BodyState, f64)]) -> (f64, bool) {
    let mut tracker = gait.start_tracker.clone();
    let mut terms = [0.0f32; REWARD_TERMS.len()];
    let mut metrics = [0.0f32; METRICS.len()];
    let zero = vec![0.0f32; config.action_dim()];
    let mut ret = 0.0;
    for (k, (body, work_j)) in bodies.iter().enumerate() {
        let evidence = StepEvidence {
            body,
            ground_m: gait
                .env
                .terrain()
                .height_at(body.position_m[0], body.position_m[1]),
            phase: gait.steps[k].phase,
            work_j: *work_j,
            action: &zero,
            previous_action: &zero,
            dt_s: config.control_dt_s(),
            clock_rate: 1.0,
        };
        tracker.update(&evidence, &mut terms, &mut metrics);
        ret += terms.iter().map(|&t| t as f64).sum::<f64>();
        // A hold that the tracker calls achieved ends the episode there.
        if tracker.goal_held() {
            break;
        }
    }
    (ret, metrics[SUCCESS] == 1.0)
}

/// The gait's walk at `factor` x its speed: step k is the gait's step
/// `factor * k`, and past the gait's last step the walk goes on at its last
/// second's velocity, times `factor`.
fn sprint(gait: &GaitEpisode, factor: usize) -> Vec<(BodyState, f64)> {
    let n = gait.steps.len();
    let last = gait.steps[n - 1].body;
    let a_second_before = gait.steps[n.saturating_sub(26)].body;
    let per_step = [0, 1].map(|i| (last.position_m[i] - a_second_before.position_m[i]) / 25.0);
    (0..n)
        .map(|k| {
            let source = factor * k;
            if source < n {
                let s = gait.steps[source];
                (s.body, factor as f64 * s.work_j)
            } else {
                let mut body = last;
                let beyond = (source - n + 1) as f64;
                for (i, d) in per_step.iter().enumerate() {
                    body.position_m[i] += d * beyond;
                }
                (body, factor as f64 * gait.steps[n - 1].work_j)
            }
        })
        .collect()
}

/// The gait's walk pushed sideways at `m_s`, to the right of the start heading.
fn drift_off(gait: &GaitEpisode, m_s: f64) -> Vec<(BodyState, f64)> {
    let yaw = gait.start_body.rpy_rad[2];
    let right = [yaw.sin(), -yaw.cos()];
    gait.steps
        .iter()
        .enumerate()
        .map(|(k, s)| {
            let mut body = s.body;
            let off = m_s * (k + 1) as f64 / 25.0;
            body.position_m[0] += right[0] * off;
            body.position_m[1] += right[1] * off;
            (body, s.work_j)
        })
        .collect()
}

/// The start pose held for the episode, for nothing.
fn stand_still(gait: &GaitEpisode) -> Vec<(BodyState, f64)> {
    let mut body = gait.start_body;
    body.linvel_m_s = [0.0; 3];
    body.angvel_rad_s = [0.0; 3];
    vec![(body, 0.0); gait.steps.len()]
}

/// Return of one episode played with `policy` from `seed`.
fn play(config: &EnvConfig, seed: u64, mut policy: impl FnMut(&mut [f32])) -> (f64, bool) {
    let mut env = Env::new(config.clone(), seed).unwrap();
    let mut record = StepRecord::new(env.obs_layout().dim());
    let mut action = vec![0.0; env.action_dim()];
    let mut ret = 0.0;
    loop {
        policy(&mut action);
        let outcome = env.step(&action, record.buffers()).unwrap();
        ret += outcome.reward as f64;
        if outcome.terminated || outcome.truncated {
            return (ret, record.metrics[SUCCESS] == 1.0);
        }
    }
}

#[test]
fn what_fails_a_task_earns_less_than_the_gait_under_every_config() {
    let mut failures = vec![];
    for name in every_config() {
        let config = config_named(&name);
        let gait = succeeding_gait(&config);
        let mut falls_at_once = config.clone();
        falls_at_once.task.termination.min_height_m = 0.5; // the body stands 84 mm up
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let standing = replay(&gait, &config, &stand_still(&gait));
        let behaviours = [
            (
                "sprint x3 past the goal",
                replay(&gait, &config, &sprint(&gait, 3)),
            ),
            (
                "drift off the road",
                replay(&gait, &config, &drift_off(&gait, 0.02)),
            ),
            ("stand still", standing),
            ("fall at once", play(&falls_at_once, 0, |_| {})),
            (
                "uniform random actions",
                play(&config, 0, |a| {
                    a.iter_mut().for_each(|x| *x = rng.random_range(-1.0..=1.0))
                }),
            ),
        ];
        eprintln!("{name}: gait {:.2} (success {})", gait.ret, gait.success);
        // A gait that fails too is no reference: then the better of it and standing
        // still (charged nothing, an upper bound on holding a pose) is.
        let (reference, against) = if gait.success || gait.ret >= standing.0 {
            (gait.ret, "the gait")
        } else {
            (standing.0, "standing still (the gait fails too)")
        };
        for (what, (ret, success)) in behaviours {
            eprintln!("  {what}: {ret:.2} (success {success})");
            if success {
                continue; // what succeeds may earn more
            }
            if what == "stand still" && !gait.success {
                continue; // both fail: either may be the reference
            }
            if ret >= reference {
                failures.push(format!(
                    "{name}: {what} earns {ret:.2}, {against} {reference:.2}"
                ));
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

/// The smallest margin, over the steps of an episode played with `policy` and
/// falls not ending it, between what a fall there would cost (the penalty the
/// task charges at that step) and what the rest of the episode costs.
fn smallest_fall_margin(config: &EnvConfig, seed: u64, mut policy: impl FnMut(&mut [f32])) -> f64 {
    let mut config = config.clone();
    let t = &mut config.task.termination;
    (t.min_height_m, t.max_tilt_rad, t.body_contact) = (0.0, std::f64::consts::PI, false);
    let dt_s = config.control_dt_s();
    let mut env = Env::new(config, seed).unwrap();
    let mut record = StepRecord::new(env.obs_layout().dim());
    let mut action = vec![0.0; env.action_dim()];
    let (mut rewards, mut penalties) = (vec![], vec![]);
    loop {
        policy(&mut action);
        let outcome = env.step(&action, record.buffers()).unwrap();
        rewards.push(outcome.reward as f64);
        // A fall on this step would end the episode here, this step's pay kept.
        penalties.push(env.tracker().termination_penalty(dt_s));
        if outcome.terminated || outcome.truncated {
            break;
        }
    }
    // The rest after step k: the sum of the rewards after it.
    let mut rest = 0.0;
    let mut smallest = f64::INFINITY;
    for (reward, penalty) in rewards.iter().zip(&penalties).rev() {
        smallest = smallest.min(penalty + rest);
        rest += reward;
    }
    smallest
}

#[test]
fn ending_early_never_pays_under_every_config() {
    // Flailing that does not fall: a fall at any step would save what the rest
    // of the episode costs, and the penalty must charge more than that. With a
    // fixed penalty this failed under straight_random's training weights (energy
    // 0.6 per J: a flailing episode's rest cost about 250 against a penalty of 60).
    type Policy = fn(&mut ChaCha8Rng, &mut [f32]);
    let policies: [(&str, Policy); 3] = [
        ("uniform", |rng, a| {
            a.iter_mut().for_each(|x| *x = rng.random_range(-1.0..=1.0))
        }),
        ("bang-bang", |rng, a| {
            a.iter_mut()
                .for_each(|x| *x = if rng.random_bool(0.5) { 1.0 } else { -1.0 })
        }),
        ("constant", |_, a| a.fill(1.0)),
    ];
    let mut failures = vec![];
    for name in every_config() {
        let config = config_named(&name);
        for (policy_name, policy) in policies {
            let mut rng = ChaCha8Rng::seed_from_u64(5);
            let margin = smallest_fall_margin(&config, 1, |a| policy(&mut rng, a));
            eprintln!("{name} {policy_name}: a fall costs at least {margin:.2} more than the rest");
            if margin <= 0.0 {
                failures.push(format!("{name} {policy_name}: a fall pays {:.2}", -margin));
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}
