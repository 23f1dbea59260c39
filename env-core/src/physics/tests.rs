use super::*;
use crate::gait::{AnalyticGait, GaitKind};
use crate::robot::kinematics::forward_kinematics;
use crate::terrain;

fn standing() -> (RobotConfig, LegAngles, Hexapod) {
    let config = RobotConfig::default();
    let stance = AnalyticGait::new(GaitKind::Stand, &config)
        .joint_targets(0.0)
        .angles;
    let world = terrain::flat_ground(config.contact.static_friction);
    let hexapod = Hexapod::new(&config, world, 0.0, &stance).unwrap();
    (config, stance, hexapod)
}

#[test]
fn friction_blends_from_static_to_kinetic() {
    let friction = SlipFriction::new(&RobotConfig::default());
    assert_eq!(friction.coefficient(0.0), 0.7);
    assert_eq!(friction.coefficient(0.1), 0.7);
    assert!((friction.coefficient(0.55) - 0.625).abs() < 1e-6);
    assert_eq!(friction.coefficient(1.0), 0.55);
    assert_eq!(friction.coefficient(5.0), 0.55);
}

#[test]
fn built_feet_sit_where_the_kinematics_put_them() {
    let (config, stance, hexapod) = standing();
    let body = hexapod.body_state().position_m;
    for (leg, foot) in hexapod.foot_positions_m().iter().enumerate() {
        let p_leg = forward_kinematics(&config.leg, stance[leg]);
        let p_body = config.mounts[leg].leg_to_body(leg, p_leg);
        for k in 0..3 {
            let expected = body[k] + p_body[k];
            assert!(
                (foot[k] - expected).abs() < 1e-6,
                "leg {} axis {k}",
                leg + 1
            );
        }
        assert!(
            (foot[2] - config.links.foot_radius_m).abs() < 1e-6,
            "foot on the ground"
        );
    }
    assert_eq!(
        hexapod.joint_angles(),
        stance.map(|q| q.map(|a| a as Real as f64))
    );
}

#[test]
fn standing_feet_carry_the_weight() {
    let (config, stance, mut hexapod) = standing();
    for _ in 0..50 {
        hexapod.step(&stance);
    }
    let total: f64 = hexapod.foot_forces_n().iter().sum();
    let weight = config.total_mass_kg() * config.physics.gravity_m_s2;
    assert!(
        (total - weight).abs() < 0.01 * weight,
        "{total} N vs {weight} N"
    );
}

#[test]
fn a_heavier_body_loads_the_feet_more() {
    let (config, stance, mut hexapod) = standing();
    hexapod.set_body_mass_scale(3.0);
    for _ in 0..50 {
        hexapod.step(&stance);
    }
    let total: f64 = hexapod.foot_forces_n().iter().sum();
    let weight = (config.total_mass_kg() + 2.0 * config.body.mass_kg) * config.physics.gravity_m_s2;
    assert!(
        (total - weight).abs() < 0.01 * weight,
        "{total} N vs {weight} N"
    );
}

#[test]
fn the_friction_hook_sets_every_foot_contact() {
    let (_, stance, mut hexapod) = standing();
    for _ in 0..5 {
        hexapod.step(&stance);
    }
    let world = hexapod.world();
    let mut contacts = 0;
    for foot in hexapod.feet {
        for pair in world.narrow_phase.contact_pairs_with(foot) {
            for manifold in pair.solver_manifolds() {
                assert_eq!(manifold.data.friction, 0.7, "a still foot sticks");
                contacts += 1;
            }
        }
    }
    assert!(contacts >= 6, "{contacts} manifolds");
}

#[test]
fn a_non_finite_command_is_clamped_not_propagated() {
    let (_, stance, mut hexapod) = standing();
    let mut command = stance;
    command[2][1] = f64::NAN;
    command[2][2] = f64::NAN;
    command[4][0] = 10.0;
    let clamped = hexapod.step(&command);
    assert_eq!(clamped, 2, "legs 3 and 5");
    assert!(hexapod.is_finite());
    assert!(hexapod
        .joint_angles()
        .iter()
        .flatten()
        .all(|q| q.is_finite()));
}

#[test]
fn torque_never_exceeds_the_limit() {
    let (config, stance, mut hexapod) = standing();
    let mut command = stance;
    for leg in &mut command {
        leg[1] += 1.0; // far from where the legs are: saturate
    }
    for _ in 0..20 {
        hexapod.step(&command);
        let limit = config.servo.torque_limit_nm;
        assert!(hexapod
            .joint_torques_nm()
            .iter()
            .flatten()
            .all(|t| t.abs() <= limit + 1e-9));
    }
}

#[test]
fn the_body_has_no_hidden_damping() {
    let (_, _, hexapod) = standing();
    let damping = hexapod.multibody().damping();
    assert!(damping.rows(0, ROOT_DOFS).iter().all(|&d| d == 0.0));
}
