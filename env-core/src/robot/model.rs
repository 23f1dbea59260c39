//! The hexapod in rapier3d: one multibody of a free body, 18 revolute servos
//! and six spherical feet.
//!
//! Reduced coordinates: the robot is a tree, its joint angles are exact
//! coordinates, and 18 impulse joints on links this light could not hold the
//! stance (docs/BENCHMARKS.md has both). Links are built with every leg
//! straight out (all angles zero, the paper's zero), so each joint coordinate
//! *is* the paper's alpha, beta or gamma; the starting pose is then applied as
//! a displacement of those coordinates.

use rapier3d::prelude::*;

use crate::config::RobotConfig;
use crate::error::Result;
use crate::robot::kinematics::forward_kinematics;
use crate::robot::mount::NUM_LEGS;
use crate::terrain::{ROBOT_GROUP, TERRAIN_GROUP};

/// Joint angles of the six legs, `[alpha, beta, gamma]` per leg, rad, legs 1..6.
pub type LegAngles = [[f64; 3]; NUM_LEGS];

const NUM_JOINTS: usize = 3 * NUM_LEGS;
/// Index of a revolute joint's free axis in rapier's 6-dof spatial layout.
const ANGULAR_X: usize = 3;
/// Degrees of freedom of the multibody's free root (the body).
const ROOT_DOFS: usize = 6;

/// One simulated hexapod in its own rapier world.
pub struct Hexapod {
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
    /// Torque each servo applied in the last step, N m.
    torques: [f64; NUM_JOINTS],
    steps: u64,
}

/// Where a joint lives in the multibody, and the two links it turns.
#[derive(Clone, Copy, Debug)]
struct ServoJoint {
    link: usize,
    dof: usize,
    parent: RigidBodyHandle,
    child: RigidBodyHandle,
    /// The joint's axis in the child link's frame.
    axis: Vector,
}

/// The servo law of [`crate::config::ServoConfig`], scaled by the motor strength.
#[derive(Clone, Copy, Debug)]
struct ServoGains {
    stiffness: f64,
    /// Damping while tracking (back-EMF and derivative gain), N m s/rad.
    damping: f64,
    /// Stall torque, N m.
    max_torque: f64,
    /// Slope of the torque-speed line, N m s/rad.
    back_emf: f64,
    /// No-load speed, rad/s.
    max_speed: f64,
    /// Slope of the speed limiter's braking line beyond the no-load speed, N m s/rad.
    brake: f64,
    max_step_rad: f64,
    /// rapier's substep, s: its implicit spring damps by `stiffness * substep_s`.
    substep_s: f64,
}

impl ServoGains {
    fn new(config: &RobotConfig, strength: f64) -> Self {
        let (servo, physics) = (&config.servo, &config.physics);
        ServoGains {
            stiffness: servo.stiffness_nm_per_rad * strength,
            damping: servo.damping_nms_per_rad * strength,
            max_torque: servo.torque_limit_nm * strength,
            back_emf: servo.back_emf_nms_per_rad() * strength,
            max_speed: servo.speed_limit_rad_s,
            brake: servo.back_emf_nms_per_rad() * strength / servo.overspeed_margin,
            max_step_rad: servo.speed_limit_rad_s * physics.dt_s,
            substep_s: physics.dt_s / physics.substeps as f64,
        }
    }

