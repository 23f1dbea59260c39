//! The hexapod in rapier3d: a free body, 18 revolute servos, six spherical feet.
//!
//! Links are built with every leg straight out (all angles zero, the paper's
//! zero), so each joint's own angle *is* the paper's alpha, beta or gamma; the
//! starting pose is applied afterwards. Two joint models are available
//! ([`JointModel`]); docs/BENCHMARKS.md compares them.

use rapier3d::prelude::*;

use crate::config::{JointModel, RobotConfig};
use crate::robot::kinematics::forward_kinematics;
use crate::robot::mount::NUM_LEGS;
use crate::terrain::{ROBOT_GROUP, TERRAIN_GROUP};

/// Joint angles of the six legs, `[alpha, beta, gamma]` per leg, rad, legs 1..6.
pub type LegAngles = [[f64; 3]; NUM_LEGS];

const NUM_JOINTS: usize = 3 * NUM_LEGS;
/// Index of a revolute joint's free axis in rapier's 6-dof spatial layout.
const ANGULAR_X: usize = 3;

/// One simulated hexapod in its own rapier world.
pub struct Hexapod {
    config: RobotConfig,
    world: PhysicsWorld,
    friction: SlipFriction,
    body: RigidBodyHandle,
    body_collider: ColliderHandle,
    /// Every joint, leg-major: index `3 * leg + j`, j = alpha, beta, gamma.
    joints: [Servo; NUM_JOINTS],
    feet: [ColliderHandle; NUM_LEGS],
    /// The servo's internal set-point, slewed toward the command at the servo's speed.
    setpoints: [f64; NUM_JOINTS],
    limits: [[f64; 2]; 3],
    gains: ServoGains,
    /// Torque each servo applied in the last step, N m.
    torques: [f64; NUM_JOINTS],
    time_s: f64,
}

impl Clone for Hexapod {
    /// A copy in a fresh world: every set is cloned, the pipelines (caches
    /// only) are new. Used to reset from a prepared template.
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
            joints: self.joints,
            feet: self.feet,
            setpoints: self.setpoints,
            limits: self.limits,
            gains: self.gains,
            torques: self.torques,
            time_s: self.time_s,
        }
    }
}

/// One joint: its handle in the set of its joint model, the two bodies it
/// links and its axis in the parent's frame (the same in the child's frame at
/// the zero pose, where every link has the body's orientation).
#[derive(Clone, Copy)]
struct Servo {
    multibody: Option<MultibodyJointHandle>,
    impulse: Option<ImpulseJointHandle>,
    parent: RigidBodyHandle,
    child: RigidBodyHandle,
    axis: Vector,
}

#[derive(Clone, Copy)]
struct ServoGains {
    stiffness: Real,
    damping: Real,
    max_torque: f64,
    max_step_rad: f64,
}

/// Body pose and velocity in the world frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BodyState {
    /// Centre of mass position in m.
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
        // Rotate by the conjugate quaternion: v' = v + 2 r x (r x v + w v), r = -(x, y, z).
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
        let all = [self.position_m, self.linvel_m_s, self.angvel_rad_s];
        all.iter()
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

