//! Start states along the walking plan (`[start] along_plan`): the robot
//! placed where and as the plan has it at a drawn time on the episode's drawn
//! course, the gait going on from there, and the plan (phases, success,
//! truncation, the fall's penalty) running on from that time.

use env_core::env::{Env, EnvConfig, StepRecord};
use env_core::physics::BodyState;
use env_core::task::{EpisodeStart, StepEvidence, TaskTracker, METRICS, REWARD_TERMS};

const PHASE: usize = 5;
const SUCCESS: usize = 6;
const COMMAND_SPEED: usize = 7;
const START_TIME: usize = 11;

fn along_plan(task: &str, weights: &[f64]) -> EnvConfig {
    let mut config = EnvConfig::from_task(task).unwrap();
    config.task.start.along_plan = true;
    config.task.start.phase_weights = weights.to_vec();
    config
}

fn zero(env: &Env) -> Vec<f32> {
    vec![0.0; env.action_dim()]
}

/// The lowest foot's gap to the terrain under its centre, m (negative: below it).
fn lowest_foot_gap_m(env: &Env) -> f64 {
    let radius = env.config().robot.links.foot_radius_m;
    env.hexapod()
        .foot_positions_m()
        .iter()
        .map(|&[x, y, z]| z - radius - env.terrain().height_at(x, y))
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn a_start_along_the_plan_is_on_the_route_at_the_plans_place_and_heading() {
    let mut phases = [0; 3];
    for seed in 0..24 {
        let mut c = along_plan("course_random", &[]);
        c.task.start.settle_s = 0.0;
        let env = Env::new(c, seed).unwrap();
        let t0 = env.start_time_s();
        assert!((0.0..80.0).contains(&t0), "seed {seed}: {t0}");
        assert_eq!(env.metrics()[START_TIME], t0 as f32);
        if t0 == 0.0 {
            continue;
        }
        let plan = env.tracker().planned_pose(t0, env.schedule());
        phases[plan.phase] += 1;
        assert_eq!(env.metrics()[PHASE], plan.phase as f32, "seed {seed}");
        let body = env.hexapod().body_state();
        let [x, y, _] = body.position_m;
        let at = env.tracker().route().locate(x, y);
        // The settle moves the body a few mm; the reset's yaw noise is 0.03 rad.
        assert!(
            (at.along_m - plan.along_m).abs() < 0.02 && at.deviation_m < 0.02,
            "seed {seed} t0 {t0}: {at:?} vs {plan:?}"
        );
        let heading_error = (body.rpy_rad[2] - plan.heading_rad).abs();
        assert!(heading_error < 0.05, "seed {seed} t0 {t0}: {heading_error}");
        // Settled, the feet sink into rapier's soft contacts under the load as
        // the gait's own stance does (to 2-4 mm on `course` from t = 0).
        let gap = lowest_foot_gap_m(&env);
        assert!(gap > -4e-3 && gap < 2e-3, "seed {seed} t0 {t0}: gap {gap}");
        // As placed, before the settle: no foot below the terrain, the lowest
        // collider 0.5 mm above it.
        let mut placed = along_plan("course_random", &[]);
        placed.task.start.settle_s = 0.0;
        let placed = Env::new(placed, seed).unwrap();
        let gap = lowest_foot_gap_m(&placed);
        assert!(
            (0.0..2e-3).contains(&gap),
            "seed {seed} t0 {t0}: placed gap {gap}"
        );
        assert!(body.tilt_rad() < 0.1, "seed {seed} t0 {t0}: tilt");
    }
    assert!(
        phases.iter().all(|&n| n > 0),
        "every phase drawn: {phases:?}"
    );
}

#[test]
fn phase_weights_pick_the_phase_and_the_same_seed_the_same_start() {
    for seed in 0..12 {
        let env = Env::new(along_plan("course_random", &[0.0, 1.0, 0.0]), seed).unwrap();
        let t0 = env.start_time_s();
        assert!((24.0..36.0).contains(&t0), "seed {seed}: {t0}");
        let again = Env::new(along_plan("course_random", &[0.0, 1.0, 0.0]), seed).unwrap();
        assert_eq!(again.start_time_s(), t0);
        assert_eq!(again.hexapod().body_state(), env.hexapod().body_state());
    }
}

#[test]
fn the_start_is_drawn_last_so_the_episode_is_the_same_as_without_it() {
    for seed in [3, 10_000] {
        let on = Env::new(along_plan("course_random", &[]), seed).unwrap();
        let off = Env::new(EnvConfig::from_task("course_random").unwrap(), seed).unwrap();
        assert_eq!(off.start_time_s(), 0.0);
        assert_eq!(on.terrain().stairs_layout(), off.terrain().stairs_layout());
        assert_eq!(on.terrain().step_rise_m(), off.terrain().step_rise_m());
        assert_eq!(on.tracker().route(), off.tracker().route());
        assert_eq!(on.tracker().headings(), off.tracker().headings());
    }
}

#[test]
fn the_gait_goes_on_from_a_start_along_the_plan_as_from_t_0() {
    // On `course`, where the gait from t = 0 walks the plan: at the same
    // plan time, 6 s on, the started robot stands as high and as level.
    let seconds = 6.0;
    let mut fell = 0;
    let seeds = 0..10;
    for seed in seeds.clone() {
        let mut started = Env::new(along_plan("course", &[]), seed).unwrap();
        let k0 = (started.start_time_s() / started.config().control_dt_s()).round() as usize;
        let n = (seconds / started.config().control_dt_s()).round() as usize;
        let n = n.min(started.config().max_episode_steps() - k0);
        let mut from_zero = Env::new(EnvConfig::from_task("course").unwrap(), seed).unwrap();
        let mut record = StepRecord::new(started.obs_layout().dim());
        let action = zero(&started);
        let mut ended = false;
        for _ in 0..k0 + n {
            from_zero.step(&action, record.buffers()).unwrap();
        }
        for _ in 0..n {
            let outcome = started.step(&action, record.buffers()).unwrap();
            if outcome.terminated {
                ended = true;
                break;
            }
        }
        if ended {
            fell += 1;
            continue;
        }
        let a = started.hexapod().body_state();
        let b = from_zero.hexapod().body_state();
        let height = |env: &Env, body: &BodyState| {
            body.position_m[2]
                - env
                    .terrain()
                    .height_at(body.position_m[0], body.position_m[1])
        };
        let (ha, hb) = (height(&started, &a), height(&from_zero, &b));
        assert!((ha - hb).abs() < 0.015, "seed {seed}: height {ha} vs {hb}");
        // The heading is the plan's, not the open-loop gait's drift from t = 0.
        assert!(a.tilt_rad() < b.tilt_rad() + 0.1, "seed {seed}: tilt");
    }
    assert!(fell <= 1, "{fell} of {} fell", seeds.end);
}

#[test]
fn a_start_along_the_plan_sets_a_paced_clock_where_the_walk_from_t_0_has_it() {
    // `command.paces_gait`: the clock runs at command / gait speed, so by plan
    // time t0 it has run to pace x t0, and the started gait is in that phase.
    let paced = |along: bool| {
        let mut c = EnvConfig::from_task("straight_random").unwrap();
        c.task.command.paces_gait = true;
        c.task.start.along_plan = along;
        c
    };
    let mut checked = 0;
    for seed in 0..8 {
        let mut started = Env::new(paced(true), 0).unwrap();
        let mut obs = vec![0.0; started.obs_layout().dim()];
        started.reset(Some(seed), &mut obs);
        let k0 = (started.start_time_s() / started.config().control_dt_s()).round() as usize;
        let pace = started.metrics()[COMMAND_SPEED] as f64 / 0.0475;
        if k0 == 0 || (pace - 1.0).abs() < 0.2 {
            continue;
        }
        let mut from_zero = Env::new(paced(false), seed).unwrap();
        let mut record = StepRecord::new(from_zero.obs_layout().dim());
        for _ in 0..k0 {
            from_zero.step(&zero(&from_zero), record.buffers()).unwrap();
        }
        // The gait's cycle, observed as its sine and cosine.
        let (a, b) = (&obs[..2], &record.obs[..2]);
        assert!(
            a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-3),
            "seed {seed}, pace {pace:.2}, t0 {}: cycle {a:?} vs {b:?}",
            started.start_time_s()
        );
        checked += 1;
    }
    assert!(
        checked >= 3,
        "only {checked} seeds with a start and a pace off 1"
    );
}

