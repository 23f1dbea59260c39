//! Building the multibody: integration parameters, the body, the legs' links,
//! their colliders and the feet.

use rapier3d::prelude::*;

use super::state::to_vector;
use crate::robot::kinematics::forward_kinematics;
use crate::robot::mount::NUM_LEGS;
use crate::robot::LegAngles;
use crate::robot_config::RobotConfig;
use crate::terrain::{ROBOT_GROUP, TERRAIN_GROUP};

pub(super) fn configure_integration(world: &mut PhysicsWorld, config: &RobotConfig) {
    let physics = &config.physics;
    let contact = &config.contact;
    world.gravity = Vector::new(0.0, 0.0, -physics.gravity_m_s2 as Real);
    let params = &mut world.integration_parameters;
    params.dt = physics.dt_s as Real;
    params.num_solver_iterations = physics.substeps;
    params.length_unit = physics.length_unit_m as Real;
    // Feet touch fixed terrain only, so the "static" softness is the one used;
    // both get the configured values.
    let softness = SpringCoefficients::new(
        contact.natural_frequency_hz as Real,
        contact.damping_ratio as Real,
    );
    params.contact_softness = softness;
    params.static_contact_softness = softness;
}

/// Height of the body centre above the ground when the lowest foot touches it.
pub fn standing_height(config: &RobotConfig, initial: &LegAngles) -> f64 {
    let lowest_foot = (0..NUM_LEGS)
        .map(|leg| {
            let p_leg = forward_kinematics(&config.leg, initial[leg]);
            config.mounts[leg].leg_to_body(leg, p_leg)[2]
        })
        .fold(f64::INFINITY, f64::min);
    config.links.foot_radius_m - lowest_foot
}

/// Robot colliders touch the terrain only: no self-collision.
pub(super) fn robot_groups() -> InteractionGroups {
    InteractionGroups::new(ROBOT_GROUP, TERRAIN_GROUP, InteractionTestMode::And)
}

pub(super) fn insert_body(
    world: &mut PhysicsWorld,
    config: &RobotConfig,
    z: f64,
) -> (RigidBodyHandle, ColliderHandle) {
    let [hx, hy, hz] = config.body.size_m.map(|s| (s / 2.0) as Real);
    let body = RigidBodyBuilder::dynamic()
        .translation(Vector::new(0.0, 0.0, z as Real))
        .can_sleep(false);
    let collider = ColliderBuilder::cuboid(hx, hy, hz)
        .mass(config.body.mass_kg as Real)
        .collision_groups(robot_groups())
        .friction(config.contact.kinetic_friction as Real);
    world.insert(body, collider)
}

/// A joint as built: its handle, the parent and child links, and its axis in
/// the child's frame.
pub(super) type BuiltJoint = (
    MultibodyJointHandle,
    RigidBodyHandle,
    RigidBodyHandle,
    Vector,
);

/// Adds coxa, femur and tibia (with its foot) of one leg, straight out along
/// the leg's outward axis, every link with the body's orientation; each link
/// collides with the terrain as a capsule from its joint to the next.
pub(super) fn insert_leg(
    world: &mut PhysicsWorld,
    config: &RobotConfig,
    body: RigidBodyHandle,
    leg: usize,
) -> ([BuiltJoint; 3], ColliderHandle) {
    let mount = &config.mounts[leg];
    let u = to_vector(mount.leg_axes(leg)[0]);
    // Positive beta and gamma raise the outer link: they rotate u toward +z.
    let pitch_axis = u.cross(Vector::Z);
    let axes = [
        to_vector(mount.alpha_axis_body(leg)),
        pitch_axis,
        pitch_axis,
    ];
    let lengths = [config.leg.l1_m, config.leg.l2_m, config.leg.l3_m];
    let masses = [
        config.links.coxa_mass_kg,
        config.links.femur_mass_kg,
        config.links.tibia_mass_kg,
    ];
    let ranges = config.joint_limits.ranges();

    let mut parent = body;
    let mut anchor_in_parent = to_vector(mount.position_m);
    let mut origin = world.bodies[body].translation() + anchor_in_parent;
    let mut handles = Vec::with_capacity(3);
    let mut tip = Vector::ZERO;
    for j in 0..3 {
        tip = u * lengths[j] as Real;
        let link = RigidBodyBuilder::dynamic()
            .translation(origin) // a link's frame sits on the joint that drives it
            .can_sleep(false)
            .additional_mass_properties(capsule_mass(masses[j], tip, config.links.radius_m));
        let child = world.insert_body(link);
        let [lo, hi] = ranges[j];
        let joint = RevoluteJointBuilder::new(axes[j])
            .local_anchor1(anchor_in_parent)
            .local_anchor2(Vector::ZERO)
            .limits([lo as Real, hi as Real])
            .contacts_enabled(false);
        let handle = world.multibody_joints.insert(parent, child, joint, true);
        let handle = handle.expect("a fresh link has no parent yet");
        handles.push((handle, parent, child, axes[j]));
        // The tibia's capsule stops where the foot's ball takes over, so that a
        // foot on the ground does not keep a (costly) contact pair for its shin.
        let collider_end = if j == 2 {
            let clear = config.links.foot_radius_m + config.links.collision_radius_m;
            tip * (1.0 - clear / lengths[j]) as Real
        } else {
            tip
        };
        insert_link_collider(world, config, child, collider_end);
        parent = child;
        anchor_in_parent = tip;
        origin += tip;
    }
    let foot = insert_foot(world, config, parent, tip);
    let handles = handles
        .try_into()
        .unwrap_or_else(|_| unreachable!("three joints"));
    (handles, foot)
}

/// Mass properties of a capsule of total mass `mass_kg` from the origin to `tip`.
pub(super) fn capsule_mass(mass_kg: f64, tip: Vector, radius_m: f64) -> MassProperties {
    let radius = radius_m as Real;
    let unit = MassProperties::from_capsule(1.0, Vector::ZERO, tip, radius);
    MassProperties::from_capsule(mass_kg as Real / unit.mass(), Vector::ZERO, tip, radius)
}

/// The link's capsule from its frame's origin (its joint) to `tip`; massless
/// (the link's mass is set apart). A link on the ground slides with the feet's
/// friction model.
pub(super) fn insert_link_collider(
    world: &mut PhysicsWorld,
    config: &RobotConfig,
    link: RigidBodyHandle,
    tip: Vector,
) {
    let radius = config.links.collision_radius_m as Real;
    let capsule = ColliderBuilder::capsule_from_endpoints(Vector::ZERO, tip, radius)
        .density(0.0)
        .friction(config.contact.static_friction as Real)
        .collision_groups(robot_groups())
        .active_hooks(ActiveHooks::MODIFY_SOLVER_CONTACTS);
    world
        .colliders
        .insert_with_parent(capsule, link, &mut world.bodies);
}

pub(super) fn insert_foot(
    world: &mut PhysicsWorld,
    config: &RobotConfig,
    tibia: RigidBodyHandle,
    at: Vector,
) -> ColliderHandle {
    let foot = ColliderBuilder::ball(config.links.foot_radius_m as Real)
        .translation(at)
        .density(0.0) // the tibia's mass includes the foot
        .friction(config.contact.static_friction as Real)
        .collision_groups(robot_groups())
        .active_hooks(ActiveHooks::MODIFY_SOLVER_CONTACTS);
    world
        .colliders
        .insert_with_parent(foot, tibia, &mut world.bodies)
}