impl Hexapod {
    /// Builds the robot with its legs at `initial`, facing +x, its lowest foot
    /// resting on ground at height `ground_z_m` of the terrain already in `world`.
    pub fn new(
        config: &RobotConfig,
        mut world: PhysicsWorld,
        ground_z_m: f64,
        initial: &LegAngles,
    ) -> Self {
        configure_integration(&mut world, config);
        let model = config.physics.joint_model;
        let body_z = ground_z_m + standing_height(config, initial);
        let (body, body_collider) = insert_body(&mut world, config, body_z);
        let mut joints = Vec::with_capacity(NUM_JOINTS);
        let mut feet = Vec::with_capacity(NUM_LEGS);
        for leg in 0..NUM_LEGS {
            let (servos, foot) = insert_leg(&mut world, config, model, body, leg);
            joints.extend(servos);
            feet.push(foot);
        }
        let servo = &config.servo;
        let limits = &config.joint_limits;
        let mut hexapod = Hexapod {
            config: config.clone(),
            world,
            friction: SlipFriction::new(config),
            body,
            body_collider,
            joints: joints
                .try_into()
                .unwrap_or_else(|_| unreachable!("3 joints per leg")),
            feet: feet
                .try_into()
                .unwrap_or_else(|_| unreachable!("one foot per leg")),
            setpoints: [0.0; NUM_JOINTS],
            limits: [limits.alpha_rad, limits.beta_rad, limits.gamma_rad],
            gains: ServoGains {
                stiffness: servo.stiffness_nm_per_rad as Real,
                damping: servo.damping_nms_per_rad as Real,
                max_torque: servo.torque_limit_nm,
                max_step_rad: servo.speed_limit_rad_s * config.physics.dt_s,
            },
            torques: [0.0; NUM_JOINTS],
            time_s: 0.0,
        };
        hexapod.set_armature_and_damping(servo.armature_kgm2 as Real);
        hexapod.pose_legs(initial);
        hexapod
    }

