//! What a learned policy cannot exploit: the servos' torque-speed envelope and
//! the leg links' collisions with the terrain.

use env_core::env::{Env, EnvConfig, StepRecord, ACTION_DIM};
use env_core::gait::{AnalyticGait, GaitKind};
use env_core::physics::{Hexapod, LegAngles};
use env_core::task::{ActionMode, TaskKind};
use env_core::terrain::{flat_ground, ROBOT_GROUP, TERRAIN_GROUP};
use env_core::RobotConfig;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rapier3d::prelude::*;

/// Bang-bang joint-absolute actions: every joint at -1 or +1 (its limits),
/// each sign drawn afresh every 3 control steps.
fn bang_bang(rng: &mut ChaCha8Rng, step: usize, action: &mut [f32; ACTION_DIM]) {
    if step % 3 == 0 {
        for a in action.iter_mut() {
            *a = if rng.random_bool(0.5) { 1.0 } else { -1.0 };
        }
    }
}

/// What `steps` control steps of bang-bang actions on the stairs (every joint
/// driven to one of its limits) do to the joints, over as many episodes as that
/// takes.
struct BangBang {
    /// Every joint's speed at every control step's end, rad/s.
    speeds: Vec<f64>,
    /// The largest angle a joint turned through in one control step, over the
    /// control period, rad/s: what the positions did, not only the velocities.
    fastest_turn: f64,
    /// Servo-steps with the drive at its torque limit.
    saturated: usize,
    /// Every joint's speed at every control step's end before the speed cap, rad/s.
    speeds_before_cap: Vec<f64>,
}

fn bang_bang_run(steps: usize, capped: bool) -> BangBang {
    let mut config = EnvConfig::builtin(TaskKind::Stairs);
    config.task.action.mode = ActionMode::JointAbsolute;
    let mut env = Env::new(config, 7).unwrap();
    if !capped {
        env.disable_speed_cap_for_testing();
    }
    let mut record = StepRecord::new(env.obs_layout().dim());
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let mut action = [0.0; ACTION_DIM];
    let control_dt = env.config().control_dt_s();
    let mut angles = env.hexapod().joint_angles();
    let mut run = BangBang {
        speeds: vec![],
        fastest_turn: 0.0,
        saturated: 0,
        speeds_before_cap: vec![],
    };
    for step in 0..steps {
        bang_bang(&mut rng, step, &mut action);
        let outcome = env.step(&action, record.buffers()).unwrap();
        let hexapod = env.hexapod();
        let speeds = hexapod.joint_velocities();
        run.speeds.extend(speeds.iter().flatten().map(|w| w.abs()));
        let before = hexapod.joint_speeds_before_cap();
        run.speeds_before_cap
            .extend(before.iter().flatten().map(|w| w.abs()));
        let now = hexapod.joint_angles();
        for (a, b) in now.iter().flatten().zip(angles.iter().flatten()) {
            run.fastest_turn = run.fastest_turn.max((a - b).abs() / control_dt);
        }
        angles = now;
        run.saturated += hexapod.saturated_servos();
        assert!(!outcome.physics_error, "step {step}: {outcome:?}");
        if outcome.terminated || outcome.truncated {
            env.reset(None, &mut record.obs);
            angles = env.hexapod().joint_angles();
        }
    }
    run
}

#[test]
fn bang_bang_actions_keep_the_joints_within_1_1_x_the_no_load_speed() {
    // v0 (no torque-speed line): 18.5 rad/s at most, 25 % of joint-steps above
    // 1.1 x the 6 rad/s no-load speed. The drive cannot push a joint past the
    // line, the speed limiter brakes an overhauled one, and the gearbox's cap
    // (1 + overspeed_margin = 1.1 x) stops what the contacts of a slammed leg add.
    let steps = 1200;
    let run = bang_bang_run(steps, true);
    let no_load = RobotConfig::default().servo.speed_limit_rad_s;
    let fastest = run.speeds.iter().copied().fold(0.0, f64::max);
    let over = run
        .speeds
        .iter()
        .filter(|&&w| w > 1.1 * no_load + 1e-4)
        .count();
    eprintln!(
        "bang-bang, {steps} steps: fastest joint {fastest:.3} rad/s, {over} joint-steps \
         above 1.1 x the no-load speed; fastest turn over a control step {:.2} rad/s; \
         {} servo-steps saturated",
        run.fastest_turn, run.saturated
    );
    assert!(
        run.saturated > steps,
        "the actions saturate the servos ({})",
        run.saturated
    );
    assert_eq!(over, 0, "fastest joint {fastest} rad/s");
    assert!(fastest > no_load, "the cap was reached: {fastest}");
    // The angles: rapier moves positions with its contacts' and joint limits'
    // stabilising (bias) velocities as well, which the velocities then drop, so a
    // joint can turn a little further in a step than its speed says (1.15 x at
    // most, in 8 of 21,600 joint-steps when the cap landed).
    assert!(
        run.fastest_turn < 1.2 * no_load,
        "fastest turn {} rad/s",
        run.fastest_turn
    );
}