#[test]
fn a_start_past_a_paced_phase_is_placed_as_the_walk_from_t_0_hands_it_over() {
    // On the drawn course a paced straight ends mid-stride: the turn starts from
    // that pose at the lifted tripod's first swing, and the climb from the
    // turn's end. A start in the turn or the climb has the clock and the legs
    // where the paced walk from t = 0 has them.
    let mut drawn = EnvConfig::from_task("course_random").unwrap();
    drawn.task.command.paces_gait = true;
    let checked = starts_past_a_paced_phase_match_the_walk(&drawn);
    assert!(checked >= 4, "only {checked} walks from t = 0 did not fall");
    // A fixed command (1.5 x the gait's speed) paces the straight and the climb
    // alike: its straight ends on a whole number of the gait's periods.
    let mut fixed = EnvConfig::from_task("course").unwrap();
    fixed.task.command.forward_speed_m_s = Some([0.07125, 0.07125]);
    fixed.task.command.paces_gait = true;
    let checked = starts_past_a_paced_phase_match_the_walk(&fixed);
    assert!(checked >= 4, "only {checked} walks from t = 0 did not fall");
}

/// Starts of `config`'s episodes in the turn and the climb, seeds 0-5, each
/// against the walk from t = 0 to the same time: the cycle observed and the
/// joints. Returns how many were compared (a walk from t = 0 that fell is not).
fn starts_past_a_paced_phase_match_the_walk(config: &EnvConfig) -> usize {
    let mut checked = 0;
    for (seed, weights) in (0..6).zip([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0]].iter().cycle()) {
        let mut along = config.clone();
        along.task.start.along_plan = true;
        along.task.start.phase_weights = weights.to_vec();
        let mut started = Env::new(along, seed).unwrap();
        let mut obs = vec![0.0; started.obs_layout().dim()];
        started.reset(Some(seed), &mut obs);
        let k0 = (started.start_time_s() / started.config().control_dt_s()).round() as usize;
        let mut from_zero = Env::new(config.clone(), seed).unwrap();
        let mut record = StepRecord::new(from_zero.obs_layout().dim());
        let mut fell = false;
        for _ in 0..k0 {
            let outcome = from_zero.step(&zero(&from_zero), record.buffers()).unwrap();
            fell |= outcome.terminated || outcome.truncated;
        }
        if fell {
            continue;
        }
        let t0 = started.start_time_s();
        let (a, b) = (&obs[..2], &record.obs[..2]);
        assert!(
            a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-3),
            "seed {seed}, t0 {t0}: cycle {a:?} vs {b:?}"
        );
        // The joints: the placed pose (reset noise and the settle on it) against
        // the walk's (servo lag on it).
        let (a, b) = (
            started.hexapod().joint_angles(),
            from_zero.hexapod().joint_angles(),
        );
        let worst = a
            .iter()
            .flatten()
            .zip(b.iter().flatten())
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max);
        assert!(worst < 0.1, "seed {seed}, t0 {t0}: a joint {worst} rad off");
        checked += 1;
    }
    checked
}

