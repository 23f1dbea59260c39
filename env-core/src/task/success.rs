//! Success: the task's condition, held long enough, and what clears it.

use super::{RoutePosition, StepEvidence, TaskKind, TaskTracker, SUCCESS_METRIC};

impl TaskTracker {
    /// Whether the task's condition holds after this step, and since when: a
    /// success once it has held `success.hold_s` (at once without a hold).
    pub(super) fn hold_success(
        &mut self,
        position: &RoutePosition,
        heading_error: f64,
        step: &StepEvidence,
    ) {
        let achieved = self.is_achieved(position, heading_error, step.ground_m);
        self.held_s = if achieved {
            self.held_s + step.dt_s
        } else {
            0.0
        };
        let hold_s = self.config.success.hold_s;
        // A small tolerance: the held time is a sum of control periods.
        self.success = achieved && self.held_s >= hold_s - 1e-9;
    }

    /// Whether the episode ends here as a success: the condition has held for
    /// `success.hold_s` (tasks with a hold only).
    pub fn goal_held(&self) -> bool {
        self.config.success.hold_s > 0.0 && self.success
    }

    /// How far along the route to this episode's goal the last step was, as a
    /// fraction (the curriculum's "fell early"); 0 on a route without length
    /// (a turn in place), where every fall is early.
    pub fn goal_progress(&self) -> f64 {
        self.share_of_goal(self.last_along_m)
    }

    /// The fraction of the way to the goal this episode covered since its
    /// start (0 when the goal is at the route's start): what a start along the
    /// plan did not already give it.
    pub fn goal_gain(&self) -> f64 {
        self.share_of_goal(self.last_along_m - self.start_along_m)
    }

    /// `along_m` of the route as a share of the way to the goal (0 without one).
    fn share_of_goal(&self, along_m: f64) -> f64 {
        if self.goal_along_m > 0.0 {
            along_m / self.goal_along_m
        } else {
            0.0
        }
    }

    /// A physics fault cut the episode short: no success.
    pub fn end_with_fault(&mut self, metrics: &mut [f32]) {
        self.success = false;
        metrics[SUCCESS_METRIC] = 0.0;
    }

    /// Whether `position` is within success's distance of the route.
    pub(super) fn on_route(&self, position: &RoutePosition) -> bool {
        position.deviation_m <= self.config.success.max_deviation_m
    }

    /// Whether `heading_error` is within success's heading tolerance.
    pub(super) fn heading_held(&self, heading_error: f64) -> bool {
        heading_error.abs() <= self.config.success.heading_tolerance_rad
    }

    fn is_achieved(&self, position: &RoutePosition, heading_error: f64, ground_m: f64) -> bool {
        let s = &self.config.success;
        let on_route = self.on_route(position);
        let heading_held = self.heading_held(heading_error);
        let walked = if self.has_command() {
            // The speed tracked, over a full window at least.
            self.speed_error_steps > 0 && self.speed_error() <= s.max_speed_error
        } else {
            position.along_m >= s.distance_m
        };
        let goal = match self.config.task {
            TaskKind::Straight => walked && heading_held,
            TaskKind::Turn => heading_held,
            // Standing on the top step: the stairs' top under the body centre.
            TaskKind::Stairs | TaskKind::Course => {
                self.top_height_m.is_some_and(|top| ground_m >= top - 1e-3)
            }
        };
        on_route && goal
    }
}