    /// Puts the robot back at rest: body at (0, 0) facing `yaw_rad`, its
    /// lowest foot on ground at `ground_z_m`, legs at `angles`, clock at zero.
    pub fn set_pose(&mut self, angles: &LegAngles, yaw_rad: f64, ground_z_m: f64) {
        let z = ground_z_m + standing_height(&self.config, angles);
        let pose = Pose::from_parts(
            Vector::new(0.0, 0.0, z as Real),
            Rotation::from_rotation_z(yaw_rad as Real),
        );
        let handles: Vec<RigidBodyHandle> = self.world.bodies.iter().map(|(h, _)| h).collect();
        for handle in handles {
            let rb = &mut self.world.bodies[handle];
            if rb.is_dynamic() {
                rb.set_linvel(Vector::ZERO, true);
                rb.set_angvel(Vector::ZERO, true);
            }
        }
        self.world.bodies[self.body].set_position(pose, true);
        for servo in &self.joints {
            if let Some(handle) = servo.multibody {
                let (multibody, _) = self
                    .world
                    .multibody_joints
                    .get_mut(handle)
                    .expect("joint exists");
                multibody.generalized_velocity_mut().fill(0.0);
            }
        }
        self.pose_legs(angles);
        self.torques = [0.0; NUM_JOINTS];
        self.time_s = 0.0;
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

    /// Scales servo stiffness and torque limit (motor strength randomisation).
    pub fn set_motor_strength_scale(&mut self, scale: f64) {
        let servo = &self.config.servo;
        self.gains.stiffness = (servo.stiffness_nm_per_rad * scale) as Real;
        self.gains.max_torque = servo.torque_limit_nm * scale;
        for servo in &self.joints {
            if let Some(handle) = servo.impulse {
                let joint = self
                    .world
                    .impulse_joints
                    .get_mut(handle, false)
                    .expect("joint exists");
                joint
                    .data
                    .set_motor_max_force(JointAxis::AngX, self.gains.max_torque as Real);
            }
        }
    }

    /// Mechanical power of the servos, sum |torque * joint speed|, W.
    pub fn mechanical_power_w(&self) -> f64 {
        let speeds = self.joint_velocities();
        self.torques
            .iter()
            .zip(speeds.iter().flatten())
            .map(|(t, w)| (t * w).abs())
            .sum()
    }

    /// Torque each servo applied during the last step, N m, `[alpha, beta, gamma]` per leg.
    pub fn joint_torques_nm(&self) -> LegAngles {
        std::array::from_fn(|leg| std::array::from_fn(|j| self.torques[3 * leg + j]))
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

    /// Simulated time in s since construction.
    pub fn time_s(&self) -> f64 {
        self.time_s
    }

    /// Physics step in s.
    pub fn dt_s(&self) -> f64 {
        self.world.integration_parameters.dt as f64
    }

    /// Advances one physics step with the servos commanded to `command`
    /// (clamped to the joint limits; each set-point slews at the servo's speed).
    pub fn step(&mut self, command: &LegAngles) {
        for i in 0..NUM_JOINTS {
            let [lo, hi] = self.limits[i % 3];
            let wanted = command[i / 3][i % 3].clamp(lo, hi);
            let max_step = self.gains.max_step_rad;
            self.setpoints[i] += (wanted - self.setpoints[i]).clamp(-max_step, max_step);
            self.aim_servo(i);
        }
        self.world.step_with_events(&self.friction, &());
        self.time_s += self.dt_s();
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
        self.per_joint(|servo| self.joint_angle(servo))
    }

    /// Measured joint velocities in rad/s.
    pub fn joint_velocities(&self) -> LegAngles {
        self.per_joint(|servo| self.joint_velocity(servo))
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

    /// The rapier world, for terrain queries and tests.
    pub fn world(&self) -> &PhysicsWorld {
        &self.world
    }

    /// The rapier world, mutably: for terrain changes between episodes only
    /// (the robot's bodies and joints are this type's to change).
    pub fn world_mut(&mut self) -> &mut PhysicsWorld {
        &mut self.world
    }

    fn per_joint(&self, read: impl Fn(&Servo) -> f64) -> LegAngles {
        let mut out = [[0.0; 3]; NUM_LEGS];
        for (i, servo) in self.joints.iter().enumerate() {
            out[i / 3][i % 3] = read(servo);
        }
        out
    }

    fn joint_angle(&self, servo: &Servo) -> f64 {
        if let Some(handle) = servo.multibody {
            let (multibody, link) = self
                .world
                .multibody_joints
                .get(handle)
                .expect("joint exists");
            return multibody.link(link).expect("link exists").joint().coords()[ANGULAR_X] as f64;
        }
        // Both links had the body's orientation at the zero pose, so their
        // relative rotation is a pure rotation about the joint axis.
        let bodies = &self.world.bodies;
        let relative = bodies[servo.parent].rotation().inverse() * bodies[servo.child].rotation();
        let sin_half = Vector::new(relative.x, relative.y, relative.z).dot(servo.axis);
        2.0 * (sin_half as f64).atan2(relative.w as f64)
    }

    fn joint_velocity(&self, servo: &Servo) -> f64 {
        if let Some(handle) = servo.multibody {
            let (multibody, link) = self
                .world
                .multibody_joints
                .get(handle)
                .expect("joint exists");
            return multibody.joint_velocity(multibody.link(link).expect("link exists"))[0] as f64;
        }
        let parent = &self.world.bodies[servo.parent];
        let child = &self.world.bodies[servo.child];
        let axis_world = parent.rotation() * servo.axis;
        ((child.angvel() - parent.angvel()).dot(axis_world)) as f64
    }

    fn aim_servo(&mut self, i: usize) {
        let servo = self.joints[i];
        let target = self.setpoints[i];
        let ServoGains {
            stiffness,
            damping,
            max_torque,
            ..
        } = self.gains;
        let (angle, velocity) = (self.joint_angle(&servo), self.joint_velocity(&servo));
        let (k, d) = (stiffness as f64, damping as f64);
        let torque = (k * (target - angle) - d * velocity).clamp(-max_torque, max_torque);
        self.torques[i] = torque;
        if let Some(handle) = servo.impulse {
            let joint = self
                .world
                .impulse_joints
                .get_mut(handle, false)
                .expect("joint exists");
            joint
                .data
                .set_motor_position(JointAxis::AngX, target as Real, stiffness, damping);
            return;
        }
        // A multibody servo is an implicit joint spring plus the dof's implicit
        // damping (stable with stiff gains on light links, and no constraint
        // to solve). Saturation: move the spring's rest point so that the
        // torque at the current state is the clamped PD torque.
        let rest = angle + (torque + d * velocity) / k;
        let handle = servo.multibody.expect("a servo is multibody or impulse");
        let (multibody, link) = self
            .world
            .multibody_joints
            .get_mut(handle)
            .expect("joint exists");
        let joint = &mut multibody.link_mut(link).expect("link exists").joint;
        joint.set_spring(ANGULAR_X, stiffness, rest as Real);
    }

    /// Rotor inertia and servo damping on every multibody dof (impulse joints
    /// have neither: one reason the multibody is steadier).
    fn set_armature_and_damping(&mut self, armature: Real) {
        let damping = self.gains.damping;
        for servo in &self.joints {
            if let Some(handle) = servo.multibody {
                let (multibody, link) = self
                    .world
                    .multibody_joints
                    .get_mut(handle)
                    .expect("joint exists");
                let dof = multibody.link(link).expect("link exists").assembly_id();
                multibody.armature_mut()[dof] = armature;
                multibody.damping_mut()[dof] = damping;
            }
        }
    }

    /// Moves every leg to `angles` and holds the servos' set-points there
    /// (the first [`Self::step`] aims the servos).
    fn pose_legs(&mut self, angles: &LegAngles) {
        self.setpoints = std::array::from_fn(|i| angles[i / 3][i % 3]);
        self.place_links(angles);
        self.set_multibody_coordinates(angles);
    }

    /// Places each link's rigid body where forward kinematics puts it for `angles`.
    fn place_links(&mut self, angles: &LegAngles) {
        let leg_lengths = &self.config.leg;
        let lengths = [leg_lengths.l1_m, leg_lengths.l2_m, leg_lengths.l3_m];
        let body_pose = *self.world.bodies[self.body].position();
        for (leg, mount) in self.config.mounts.iter().enumerate() {
            let u = to_vector(mount.leg_axes(leg)[0]);
            let mut rotation = body_pose.rotation;
            let mut origin = body_pose * to_vector(mount.position_m);
            for j in 0..3 {
                let servo = self.joints[3 * leg + j];
                rotation *= Rotation::from_axis_angle(servo.axis, angles[leg][j] as Real);
                let pose = Pose::from_parts(origin, rotation);
                self.world.bodies[servo.child].set_position(pose, true);
                origin += rotation * (u * lengths[j] as Real);
            }
        }
    }

    /// Sets the multibody coordinates (zero at the straight pose) to `angles`;
    /// the multibody roots keep the poses [`Self::place_links`] gave them.
    fn set_multibody_coordinates(&mut self, angles: &LegAngles) {
        for (i, servo) in self.joints.iter().enumerate() {
            let Some(handle) = servo.multibody else {
                continue;
            };
            let (multibody, link) = self
                .world
                .multibody_joints
                .get_mut(handle)
                .expect("joint exists");
            let joint = &mut multibody.link_mut(link).expect("link exists").joint;
            joint.apply_displacement(&[angles[i / 3][i % 3] as Real]);
        }
        for servo in self.joints.iter().skip(2).step_by(3) {
            let Some(handle) = servo.multibody else {
                continue;
            };
            let (multibody, _) = self
                .world
                .multibody_joints
                .get_mut(handle)
                .expect("joint exists");
            multibody.forward_kinematics(&self.world.bodies, true);
            multibody.update_rigid_bodies(&mut self.world.bodies, true);
        }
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

/// Adds coxa, femur and tibia (with its foot) of one leg, straight out along
/// the leg's outward axis, every link with the body's orientation.
fn insert_leg(
    world: &mut PhysicsWorld,
    config: &RobotConfig,
    model: JointModel,
    body: RigidBodyHandle,
    leg: usize,
) -> ([Servo; 3], ColliderHandle) {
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

    let mut parent = body;
    let mut anchor_in_parent = to_vector(mount.position_m);
    let mut origin = world.bodies[body].translation() + anchor_in_parent;
    let mut servos = Vec::with_capacity(3);
    let mut tip = Vector::ZERO;
    for j in 0..3 {
        tip = u * lengths[j] as Real;
        let link = RigidBodyBuilder::dynamic()
            .translation(origin) // a link's frame sits on the joint that drives it
            .can_sleep(false)
            .additional_mass_properties(capsule_mass(masses[j], tip, config.links.radius_m));
        let child = world.insert_body(link);
        let multibody = model == JointModel::Multibody;
        let joint = servo_joint(config, axes[j], anchor_in_parent, j, !multibody);
        servos.push(insert_joint(
            world, multibody, parent, child, joint, axes[j],
        ));
        parent = child;
        anchor_in_parent = tip;
        origin += tip;
    }
    let foot = insert_foot(world, config, parent, tip);
    (
        servos
            .try_into()
            .unwrap_or_else(|_| unreachable!("three joints")),
        foot,
    )
}

/// A position servo about `axis`: ForceBased motor (gains in N m/rad) with the torque limit.
/// A revolute joint about `axis` with the joint limits; impulse joints also get
/// their position motor (ForceBased: gains in N m/rad, capped at the torque limit).
fn servo_joint(
    config: &RobotConfig,
    axis: Vector,
    anchor_in_parent: Vector,
    joint: usize,
    motor: bool,
) -> GenericJoint {
    let servo = &config.servo;
    let limits = &config.joint_limits;
    let [lo, hi] = [limits.alpha_rad, limits.beta_rad, limits.gamma_rad][joint];
    let mut builder = RevoluteJointBuilder::new(axis)
        .local_anchor1(anchor_in_parent)
        .local_anchor2(Vector::ZERO)
        .limits([lo as Real, hi as Real])
        .contacts_enabled(false);
    if motor {
        builder = builder
            .motor_model(MotorModel::ForceBased)
            .motor_position(
                0.0,
                servo.stiffness_nm_per_rad as Real,
                servo.damping_nms_per_rad as Real,
            )
            .motor_max_force(servo.torque_limit_nm as Real);
    }
    builder.build().into()
}

fn insert_joint(
    world: &mut PhysicsWorld,
    multibody: bool,
    parent: RigidBodyHandle,
    child: RigidBodyHandle,
    joint: GenericJoint,
    axis: Vector,
) -> Servo {
    let mut servo = Servo {
        multibody: None,
        impulse: None,
        parent,
        child,
        axis,
    };
    if multibody {
        let handle = world.multibody_joints.insert(parent, child, joint, true);
        servo.multibody = Some(handle.expect("a fresh link has no parent yet"));
    } else {
        servo.impulse = Some(world.impulse_joints.insert(parent, child, joint, true));
    }
    servo
}

/// Mass properties of a capsule of total mass `mass_kg` from the origin to `tip`.
fn capsule_mass(mass_kg: f64, tip: Vector, radius_m: f64) -> MassProperties {
    let radius = radius_m as Real;
    let unit = MassProperties::from_capsule(1.0, Vector::ZERO, tip, radius);
    MassProperties::from_capsule(mass_kg as Real / unit.mass(), Vector::ZERO, tip, radius)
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
#[derive(Clone)]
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

    #[test]
    fn friction_blends_from_static_to_kinetic() {
        let friction = SlipFriction::new(&RobotConfig::default());
        assert_eq!(friction.coefficient(0.0), 0.7);
        assert_eq!(friction.coefficient(0.1), 0.7);
        assert!((friction.coefficient(0.55) - 0.625).abs() < 1e-6);
        assert_eq!(friction.coefficient(1.0), 0.55);
        assert_eq!(friction.coefficient(5.0), 0.55);
    }
}
