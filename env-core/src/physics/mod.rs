//! The hexapod in rapier3d: one multibody of a free body, 18 revolute servos
//! and six spherical feet.
//!
//! Reduced coordinates: the robot is a tree, its joint angles are exact
//! coordinates, and 18 impulse joints on links this light could not hold the
//! stance (docs/BENCHMARKS.md has both). Links are built with every leg
//! straight out (all angles zero, the paper's zero), so each joint coordinate
//! *is* the paper's alpha, beta or gamma; the starting pose is then applied as
//! a displacement of those coordinates.
//!
//! By concern: [`Hexapod`]'s state and readings here; the servo law in
//! `servo.rs`; the slip-dependent friction hook in `friction.rs`; the body's
//! state and its quaternion helpers in `state.rs`; building the multibody in
//! `build.rs`; copying a world in `clone.rs`; placing it anywhere in `place.rs`.

mod build;
mod clone;
mod friction;
mod place;
mod servo;
mod state;
#[cfg(test)]
mod tests;

use rapier3d::prelude::*;

pub use crate::robot::LegAngles;
pub use state::BodyState;

use crate::error::Result;
use crate::robot::mount::NUM_LEGS;
use crate::robot_config::RobotConfig;
pub use build::standing_height;
use build::{configure_integration, insert_body, insert_leg};
pub use friction::SlipFriction;
use servo::ServoJoint;
pub use servo::{ServoGains, ServoMode};
use state::{to_array, to_vector};

const NUM_JOINTS: usize = 3 * NUM_LEGS;
/// Index of a revolute joint's free axis in rapier's 6-dof spatial layout.
const ANGULAR_X: usize = 3;
/// Degrees of freedom of the multibody's free root (the body).
const ROOT_DOFS: usize = 6;

/// One simulated hexapod in its own rapier world.
///
/// Serialisable as a whole (world and servos) for the saved state of `env/snapshot.rs`.
#[derive(serde::Serialize, serde::Deserialize)]
pub struct Hexapod {
    /// Not in a saved state: the environment's ([`Hexapod::adopt_config`]).
    #[serde(skip)]
    config: RobotConfig,
    world: PhysicsWorld,
    friction: SlipFriction,
    body: RigidBodyHandle,
    body_collider: ColliderHandle,
    /// Any joint of the multibody: the handle to reach it.
    multibody: MultibodyJointHandle,
    /// Every joint, leg-major: index `3 * leg + j`, j = alpha, beta, gamma.
    joints: [ServoJoint; NUM_JOINTS],
    feet: [ColliderHandle; NUM_LEGS],
    /// The servo's internal set-point, slewed toward the command at the servo's speed.
    setpoints: [f64; NUM_JOINTS],
    gains: ServoGains,
    /// Each servo's mode in the last step.
    modes: [ServoMode; NUM_JOINTS],
    /// Each servo's law in the last step: constant torque (N m) and damping (N m s/rad).
    laws: [(f64, f64); NUM_JOINTS],
    /// Torque each servo applied in the last step, N m (its speed cap's included).
    torques: [f64; NUM_JOINTS],
    /// Each joint's speed as the last step's solve left it, before the speed cap, rad/s.
    speeds_before_cap: [f64; NUM_JOINTS],
    /// The physics step, s: the config's, or the episode's draw ([`Hexapod::set_dt_s`]).
    dt_s: f64,
    steps: u64,
}

