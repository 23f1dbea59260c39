//! The buffers a step writes into, and what it reports beside them.

use super::{NUM_METRICS, NUM_TERMS, POSE_DIM};
use crate::robot::mount::NUM_LEGS;

/// What a step did, beyond the buffers it filled.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StepOutcome {
    /// Sum of the reward terms.
    pub reward: f32,
    /// The episode ended in a terminal state: a fall or body contact (with the
    /// termination penalty), or a success held for `success.hold_s`.
    pub terminated: bool,
    /// The episode was cut short of a terminal state: the task's duration, or a
    /// physics fault.
    pub truncated: bool,
    /// The physics state became non-finite or left the physical range (see
    /// [`MAX_BODY_SPEED_M_S`] and the bounds below it), or the step produced a
    /// non-finite observation or reward; the step's buffers hold the last
    /// finite values.
    pub physics_error: bool,
    /// How many of the action's entries were outside [-1, 1] (and clipped).
    pub action_clipped: u32,
}

/// Where one environment writes a step's results.
pub struct StepBuffers<'a> {
    /// Observation, `obs_layout().dim()` entries.
    pub obs: &'a mut [f32],
    /// Reward terms, [`REWARD_TERMS`] order.
    pub terms: &'a mut [f32],
    /// Metrics, [`METRICS`] order.
    pub metrics: &'a mut [f32],
    /// Body pose, [`POSE_DIM`] entries.
    pub pose: &'a mut [f32],
    /// Normal force of the terrain on each foot in N, legs 1..6.
    pub foot_forces: &'a mut [f32],
}

/// Owned storage for one environment's step results, for tools and tests
/// that step a single [`Env`] (the vector env has its own batch buffers).
#[derive(Clone, Debug, PartialEq)]
pub struct StepRecord {
    /// Observation.
    pub obs: Vec<f32>,
    /// Reward terms, [`REWARD_TERMS`] order.
    pub terms: [f32; NUM_TERMS],
    /// Metrics, [`METRICS`] order.
    pub metrics: [f32; NUM_METRICS],
    /// Body pose: x, y, z (m), roll, pitch, yaw (rad).
    pub pose: [f32; POSE_DIM],
    /// Normal force on each foot, N.
    pub foot_forces: [f32; NUM_LEGS],
}

impl StepRecord {
    /// Zeroed storage for an environment with observations of `obs_dim` entries.
    pub fn new(obs_dim: usize) -> Self {
        StepRecord {
            obs: vec![0.0; obs_dim],
            terms: [0.0; NUM_TERMS],
            metrics: [0.0; NUM_METRICS],
            pose: [0.0; POSE_DIM],
            foot_forces: [0.0; NUM_LEGS],
        }
    }

    /// The buffers [`Env::step`] writes into.
    pub fn buffers(&mut self) -> StepBuffers<'_> {
        StepBuffers {
            obs: &mut self.obs,
            terms: &mut self.terms,
            metrics: &mut self.metrics,
            pose: &mut self.pose,
            foot_forces: &mut self.foot_forces,
        }
    }
}
