//! The library's multibody against the other joint models stock rapier3d
//! offers (issue 14): 18 revolute impulse joints with ForceBased motors, and a
//! hybrid of one multibody per leg tied to the body by an impulse joint.
//! Fidelity on the paper's walks and cost per simulated second, models
//! interleaved in one run.
//!
//! ```text
//! cargo run --release -p env-core --example compare_joint_models -- screen [--repeats 3] [--models a,b,..]
//! cargo run --release -p env-core --example compare_joint_models -- table  [--repeats 5] [--models a,b,..]
//! valgrind --tool=callgrind --callgrind-out-file=/dev/null \
//!     target/release/examples/compare_joint_models cost MODEL SECONDS
//! ```
//! `screen` walks 24 s straight and stands 10 s; `table` adds the 12 s turn
//! and a bang-bang test of the servo envelope and the leg colliders. The wall
//! time is the median over `--repeats` straight walks of 8 s per model,
//! interleaved; `cost` walks straight for SECONDS, and the instruction counts
//! of two lengths differ by the cost of the seconds between them.
//!
//! A model is `mb` (the library's multibody at the configured step) or
//! `LAYOUT-DT-SUB[-flags]`: LAYOUT `imp` (all impulse joints), `hyb` (each leg
//! a multibody rooted at its coxa, tied to the body by an impulse joint), `trk1`
//! or `trk2` (one multibody of the body and its coxas, or coxas and femurs; the
//! outer joints impulse joints); DT the physics step in ms, SUB rapier's
//! substeps (`num_solver_iterations`); flags: `w` joint warm-starting
//! (`warmstart_joints`), `aN` the armature at N times the configured one, `i`
//! that armature about every axis of the child link (`iF`: a share F of it;
//! else about the joint axis only), `xN` N extra substeps on every robot body
//! (`additional_solver_iterations`), `pN` N PGS sweeps per substep
//! (`num_internal_pgs_iterations`), `t` every servo a position motor (no
//! torque-speed line), `c` no leg capsules. Every candidate carries the
//! library's servo law ([`ServoGains`]) and friction hook ([`SlipFriction`]);
//! the builders live here, not in the library: no candidate met the bars
//! (docs/BENCHMARKS.md).

use std::time::Instant;

use env_core::gait::{GaitKind, GaitSchedule};
use env_core::physics::{
    standing_height, BodyState, Hexapod, LegAngles, ServoGains, ServoMode, SlipFriction,
};
use env_core::robot::mount::NUM_LEGS;
use env_core::terrain::{self, ROBOT_GROUP, TERRAIN_GROUP};
use env_core::RobotConfig;
use rapier3d::math::Matrix;
use rapier3d::prelude::*;

const NUM_JOINTS: usize = 3 * NUM_LEGS;

/// What the table needs from a simulated robot, whichever its joint model.
trait Robot {
    fn step(&mut self, command: &LegAngles);
    fn body_state(&self) -> BodyState;
    fn joint_velocities(&self) -> LegAngles;
    fn foot_forces_n(&self) -> [f64; NUM_LEGS];
    /// Whether any leg link's capsule (not a foot) touches the terrain.
    fn shin_contact(&self) -> bool;
    fn dt_s(&self) -> f64;
}

impl Robot for Hexapod {
    fn step(&mut self, command: &LegAngles) {
        Hexapod::step(self, command);
    }
    fn body_state(&self) -> BodyState {
        Hexapod::body_state(self)
    }
    fn joint_velocities(&self) -> LegAngles {
        Hexapod::joint_velocities(self)
    }

    fn foot_forces_n(&self) -> [f64; NUM_LEGS] {
        Hexapod::foot_forces_n(self)
    }
    fn shin_contact(&self) -> bool {
        let world = self.world();
        self.link_bodies().iter().flatten().any(|&link| {
            world.bodies[link].colliders().iter().any(|&c| {
                world.colliders[c].shape().as_capsule().is_some()
                    && world
                        .narrow_phase
                        .contact_pairs_with(c)
                        .any(|p| p.has_any_active_contact())
            })
        })
    }
    fn dt_s(&self) -> f64 {
        Hexapod::dt_s(self)
    }
}

