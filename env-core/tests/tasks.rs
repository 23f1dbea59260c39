//! The tasks with the analytic gait (zero residual): Table 2 reproduced
//! through the environment, phase by phase.

use env_core::env::{Env, EnvConfig, StepOutcome, StepRecord, ACTION_DIM, NUM_METRICS, POSE_DIM};
use env_core::task::{TaskKind, METRICS};

const DEG: f64 = std::f64::consts::PI / 180.0;

/// Per-step record of a zero-action episode.
struct Record {
    metrics: Vec<[f32; NUM_METRICS]>,
    poses: Vec<[f32; POSE_DIM]>,
    outcomes: Vec<StepOutcome>,
}

fn run_zero_action(config: EnvConfig) -> Record {
    let mut env = Env::new(config, 0).unwrap();
    let mut step = StepRecord::new(env.obs_layout().dim());
    let mut record = Record {
        metrics: vec![],
        poses: vec![],
        outcomes: vec![],
    };
    loop {
        let outcome = env.step(&[0.0; ACTION_DIM], step.buffers()).unwrap();
        record.metrics.push(step.metrics);
        record.poses.push(step.pose);
        record.outcomes.push(outcome);
        if outcome.terminated || outcome.truncated {
            return record;
        }
    }
}

fn metric(name: &str) -> usize {
    METRICS.iter().position(|m| *m == name).unwrap()
}

/// The step at simulated time `t` s (25 Hz control).
fn at(record: &Record, t: f64) -> usize {
    ((t * 25.0).round() as usize - 1).min(record.outcomes.len() - 1)
}

#[test]
fn course_covers_the_three_phases_of_table_2() {
    let r = run_zero_action(EnvConfig::paper_reproduction(TaskKind::Course));
    let last = r.outcomes.last().unwrap();
    assert!(
        last.truncated && !last.terminated,
        "ran the 80 s without falling: {last:?}"
    );
    let end_of_straight = r.poses[at(&r, 24.0)];
    let end_of_turn = r.poses[at(&r, 36.0)];
    let end = r.poses[at(&r, 80.0)];
    let m = r.metrics[at(&r, 80.0)];
    eprintln!("course: after 24 s {end_of_straight:?}, after 36 s {end_of_turn:?}, end {end:?}, metrics {m:?}");
    // Phase 1: about 1200 mm straight (the gait's kinematics give 1140 mm).
    assert!(
        (1.08..=1.32).contains(&(end_of_straight[0] as f64)),
        "x after 24 s: {}",
        end_of_straight[0]
    );
    assert!(end_of_straight[1].abs() < 0.06);
    // Phase 2: +90 degrees of yaw.
    let yaw = r.metrics[at(&r, 36.0)][metric("yaw")] as f64;
    assert!(
        (yaw / DEG - 90.0).abs() <= 10.0,
        "yaw after the turn: {:.1} deg",
        yaw / DEG
    );
    // Phase 3: the top of the stepped section (8 x 20 mm).
    assert!(
        (m[metric("height_gained")] - 0.16).abs() < 1e-3,
        "height gained {}",
        m[metric("height_gained")]
    );
    assert_eq!(m[metric("success")], 1.0);
    assert_eq!(m[metric("phase")], 2.0);
}

#[test]
fn stairs_with_20_mm_rises_are_climbed_without_falling() {
    let config = EnvConfig::paper_reproduction(TaskKind::Stairs);
    let r = run_zero_action(config);
    let last = r.outcomes.last().unwrap();
    let m = r.metrics.last().unwrap();
    eprintln!(
        "stairs: end pose {:?}, metrics {m:?}",
        r.poses.last().unwrap()
    );
    // Success is standing on the top for `success.hold_s`: the episode ends
    // there, a terminal state without the termination penalty.
    assert!(last.terminated && !last.truncated, "{last:?}");
    assert!(last.reward > -1.0, "no penalty: {last:?}");
    assert!(
        (m[metric("height_gained")] - 0.16).abs() < 1e-3,
        "climbed all 8 steps: {m:?}"
    );
    assert_eq!(m[metric("success")], 1.0);
    let held = r
        .metrics
        .iter()
        .rev()
        .take_while(|m| m[metric("height_gained")] > 0.159);
    assert!(held.count() >= 25, "1 s on the top, 25 control steps");
}

