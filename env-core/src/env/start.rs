//! Start states along the walking plan ([`StartConfig`]): the plan time an
//! episode starts at, and the robot placed where and as the paper's gait has
//! it then.
//!
//! Placement is the plan's kinematics, not a replay of the gait from t = 0
//! (80 s of physics per reset): the body at the route point the plan gives
//! for t0, at the phase's heading, the joints at the schedule's targets; the
//! whole robot lowered until its first collider touches the terrain (a shape
//! cast of every collider, so nothing starts in penetration, on a riser's
//! edge either), then settled with its joints held so the stance feet load.
//!
//! [`StartConfig`]: crate::task::StartConfig

use rand::Rng;

use super::Env;
use crate::gait::{Modulation, PhaseStart};
use crate::physics::LegAngles;
use crate::task::PlannedPose;

/// The body is first put this far above the ground under its centre, m: above
/// any terrain under its legs (steps rise at most 0.1 m each, several at most
/// within the robot's 0.4 m), so the drop onto the terrain starts clear of it.
const PLACEMENT_HEIGHT_M: f64 = 0.4;
/// The placed robot's lowest collider stops this far above the terrain, m:
/// clear of it despite f32 rounding; the settle closes the gap.
const PLACEMENT_GAP_M: f64 = 5e-4;

/// The reset's joint and yaw noise, rad, applied to a start along the plan as to one at t = 0.
pub(super) type StartNoise = (LegAngles, f64);

impl Env {
    /// The control step of the plan this episode starts at: 0 unless
    /// `start.along_plan`, then drawn (after every other draw of the reset,
    /// so the option off leaves the streams as they were) uniformly over the
    /// plan, or a phase by `start.phase_weights` and uniformly within it.
    /// At least one control step is left before `duration_s`.
    pub(super) fn draw_start_step(&mut self) -> usize {
        let start = &self.config.task.start;
        let last = self.config.max_episode_steps().max(1) - 1;
        if !start.along_plan {
            return 0;
        }
        if start.phase_weights.is_empty() {
            return self.rng.random_range(0..=last);
        }
        let total: f64 = start.phase_weights.iter().sum();
        let mut pick = self.rng.random_range(0.0..total);
        let phase = start
            .phase_weights
            .iter()
            .position(|&w| {
                pick -= w;
                pick < 0.0
            })
            .unwrap_or(start.phase_weights.len() - 1);
        let dt_s = self.config.control_dt_s();
        let first = (self.phase_start_s(phase) / dt_s).round() as usize;
        let end = self
            .schedule
            .phase_end_s(phase)
            .map_or(last + 1, |end_s| (end_s / dt_s).round() as usize);
        let (first, end) = (first.min(last), end.min(last + 1));
        if first + 1 >= end {
            return first;
        }
        self.rng.random_range(first..end)
    }

    /// When phase `phase` starts on the plan, s.
    fn phase_start_s(&self, phase: usize) -> f64 {
        self.config.task.phases[..phase]
            .iter()
            .map(|p| p.duration_s)
            .sum()
    }