    /// What the servo does this step from angle `q` and speed `w`: the
    /// controller's drive (its voltage, as a torque) is the PD law plus the
    /// back-EMF it must overcome; within the stall torque it tracks, beyond
    /// it the drive saturates.
    ///
    /// At or beyond the no-load speed, a drive that would keep the joint going
    /// gives way to the speed limiter, which brakes along a line from zero at the
    /// no-load speed to the stall torque at `1 + overspeed_margin` times it (or
    /// at full reverse drive, if that brakes harder): a load that overhauls the
    /// motor cannot run the joint away.
    fn mode(&self, setpoint: f64, q: f64, w: f64) -> ServoMode {
        let drive = self.stiffness * (setpoint - q) - (self.damping - self.back_emf) * w;
        if w.abs() >= self.max_speed && drive * w > 0.0 {
            let full_reverse = -self.max_torque.copysign(w) - self.back_emf * w;
            let limiter = self.brake * (self.max_speed.copysign(w) - w);
            if limiter.abs() < full_reverse.abs() {
                ServoMode::SpeedLimit(self.max_speed.copysign(w))
            } else {
                ServoMode::Saturated(-self.max_torque.copysign(w))
            }
        } else if drive.abs() <= self.max_torque {
            ServoMode::Track
        } else {
            ServoMode::Saturated(self.max_torque.copysign(drive))
        }
    }

    /// The constant part of a mode's torque (N m) and its damping (N m s/rad),
    /// applied implicitly: torque = constant - damping * speed (tracking's
    /// constant is the spring's at the step's start, `stiffness * (setpoint - q)`).
    fn law(&self, mode: ServoMode, setpoint: f64, q: f64) -> (f64, f64) {
        match mode {
            ServoMode::Track => (self.stiffness * (setpoint - q), self.damping),
            ServoMode::Saturated(drive) => (drive, self.back_emf),
            ServoMode::SpeedLimit(speed) => (self.brake * speed, self.brake),
        }
    }
}

/// How a servo acts during one physics step.
#[derive(Clone, Copy, Debug, PartialEq)]
enum ServoMode {
    /// The PD law, as rapier's implicit joint spring and the dof's damping.
    Track,
    /// A constant drive of this torque, N m, less the back-EMF (the dof's damping).
    Saturated(f64),
    /// The speed limiter toward this speed, rad/s: braking, implicit in the speed.
    SpeedLimit(f64),
}

/// Body pose and velocity in the world frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BodyState {
    /// Position of the torso's centre (its centre of mass) in m.
    pub position_m: [f64; 3],
    /// Roll, pitch, yaw in rad (yaw about world z, then pitch, then roll).
    pub rpy_rad: [f64; 3],
    /// Linear velocity in m/s, world frame.
    pub linvel_m_s: [f64; 3],
    /// Angular velocity in rad/s, world frame.
    pub angvel_rad_s: [f64; 3],
    /// Orientation as a unit quaternion `[x, y, z, w]`.
    pub rotation_xyzw: [f64; 4],
}

impl BodyState {
    /// `v` (world frame) expressed in the body frame.
    pub fn world_to_body(&self, v: [f64; 3]) -> [f64; 3] {
        let [x, y, z, w] = self.rotation_xyzw;
        // Rotate by the conjugate quaternion: v' = v + w t + r x t, t = 2 r x v, r = -(x, y, z).
        let r = [-x, -y, -z];
        let t = cross(r, v).map(|c| 2.0 * c);
        let rt = cross(r, t);
        [0, 1, 2].map(|i| v[i] + w * t[i] + rt[i])
    }

    /// Angle in rad between the body's up axis and world up.
    pub fn tilt_rad(&self) -> f64 {
        let up = self.world_to_body([0.0, 0.0, 1.0]);
        up[2].clamp(-1.0, 1.0).acos()
    }

