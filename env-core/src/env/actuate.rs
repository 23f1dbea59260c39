//! From an action to the servos' set-points: gait modulation and its clock,
//! the joint or foot residual, and the pushes of randomisation.

use std::f64::consts::PI;

use rand::Rng;

use super::{Env, NO_MODULATION};
use crate::gait::{is_tripod_a, Modulation};
use crate::physics::LegAngles;
use crate::robot::kinematics::{forward_kinematics, inverse_kinematics};
use crate::robot::mount::NUM_LEGS;
use crate::task::{ActionMode, JOINT_ACTIONS};
use crate::terrain::at_level;

impl Env {
    /// Moves the gait's factors in use towards those `action`'s last 4 entries
    /// ask for ([`ModulationConfig::time_constant_s`]) and returns them as the
    /// gait's modulation and the rate of its clock (the command's pace over
    /// the period's factor); no modulation, the pace alone, without them.
    ///
    /// [`ModulationConfig::time_constant_s`]: crate::task::ModulationConfig::time_constant_s
    pub(super) fn modulation(&mut self, action: &[f32]) -> (Modulation, f64) {
        let pace = self.pace_in(self.schedule.phase_at(self.hexapod.time_s()));
        let m = &self.config.task.action.modulation;
        let Some(&[stride, height, period, turn]) = action.get(JOINT_ACTIONS..) else {
            return (Modulation::NONE, pace);
        };
        let asked = [
            scale_within(stride, m.stride_scale),
            scale_within(height, m.step_height_scale),
            scale_within(period, m.period_scale),
            turn as f64 * m.turn,
        ];
        if m.time_constant_s > 0.0 {
            // First order: a step of the action reaches 63 % of its way in one
            // time constant. A factor already where it is asked stays exactly there.
            let rate = 1.0 - (-self.config.control_dt_s() / m.time_constant_s).exp();
            for (used, target) in self.modulation_in_use.iter_mut().zip(asked) {
                *used += rate * (target - *used);
            }
        } else {
            self.modulation_in_use = asked;
        }
        let [stride_scale, step_height_scale, period_scale, turn] = self.modulation_in_use;
        let modulation = Modulation {
            stride_scale,
            step_height_scale,
            turn,
        };
        (modulation, pace / period_scale)
    }

    /// How fast the gait's clock runs in `phase` before the period's factor:
    /// with `command.paces_gait` in a walking phase with a command, the
    /// command over the gait's own speed, within what the period's factor
    /// alone can reach (1 / `period_scale`); else 1.
    pub(super) fn pace_in(&self, phase: usize) -> f64 {
        let task = &self.config.task;
        if !task.command.paces_gait {
            return 1.0;
        }
        let gait_m_s = self.schedule.gait(phase).forward_speed_m_s();
        match self.tracker.command_in(phase) {
            Some(command_m_s) if gait_m_s > 0.0 => {
                let [lo, hi] = task.action.modulation.period_scale;
                (command_m_s / gait_m_s).clamp(1.0 / hi, 1.0 / lo)
            }
            _ => 1.0,
        }
    }

    /// Time in s since the current phase began, on the gait's clock (what the
    /// gait and its phase observation follow); the phase's index.
    pub(super) fn gait_time_in_phase(&self) -> (usize, f64) {
        let t = self.hexapod.time_s();
        let phase = self.schedule.phase_at(t);
        let offset = if phase == self.gait_clock_phase {
            self.gait_clock_offset_s
        } else {
            0.0
        };
        (phase, self.schedule.time_in_phase(phase, t) + offset)
    }

    /// Every `push_interval_s`, a random change of the body's horizontal
    /// velocity of up to `push_speed_m_s` and of its yaw rate of up to
    /// `push_yaw_rate_rad_s` (no draw when pushes are off).
    pub(super) fn push_if_due(&mut self) {
        let r = &self.config.task.randomization;
        if !r.pushes() || self.steps == 0 {
            return;
        }
        let every = (r.push_interval_s / self.config.control_dt_s())
            .round()
            .max(1.0) as usize;
        // On the plan's time: a start along the plan keeps the plan's push times.
        if (self.start_step + self.steps) % every != 0 {
            return;
        }
        let speed = self.rng.random_range(0.0..=r.push_speed_m_s);
        let angle = self.rng.random_range(-PI..PI);
        let yaw_rate = self
            .rng
            .random_range(-r.push_yaw_rate_rad_s..=r.push_yaw_rate_rad_s);
        // A curriculum's level scales the pushes toward none.
        let (speed, yaw_rate) = (
            at_level(speed, 0.0, self.difficulty),
            at_level(yaw_rate, 0.0, self.difficulty),
        );
        self.hexapod
            .push_body([speed * angle.cos(), speed * angle.sin(), 0.0], yaw_rate);
    }