/// A joint model and its solver settings.
#[derive(Clone, Debug, PartialEq)]
enum Model {
    Multibody,
    Candidate(Settings),
}

/// Which servos are impulse joints; the others are multibody joints.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Layout {
    /// Every servo (`imp`).
    Impulse,
    /// The body-coxa joints; each leg a multibody rooted at its coxa (`hyb`).
    LegMultibodies,
    /// The joints this many links or more from the body; the body and the
    /// links nearer to it one multibody (`trk1`: body and coxas, `trk2`: and femurs).
    Trunk(usize),
}

impl Layout {
    fn impulse(self, joint: usize) -> bool {
        match self {
            Layout::Impulse => true,
            Layout::LegMultibodies => joint == 0,
            Layout::Trunk(depth) => joint >= depth,
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
struct Settings {
    layout: Layout,
    dt_s: f64,
    substeps: usize,
    warmstart: bool,
    armature_scale: f64,
    extra_iterations: usize,
    pgs_iterations: usize,
    /// Every servo a position motor capped at the stall torque (no torque-speed line).
    track_only: bool,
    /// Leg links without their capsule colliders (feet only).
    no_capsules: bool,
    /// The share of the armature put about every axis of the child link, the
    /// rest about the joint axis only (see `insert_leg`).
    isotropic_share: f64,
}

impl Model {
    fn parse(name: &str) -> Model {
        if name == "mb" {
            return Model::Multibody;
        }
        let mut parts = name.split('-');
        let layout = match parts.next() {
            Some("imp") => Layout::Impulse,
            Some("hyb") => Layout::LegMultibodies,
            Some("trk1") => Layout::Trunk(1),
            Some("trk2") => Layout::Trunk(2),
            _ => panic!("unknown model {name}"),
        };
        let number = |p: Option<&str>| -> f64 {
            p.and_then(|s| s.parse().ok())
                .unwrap_or_else(|| panic!("{name}: DT-SUB expected"))
        };
        let mut settings = Settings {
            layout,
            dt_s: number(parts.next()) * 1e-3,
            substeps: number(parts.next()) as usize,
            warmstart: false,
            armature_scale: 1.0,
            extra_iterations: 0,
            pgs_iterations: 1,
            track_only: false,
            no_capsules: false,
            isotropic_share: 0.0,
        };
        for flag in parts {
            let value = || -> f64 { flag[1..].parse().expect("a number after the flag") };
            match &flag[..1] {
                "w" => settings.warmstart = true,
                "t" => settings.track_only = true,
                "c" => settings.no_capsules = true,
                "i" if flag.len() == 1 => settings.isotropic_share = 1.0,
                "i" => settings.isotropic_share = value(),
                "a" => settings.armature_scale = value(),
                "x" => settings.extra_iterations = value() as usize,
                "p" => settings.pgs_iterations = value() as usize,
                _ => panic!("{name}: unknown flag {flag}"),
            }
        }
        Model::Candidate(settings)
    }

    fn dt_s(&self, config: &RobotConfig) -> f64 {
        match self {
            Model::Multibody => config.physics.dt_s,
            Model::Candidate(s) => s.dt_s,
        }
    }

    /// The robot standing on flat ground at `initial`, lowest foot on z = 0.
    fn build(&self, config: &RobotConfig, initial: &LegAngles) -> Box<dyn Robot> {
        let world = terrain::flat_ground(config.contact.static_friction);
        match self {
            Model::Multibody => {
                Box::new(Hexapod::new(config, world, 0.0, initial).expect("valid config"))
            }
            Model::Candidate(settings) => Box::new(Jointed::new(config, settings, world, initial)),
        }
    }
}

/// A servo's mode ([`ServoGains::mode`], the library's envelope) as a
/// ForceBased joint motor, solved implicitly by rapier: tracking is the PD law
/// (k, D) capped at the stall torque; the saturated drive minus the back-EMF is
/// a velocity motor `b (drive / b - w)`; the limiter is one toward the no-load
/// speed with the brake's slope. Each mode's slope (D, b or the brake's) is its
/// damping in [`ServoGains::law`].
fn set_motor(gains: &ServoGains, mode: ServoMode, setpoint: f64, q: f64, joint: &mut GenericJoint) {
    let axis = JointAxis::AngX;
    let (_, slope) = gains.law(mode, setpoint, q);
    // The torque-speed line itself bounds the velocity motors; the cap
    // only keeps rapier's impulse bound finite.
    let uncapped = (4.0 * gains.stall_torque_nm()) as Real;
    match mode {
        ServoMode::Track => {
            joint.set_motor_position(
                axis,
                setpoint as Real,
                gains.stiffness_nm_per_rad() as Real,
                slope as Real,
            );
            joint.set_motor_max_force(axis, gains.stall_torque_nm() as Real);
        }
        ServoMode::Saturated(drive) => {
            joint.set_motor_velocity(axis, (drive / slope) as Real, slope as Real);
            joint.set_motor_max_force(axis, uncapped);
        }
        ServoMode::SpeedLimit(speed) => {
            joint.set_motor_velocity(axis, speed as Real, slope as Real);
            joint.set_motor_max_force(axis, uncapped);
        }
    }
}

#[derive(Clone, Copy, Debug)]
enum JointHandle {
    Impulse(ImpulseJointHandle),
    Multibody(MultibodyJointHandle),
}

#[derive(Clone, Copy, Debug)]
struct Servo {
    handle: JointHandle,
    parent: RigidBodyHandle,
    child: RigidBodyHandle,
    /// The joint's axis in both links' frames (equal at the zero pose, where
    /// every link has the body's orientation).
    axis: Vector,
}

/// A candidate robot: 19 rigid bodies, its servos impulse joints (all, or the
/// body-coxa ones with each leg a multibody rooted at its coxa).
struct Jointed {
    world: PhysicsWorld,
    hook: SlipFriction,
    body: RigidBodyHandle,
    servos: Vec<Servo>,
    feet: Vec<ColliderHandle>,
    capsules: Vec<ColliderHandle>,
    setpoints: [f64; NUM_JOINTS],
    gains: ServoGains,
    limits: RobotConfig,
    max_step_rad: f64,
    track_only: bool,
}

impl Jointed {
    fn new(
        config: &RobotConfig,
        settings: &Settings,
        mut world: PhysicsWorld,
        initial: &LegAngles,
    ) -> Self {
        configure(&mut world, config, settings);
        let body_z = standing_height(config, initial);
        let body = world.insert_body(
            RigidBodyBuilder::dynamic()
                .translation(Vector::new(0.0, 0.0, body_z as Real))
                .can_sleep(false)
                .additional_solver_iterations(settings.extra_iterations),
        );
        let [hx, hy, hz] = config.body.size_m.map(|s| (s / 2.0) as Real);
        world.colliders.insert_with_parent(
            ColliderBuilder::cuboid(hx, hy, hz)
                .mass(config.body.mass_kg as Real)
                .collision_groups(robot_groups())
                .friction(config.contact.kinetic_friction as Real),
            body,
            &mut world.bodies,
        );
        let mut robot = Jointed {
            world,
            hook: SlipFriction::new(config),
            body,
            servos: Vec::with_capacity(NUM_JOINTS),
            feet: Vec::new(),
            capsules: Vec::new(),
            setpoints: std::array::from_fn(|i| initial[i / 3][i % 3]),
            gains: ServoGains::new(config, 1.0),
            limits: config.clone(),
            max_step_rad: config.servo.speed_limit_rad_s * settings.dt_s,
            track_only: settings.track_only,
        };
        for (leg, angles) in initial.iter().enumerate() {
            robot.insert_leg(config, settings, leg, *angles);
        }
        robot.pose_multibodies(
            initial,
            config.servo.armature_kgm2 * settings.armature_scale,
        );
        robot
    }

    /// Coxa, femur and tibia of one leg placed at `angles`, each link's frame on
    /// its joint and with the body's axes at the zero pose.
    fn insert_leg(
        &mut self,
        config: &RobotConfig,
        settings: &Settings,
        leg: usize,
        angles: [f64; 3],
    ) {
        let mount = &config.mounts[leg];
        let u = to_vector(mount.leg_axes(leg)[0]);
        let pitch = u.cross(Vector::Z);
        let axes = [to_vector(mount.alpha_axis_body(leg)), pitch, pitch];
        let lengths = [config.leg.l1_m, config.leg.l2_m, config.leg.l3_m];
        let masses = [
            config.links.coxa_mass_kg,
            config.links.femur_mass_kg,
            config.links.tibia_mass_kg,
        ];
        let ranges = config.joint_limits.ranges();
        let armature = config.servo.armature_kgm2 * settings.armature_scale;
        let body_pose = *self.world.bodies[self.body].position();
        let mut parent = self.body;
        let mut anchor = to_vector(mount.position_m);
        let mut rotation = body_pose.rotation;
        let mut origin = body_pose * anchor;
        let mut links = Vec::new();
        for j in 0..3 {
            rotation *= Rotation::from_axis_angle(axes[j], angles[j] as Real);
            let tip = u * lengths[j] as Real;
            let impulse = settings.layout.impulse(j);
            let mut mass = capsule_mass(masses[j], tip, config.links.radius_m);
            if impulse {
                // No armature on an impulse joint: the rotor's reflected inertia
                // goes on the child link instead (massless, so where it sits does
                // not matter). About the joint axis alone it is the physical
                // placement, but it makes the link's principal inertias differ
                // by 1700:1 and the solver blows up; a share about every axis
                // keeps it stable, at the price of resisting the body's rotation.
                let n = axes[j];
                let share = settings.isotropic_share as Real;
                let on_axis = Matrix::from_cols(n * n.x, n * n.y, n * n.z);
                let rotor = (on_axis * (1.0 - share) + Matrix::IDENTITY * share) * armature as Real;
                mass = MassProperties::with_inertia_matrix(
                    mass.local_com,
                    mass.mass(),
                    mass.reconstruct_inertia_matrix() + rotor,
                );
            }
            let child = self.world.insert_body(
                RigidBodyBuilder::dynamic()
                    .pose(Pose::from_parts(origin, rotation))
                    .can_sleep(false)
                    .additional_solver_iterations(settings.extra_iterations)
                    .additional_mass_properties(mass),
            );
            let [lo, hi] = ranges[j];
            let joint: GenericJoint = RevoluteJointBuilder::new(axes[j])
                .local_anchor1(anchor)
                .local_anchor2(Vector::ZERO)
                .limits([lo as Real, hi as Real])
                .contacts_enabled(false)
                .motor_model(MotorModel::ForceBased)
                .motor_position(angles[j] as Real, 0.0, 0.0)
                .into();
            let handle = if impulse {
                JointHandle::Impulse(self.world.impulse_joints.insert(parent, child, joint, true))
            } else {
                let h = self
                    .world
                    .multibody_joints
                    .insert(parent, child, joint, true);
                JointHandle::Multibody(h.expect("a fresh link"))
            };
            self.servos.push(Servo {
                handle,
                parent,
                child,
                axis: axes[j],
            });
            links.push((j, child));
            let clear = config.links.foot_radius_m + config.links.collision_radius_m;
            let end = if j == 2 {
                tip * (1.0 - clear / lengths[j]) as Real
            } else {
                tip
            };
            let capsule = ColliderBuilder::capsule_from_endpoints(
                Vector::ZERO,
                end,
                config.links.collision_radius_m as Real,
            )
            .density(0.0)
            .friction(config.contact.static_friction as Real)
            .collision_groups(robot_groups())
            .active_hooks(ActiveHooks::MODIFY_SOLVER_CONTACTS);
            if !settings.no_capsules {
                let c =
                    self.world
                        .colliders
                        .insert_with_parent(capsule, child, &mut self.world.bodies);
                self.capsules.push(c);
            }
            parent = child;
            anchor = tip;
            origin += rotation * tip;
        }
        let foot = ColliderBuilder::ball(config.links.foot_radius_m as Real)
            .translation(anchor)
            .density(0.0)
            .friction(config.contact.static_friction as Real)
            .collision_groups(robot_groups())
            .active_hooks(ActiveHooks::MODIFY_SOLVER_CONTACTS);
        let foot = self
            .world
            .colliders
            .insert_with_parent(foot, parent, &mut self.world.bodies);
        self.feet.push(foot);
    }

    /// Multibody joints are inserted at zero coordinates: move each to its
    /// angle in `initial`, give its dof the armature, and take rapier's default
    /// damping off each multibody's free root (the body, or a hybrid's coxa).
    fn pose_multibodies(&mut self, initial: &LegAngles, armature: f64) {
        for (i, servo) in self.servos.iter().enumerate() {
            let JointHandle::Multibody(h) = servo.handle else {
                continue;
            };
            let (multibody, link) = self.world.multibody_joints.get_mut(h).expect("joint");
            multibody.damping_mut().rows_mut(0, 6).fill(0.0);
            let dof = multibody.link(link).expect("link").assembly_id();
            multibody.armature_mut()[dof] = armature as Real;
            let joint = &mut multibody.link_mut(link).expect("link").joint;
            let current = joint.coords()[3];
            joint.apply_displacement(&[initial[i / 3][i % 3] as Real - current]);
        }
        for servo in &self.servos {
            if let JointHandle::Multibody(h) = servo.handle {
                let (multibody, _) = self.world.multibody_joints.get_mut(h).expect("joint");
                multibody.forward_kinematics(&self.world.bodies, true);
                multibody.update_rigid_bodies(&mut self.world.bodies, true);
            }
        }
    }

    fn angle(&self, servo: &Servo) -> f64 {
        let bodies = &self.world.bodies;
        let relative = bodies[servo.parent].rotation().inverse() * bodies[servo.child].rotation();
        let sin_half = Vector::new(relative.x, relative.y, relative.z).dot(servo.axis);
        2.0 * (sin_half as f64).atan2(relative.w as f64)
    }

    fn speed(&self, servo: &Servo) -> f64 {
        let bodies = &self.world.bodies;
        let axis = bodies[servo.child].rotation() * servo.axis;
        let relative = bodies[servo.child].angvel() - bodies[servo.parent].angvel();
        relative.dot(axis) as f64
    }

    fn joint_mut(&mut self, handle: JointHandle) -> &mut GenericJoint {
        match handle {
            JointHandle::Impulse(h) => {
                &mut self
                    .world
                    .impulse_joints
                    .get_mut(h, false)
                    .expect("joint")
                    .data
            }
            JointHandle::Multibody(h) => {
                let (multibody, link) = self.world.multibody_joints.get_mut(h).expect("joint");
                &mut multibody.link_mut(link).expect("link").joint.data
            }
        }
    }
}

impl Robot for Jointed {
    fn step(&mut self, command: &LegAngles) {
        for (leg, leg_command) in command.iter().enumerate() {
            let (wanted, _) = self.limits.joint_limits.clamp(*leg_command);
            for (j, &q) in wanted.iter().enumerate() {
                let i = 3 * leg + j;
                let max = self.max_step_rad;
                self.setpoints[i] += (q - self.setpoints[i]).clamp(-max, max);
            }
        }
        let gains = self.gains;
        for i in 0..NUM_JOINTS {
            let servo = self.servos[i];
            let (setpoint, q) = (self.setpoints[i], self.angle(&servo));
            let mode = if self.track_only {
                ServoMode::Track
            } else {
                gains.mode(setpoint, q, self.speed(&servo))
            };
            set_motor(&gains, mode, setpoint, q, self.joint_mut(servo.handle));
        }
        self.world.step_with_events(&self.hook, &());
    }

    fn body_state(&self) -> BodyState {
        let rb = &self.world.bodies[self.body];
        let q = rb.rotation();
        let (roll, pitch, yaw) = {
            let (x, y, z, w) = (q.x as f64, q.y as f64, q.z as f64, q.w as f64);
            let roll = (2.0 * (w * x + y * z)).atan2(1.0 - 2.0 * (x * x + y * y));
            let pitch = (2.0 * (w * y - z * x)).clamp(-1.0, 1.0).asin();
            let yaw = (2.0 * (w * z + x * y)).atan2(1.0 - 2.0 * (y * y + z * z));
            (roll, pitch, yaw)
        };
        BodyState {
            position_m: to_array(rb.translation()),
            rpy_rad: [roll, pitch, yaw],
            linvel_m_s: to_array(rb.linvel()),
            angvel_rad_s: to_array(rb.angvel()),
            rotation_xyzw: [q.x as f64, q.y as f64, q.z as f64, q.w as f64],
        }
    }

    fn joint_velocities(&self) -> LegAngles {
        std::array::from_fn(|leg| std::array::from_fn(|j| self.speed(&self.servos[3 * leg + j])))
    }

    fn foot_forces_n(&self) -> [f64; NUM_LEGS] {
        let inv_dt = 1.0 / self.dt_s();
        std::array::from_fn(|leg| {
            let impulse: Real = self
                .world
                .narrow_phase
                .contact_pairs_with(self.feet[leg])
                .map(|pair| pair.total_impulse_magnitude())
                .sum();
            impulse as f64 * inv_dt
        })
    }

    fn shin_contact(&self) -> bool {
        self.capsules.iter().any(|&c| {
            self.world
                .narrow_phase
                .contact_pairs_with(c)
                .any(|p| p.has_any_active_contact())
        })
    }

    fn dt_s(&self) -> f64 {
        self.world.integration_parameters.dt as f64
    }
}

fn configure(world: &mut PhysicsWorld, config: &RobotConfig, settings: &Settings) {
    let contact = &config.contact;
    world.gravity = Vector::new(0.0, 0.0, -config.physics.gravity_m_s2 as Real);
    let params = &mut world.integration_parameters;
    params.dt = settings.dt_s as Real;
    params.num_solver_iterations = settings.substeps;
    params.num_internal_pgs_iterations = settings.pgs_iterations;
    params.warmstart_joints = settings.warmstart;
    params.length_unit = config.physics.length_unit_m as Real;
    let softness = SpringCoefficients::new(
        contact.natural_frequency_hz as Real,
        contact.damping_ratio as Real,
    );
    params.contact_softness = softness;
    params.static_contact_softness = softness;
}

fn robot_groups() -> InteractionGroups {
    InteractionGroups::new(ROBOT_GROUP, TERRAIN_GROUP, InteractionTestMode::And)
}

fn capsule_mass(mass_kg: f64, tip: Vector, radius_m: f64) -> MassProperties {
    let radius = radius_m as Real;
    let unit = MassProperties::from_capsule(1.0, Vector::ZERO, tip, radius);
    MassProperties::from_capsule(mass_kg as Real / unit.mass(), Vector::ZERO, tip, radius)
}

fn to_vector(v: [f64; 3]) -> Vector {
    Vector::new(v[0] as Real, v[1] as Real, v[2] as Real)
}

fn to_array(v: Vector) -> [f64; 3] {
    [v.x as f64, v.y as f64, v.z as f64]
}

/// What one run of a gait gave.
#[derive(Clone, Debug, Default)]
struct Trace {
    displacement_m: [f64; 3],
    yaw_change_rad: f64,
    /// Largest |roll| and |pitch| after the first second, rad.
    max_roll_rad: f64,
    max_pitch_rad: f64,
    /// Body height at the start and at the end, m.
    start_z_m: f64,
    end_z_m: f64,
    /// Peak-to-peak body height over the last half of the run, m.
    late_z_span_m: f64,
    /// Largest body speed over the last half of the run, m/s.
    late_max_speed_m_s: f64,
    /// Mean over the last second of the feet's summed normal force, N.
    late_foot_force_n: f64,
    /// Largest |joint speed| over the run, rad/s.
    max_joint_speed: f64,
    finite: bool,
    wall_s: f64,
}

fn wrap(angle: f64) -> f64 {
    let tau = std::f64::consts::TAU;
    angle - tau * (angle / tau).round()
}

fn run(model: &Model, config: &RobotConfig, kind: GaitKind, seconds: f64) -> Trace {
    let mut config = config.clone();
    config.physics.dt_s = model.dt_s(&config);
    let gait = GaitSchedule::single(kind, &config);
    let mut robot = model.build(&config, &gait.initial_pose());
    let start = robot.body_state();
    let dt = robot.dt_s();
    let steps = (seconds / dt).round() as usize;
    let mut trace = Trace {
        start_z_m: start.position_m[2],
        finite: true,
        ..Trace::default()
    };
    let (mut last_yaw, mut z_lo, mut z_hi, mut forces) =
        (start.rpy_rad[2], f64::INFINITY, f64::NEG_INFINITY, 0.0);
    let mut force_samples = 0;
    let clock = Instant::now();
    for k in 0..steps {
        let t = k as f64 * dt;
        robot.step(&gait.joint_targets(t));
        let state = robot.body_state();
        trace.yaw_change_rad += wrap(state.rpy_rad[2] - last_yaw);
        last_yaw = state.rpy_rad[2];
        let t = t + dt;
        if t > 1.0 {
            trace.max_roll_rad = trace.max_roll_rad.max(state.rpy_rad[0].abs());
            trace.max_pitch_rad = trace.max_pitch_rad.max(state.rpy_rad[1].abs());
        }
        if t > seconds / 2.0 {
            z_lo = z_lo.min(state.position_m[2]);
            z_hi = z_hi.max(state.position_m[2]);
            let v = state.linvel_m_s;
            let speed = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            trace.late_max_speed_m_s = trace.late_max_speed_m_s.max(speed);
        }
        if t > seconds - 1.0 {
            forces += robot.foot_forces_n().iter().sum::<f64>();
            force_samples += 1;
        }
        let w = robot.joint_velocities();
        let fastest = w.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
        trace.max_joint_speed = trace.max_joint_speed.max(fastest);
        trace.finite &= state.is_finite();
    }
    trace.wall_s = clock.elapsed().as_secs_f64();
    let end = robot.body_state();
    trace.displacement_m = [0, 1, 2].map(|i| end.position_m[i] - start.position_m[i]);
    trace.end_z_m = end.position_m[2];
    trace.late_z_span_m = z_hi - z_lo;
    trace.late_foot_force_n = forces / force_samples.max(1) as f64;
    trace
}

/// The servo envelope and the leg colliders: from the stance, every femur
/// and tibia is commanded bang-bang between its limits every 0.4 s for 4 s
/// (the body drops onto its legs and the shins reach the ground). Returns the
/// fastest joint speed over the no-load speed, the share of joint-steps beyond
/// 1.02 times it, and whether a leg capsule touched the ground.
fn bang_bang(model: &Model, config: &RobotConfig) -> (f64, f64, bool) {
    let mut config = config.clone();
    config.physics.dt_s = model.dt_s(&config);
    let stance = GaitSchedule::single(GaitKind::Stand, &config).initial_pose();
    let mut robot = model.build(&config, &stance);
    let dt = robot.dt_s();
    let ranges = config.joint_limits.ranges();
    let no_load = config.servo.speed_limit_rad_s;
    let (mut fastest, mut beyond, mut samples, mut shins) = (0.0f64, 0usize, 0usize, false);
    let steps = (4.0 / dt).round() as usize;
    for k in 0..steps {
        let high = ((k as f64 * dt) / 0.4) as usize % 2 == 0;
        let mut command = stance;
        for leg in command.iter_mut() {
            for j in 1..3 {
                leg[j] = if high { ranges[j][1] } else { ranges[j][0] };
            }
        }
        robot.step(&command);
        for w in robot.joint_velocities().iter().flatten() {
            fastest = fastest.max(w.abs());
            beyond += usize::from(w.abs() > 1.02 * no_load);
            samples += 1;
        }
        shins |= robot.shin_contact();
    }
    (fastest / no_load, beyond as f64 / samples as f64, shins)
}

fn median(mut xs: Vec<f64>) -> f64 {
    xs.sort_by(f64::total_cmp);
    xs[xs.len() / 2]
}

fn arg<T: std::str::FromStr>(args: &[String], flag: &str, default: T) -> T {
    match args.iter().position(|a| a == flag) {
        Some(i) => args[i + 1].parse().ok().expect("a value after the flag"),
        None => default,
    }
}

const SCREEN: &str = "mb,imp-20-1,imp-20-4-w,imp-20-8-w,imp-10-2-w,imp-10-4-w,imp-10-8-w,hyb-20-1,hyb-20-4-w,hyb-10-2-w,hyb-10-4-w";

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let config = RobotConfig::default();
    let what = args.first().map_or("screen", String::as_str);
    if what == "cost" {
        // One straight walk of the given length, for callgrind: the difference
        // between two lengths is the cost of the seconds between them.
        let model = Model::parse(&args[1]);
        let seconds: f64 = args[2].parse().expect("seconds");
        let trace = run(&model, &config, GaitKind::Straight, seconds);
        println!("{} {:.1} mm", args[1], trace.displacement_m[0] * 1e3);
        return;
    }
    let names: String = arg(&args, "--models", SCREEN.to_string());
    let repeats: usize = arg(&args, "--repeats", 3);
    let models: Vec<(String, Model)> = names
        .split(',')
        .map(|n| (n.to_string(), Model::parse(n)))
        .collect();
    // Cost: a straight walk of 8 s per model, interleaved over the repeats.
    let mut walls = vec![Vec::new(); models.len()];
    for _ in 0..repeats {
        for (i, (_, model)) in models.iter().enumerate() {
            walls[i].push(run(model, &config, GaitKind::Straight, 8.0).wall_s / 8.0);
        }
    }
    let load = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    println!("load average at the end of the timing: {}", load.trim());
    let deg = 180.0 / std::f64::consts::PI;
    let weight = config.total_mass_kg() * config.physics.gravity_m_s2;
    let reference = models.iter().position(|(_, m)| *m == Model::Multibody);
    let reference_wall = reference.map(|i| median(walls[i].clone()));
    if what == "screen" {
        println!("| model | straight x / mm | drift y / mm | stand sag / mm | stand z span (last 5 s) / mm | wall per sim s / ms | vs mb |");
        println!("|---|---|---|---|---|---|---|");
    } else {
        println!("| model | straight x / mm | drift y / mm | max roll, pitch / deg | turn yaw / deg | stand sag / mm | z span / mm | body speed / mm/s | feet / weight | bang-bang max / no-load | beyond 1.02 | shins touch | wall per sim s / ms | vs mb |");
        println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    }
    for (i, (name, model)) in models.iter().enumerate() {
        let straight = run(model, &config, GaitKind::Straight, 24.0);
        let stand = run(model, &config, GaitKind::Stand, 10.0);
        let wall = median(walls[i].clone());
        let ratio = reference_wall.map_or(f64::NAN, |r| wall / r);
        let sag = (stand.start_z_m - stand.end_z_m) * 1e3;
        let finite = if straight.finite && stand.finite {
            ""
        } else {
            " (non-finite)"
        };
        if what == "screen" {
            println!(
                "| {name}{finite} | {:.1} | {:.1} | {:.2} | {:.3} | {:.2} | {:.2} |",
                straight.displacement_m[0] * 1e3,
                straight.displacement_m[1] * 1e3,
                sag,
                stand.late_z_span_m * 1e3,
                wall * 1e3,
                ratio,
            );
        } else {
            let turn = run(model, &config, GaitKind::Turn, 12.0);
            let (fastest, beyond, shins) = bang_bang(model, &config);
            println!(
                "| {name}{finite} | {:.1} | {:.1} | {:.2}, {:.2} | {:.1} | {:.2} | {:.3} | {:.2} | {:.4} | {:.3} | {:.4} | {} | {:.2} | {:.2} |",
                straight.displacement_m[0] * 1e3,
                straight.displacement_m[1] * 1e3,
                straight.max_roll_rad * deg,
                straight.max_pitch_rad * deg,
                turn.yaw_change_rad * deg,
                sag,
                stand.late_z_span_m * 1e3,
                stand.late_max_speed_m_s * 1e3,
                stand.late_foot_force_n / weight,
                fastest,
                beyond,
                shins,
                wall * 1e3,
                ratio,
            );
        }
    }
}