#[test]
fn the_servo_law_not_the_cap_keeps_bang_bang_joints_near_the_no_load_speed() {
    // What the cap clamps cannot show a broken servo law: the speeds before the
    // cap can. A law that let the drive run away would put many joint-steps far
    // past the cap; the limiter and the back-EMF leave a few just past it, from
    // a leg slammed into a riser (0.2 % of joint-steps, 1.4 x the no-load speed).
    let steps = 1200;
    let run = bang_bang_run(steps, true);
    let no_load = RobotConfig::default().servo.speed_limit_rad_s;
    let cap = 1.1 * no_load;
    let over = run
        .speeds_before_cap
        .iter()
        .filter(|&&w| w > cap + 1e-4)
        .count();
    let share = over as f64 / run.speeds_before_cap.len() as f64;
    let fastest = run.speeds_before_cap.iter().copied().fold(0.0, f64::max);
    eprintln!(
        "before the cap: {over} joint-steps past it ({:.3} %), fastest {fastest:.2} rad/s",
        100.0 * share
    );
    assert!(
        share < 0.01,
        "{:.3} % of joint-steps past the cap before it",
        100.0 * share
    );
    assert!(
        fastest < 2.0 * no_load,
        "fastest joint before the cap: {fastest} rad/s"
    );
}

#[test]
fn the_caps_brake_is_the_servos_torque_and_its_work_is_charged() {
    // The first control step of the bang-bang run in which the cap acts, taken
    // again from the state before it with the cap off: the capped step reports
    // a braking torque on the capped joint that the uncapped one does not.
    let mut config = EnvConfig::builtin(TaskKind::Stairs);
    config.task.action.mode = ActionMode::JointAbsolute;
    let mut env = Env::new(config, 7).unwrap();
    let mut record = StepRecord::new(env.obs_layout().dim());
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let mut action = [0.0; ACTION_DIM];
    let cap = 1.1 * RobotConfig::default().servo.speed_limit_rad_s;
    for step in 0..1200 {
        bang_bang(&mut rng, step, &mut action);
        let before = env.clone();
        let outcome = env.step(&action, record.buffers()).unwrap();
        if outcome.terminated || outcome.truncated {
            env.reset(None, &mut record.obs);
            continue;
        }
        let speeds = env.hexapod().joint_speeds_before_cap();
        let Some(joint) = (0..18).find(|&i| speeds[i / 3][i % 3].abs() > cap + 1e-3) else {
            continue;
        };
        // The cap acts on the last physics step of the control step: compare that one.
        let mut uncapped = before;
        uncapped.disable_speed_cap_for_testing();
        uncapped.step(&action, record.buffers()).unwrap();
        let (l, j) = (joint / 3, joint % 3);
        let speed = speeds[l][j];
        let with_cap = env.hexapod().joint_torques_nm()[l][j];
        let without = uncapped.hexapod().joint_torques_nm()[l][j];
        eprintln!(
            "step {step}, joint {joint}: {speed:.2} rad/s before the cap; torque {with_cap:.3} \
             N m with it, {without:.3} without"
        );
        // The cap brakes: its torque opposes the excess speed.
        assert!(
            (with_cap - without) * speed.signum() < -0.05,
            "{with_cap} vs {without} at {speed} rad/s"
        );
        return;
    }
    panic!("the cap never acted in 1200 bang-bang steps");
}

#[test]
fn without_the_cap_slammed_joints_pass_it() {
    // The cap's own test above can fail: the same run with the cap off has
    // joint-steps past 1.1 x the no-load speed at the step's end.
    let run = bang_bang_run(1200, false);
    let no_load = RobotConfig::default().servo.speed_limit_rad_s;
    let over = run
        .speeds
        .iter()
        .filter(|&&w| w > 1.1 * no_load + 1e-4)
        .count();
    eprintln!("no cap: {over} joint-steps past 1.1 x the no-load speed");
    assert!(
        over > 0,
        "the servo law alone held every joint under the cap"
    );
}

