//! The servo law: a PD controller on a DC motor's torque-speed line, as
//! rapier's implicit joint spring, a drive torque or a speed limiter.

use rapier3d::prelude::*;

use super::{Hexapod, ANGULAR_X, NUM_JOINTS, ROOT_DOFS};
use crate::robot::LegAngles;
use crate::robot_config::RobotConfig;

/// Where a joint lives in the multibody, and the two links it turns.
#[derive(Clone, Copy, Debug, serde::Serialize, serde::Deserialize)]
pub(super) struct ServoJoint {
    pub(super) link: usize,
    pub(super) dof: usize,
    pub(super) parent: RigidBodyHandle,
    pub(super) child: RigidBodyHandle,
    /// The joint's axis in the child link's frame.
    pub(super) axis: Vector,
}

/// The servo law of [`crate::robot_config::ServoConfig`], scaled by the motor strength.
///
/// Public for other joint models to carry the same envelope
/// (`examples/compare_joint_models.rs`); [`Hexapod`] applies it through rapier's
/// implicit joint springs and dof damping.
#[derive(Clone, Copy, Debug, serde::Serialize, serde::Deserialize)]
pub struct ServoGains {
    pub(super) stiffness: f64,
    /// Damping while tracking (back-EMF and derivative gain), N m s/rad.
    pub(super) damping: f64,
    /// Stall torque, N m.
    pub(super) max_torque: f64,
    /// Slope of the torque-speed line, N m s/rad.
    pub(super) back_emf: f64,
    /// No-load speed, rad/s.
    pub(super) max_speed: f64,
    /// Slope of the speed limiter's braking line beyond the no-load speed, N m s/rad.
    pub(super) brake: f64,
    /// The gearbox's cap on the joint speed, `1 + overspeed_margin` times the no-load
    /// speed, rad/s: where the limiter reaches the stall torque.
    pub(super) speed_cap: f64,
    pub(super) max_step_rad: f64,
    /// rapier's substep, s: its implicit spring damps by `stiffness * substep_s`.
    pub(super) substep_s: f64,
}

impl ServoGains {
    /// The servo law of `config` at its physics step, its torques scaled by
    /// `strength` (1: as configured).
    pub fn new(config: &RobotConfig, strength: f64) -> Self {
        let (servo, physics) = (&config.servo, &config.physics);
        let law = ServoGains {
            stiffness: servo.stiffness_nm_per_rad * strength,
            damping: servo.damping_nms_per_rad * strength,
            max_torque: servo.torque_limit_nm * strength,
            back_emf: servo.back_emf_nms_per_rad() * strength,
            max_speed: servo.speed_limit_rad_s,
            brake: servo.back_emf_nms_per_rad() * strength / servo.overspeed_margin,
            speed_cap: servo.speed_limit_rad_s * (1.0 + servo.overspeed_margin),
            // What depends on the physics step is set by `at_step`, for any step.
            max_step_rad: 0.0,
            substep_s: 0.0,
        };
        law.at_step(physics.dt_s, physics.substeps)
    }