#[test]
fn randomised_rises_are_judged_against_that_episodes_top() {
    // Every episode draws a 10 mm rise, above or below the configured one: success
    // needs the top of the stairs the robot stands on (8 x 10 mm), not the config's.
    for configured_rise_m in [0.02, 0.005] {
        let overrides = [
            (
                "task.terrain.step_rise_m",
                toml::Value::Float(configured_rise_m),
            ),
            (
                "task.terrain.rise_range_m",
                toml::Value::try_from([0.01, 0.01]).unwrap(),
            ),
        ]
        .map(|(key, value)| (key.to_owned(), value));
        let config = EnvConfig::paper_reproduction(TaskKind::Stairs)
            .with_overrides(&overrides)
            .unwrap();
        let r = run_zero_action(config);
        let success = metric("success");
        let first = r.metrics.iter().position(|m| m[success] == 1.0);
        let Some(first) = first else {
            panic!(
                "configured {configured_rise_m} m: no success, metrics {:?}",
                r.metrics.last()
            );
        };
        let gained = r.metrics[first][metric("height_gained")];
        assert!(
            (gained - 0.08).abs() < 1e-3,
            "configured {configured_rise_m} m: success at {gained} m gained, the top is 0.08 m"
        );
    }
}

#[test]
fn a_success_is_paid_once_on_the_step_that_ends_it_and_a_fall_never() {
    // The stairs end at the hold on the top; straight is judged at its last step.
    let rewards = |task: TaskKind, success: f64, min_height_m: f64| {
        let mut config = EnvConfig::paper_reproduction(task);
        config.task.reward.success = success;
        config.task.termination.min_height_m = min_height_m;
        let r = run_zero_action(config);
        let succeeded = r.metrics.last().unwrap()[metric("success")] == 1.0;
        let rewards: Vec<f32> = r.outcomes.iter().map(|o| o.reward).collect();
        (rewards, succeeded)
    };
    for task in [TaskKind::Stairs, TaskKind::Straight] {
        let (without, succeeded) = rewards(task, 0.0, 0.04);
        let (with, _) = rewards(task, 7.0, 0.04);
        assert!(succeeded, "{task:?}: the gait succeeds");
        let n = without.len();
        assert_eq!(with.len(), n, "{task:?}");
        assert_eq!(
            with[..n - 1],
            without[..n - 1],
            "{task:?}: paid before the end"
        );
        assert!(
            (with[n - 1] - without[n - 1] - 7.0).abs() < 1e-4,
            "{task:?}"
        );
        // A fall (the body above 0.5 m is a fall at once) is paid no success.
        let (fell_without, _) = rewards(task, 0.0, 0.5);
        assert_eq!(rewards(task, 7.0, 0.5).0, fell_without, "{task:?}");
    }
}

#[test]
fn a_fall_pace_floor_charges_the_time_left_at_the_roads_weight_times_it() {
    // A fall at the first step: the pace has seen one step of costs, the floor
    // charges the 43.96 s left at lateral 5 x 0.5 m = 2.5 per s at least.
    let first_reward = |floor_m: f64| {
        let mut config = EnvConfig::paper_reproduction(TaskKind::Stairs);
        config.task.reward.lateral = 5.0;
        config.task.reward.fall_pace_floor_m = floor_m;
        config.task.termination.min_height_m = 0.5;
        let r = run_zero_action(config);
        assert!(r.outcomes.len() == 1 && r.outcomes[0].terminated);
        r.outcomes[0].reward
    };
    // The floor replaces the pace (one step's small costs per s), not adds to it.
    let extra = first_reward(0.0) - first_reward(0.5);
    assert!(extra < 2.5 * 43.96 && extra > 2.4 * 43.96, "{extra}");
}

#[test]
fn straight_task_reproduces_the_walk() {
    let r = run_zero_action(EnvConfig::paper_reproduction(TaskKind::Straight));
    let m = r.metrics.last().unwrap();
    let x = r.poses.last().unwrap()[0];
    assert!((1.08..=1.32).contains(&(x as f64)), "x {x}");
    assert_eq!(m[metric("success")], 1.0);
    assert_eq!(r.outcomes.len(), 600, "24 s at 25 Hz");
}

#[test]
fn turn_task_turns_90_degrees_left() {
    let r = run_zero_action(EnvConfig::paper_reproduction(TaskKind::Turn));
    let m = r.metrics.last().unwrap();
    let yaw = m[metric("yaw")] as f64 / DEG;
    assert!((yaw - 90.0).abs() <= 10.0, "yaw {yaw:.1}");
    assert!(m[metric("deviation")] < 0.06);
    assert_eq!(m[metric("success")], 1.0);
}

/// Steps `env` with zero actions for `steps` control steps; returns the last pose.
fn walk_env(env: &mut Env, steps: usize) -> [f32; POSE_DIM] {
    let mut step = StepRecord::new(env.obs_layout().dim());
    for _ in 0..steps {
        env.step(&[0.0; ACTION_DIM], step.buffers()).unwrap();
    }
    step.pose
}