    /// The analytic gait's targets now, modulated by `modulation` on the
    /// gait's clock, with the action's joint residual applied.
    pub(super) fn joint_targets(&mut self, action: &[f32], modulation: &Modulation) -> LegAngles {
        let t = self.hexapod.time_s();
        let phase = self.schedule.phase_at(t);
        if phase != self.gait_clock_phase {
            // A new phase starts on the episode's time, its gait from its own
            // start. The paper's phases end on whole periods, on the plan's
            // start pose; a modulated gait can end mid-stride, and jumping
            // from there to the new gait's start drove the servos at 6 rad/s
            // (the course's turn, period x1.3). From its real pose instead,
            // each leg holds until its first swing and blends in during it; a
            // tripod left in the air swings first (`PhaseStart`).
            let modulated =
                self.gait_clock_offset_s != 0.0 || self.modulation_in_use != NO_MODULATION;
            self.phase_start = modulated.then(|| {
                self.schedule.hand_over(
                    self.gait_clock_phase,
                    t,
                    self.gait_clock_offset_s,
                    self.last_gait_targets,
                )
            });
            self.gait_clock_phase = phase;
            self.gait_clock_offset_s = self.phase_start.map_or(0.0, |start| start.clock_s);
        }
        let a = |leg: usize, j: usize| action[3 * leg + j] as f64;
        if self.config.task.action.mode == ActionMode::JointAbsolute {
            let limits = &self.config.robot.joint_limits;
            let ranges = [limits.alpha_rad, limits.beta_rad, limits.gamma_rad];
            return std::array::from_fn(|leg| {
                std::array::from_fn(|j| {
                    let [lo, hi] = ranges[j];
                    lo + 0.5 * (a(leg, j) + 1.0) * (hi - lo)
                })
            });
        }
        let gait = self.gait_targets(t, modulation);
        self.last_gait_targets = gait;
        let (robot, act) = (&self.config.robot, &self.config.task.action);
        match act.mode {
            ActionMode::JointResidual => std::array::from_fn(|leg| {
                std::array::from_fn(|j| gait[leg][j] + act.residual_scale_rad * a(leg, j))
            }),
            ActionMode::FootResidual => std::array::from_fn(|leg| {
                let foot = forward_kinematics(&robot.leg, gait[leg]);
                let target =
                    std::array::from_fn(|j| foot[j] + act.foot_residual_scale_m * a(leg, j));
                inverse_kinematics(&robot.leg, target).angles
            }),
            ActionMode::JointAbsolute => unreachable!("handled above"),
        }
    }

    /// The analytic gait's targets at time `t` in s, modulated by `modulation`;
    /// under `per_step` each tripod walks the stride, lift and turn that were
    /// in use when it last lifted off (the clock, the period's factor, stays live).
    fn gait_targets(&mut self, t: f64, modulation: &Modulation) -> LegAngles {
        let (schedule, phase_start) = (&self.schedule, &self.phase_start);
        let offset = self.gait_clock_offset_s;
        let targets_with = |m: &Modulation| {
            schedule.modulated_joint_targets_since(t, offset, m, phase_start.as_ref())
        };
        let mut targets = targets_with(modulation);
        if !self.config.task.action.modulation.per_step {
            return targets;
        }
        let phase = schedule.phase_at(t);
        let (gait, tau) = (
            schedule.gait(phase),
            schedule.time_in_phase(phase, t) + offset,
        );
        // Index 0 is tripod A, 1 tripod B; leg 0 is in A and leg 1 in B, and a tripod's
        // legs swing together.
        for tripod in 0..2 {
            let swinging = gait.in_swing(tripod, tau);
            if swinging && !self.tripod_swinging[tripod] {
                self.step_modulation[tripod] = *modulation;
            }
            self.tripod_swinging[tripod] = swinging;
            let step = self.step_modulation[tripod];
            if step != *modulation {
                let with_step = targets_with(&step);
                for leg in (0..NUM_LEGS).filter(|&leg| is_tripod_a(leg) == (tripod == 0)) {
                    targets[leg] = with_step[leg];
                }
            }
        }
        targets
    }
}

/// The factor an action entry `a` in [-1, 1] gives within `[lo, hi]`: 1 at
/// 0 (exactly, the paper's value), the bounds at -1 and +1, linear between.
fn scale_within(a: f32, [lo, hi]: [f64; 2]) -> f64 {
    let a = a as f64;
    if a >= 0.0 {
        1.0 + a * (hi - 1.0)
    } else {
        1.0 + a * (1.0 - lo)
    }
}