    /// Whether every number is finite.
    pub fn is_finite(&self) -> bool {
        let vectors = [self.position_m, self.linvel_m_s, self.angvel_rad_s];
        vectors
            .iter()
            .flatten()
            .chain(&self.rotation_xyzw)
            .all(|v| v.is_finite())
    }
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

impl Clone for Hexapod {
    /// A copy in a fresh world: every set is cloned, the pipelines (caches
    /// only) are new. Resetting from a prepared template is such a copy.
    fn clone(&self) -> Self {
        let w = &self.world;
        let world = PhysicsWorld {
            gravity: w.gravity,
            integration_parameters: w.integration_parameters,
            physics_pipeline: PhysicsPipeline::new(),
            collision_pipeline: CollisionPipeline::new(),
            islands: w.islands.clone(),
            broad_phase: w.broad_phase.clone(),
            narrow_phase: w.narrow_phase.clone(),
            bodies: w.bodies.clone(),
            colliders: w.colliders.clone(),
            impulse_joints: w.impulse_joints.clone(),
            multibody_joints: w.multibody_joints.clone(),
            soft_bodies: w.soft_bodies.clone(),
            ccd_solver: CCDSolver::new(),
        };
        Hexapod {
            config: self.config.clone(),
            world,
            friction: self.friction.clone(),
            body: self.body,
            body_collider: self.body_collider,
            multibody: self.multibody,
            joints: self.joints,
            feet: self.feet,
            setpoints: self.setpoints,
            gains: self.gains,
            modes: self.modes,
            laws: self.laws,
            torques: self.torques,
            steps: self.steps,
        }
    }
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
        let pose = Pose::from_parts(
            Vector::new(0.0, 0.0, z as Real),
            Rotation::from_rotation_z(yaw_rad as Real),
        );
        self.world.bodies[self.body].set_position(pose, true);
        self.multibody_mut().generalized_velocity_mut().fill(0.0);
        self.pose_legs(angles);
        self.modes = [ServoMode::Track; NUM_JOINTS];
        self.laws = [(0.0, 0.0); NUM_JOINTS];
        self.torques = [0.0; NUM_JOINTS];
        self.steps = 0;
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
        self.gains = ServoGains::new(&self.config, scale);
        self.set_dof_inertia_and_damping();
    }

    /// Simulated time in s since construction or the last [`Self::set_pose`].
    pub fn time_s(&self) -> f64 {
        self.steps as f64 * self.config.physics.dt_s
    }

    /// Physics step in s.
    pub fn dt_s(&self) -> f64 {
        self.config.physics.dt_s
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
        self.steps += 1;
        clamped
    }