impl Hexapod {
    /// Builds the robot of `config` (validated here) with its legs at
    /// `initial`, facing +x, its lowest foot resting on ground at height
    /// `ground_z_m` of the terrain already in `world`.
    pub fn new(
        config: &RobotConfig,
        mut world: PhysicsWorld,
        ground_z_m: f64,
        initial: &LegAngles,
    ) -> Result<Self> {
        config.validate()?;
        configure_integration(&mut world, config);
        let body_z = ground_z_m + standing_height(config, initial);
        let (body, body_collider) = insert_body(&mut world, config, body_z);
        let mut handles = Vec::with_capacity(NUM_JOINTS);
        let mut feet = Vec::with_capacity(NUM_LEGS);
        for leg in 0..NUM_LEGS {
            let (leg_joints, foot) = insert_leg(&mut world, config, body, leg);
            handles.extend(leg_joints);
            feet.push(foot);
        }
        let joints: Vec<ServoJoint> = handles
            .iter()
            .map(|&(handle, parent, child, axis)| {
                let (multibody, link) = world.multibody_joints.get(handle).expect("just inserted");
                let dof = multibody.link(link).expect("just inserted").assembly_id();
                ServoJoint {
                    link,
                    dof,
                    parent,
                    child,
                    axis,
                }
            })
            .collect();
        let mut hexapod = Hexapod {
            config: config.clone(),
            world,
            friction: SlipFriction::new(config),
            body,
            body_collider,
            multibody: handles[0].0,
            joints: joints
                .try_into()
                .unwrap_or_else(|_| unreachable!("3 joints per leg")),
            feet: feet
                .try_into()
                .unwrap_or_else(|_| unreachable!("one foot per leg")),
            setpoints: [0.0; NUM_JOINTS],
            gains: ServoGains::new(config, 1.0),
            modes: [ServoMode::Track; NUM_JOINTS],
            laws: [(0.0, 0.0); NUM_JOINTS],
            torques: [0.0; NUM_JOINTS],
            speeds_before_cap: [0.0; NUM_JOINTS],
            dt_s: config.physics.dt_s,
            steps: 0,
        };
        hexapod.set_dof_inertia_and_damping();
        hexapod.pose_legs(initial);
        Ok(hexapod)
    }

    /// Puts the robot back at rest: body at (0, 0) facing `yaw_rad`, its
    /// lowest foot on ground at `ground_z_m`, legs at `angles`, clock at zero.
    pub fn set_pose(&mut self, angles: &LegAngles, yaw_rad: f64, ground_z_m: f64) {
        let z = ground_z_m + standing_height(&self.config, angles);
        self.set_pose_at(angles, [0.0, 0.0, z], yaw_rad);
    }

    /// Scales both friction coefficients of the feet (domain randomisation).
    pub fn set_friction_scale(&mut self, scale: f64) {
        let mut config = self.config.clone();
        config.contact.static_friction *= scale;
        config.contact.kinetic_friction *= scale;
        self.friction = SlipFriction::new(&config);
    }

    /// Sets the body's mass to `scale` times the configured mass.
    pub fn set_body_mass_scale(&mut self, scale: f64) {
        let mass = (self.config.body.mass_kg * scale) as Real;
        self.world.colliders[self.body_collider].set_mass(mass);
    }

    /// Scales the servos' gains and stall torque, and so the slope of their
    /// torque-speed line: the no-load speed stays (motor strength randomisation).
    pub fn set_motor_strength_scale(&mut self, scale: f64) {
        self.gains =
            ServoGains::new(&self.config, scale).at_step(self.dt_s, self.config.physics.substeps);
        self.set_dof_inertia_and_damping();
    }

    /// Sets the physics step to `dt_s` seconds (the episode's draw of
    /// `task.randomization.physics_dt_s`): rapier's step and the servos'
    /// per-step slew and spring substep. The environment keeps its control
    /// period by stepping more or fewer times per action.
    pub fn set_dt_s(&mut self, dt_s: f64) {
        self.dt_s = dt_s;
        self.world.integration_parameters.dt = dt_s as Real;
        self.gains = self.gains.at_step(dt_s, self.config.physics.substeps);
    }

    /// Simulated time in s since construction or the last [`Self::set_pose`].
    pub fn time_s(&self) -> f64 {
        self.steps as f64 * self.dt_s
    }

    /// Physics step in s.
    pub fn dt_s(&self) -> f64 {
        self.dt_s
    }

    /// Advances one physics step with the servos commanded to `command`.
    ///
    /// Each command is clamped to its joint limits (a non-finite one to a
    /// limit); each set-point then slews toward it at the servo's speed.
    /// Returns how many legs (0-6) had at least one command clamped.
    pub fn step(&mut self, command: &LegAngles) -> usize {
        let mut clamped = 0;
        let max_step = self.gains.max_step_rad;
        for (leg, leg_command) in command.iter().enumerate() {
            let (wanted, was_clamped) = self.config.joint_limits.clamp(*leg_command);
            clamped += usize::from(was_clamped);
            for (j, &q) in wanted.iter().enumerate() {
                let i = 3 * leg + j;
                self.setpoints[i] += (q - self.setpoints[i]).clamp(-max_step, max_step);
            }
        }
        let start_speeds = self.joint_velocities();
        self.drive_servos(&start_speeds);
        self.world.step_with_events(&self.friction, &());
        self.record_applied_torques(&start_speeds);
        self.cap_joint_speeds();
        self.steps += 1;
        clamped
    }

