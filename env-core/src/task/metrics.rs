//! The metrics of every step, and the tracked speed they report.

use super::{RoutePosition, SpeedKernel, StepEvidence, TaskTracker};

/// Metrics, in the order of the metric buffers; `info["<metric>"]`.
///
/// - `distance`: arc length along the route of the nearest route point, m;
/// - `deviation`: distance from the route, m;
/// - `yaw`: heading, unwrapped, rad;
/// - `height_gained`: terrain height under the body minus at the start, m;
/// - `energy`: mechanical work sum |torque * joint speed| dt this episode, J;
/// - `phase`: index of the walking-plan phase (Table 2 row - 1);
/// - `success`: 1 while the task's success condition holds (with `success.hold_s`,
///   once it has held that long), else 0; a fall clears it. Its value at the
///   episode's last step is the episode's success (`info["is_success"]`);
/// - `command_speed`: the episode's commanded forward speed, m/s (0: no
///   command, or a phase that does not walk);
/// - `speed`: progress along the route per s over the last
///   `command.speed_window_s` of the gait's clock, within the current phase
///   (less at the start of a phase), m/s;
/// - `speed_error`: RMS of (speed - command) / command over the walking steps
///   with a full window so far (0 before, and without a command); its value at
///   the episode's last step is the episode's speed-tracking error;
/// - `difficulty`: the curriculum's level this episode was drawn at, in [0, 1]
///   (1: the task's full ranges, the default; `Env::set_difficulty`);
/// - `start_time`: the plan time this episode started at, s (0 unless
///   `start.along_plan`).
pub const METRICS: [&str; 12] = [
    "distance",
    "deviation",
    "yaw",
    "height_gained",
    "energy",
    "phase",
    "success",
    "command_speed",
    "speed",
    "speed_error",
    "difficulty",
    "start_time",
];

/// Index of `success` in [`METRICS`].
pub const SUCCESS_METRIC: usize = 6;

/// One step's entry in the tracked speed's window.
#[derive(Clone, Copy, Debug, serde::Serialize, serde::Deserialize)]
pub(super) struct Sample {
    step: usize,
    gait_clock_s: f64,
    along_m: f64,
}

impl TaskTracker {
    /// Starts the tracked speed's window afresh at progress `along_m`.
    pub(super) fn restart_speed_window(&mut self, along_m: f64) {
        self.recent.clear();
        self.recent.push_back(Sample {
            step: self.steps,
            gait_clock_s: self.gait_clock_s,
            along_m,
        });
    }

    /// Updates the tracked speed with this step's progress `along_m` and
    /// returns what the tracking kernel ([`SpeedKernel`](super::SpeedKernel))
    /// pays, 0 without a command.
    ///
    /// The window is `speed_window_s` of the gait's clock, not of the
    /// episode's: the body's speed swings within each gait period, so only a
    /// window of whole periods reads a steady walk as steady, at any period
    /// factor. It restarts with each phase (a turn's progress is not a walk's).
    pub(super) fn track_speed(&mut self, along_m: f64, step: &StepEvidence) -> f64 {
        if step.phase != self.last_phase {
            self.last_phase = step.phase;
            let last = self.recent.back().map_or(along_m, |s| s.along_m);
            self.restart_speed_window(last);
        }
        self.steps += 1;
        self.gait_clock_s += step.clock_rate * step.dt_s;
        self.recent.push_back(Sample {
            step: self.steps,
            gait_clock_s: self.gait_clock_s,
            along_m,
        });
        // A tolerance: the clock is a sum of control periods.
        let window_start = self.gait_clock_s - self.config.command.speed_window_s + 1e-9;
        while self
            .recent
            .get(1)
            .is_some_and(|s| s.gait_clock_s <= window_start)
        {
            self.recent.pop_front();
        }
        let oldest = self.recent[0];
        let span_s = (self.steps - oldest.step) as f64 * step.dt_s;
        self.speed_m_s = (along_m - oldest.along_m) / span_s;
        let Some(command) = self.command_in(step.phase) else {
            return 0.0;
        };
        let error = (self.speed_m_s - command) / command;
        if oldest.gait_clock_s <= window_start {
            self.speed_error_sq_sum += error * error;
            self.speed_error_steps += 1;
        }
        let c = &self.config.command;
        let wide = c.speed_kernel.pay(error, c.speed_tolerance);
        if c.speed_precision > 0.0 {
            0.5 * wide + 0.5 * SpeedKernel::Gaussian.pay(error, c.speed_precision)
        } else {
            wide
        }
    }

    /// RMS of (speed - command) / command over the walking steps with a full
    /// window so far; 0 before the first.
    pub(super) fn speed_error(&self) -> f64 {
        if self.speed_error_steps == 0 {
            return 0.0;
        }
        (self.speed_error_sq_sum / self.speed_error_steps as f64).sqrt()
    }

    pub(super) fn write_metrics(
        &self,
        position: &RoutePosition,
        phase: usize,
        ground_m: f64,
        metrics: &mut [f32],
    ) {
        let values = [
            position.along_m,
            position.deviation_m,
            self.yaw,
            ground_m - self.start_ground_m,
            self.energy_j,
            phase as f64,
            if self.success { 1.0 } else { 0.0 },
            self.command_in(phase).unwrap_or(0.0),
            self.speed_m_s,
            self.speed_error(),
            self.difficulty,
            self.start_s,
        ];
        for (metric, value) in metrics.iter_mut().zip(values) {
            *metric = value as f32;
        }
    }
}