#[test]
fn zero_residual_is_exactly_the_analytic_gait() {
    use env_core::gait::GaitKind;
    let config = EnvConfig::paper_reproduction(TaskKind::Straight);
    let mut env = Env::new(config.clone(), 0).unwrap();
    walk_env(&mut env, 50);
    let mut walk = env_core::Walk::on_flat_ground(&config.robot, GaitKind::Straight).unwrap();
    walk.run_for(50.0 * config.control_dt_s());
    assert_eq!(
        env.hexapod().body_state(),
        walk.hexapod().body_state(),
        "bit for bit"
    );
}

#[test]
fn zero_foot_residual_follows_the_gait_too() {
    let mut joint = Env::new(EnvConfig::paper_reproduction(TaskKind::Straight), 0).unwrap();
    let mut config = EnvConfig::paper_reproduction(TaskKind::Straight);
    config.task.action.mode = env_core::task::ActionMode::FootResidual;
    let mut foot = Env::new(config, 0).unwrap();
    let (a, b) = (walk_env(&mut joint, 100), walk_env(&mut foot, 100));
    // IK(FK(q)) = q to about 1e-12 rad: the two runs stay within a millimetre.
    assert!(
        (a[0] - b[0]).abs() < 1e-3 && (a[1] - b[1]).abs() < 1e-3,
        "{a:?} vs {b:?}"
    );
    assert!(a[0] > 0.15, "it walked: {a:?}");
}

#[test]
fn joint_absolute_spans_the_limits_and_has_no_gait() {
    let mut config = EnvConfig::paper_reproduction(TaskKind::Straight);
    config.task.action.mode = env_core::task::ActionMode::JointAbsolute;
    config.task.duration_s = 4.0;
    let mut env = Env::new(config, 0).unwrap();
    let pose = walk_env(&mut env, 50);
    // Zero action = mid-range of every joint: the robot does not walk.
    assert!(pose[0].abs() < 0.05, "{pose:?}");
}

fn standing_height_after(config: EnvConfig) -> f64 {
    let mut config = config;
    config.task.phases[0].gait = env_core::gait::GaitKind::Stand;
    let mut env = Env::new(config, 3).unwrap();
    walk_env(&mut env, 25);
    env.hexapod().body_state().position_m[2]
}

#[test]
fn randomisation_changes_the_physics_and_is_off_by_default() {
    let base = EnvConfig::paper_reproduction(TaskKind::Straight);
    let nominal = standing_height_after(base.clone());
    let mut heavy = base.clone();
    heavy.task.randomization.body_mass_scale = [3.0, 3.0];
    let mut weak = base.clone();
    weak.task.randomization.motor_strength_scale = [0.25, 0.25];
    let (heavy, weak) = (standing_height_after(heavy), standing_height_after(weak));
    assert!(
        nominal - heavy > 0.5e-3,
        "a 3x body sags more: {nominal} vs {heavy}"
    );
    assert!(
        nominal - weak > 0.5e-3,
        "half-strength servos sag more: {nominal} vs {weak}"
    );
    // Friction: every foot contact uses the scaled coefficient (a foot at
    // rest: the static one, 0.7 x 0.5). The quasi-static gait barely needs
    // friction on flat ground, so the coefficient is checked, not the walk.
    let mut slippery = base;
    slippery.task.randomization.friction_scale = [0.5, 0.5];
    let mut env = Env::new(slippery, 0).unwrap();
    walk_env(&mut env, 5);
    let frictions: Vec<f32> = env
        .hexapod()
        .world()
        .narrow_phase
        .contact_pairs()
        .flat_map(|pair| pair.solver_manifolds().iter().map(|m| m.data.friction))
        .collect();
    assert!(frictions.len() >= 3, "{frictions:?}");
    assert!(
        frictions.iter().all(|&f| (0.275..=0.35).contains(&f)),
        "{frictions:?}"
    );
}

#[test]
fn reset_noise_moves_the_start_and_follows_the_seed() {
    let mut config = EnvConfig::paper_reproduction(TaskKind::Straight);
    config.task.reset.joint_noise_rad = 0.05;
    config.task.reset.yaw_noise_rad = 0.2;
    let angles = |seed| {
        let env = Env::new(config.clone(), seed).unwrap();
        (
            env.hexapod().joint_angles(),
            env.hexapod().body_state().rpy_rad[2],
        )
    };
    assert_eq!(angles(1), angles(1));
    assert_ne!(angles(1), angles(2));
    let (_, yaw) = angles(1);
    assert!(yaw.abs() <= 0.2 && yaw != 0.0);
}