    /// Body pose and velocities.
    pub fn body_state(&self) -> BodyState {
        let rb = &self.world.bodies[self.body];
        let rotation = rb.rotation();
        let (yaw, pitch, roll) = rotation.to_euler(glamx::EulerRot::ZYX);
        // The free root's dofs, not the rigid body's velocity: after a capped step
        // they hold the cap's reaction, which rapier copies to the body only at
        // the next step's start.
        let v = self.multibody().generalized_velocity();
        BodyState {
            position_m: to_array(rb.translation()),
            rpy_rad: [roll as f64, pitch as f64, yaw as f64],
            linvel_m_s: [0, 1, 2].map(|i| v[i] as f64),
            angvel_rad_s: [3, 4, 5].map(|i| v[i] as f64),
            rotation_xyzw: [rotation.x, rotation.y, rotation.z, rotation.w].map(|c| c as f64),
        }
    }

    /// Measured joint angles in rad.
    pub fn joint_angles(&self) -> LegAngles {
        let multibody = self.multibody();
        self.per_joint(|joint| {
            let link = multibody.link(joint.link).expect("link exists");
            link.joint().coords()[ANGULAR_X] as f64
        })
    }

    /// Measured joint velocities in rad/s.
    pub fn joint_velocities(&self) -> LegAngles {
        let velocities = self.multibody().generalized_velocity();
        self.per_joint(|joint| velocities[joint.dof] as f64)
    }

    /// Torque each servo applied during the last step, N m: its drive, and
    /// where the step's contacts drove the joint past the speed cap, the cap's
    /// impulse over the step.
    pub fn joint_torques_nm(&self) -> LegAngles {
        self.per_joint_index(|i| self.torques[i])
    }

    /// Each joint's speed at the end of the last step's solve, before the
    /// speed cap brought it back, rad/s: what the servo law and the contacts
    /// did, which the cap's clamp would hide.
    pub fn joint_speeds_before_cap(&self) -> LegAngles {
        self.per_joint_index(|i| self.speeds_before_cap[i])
    }

    /// How many servos saturated (drove at their stall torque) in the last step.
    pub fn saturated_servos(&self) -> usize {
        self.modes
            .iter()
            .filter(|m| matches!(m, ServoMode::Saturated(_)))
            .count()
    }

    /// Mechanical power of the servos, sum |torque * joint speed|, W.
    pub fn mechanical_power_w(&self) -> f64 {
        let speeds = self.joint_velocities();
        let speeds = speeds.iter().flatten();
        self.torques
            .iter()
            .zip(speeds)
            .map(|(t, w)| (t * w).abs())
            .sum()
    }

    /// Normal force of the terrain on each foot in N (zero in the air).
    pub fn foot_forces_n(&self) -> [f64; NUM_LEGS] {
        let inv_dt = 1.0 / self.dt_s();
        self.feet.map(|foot| {
            let impulse: Real = self
                .world
                .narrow_phase
                .contact_pairs_with(foot)
                .map(|pair| pair.total_impulse_magnitude())
                .sum();
            impulse as f64 * inv_dt
        })
    }

    /// Centres of the six feet in the world frame, m (from the tibias' poses,
    /// so current even before the first step has moved the colliders).
    pub fn foot_positions_m(&self) -> [[f64; 3]; NUM_LEGS] {
        self.feet.map(|foot| {
            let collider = &self.world.colliders[foot];
            let tibia = collider.parent().expect("a foot is attached to its tibia");
            let local = collider
                .position_wrt_parent()
                .map_or(Vector::ZERO, |p| p.translation);
            to_array(*self.world.bodies[tibia].position() * local)
        })
    }

    /// The rigid bodies of the links, `[coxa, femur, tibia]` per leg, legs 1..6
    /// (read-only use: rendering, inspection).
    ///
    /// A link's frame sits on the joint that drives it and has the body's axes
    /// when every joint angle is zero: the link runs from its frame's origin
    /// along the leg's outward axis (`mounts[leg].leg_axes(leg)[0]`, body
    /// frame) for its length (`leg.l1_m`, `l2_m`, `l3_m`).
    pub fn link_bodies(&self) -> [[RigidBodyHandle; 3]; NUM_LEGS] {
        let multibody = self.multibody();
        std::array::from_fn(|leg| {
            std::array::from_fn(|j| {
                let link = self.joints[3 * leg + j].link;
                multibody
                    .link(link)
                    .expect("link exists")
                    .rigid_body_handle()
            })
        })
    }