    /// The same law at a physics step of `dt_s` with rapier's `substeps`: the
    /// set-point's slew per step and the implicit spring's substep follow it.
    pub(super) fn at_step(self, dt_s: f64, substeps: usize) -> Self {
        ServoGains {
            max_step_rad: self.max_speed * dt_s,
            substep_s: dt_s / substeps as f64,
            ..self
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
    pub fn mode(&self, setpoint: f64, q: f64, w: f64) -> ServoMode {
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
    pub fn law(&self, mode: ServoMode, setpoint: f64, q: f64) -> (f64, f64) {
        match mode {
            ServoMode::Track => (self.stiffness * (setpoint - q), self.damping),
            ServoMode::Saturated(drive) => (drive, self.back_emf),
            ServoMode::SpeedLimit(speed) => (self.brake * speed, self.brake),
        }
    }

    /// The PD law's stiffness while tracking, N m/rad.
    pub fn stiffness_nm_per_rad(&self) -> f64 {
        self.stiffness
    }

    /// The stall torque, N m: the most a drive gives.
    pub fn stall_torque_nm(&self) -> f64 {
        self.max_torque
    }
}

/// How a servo acts during one physics step ([`ServoGains::mode`]).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum ServoMode {
    /// The PD law, as rapier's implicit joint spring and the dof's damping.
    Track,
    /// A constant drive of this torque, N m, less the back-EMF (the dof's damping).
    Saturated(f64),
    /// The speed limiter toward this speed, rad/s: braking, implicit in the speed.
    SpeedLimit(f64),
}

impl Hexapod {
    /// Brings every joint that the step's contacts drove past the speed cap back to it.
    ///
    /// The speed limiter brakes the free velocity, but rapier's contact impulses come
    /// after it in the same step, and a leg slammed into the ground can be driven
    /// past the cap (bang-bang actions on the stairs: 0.2 % of joint-steps, up to 1.4
    /// times the no-load speed). A servo's gearbox does not spin that fast. Each such
    /// joint gets an impulse along its dof through the multibody's (augmented)
    /// mass matrix, `dv = M^-1 e_j lambda`, sized so that its speed ends at the cap:
    /// an internal torque pair, so the body and the other links take the reaction
    /// and momentum is kept, as PhysX's articulations cap a joint's speed
    /// (`maxJointVelocity`). The step's positions are then moved by `dv` times the
    /// (last) substep, as if the cap had been a constraint of the step's solve
    /// (rapier integrates positions with the solved velocities), so that the angle
    /// a joint turns through in a step keeps to the cap too. rapier derives the
    /// links' velocities from these at the next step's start. Never active under
    /// the paper's gait (1.5 rad/s at most): its trajectories are unchanged.
    ///
    /// The cap is the servo's too: its impulse over the step is added to the
    /// joint's torque ([`Hexapod::joint_torques_nm`]), so the work charged is what
    /// the servo delivered, cap included. The speeds it brought back are kept
    /// ([`Hexapod::joint_speeds_before_cap`]). Should the mass matrix not
    /// factor, nothing is changed: the step stands as rapier solved it.
    pub(super) fn cap_joint_speeds(&mut self) {
        let cap = self.gains.speed_cap as Real;
        let dofs: [usize; NUM_JOINTS] = std::array::from_fn(|i| self.joints[i].dof);
        let substep = self.gains.substep_s as Real;
        let dt = self.dt_s();
        let world = &mut self.world;
        let multibody = &mut world
            .multibody_joints
            .get_mut(self.multibody)
            .expect("robot multibody")
            .0;
        let velocity = multibody.generalized_velocity();
        self.speeds_before_cap = std::array::from_fn(|i| velocity[dofs[i]] as f64);
        // Copied only when the cap acts: this runs every physics step.
        if !dofs.iter().any(|&d| velocity[d].abs() > cap) {
            return;
        }
        let solved = velocity.clone_owned();
        let Some((capped, impulses)) = capped_velocities(multibody, &solved, &dofs, cap) else {
            return;
        };
        multibody.generalized_velocity_mut().copy_from(&capped);
        let displacement = (&capped - &solved) * substep;
        multibody.apply_displacements(displacement.as_slice());
        multibody.forward_kinematics(&world.bodies, false);
        multibody.update_rigid_bodies(&mut world.bodies, true);
        for (torque, impulse) in self.torques.iter_mut().zip(impulses) {
            *torque += impulse / dt;
        }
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
    pub(super) fn drive_servos(&mut self, speeds: &LegAngles) {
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
    pub(super) fn apply_drive_torques(&mut self, modes: &[ServoMode], laws: &[(f64, f64)]) {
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
    pub(super) fn set_springs_and_damping(&mut self, modes: &[ServoMode], laws: &[(f64, f64)]) {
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
    pub(super) fn record_applied_torques(&mut self, start_speeds: &LegAngles) {
        let speeds = self.free_speeds(start_speeds);
        self.torques = std::array::from_fn(|i| {
            let (constant, damping) = self.laws[i];
            constant - damping * speeds[i]
        });
    }

    /// The joint speeds the servo's damping acted on in the step just taken:
    /// rapier's free velocities, before contacts and joint limits (exact with one
    /// substep; with several, the step's end speed stands in for them).
    pub(super) fn free_speeds(&self, start_speeds: &LegAngles) -> [f64; NUM_JOINTS] {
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
    pub(super) fn set_dof_inertia_and_damping(&mut self) {
        let armature = self.config.servo.armature_kgm2 as Real;
        let joints = self.joints;
        let multibody = self.multibody_mut();
        multibody.damping_mut().rows_mut(0, ROOT_DOFS).fill(0.0);
        for joint in joints {
            multibody.armature_mut()[joint.dof] = armature;
        }
    }
}

/// `solved` with every joint dof of `dofs` brought back to `cap`, by impulses
/// along each dof through the multibody's (augmented) mass matrix, `dv = M^-1
/// e_j lambda`, and each joint's summed impulse lambda, N m s; None if the
/// matrix does not factor.
fn capped_velocities(
    multibody: &Multibody,
    solved: &rapier3d::na::DVector<Real>,
    dofs: &[usize; NUM_JOINTS],
    cap: Real,
) -> Option<(rapier3d::na::DVector<Real>, [f64; NUM_JOINTS])> {
    let mut velocity = solved.clone();
    let mut impulses = [0.0; NUM_JOINTS];
    // A correction moves the other dofs a little: a few sweeps settle them.
    for _ in 0..4 {
        for (i, &dof) in dofs.iter().enumerate() {
            let speed = velocity[dof];
            if speed.abs() <= cap {
                continue;
            }
            let mut response = rapier3d::na::DVector::<Real>::zeros(multibody.ndofs());
            response[dof] = 1.0;
            if !multibody.inv_augmented_mass().solve_mut(&mut response) {
                return None;
            }
            let impulse = (cap.copysign(speed) - speed) / response[dof];
            velocity.axpy(impulse, &response, 1.0);
            impulses[i] += impulse as f64;
        }
        if !dofs.iter().any(|&d| velocity[d].abs() > cap) {
            break;
        }
    }
    Some((velocity, impulses))
}