    /// Body pose and velocities.
    pub fn body_state(&self) -> BodyState {
        let rb = &self.world.bodies[self.body];
        let rotation = rb.rotation();
        let (yaw, pitch, roll) = rotation.to_euler(glamx::EulerRot::ZYX);
        BodyState {
            position_m: to_array(rb.translation()),
            rpy_rad: [roll as f64, pitch as f64, yaw as f64],
            linvel_m_s: to_array(rb.linvel()),
            angvel_rad_s: to_array(rb.angvel()),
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

    /// Torque each servo applied during the last step, N m.
    pub fn joint_torques_nm(&self) -> LegAngles {
        self.per_joint_index(|i| self.torques[i])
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

    /// Test hook: sets the body's linear velocity in m/s (world frame).
    #[doc(hidden)]
    pub fn set_body_linvel_for_testing(&mut self, linvel_m_s: [f64; 3]) {
        self.world.bodies[self.body].set_linvel(to_vector(linvel_m_s), true);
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

    /// Sets every servo for the coming step ([`ServoMode`], chosen from the
    /// state at the step's start).
    ///
    /// Tracking, a servo is rapier's implicit joint spring at its set-point plus
    /// the dof's damping (the PD law, stable with stiff gains on light links).
    /// Saturated, it is a constant torque on the joint (equal and opposite
    /// torques on the two links it connects) and the dof's damping is the
    /// motor's back-EMF, implicit in rapier's solve: the step applies `drive - b
    /// v` at its own speed v, on the torque-speed line, and a joint the drive
    /// alone pushes approaches the no-load speed from below (an explicit
    /// back-EMF at 20 ms would overshoot it).
    fn drive_servos(&mut self, speeds: &LegAngles) {
        let angles = self.joint_angles();
        let gains = self.gains;
        let modes: [ServoMode; NUM_JOINTS] = std::array::from_fn(|i| {
            let (q, w) = (angles[i / 3][i % 3], speeds[i / 3][i % 3]);
            gains.mode(self.setpoints[i], q, w)
        });
        let setpoints = self.setpoints;
        let laws: [(f64, f64); NUM_JOINTS] =
            std::array::from_fn(|i| gains.law(modes[i], setpoints[i], angles[i / 3][i % 3]));
        self.apply_drive_torques(&modes, &laws);
        self.set_springs_and_damping(&modes, &laws);
        self.laws = laws;
        self.modes = modes;
    }

    /// The saturated and limiting servos' constant torques, as equal and
    /// opposite torques on the two links each joint connects (tracking servos
    /// act through their springs instead).
    fn apply_drive_torques(&mut self, modes: &[ServoMode], laws: &[(f64, f64)]) {
        let bodies = &mut self.world.bodies;
        for joint in &self.joints {
            bodies[joint.parent].reset_torques(false);
            bodies[joint.child].reset_torques(false);
        }
        for ((joint, mode), (constant, _)) in self.joints.iter().zip(modes).zip(laws) {
            if *mode != ServoMode::Track {
                let torque = bodies[joint.child].rotation() * joint.axis * *constant as Real;
                bodies[joint.child].add_torque(torque, false);
                bodies[joint.parent].add_torque(-torque, false);
            }
        }
    }

    /// Each joint's implicit spring (tracking only) and dof damping for its mode.
    fn set_springs_and_damping(&mut self, modes: &[ServoMode], laws: &[(f64, f64)]) {
        let (joints, setpoints, gains) = (self.joints, self.setpoints, self.gains);
        // rapier's implicit spring already damps by k times its substep.
        let spring_damping = gains.stiffness * gains.substep_s;
        let multibody = self.multibody_mut();
        for (i, (joint, mode)) in joints.iter().zip(modes).enumerate() {
            let (stiffness, damping) = match mode {
                ServoMode::Track => (gains.stiffness, (laws[i].1 - spring_damping).max(0.0)),
                _ => (0.0, laws[i].1),
            };
            multibody.damping_mut()[joint.dof] = damping as Real;
            let link = multibody.link_mut(joint.link).expect("link exists");
            link.joint
                .set_spring(ANGULAR_X, stiffness as Real, setpoints[i] as Real);
        }
    }

    /// The torque each servo applied in the step just taken: its law's constant
    /// (the spring's at the step's start, or the saturated drive) less its
    /// damping at rapier's free speed, as the implicit step applies it.
    fn record_applied_torques(&mut self, start_speeds: &LegAngles) {
        let speeds = self.free_speeds(start_speeds);
        self.torques = std::array::from_fn(|i| {
            let (constant, damping) = self.laws[i];
            constant - damping * speeds[i]
        });
    }

    /// The joint speeds the servo's damping acted on in the step just taken:
    /// rapier's free velocities, before contacts and joint limits (exact with one
    /// substep; with several, the step's end speed stands in for them).
    fn free_speeds(&self, start_speeds: &LegAngles) -> [f64; NUM_JOINTS] {
        let multibody = self.multibody();
        let (accelerations, velocities) = (
            multibody.generalized_acceleration(),
            multibody.generalized_velocity(),
        );
        let one_substep = self.config.physics.substeps == 1;
        std::array::from_fn(|i| {
            let dof = self.joints[i].dof;
            if one_substep {
                start_speeds[i / 3][i % 3] + self.dt_s() * accelerations[dof] as f64
            } else {
                velocities[dof] as f64
            }
        })
    }

    /// Rotor inertia (armature) on every joint dof; no damping on the body's
    /// free dofs (rapier's default would drag the body). The joints' damping is
    /// set each step with their mode.
    fn set_dof_inertia_and_damping(&mut self) {
        let armature = self.config.servo.armature_kgm2 as Real;
        let joints = self.joints;
        let multibody = self.multibody_mut();
        multibody.damping_mut().rows_mut(0, ROOT_DOFS).fill(0.0);
        for joint in joints {
            multibody.armature_mut()[joint.dof] = armature;
        }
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

fn configure_integration(world: &mut PhysicsWorld, config: &RobotConfig) {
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
fn standing_height(config: &RobotConfig, initial: &LegAngles) -> f64 {
    let lowest_foot = (0..NUM_LEGS)
        .map(|leg| {
            let p_leg = forward_kinematics(&config.leg, initial[leg]);
            config.mounts[leg].leg_to_body(leg, p_leg)[2]
        })
        .fold(f64::INFINITY, f64::min);
    config.links.foot_radius_m - lowest_foot
}

/// Robot colliders touch the terrain only: no self-collision.
fn robot_groups() -> InteractionGroups {
    InteractionGroups::new(ROBOT_GROUP, TERRAIN_GROUP, InteractionTestMode::And)
}

fn insert_body(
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
type BuiltJoint = (
    MultibodyJointHandle,
    RigidBodyHandle,
    RigidBodyHandle,
    Vector,
);

/// Adds coxa, femur and tibia (with its foot) of one leg, straight out along
/// the leg's outward axis, every link with the body's orientation; each link
/// collides with the terrain as a capsule from its joint to the next.
fn insert_leg(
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
fn capsule_mass(mass_kg: f64, tip: Vector, radius_m: f64) -> MassProperties {
    let radius = radius_m as Real;
    let unit = MassProperties::from_capsule(1.0, Vector::ZERO, tip, radius);
    MassProperties::from_capsule(mass_kg as Real / unit.mass(), Vector::ZERO, tip, radius)
}

/// The link's capsule from its frame's origin (its joint) to `tip`; massless
/// (the link's mass is set apart). A link on the ground slides with the feet's
/// friction model.
fn insert_link_collider(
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

fn insert_foot(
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

fn to_vector(v: [f64; 3]) -> Vector {
    Vector::new(v[0] as Real, v[1] as Real, v[2] as Real)
}

fn to_array(v: Vector) -> [f64; 3] {
    [v.x as f64, v.y as f64, v.z as f64]
}

/// Static/kinetic Coulomb friction chosen from the slip speed, blended as ADAMS does.
#[derive(Clone, Debug)]
struct SlipFriction {
    static_mu: Real,
    kinetic_mu: Real,
    stiction_speed: Real,
    friction_speed: Real,
}

impl SlipFriction {
    fn new(config: &RobotConfig) -> Self {
        let contact = &config.contact;
        SlipFriction {
            static_mu: contact.static_friction as Real,
            kinetic_mu: contact.kinetic_friction as Real,
            stiction_speed: contact.stiction_velocity_m_s as Real,
            friction_speed: contact.friction_velocity_m_s as Real,
        }
    }

    /// Static up to the stiction speed, kinetic from the friction speed, linear between.
    fn coefficient(&self, slip_speed: Real) -> Real {
        let blend =
            (slip_speed - self.stiction_speed) / (self.friction_speed - self.stiction_speed);
        self.static_mu + (self.kinetic_mu - self.static_mu) * blend.clamp(0.0, 1.0)
    }
}

impl PhysicsHooks for SlipFriction {
    fn modify_solver_contacts(&self, context: &mut ContactModificationContext) {
        let slip = slip_speed(context);
        if let Some(manifold) = context.rigid_mut() {
            *manifold.friction = self.coefficient(slip);
        }
    }
}

/// Tangential speed between the two bodies at the manifold's first contact.
fn slip_speed(context: &ContactModificationContext) -> Real {
    let Some(manifold) = context.rigid() else {
        return 0.0;
    };
    let Some(contact) = manifold.solver_contacts.first() else {
        return 0.0;
    };
    let velocity = |handle: Option<RigidBodyHandle>, point: Vector| {
        handle.map_or(Vector::ZERO, |h| context.bodies[h].velocity_at_point(point))
    };
    let relative = velocity(context.rigid_body1, contact.anchor1)
        - velocity(context.rigid_body2, contact.anchor2);
    let normal = *manifold.normal;
    (relative - normal * relative.dot(normal)).length()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gait::{AnalyticGait, GaitKind};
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
        let weight =
            (config.total_mass_kg() + 2.0 * config.body.mass_kg) * config.physics.gravity_m_s2;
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
}
