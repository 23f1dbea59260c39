//! The reward: its named terms, paid each step, and what a fall costs.

use super::{in_heading_frame, RoutePosition, StepEvidence, TaskTracker, SUCCESS_METRIC};
use crate::physics::BodyState;

/// Reward terms, in the order of the per-term buffers; `info["reward_<term>"]`.
pub const REWARD_TERMS: [&str; 13] = [
    "progress",
    "speed",
    "lateral",
    "heading",
    "height",
    "attitude",
    "energy",
    "action",
    "action_rate",
    "on_course",
    "alive",
    "success",
    "termination",
];

/// Index of the success's payment in [`REWARD_TERMS`].
const SUCCESS: usize = REWARD_TERMS.len() - 2;
/// Index of the termination penalty in [`REWARD_TERMS`].
const TERMINATION: usize = REWARD_TERMS.len() - 1;

/// Indices in [`REWARD_TERMS`] of the terms paid per second (or per J): the
/// ones a fall stops, as against progress, heading and height, which pay for
/// a change of state and sum to the same whenever it is reached.
const RATE_TERMS: [usize; 8] = [1, 2, 5, 6, 7, 8, 9, 10];

impl TaskTracker {
    /// Pays this step's reward terms into `terms` (order of [`REWARD_TERMS`]),
    /// each unweighted value times its weight, and adds the per-second ones'
    /// costs to the episode's sum. `position` is the body's place on the route
    /// after the step, `steering_error` the heading error the `heading` term
    /// pays to remove, `tracking` what the speed's kernel pays.
    pub(super) fn pay(
        &mut self,
        step: &StepEvidence,
        position: &RoutePosition,
        steering_error: f64,
        tracking: f64,
        terms: &mut [f32],
    ) {
        let body = step.body;
        let w = &self.config.reward;
        let [roll, pitch, _] = body.rpy_rad;
        let on_course =
            self.on_route(position) && self.heading_held(self.heading_error(step.phase));
        let values = [
            w.progress * (position.along_m - self.last_along_m),
            w.speed * tracking * step.dt_s,
            -w.lateral * position.deviation_m * step.dt_s,
            w.heading * (self.last_steering_error.abs() - steering_error.abs()),
            w.height * (step.ground_m - self.last_ground_m),
            -w.attitude * (roll * roll + pitch * pitch) * step.dt_s,
            -w.energy * step.work_j * self.energy_scale(step.phase),
            -w.action * mean_square(step.action.iter().map(|&a| a as f64)) * step.dt_s,
            -w.action_rate
                * mean_square(
                    step.action
                        .iter()
                        .zip(step.previous_action)
                        .map(|(&a, &b)| (a - b) as f64),
                )
                * step.dt_s,
            if on_course {
                w.on_course * step.dt_s
            } else {
                0.0
            },
            w.alive * step.dt_s,
            0.0, // success: see `end_with_success`
            0.0, // termination: see `end_with_fall`
        ];
        for (term, value) in terms.iter_mut().zip(values) {
            *term = value as f32;
        }
        // Costs only: a gain (the speed's, on course, alive) can stop well before a
        // fall, as a walk leaves the road, and netted against the costs it hid them.
        self.rate_costs_sum += RATE_TERMS.iter().map(|&t| values[t].min(0.0)).sum::<f64>();
    }

    /// The heading error the `heading` term pays to remove: `heading_error`,
    /// or with `reward.heading_lookahead_m` > 0 in a walking phase, the
    /// heading error plus the bearing of the road that far ahead (`nearest_m`
    /// the nearest route point): a walk pushed off the road is paid for
    /// turning back to it, as a steering rule would.
    pub(super) fn steering_error(
        &self,
        phase: usize,
        heading_error: f64,
        body: &BodyState,
        nearest_m: [f64; 2],
    ) -> f64 {
        let lookahead_m = self.config.reward.heading_lookahead_m;
        if lookahead_m <= 0.0 || !self.is_walking(phase) {
            return heading_error;
        }
        let [_, left_m] = in_heading_frame(body, nearest_m);
        heading_error + left_m.atan2(lookahead_m)
    }

    /// What a J costs in `phase`, times the `energy` weight: 1, or with
    /// `reward.energy_reference_speed_m_s` and a command, that speed over it.
    fn energy_scale(&self, phase: usize) -> f64 {
        let reference = self.config.reward.energy_reference_speed_m_s;
        match self.command_in(phase) {
            Some(command) if reference > 0.0 => reference / command,
            _ => 1.0,
        }
    }

    /// The step ended the episode with a fall: the termination penalty goes
    /// into `terms` and success is cleared in `metrics`. `dt_s` is the control
    /// period.
    ///
    /// The penalty is `reward.termination` plus the costs the fall stops: the
    /// per-second terms' costs per s so far this episode (their gains left
    /// out, which the fall forfeits anyway) times the time left. Under weights
    /// that make a flailing second cost more than the fixed part
    /// (straight_random trains with 120 x the default energy weight), a fixed
    /// penalty alone would pay a policy to fall; this one charges the fall what
    /// the rest of the episode would have cost at the pace it was going.
    pub fn end_with_fall(&mut self, dt_s: f64, terms: &mut [f32], metrics: &mut [f32]) {
        terms[TERMINATION] = -self.termination_penalty(dt_s) as f32;
        self.success = false;
        metrics[SUCCESS_METRIC] = 0.0;
    }

    /// The step ended the episode as a success: `reward.success` goes into
    /// `terms`, once.
    pub fn end_with_success(&self, terms: &mut [f32]) {
        terms[SUCCESS] = self.config.reward.success as f32;
    }

    /// What a fall at this step costs: see [`Self::end_with_fall`].
    ///
    /// Both times count this episode: the pace is this episode's costs over
    /// its own elapsed time (at least `lateral` x `reward.fall_pace_floor_m`),
    /// and the time left runs to the time limit, the plan's `duration_s` (an
    /// episode started along the plan at t0 has `duration_s - t0` in all, and
    /// that is what a fall cuts short).
    pub fn termination_penalty(&self, dt_s: f64) -> f64 {
        let elapsed_s = self.steps as f64 * dt_s;
        let left_s = (self.config.duration_s - self.start_s - elapsed_s).max(0.0);
        let pace_per_s = if elapsed_s > 0.0 {
            -self.rate_costs_sum / elapsed_s
        } else {
            0.0
        };
        let w = &self.config.reward;
        let cost_per_s = pace_per_s.max(w.lateral * w.fall_pace_floor_m);
        w.termination + cost_per_s * left_s
    }
}

fn mean_square(values: impl ExactSizeIterator<Item = f64>) -> f64 {
    let n = values.len().max(1) as f64;
    values.map(|v| v * v).sum::<f64>() / n
}