    /// The gait's clock at plan step `physics_steps` (t0), as the zero action's
    /// walk from t = 0 has it: its offset from the plan's time in the phase,
    /// and how the phase started (`None`: on the plan's pose, clock at 0).
    ///
    /// Unpaced, the clock is the plan's (offset 0, every phase from its start
    /// pose). Paced (`command.paces_gait`), each walking phase's clock runs at
    /// its pace, so a phase can end mid-stride and the next starts from that
    /// pose and at that tripod's first swing ([`PhaseStart`]). This replays the
    /// step loop's own arithmetic up to t0 without the physics: the offset
    /// summed per physics step at the pace of the control step's phase
    /// ([`Env::simulate`]), each hand-over made at the first physics step of a
    /// phase from the targets of the step before ([`Env::joint_targets`]), so
    /// that a swing's edge falls on the same side of the clock as in the walk.
    pub(super) fn zero_action_clock_at(&self, physics_steps: u64) -> (f64, Option<PhaseStart>) {
        if !self.config.task.command.paces_gait {
            return (0.0, None);
        }
        let dt_s = self.hexapod.dt_s();
        let per_action = self.physics_steps_per_action() as u64;
        let none = &Modulation::NONE;
        let (mut offset_s, mut last_offset_s) = (0.0, 0.0);
        let mut started: Option<PhaseStart> = None;
        let mut clock_phase = 0;
        for k in 0..=physics_steps {
            let t = k as f64 * dt_s;
            let phase = self.schedule.phase_at(t);
            if phase != clock_phase {
                // The hand-over takes the targets of the step before, at its offset.
                let t_before = (k - 1) as f64 * dt_s;
                let pose = self.schedule.modulated_joint_targets_since(
                    t_before,
                    last_offset_s,
                    none,
                    started.as_ref(),
                );
                started = (offset_s != 0.0)
                    .then(|| self.schedule.hand_over(clock_phase, t, offset_s, pose));
                offset_s = started.map_or(0.0, |start| start.clock_s);
                clock_phase = phase;
            }
            if k == physics_steps {
                break;
            }
            // The clock's rate is set once a control step, from the phase it starts in.
            let control_start_s = (k / per_action * per_action) as f64 * dt_s;
            let pace = self.pace_in(self.schedule.phase_at(control_start_s));
            last_offset_s = offset_s;
            offset_s += (pace - 1.0) * dt_s;
        }
        (offset_s, started)
    }

    /// Places the robot as the plan has it at plan time `t0_s` (`pose`, from
    /// [`crate::task::TaskTracker::planned_pose`]), its legs at the schedule's
    /// targets then plus the reset's `noise`, lowered onto the terrain and
    /// settled for `start.settle_s` with its joints held; its clock then reads
    /// `physics_steps` (t0 = physics_steps x dt). The gait's clock is the one
    /// [`Env::zero_action_clock_at`] set. Returns the legs' targets at t0
    /// (without the noise).
    pub(super) fn place_along_plan(
        &mut self,
        physics_steps: u64,
        pose: &PlannedPose,
        noise: &StartNoise,
    ) -> LegAngles {
        let t0_s = physics_steps as f64 * self.hexapod.dt_s();
        let targets = self.schedule.modulated_joint_targets_since(
            t0_s,
            self.gait_clock_offset_s,
            &Modulation::NONE,
            self.phase_start.as_ref(),
        );
        let (joint_noise, yaw_noise) = noise;
        let angles: LegAngles = std::array::from_fn(|leg| {
            std::array::from_fn(|j| targets[leg][j] + joint_noise[leg][j])
        });
        let yaw = pose.heading_rad + yaw_noise;
        let [x, y] = pose.position_m;
        let mut z = self.terrain.height_at(x, y) + PLACEMENT_HEIGHT_M;
        self.hexapod.set_pose_at(&angles, [x, y, z], yaw);
        // Penetrating even that high (no shipped terrain does): try higher.
        while self.hexapod.drop_to_terrain_m(2.0 * PLACEMENT_HEIGHT_M) == Some(0.0) && z < 10.0 {
            z += PLACEMENT_HEIGHT_M;
            self.hexapod.set_pose_at(&angles, [x, y, z], yaw);
        }
        if let Some(drop_m) = self.hexapod.drop_to_terrain_m(2.0 * PLACEMENT_HEIGHT_M) {
            let z = z - drop_m + PLACEMENT_GAP_M;
            self.hexapod.set_pose_at(&angles, [x, y, z], yaw);
        }
        let settle_steps = (self.config.task.start.settle_s / self.hexapod.dt_s()).round() as usize;
        for _ in 0..settle_steps {
            self.hexapod.step(&angles);
        }
        self.hexapod.set_clock_steps(physics_steps);
        targets
    }
}