#[test]
fn a_saturated_servo_follows_the_torque_speed_line() {
    // One joint of a lifted leg driven far from its angle: the drive saturates
    // and the joint's speed settles below the no-load speed, the torque on the line.
    let (config, stance) = standing_config();
    let mut hexapod = Hexapod::new(&config, flat_ground(0.7), 0.0, &stance).unwrap();
    let mut command = lifted(&stance, 1);
    settle(&mut hexapod, &command, 50);
    command[1][0] = 1.2; // leg 2's root joint, from about 0 rad
    let servo = &config.servo;
    let b = servo.back_emf_nms_per_rad();
    let mut fastest = 0.0_f64;
    for _ in 0..15 {
        hexapod.step(&command);
        let w = hexapod.joint_velocities()[1][0];
        let torque = hexapod.joint_torques_nm()[1][0];
        fastest = fastest.max(w.abs());
        if hexapod.joint_angles()[1][0] < 0.8 {
            // Saturated and turning toward the command: on the line.
            let on_line = servo.torque_limit_nm - b * w;
            // The line at the step's free speed (before contacts and limits),
            // which differs from its end speed by the legs' coupling.
            assert!((torque - on_line).abs() < 0.02, "{torque} vs {on_line}");
        }
    }
    assert!(
        fastest > 0.5 * servo.speed_limit_rad_s,
        "it turned: {fastest}"
    );
    assert!(
        fastest <= servo.speed_limit_rad_s,
        "{fastest} rad/s, no-load {}",
        servo.speed_limit_rad_s
    );
}

fn standing_config() -> (RobotConfig, LegAngles) {
    let config = RobotConfig::default();
    let stance = AnalyticGait::new(GaitKind::Stand, &config)
        .joint_targets(0.0)
        .angles;
    (config, stance)
}

/// The stance with `leg` (0-based) lifted clear of the ground.
fn lifted(stance: &LegAngles, leg: usize) -> LegAngles {
    let mut command = *stance;
    command[leg][1] += 0.5;
    command
}

fn settle(hexapod: &mut Hexapod, command: &LegAngles, steps: usize) {
    for _ in 0..steps {
        hexapod.step(command);
    }
}

/// Midpoint of leg 1's tibia (knee to foot), world frame.
fn tibia_middle(hexapod: &Hexapod) -> [f64; 3] {
    let tibia = hexapod.link_bodies()[0][2];
    let knee = hexapod.world().bodies[tibia].translation();
    let foot = hexapod.foot_positions_m()[0];
    [0, 1, 2].map(|k| 0.5 * (knee[k] as f64 + foot[k]))
}

/// Swings the lifted leg 1's root joint toward 0.9 rad from where it stands,
/// for 1 s; returns the tibia's midpoint at every step.
fn swing_leg_1(world: PhysicsWorld) -> Vec<[f64; 3]> {
    let (config, stance) = standing_config();
    let mut hexapod = Hexapod::new(&config, world, 0.0, &stance).unwrap();
    let mut command = lifted(&stance, 0);
    settle(&mut hexapod, &command, 50);
    command[0][0] = hexapod.joint_angles()[0][0] + 0.9;
    (0..50)
        .map(|_| {
            hexapod.step(&command);
            tibia_middle(&hexapod)
        })
        .collect()
}

/// Largest coordinate difference (the box metric), m.
fn box_distance(a: [f64; 3], b: [f64; 3]) -> f64 {
    (0..3).map(|k| (a[k] - b[k]).abs()).fold(0.0, f64::max)
}

/// Distance from `p` to the cube of half-size `half` centred on `centre`, m.
fn distance_to_cube(p: [f64; 3], centre: [f64; 3], half: f64) -> f64 {
    let outside = (0..3).map(|k| ((p[k] - centre[k]).abs() - half).max(0.0));
    outside.map(|d| d * d).sum::<f64>().sqrt()
}

#[test]
fn a_tibia_driven_into_a_riser_stops_at_it() {
    // Free swing: the block is put where the tibia's middle is halfway through it.
    let free = swing_leg_1(flat_ground(0.7));
    let centre = free[free.len() / 8];
    let half = 0.02;
    let mut world = flat_ground(0.7);
    let block = ColliderBuilder::cuboid(half as Real, half as Real, half as Real)
        .translation(Vector::new(
            centre[0] as Real,
            centre[1] as Real,
            centre[2] as Real,
        ))
        .collision_groups(InteractionGroups::new(
            TERRAIN_GROUP,
            ROBOT_GROUP,
            InteractionTestMode::And,
        ));
    world.colliders.insert(block);
    let blocked = swing_leg_1(world);
    // The tibia's axis stays outside the block (pressed by the stalled servo,
    // about 20 N, rapier's soft contact lets the 6 mm capsule in by 3-4 mm), and
    // it stops: its middle ends where it met the block, not where the free
    // swing took it.
    let radius = RobotConfig::default().links.collision_radius_m;
    let closest = blocked
        .iter()
        .map(|&p| distance_to_cube(p, centre, half))
        .fold(f64::INFINITY, f64::min);
    let (free_end, blocked_end) = (free[free.len() - 1], blocked[blocked.len() - 1]);
    eprintln!(
        "tibia middle: closest to the block {closest:.4} m (capsule radius {radius} m); \
         ends {:.4} m from the free swing's end",
        box_distance(free_end, blocked_end)
    );
    assert!(closest > 0.25 * radius, "{closest} m");
    assert!(box_distance(free_end, blocked_end) > 0.02);
}