#[test]
fn on_the_drawn_course_the_gait_keeps_walking_from_most_starts() {
    let mut fell = 0;
    let seeds = 0..16;
    for seed in seeds.clone() {
        let mut env = Env::new(along_plan("course_random", &[]), seed).unwrap();
        let mut record = StepRecord::new(env.obs_layout().dim());
        let action = zero(&env);
        for _ in 0..100 {
            let outcome = env.step(&action, record.buffers()).unwrap();
            if outcome.terminated {
                fell += 1;
            }
            if outcome.terminated || outcome.truncated {
                break;
            }
        }
    }
    assert!(fell <= 2, "{fell} of {} fell within 4 s", seeds.end);
}

#[test]
fn a_start_in_the_climb_runs_to_the_plans_end_and_the_gait_reaches_the_top() {
    let mut succeeded = 0;
    let seeds = 0..6;
    for seed in seeds.clone() {
        let mut env = Env::new(along_plan("course", &[0.0, 0.0, 1.0]), seed).unwrap();
        let t0 = env.start_time_s();
        assert!((36.0..80.0).contains(&t0), "seed {seed}: {t0}");
        let max = env.config().max_episode_steps();
        let k0 = (t0 / env.config().control_dt_s()).round() as usize;
        let mut record = StepRecord::new(env.obs_layout().dim());
        let action = zero(&env);
        loop {
            let outcome = env.step(&action, record.buffers()).unwrap();
            assert_eq!(record.metrics[PHASE], 2.0);
            assert_eq!(record.metrics[START_TIME], t0 as f32);
            if outcome.truncated {
                // At the plan's end, 80 s, not t0 + 80 s.
                assert_eq!(k0 + env.episode_steps(), max, "seed {seed}");
                succeeded += usize::from(record.metrics[SUCCESS] == 1.0);
                break;
            }
            assert!(!outcome.terminated, "seed {seed}: fell from t0 = {t0}");
        }
    }
    assert!(succeeded >= 5, "{succeeded} of {} on the top", seeds.end);
}