    /// Whether the body box touches the terrain.
    pub fn body_touches_terrain(&self) -> bool {
        self.world
            .narrow_phase
            .contact_pairs_with(self.body_collider)
            .any(|pair| pair.has_any_active_contact())
    }

    /// Whether the whole state is finite (rapier quarantines bodies that are not).
    pub fn is_finite(&self) -> bool {
        self.body_state().is_finite()
            && self.joint_angles().iter().flatten().all(|q| q.is_finite())
            && self.world.quarantine().is_empty()
    }

    /// Test hook: makes the body's velocity non-finite, as a physics blow-up would.
    #[doc(hidden)]
    pub fn corrupt_state_for_testing(&mut self) {
        let nan = Real::NAN;
        self.world.bodies[self.body].set_linvel(Vector::new(nan, nan, nan), true);
    }

    /// A push: adds `delta_m_s` (world frame, m/s) to the body's velocity and
    /// `yaw_rate_rad_s` to its turning rate about world z.
    ///
    /// The multibody's state is its generalized velocity, whose first six
    /// entries are the free root's linear and angular velocity in the world
    /// frame (a rigid body's own velocity would be overwritten from it at the
    /// next step).
    pub fn push_body(&mut self, delta_m_s: [f64; 3], yaw_rate_rad_s: f64) {
        let mut velocity = self.multibody_mut().generalized_velocity_mut();
        for (v, dv) in velocity.iter_mut().zip(delta_m_s) {
            *v += dv as Real;
        }
        velocity[5] += yaw_rate_rad_s as Real;
        self.world.bodies[self.body].wake_up(true);
    }

    /// Points gravity along the unit vector `direction` (world frame), at the
    /// robot's `gravity_m_s2`: a tilt of it from -z is flat ground tilted the other way.
    pub fn set_gravity_direction(&mut self, direction: [f64; 3]) {
        let g = self.config.physics.gravity_m_s2;
        self.world.gravity = to_vector(direction.map(|d| d * g));
    }

    /// Test hook: no speed cap (the servo law and the contacts alone), to show
    /// what the cap holds back.
    #[doc(hidden)]
    pub fn disable_speed_cap_for_testing(&mut self) {
        self.gains.speed_cap = f64::INFINITY;
    }

    /// Test hook: sets the body's linear velocity in m/s (world frame).
    #[doc(hidden)]
    pub fn set_body_linvel_for_testing(&mut self, linvel_m_s: [f64; 3]) {
        let mut velocity = self.multibody_mut().generalized_velocity_mut();
        for (v, set) in velocity.iter_mut().zip(linvel_m_s) {
            *v = set as Real;
        }
        self.world.bodies[self.body].wake_up(true);
    }

    /// The rapier world, for terrain queries and tests.
    pub fn world(&self) -> &PhysicsWorld {
        &self.world
    }

    /// The rapier world, mutably: for terrain changes between episodes only
    /// (the robot's bodies and joints are this type's to change).
    pub fn world_mut(&mut self) -> &mut PhysicsWorld {
        &mut self.world
    }

    fn multibody(&self) -> &Multibody {
        self.world
            .multibody_joints
            .get(self.multibody)
            .expect("robot multibody")
            .0
    }

    fn multibody_mut(&mut self) -> &mut Multibody {
        self.world
            .multibody_joints
            .get_mut(self.multibody)
            .expect("robot multibody")
            .0
    }

    fn per_joint(&self, read: impl Fn(&ServoJoint) -> f64) -> LegAngles {
        self.per_joint_index(|i| read(&self.joints[i]))
    }

    fn per_joint_index(&self, read: impl Fn(usize) -> f64) -> LegAngles {
        std::array::from_fn(|leg| std::array::from_fn(|j| read(3 * leg + j)))
    }

    /// Moves every leg to `angles` (coordinates, not motors) and holds the
    /// servos' set-points there; the body keeps its pose.
    fn pose_legs(&mut self, angles: &LegAngles) {
        self.setpoints = std::array::from_fn(|i| angles[i / 3][i % 3]);
        let joints = self.joints;
        let multibody = self
            .world
            .multibody_joints
            .get_mut(self.multibody)
            .expect("robot")
            .0;
        for (i, joint) in joints.iter().enumerate() {
            let link = multibody.link_mut(joint.link).expect("link exists");
            let current = link.joint.coords()[ANGULAR_X];
            link.joint
                .apply_displacement(&[angles[i / 3][i % 3] as Real - current]);
        }
        multibody.forward_kinematics(&self.world.bodies, true);
        multibody.update_rigid_bodies(&mut self.world.bodies, true);
    }
}