#[test]
fn the_height_scan_sees_the_first_step() {
    let mut config = EnvConfig::paper_reproduction(TaskKind::Stairs);
    config.task.observation.height_scan = true;
    config.task.observation.scan_forward_m = vec![0.1, 0.4];
    config.task.observation.scan_lateral_m = vec![0.0];
    let mut env = Env::new(config, 0).unwrap();
    let layout = env.obs_layout().clone();
    let scan = layout.range("height_scan").unwrap();
    let mut obs = vec![0.0; layout.dim()];
    env.reset(None, &mut obs);
    let z = env.hexapod().body_state().position_m[2] as f32;
    // 0.1 m ahead is flat ground, 0.4 m ahead is the first 20 mm step (riser at 0.3 m).
    assert!(
        (obs[scan.start] - z).abs() < 1e-4,
        "{:?}",
        &obs[scan.clone()]
    );
    assert!(
        (obs[scan.start + 1] - (z - 0.02)).abs() < 1e-4,
        "{:?}",
        &obs[scan]
    );
}

#[test]
fn the_route_offset_points_at_the_road() {
    // A road 0.1 m to the left of the start; the start pose turned a little.
    let mut config = EnvConfig::paper_reproduction(TaskKind::Straight);
    config.task.route_m = vec![[-1.0, 0.1], [3.0, 0.1]];
    config.task.observation.route_offset = true;
    config.task.reset.yaw_noise_rad = 0.3;
    let mut env = Env::new(config, 3).unwrap();
    let layout = env.obs_layout().clone();
    let offset = layout.range("route_offset").unwrap();
    assert_eq!(offset, 74..76);
    let mut step = StepRecord::new(layout.dim());
    env.reset(None, &mut step.obs);
    let check = |obs: &[f32], pose: [f64; 6], deviation: f32| {
        let [forward, left] = [obs[offset.start], obs[offset.start + 1]];
        let (sin, cos) = pose[5].sin_cos();
        let across = 0.1 - pose[1];
        // The nearest road point is straight across (+y in the world).
        assert!(
            (forward as f64 - sin * across).abs() < 1e-5,
            "{forward} {pose:?}"
        );
        assert!((left as f64 - cos * across).abs() < 1e-5, "{left} {pose:?}");
        assert!((forward.hypot(left) - deviation).abs() < 1e-5);
    };
    let body = env.hexapod().body_state();
    let [x, y, z] = body.position_m;
    let [roll, pitch, yaw] = body.rpy_rad;
    assert!(yaw.abs() > 0.01, "the seed turns the start pose: {yaw}");
    check(
        &step.obs,
        [x, y, z, roll, pitch, yaw],
        env.metrics()[metric("deviation")],
    );
    let start_left = step.obs[offset.start + 1];
    for _ in 0..100 {
        env.step(&[0.0; ACTION_DIM], step.buffers()).unwrap();
        let pose = step.pose.map(f64::from);
        check(&step.obs, pose, step.metrics[metric("deviation")]);
    }
    // The seed turned the robot left, towards the road: walking closed in on it.
    assert!(yaw > 0.0);
    let left = step.obs[offset.start + 1];
    assert!(
        0.0 < left && left < start_left - 0.03,
        "{start_left} -> {left}"
    );
}

#[test]
fn with_the_default_reset_noise_every_seed_is_its_own_episode() {
    // The gait (zero action) on every task, 20 seeds: 20 different episodes;
    // the success rate is the gait's baseline on that task.
    for task in [
        TaskKind::Straight,
        TaskKind::Turn,
        TaskKind::Stairs,
        TaskKind::Course,
    ] {
        let mut ends = Vec::new();
        let mut successes = 0;
        for seed in 0..20 {
            let mut env = Env::new(EnvConfig::builtin(task), seed).unwrap();
            let mut step = StepRecord::new(env.obs_layout().dim());
            loop {
                let outcome = env.step(&[0.0; ACTION_DIM], step.buffers()).unwrap();
                if outcome.terminated || outcome.truncated {
                    break;
                }
            }
            successes += usize::from(step.metrics[metric("success")] == 1.0);
            ends.push(step.pose.map(f32::to_bits));
        }
        ends.sort();
        ends.dedup();
        eprintln!("{task:?}: the gait succeeds on {successes} of 20 seeds");
        assert_eq!(ends.len(), 20, "{task:?}: 20 different episodes");
        assert!(
            successes >= 10,
            "{task:?}: the gait mostly succeeds ({successes}/20)"
        );
    }
}