#[test]
fn a_fall_is_charged_the_rate_costs_until_the_plans_end() {
    let config = EnvConfig::from_task("course").unwrap();
    let env = Env::new(config.clone(), 0).unwrap();
    // Level and on the route: the action terms are the only per-second costs.
    let body = BodyState {
        position_m: [0.5, 0.0, 0.084],
        rpy_rad: [0.0; 3],
        linvel_m_s: [0.0; 3],
        angvel_rad_s: [0.0; 3],
        rotation_xyzw: [0.0, 0.0, 0.0, 1.0],
    };
    let dt = config.control_dt_s();
    // 10 s of a full action from plan time `start_s` in `phase`, under `task`'s
    // weights: the charge beyond the fixed part, and the last step's terms.
    let charge_after = |task: &env_core::task::TaskConfig, start_s: f64, phase: usize| {
        let mut tracker = TaskTracker::new(task);
        let episode = EpisodeStart {
            ground_m: 0.0,
            top_height_m: env.terrain().top_height_m(),
            command_m_s: None,
            goal_m: None,
            layout: None,
            difficulty: 1.0,
            start_s,
            phase,
        };
        let mut terms = [0.0; REWARD_TERMS.len()];
        let mut metrics = [0.0; METRICS.len()];
        tracker.start(&body, &episode, &mut metrics);
        // The `action` term costs 0.05 per s.
        let action = vec![1.0f32; 18];
        let step = StepEvidence {
            body: &body,
            ground_m: 0.0,
            phase,
            work_j: 0.0,
            action: &action,
            previous_action: &action,
            dt_s: dt,
            clock_rate: 1.0,
        };
        for _ in 0..250 {
            tracker.update(&step, &mut terms, &mut metrics);
        }
        (
            tracker.termination_penalty(dt) - task.reward.termination,
            terms,
        )
    };
    let penalty_after = |start_s: f64| charge_after(&config.task, start_s, 2).0;
    // From t0 = 0: 70 s left at 0.05 per s; from t0 = 60 s: 10 s left.
    assert!((penalty_after(0.0) - 0.05 * 70.0).abs() < 1e-3);
    assert!((penalty_after(60.0) - 0.05 * 10.0).abs() < 1e-3);
    assert!(
        penalty_after(75.0).abs() < 1e-12,
        "past the plan's end: none left"
    );
    // A gain paid beside the costs (4 per s on course, 80 x what the action
    // costs) leaves the charge as it was: it stops when the walk leaves the
    // road, long before a fall, and the fall forfeits it anyway.
    let mut paid = config.task.clone();
    paid.reward.on_course = 4.0;
    let (charged, terms) = charge_after(&paid, 0.0, 0);
    let on_course = terms[REWARD_TERMS.iter().position(|t| *t == "on_course").unwrap()];
    assert!(on_course > 0.0, "the body is on course: {on_course}");
    assert!((charged - 0.05 * 70.0).abs() < 1e-3, "charged {charged}");
}

#[test]
fn bad_start_options_are_errors_naming_the_key() {
    let cases = [
        (
            "[start]\nphase_weights = [1.0, 1.0]\n",
            "start.phase_weights: needs one weight per phase (3 phases, got 2 weights)",
        ),
        (
            "[start]\nphase_weights = [0.0, 0.0, 0.0]\n",
            "start.phase_weights: needs a weight above 0",
        ),
        (
            "[start]\nphase_weights = [1.0, -1.0, 0.0]\n",
            "start.phase_weights[1]: must be in [0,",
        ),
        (
            "[start]\nsettle_s = -0.1\n",
            "start.settle_s: must be in [0, 10]",
        ),
        (
            "[start]\nalong = true\n",
            "start.along: unknown field `along`",
        ),
    ];
    for (table, expected) in cases {
        let text = format!("extends = \"course_random\"\n{table}");
        let message = env_core::task::TaskConfig::from_toml_str(&text, "task.toml")
            .unwrap_err()
            .to_string();
        assert!(message.contains(expected), "{table}: {message}");
    }
}
