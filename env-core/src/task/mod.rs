//! Tasks: what the robot is asked to do, how well it does it, and what it sees.
//!
//! A task ([`TaskConfig`]) fixes the terrain, the analytic gait's schedule, the
//! route and target headings, the reward weights, termination and success.
//! [`TaskTracker`] turns body states into the named reward terms
//! ([`REWARD_TERMS`]) and metrics ([`METRICS`]) of every step.
//!
//! By concern: the tracker's state and its step here; the reward terms and a
//! fall's penalty in `reward.rs`; the metrics and the tracked speed in
//! `metrics.rs`; the success condition and its hold in `success.rs`; this
//! episode's route, headings, commands and planned pose in `plan.rs`; the
//! config in `config.rs`, read from task files by `file.rs` and checked by
//! `validate.rs`; the route's geometry in `route.rs`; the observation layout in
//! `observation.rs`.

mod config;
mod file;
mod metrics;
mod observation;
mod plan;
mod reward;
mod route;
mod snapshot;
mod success;
mod validate;

pub use config::{
    ActionConfig, ActionMode, CommandConfig, CurriculumConfig, ModulationConfig, ObservationConfig,
    PhaseConfig, RandomizationConfig, ResetConfig, RewardWeights, SpeedKernel, StartConfig,
    SuccessConfig, TaskConfig, TaskKind, TerminationConfig, JOINT_ACTIONS, MODULATION_ACTIONS,
    MODULATION_NAMES,
};
pub use file::{builtin_text, task_names};
pub use metrics::{METRICS, SUCCESS_METRIC};
pub use observation::{ObsGroup, ObsLayout, ObsOptions};
pub use plan::PlannedPose;
pub use reward::REWARD_TERMS;
pub use route::{Route, RoutePosition};

use std::collections::VecDeque;

use crate::physics::BodyState;
use crate::robot::kinematics::wrap_angle;
use crate::terrain::LayoutChange;
use metrics::Sample;

/// What one environment step did, as the task sees it.
#[derive(Clone, Copy, Debug)]
pub struct StepEvidence<'a> {
    /// Body state after the step.
    pub body: &'a BodyState,
    /// Terrain height under the body centre after the step, m.
    pub ground_m: f64,
    /// Index of the current phase in the task's schedule.
    pub phase: usize,
    /// Mechanical work done by the servos during the step, J.
    pub work_j: f64,
    /// The action of this step and of the step before, in [-1, 1].
    pub action: &'a [f32],
    /// The previous step's action.
    pub previous_action: &'a [f32],
    /// Control period in s.
    pub dt_s: f64,
    /// How fast the gait's clock ran during the step, relative to the
    /// episode's (the command's pace over the period's factor; 1 without
    /// gait modulation or `command.paces_gait`).
    pub clock_rate: f64,
}

/// What an episode starts from, beside the body.
#[derive(Clone, Copy, Debug)]
pub struct EpisodeStart {
    /// Terrain height under the body, m.
    pub ground_m: f64,
    /// This episode's stairs' top (a randomised rise changes it), m; None without stairs.
    pub top_height_m: Option<f64>,
    /// This episode's commanded forward speed, m/s; None without a command.
    pub command_m_s: Option<f64>,
    /// World (x, y) in m where the last walking phase ends, if not at the
    /// route's end (the stairs' landing's middle); for `command.paced_by_route`.
    pub goal_m: Option<[f64; 2]>,
    /// How this episode's terrain layout differs from the config's (a drawn
    /// corner or flight); None: as configured.
    pub layout: Option<LayoutChange>,
    /// The curriculum's level this episode was drawn at, in [0, 1].
    pub difficulty: f64,
    /// The plan time the episode starts at, s (0 but with `start.along_plan`).
    pub start_s: f64,
    /// The plan's phase at `start_s`.
    pub phase: usize,
}

/// Per-episode bookkeeping: progress, speed, heading, height gained, success.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct TaskTracker {
    /// Not in a saved state: the environment's (see `snapshot.rs`).
    #[serde(skip, default = "snapshot::unsaved_config")]
    config: TaskConfig,
    /// This episode's route and target heading per phase (the config's,
    /// unless the layout was drawn).
    route: Route,
    headings: Vec<f64>,
    /// Whether an episode's drawn layout replaced the config's route.
    laid_out: bool,
    top_height_m: Option<f64>,
    /// How far along the route this episode's goal is, m: the stairs' landing's
    /// middle, else the route's end (the curriculum's progress).
    goal_along_m: f64,
    /// The command of each phase, m/s (None: a phase without one).
    commands_m_s: Vec<Option<f64>>,
    /// The window of the tracked speed: the last steps of this phase.
    recent: VecDeque<Sample>,
    /// Control steps and gait-clock time since the start, s.
    steps: usize,
    /// The plan time the episode started at, s.
    start_s: f64,
    gait_clock_s: f64,
    last_phase: usize,
    speed_m_s: f64,
    speed_error_sq_sum: f64,
    speed_error_steps: usize,
    start_ground_m: f64,
    /// Where along the route the episode started, m (the curriculum's gain).
    start_along_m: f64,
    last_along_m: f64,
    last_nearest_m: [f64; 2],
    /// The heading error the `heading` term removes ([`Self::steering_error`]).
    last_steering_error: f64,
    last_ground_m: f64,
    yaw: f64,
    last_raw_yaw: f64,
    energy_j: f64,
    difficulty: f64,
    /// The per-second terms' costs this episode (speed, lateral, attitude,
    /// energy, action, action_rate, on_course, alive; each step's negative
    /// ones): their rate is what a fall stops.
    rate_costs_sum: f64,
    held_s: f64,
    success: bool,
}

impl TaskTracker {
    /// A tracker for `config`; [`TaskTracker::start`] gives it each episode's terrain.
    pub fn new(config: &TaskConfig) -> Self {
        TaskTracker {
            config: config.clone(),
            route: Route::new(config.route_m.clone()),
            headings: config.phases.iter().map(|p| p.heading_rad).collect(),
            laid_out: false,
            top_height_m: None,
            goal_along_m: 0.0,
            commands_m_s: vec![None; config.phases.len()],
            recent: VecDeque::new(),
            steps: 0,
            start_s: 0.0,
            gait_clock_s: 0.0,
            last_phase: 0,
            speed_m_s: 0.0,
            speed_error_sq_sum: 0.0,
            speed_error_steps: 0,
            start_ground_m: 0.0,
            start_along_m: 0.0,
            last_along_m: 0.0,
            last_nearest_m: [0.0; 2],
            last_steering_error: 0.0,
            last_ground_m: 0.0,
            yaw: 0.0,
            last_raw_yaw: 0.0,
            energy_j: 0.0,
            difficulty: 1.0,
            rate_costs_sum: 0.0,
            held_s: 0.0,
            success: false,
        }
    }

    /// Starts an episode from `body` and `episode`; writes the starting metrics.
    pub fn start(&mut self, body: &BodyState, episode: &EpisodeStart, metrics: &mut [f32]) {
        self.lay_out_episode(episode);
        let position = self.route.locate(body.position_m[0], body.position_m[1]);
        let ground_m = episode.ground_m;
        let phase = episode.phase;
        self.steps = 0;
        self.start_s = episode.start_s;
        self.gait_clock_s = 0.0;
        self.last_phase = phase;
        self.restart_speed_window(position.along_m);
        self.speed_m_s = 0.0;
        self.speed_error_sq_sum = 0.0;
        self.speed_error_steps = 0;
        self.yaw = body.rpy_rad[2];
        self.last_raw_yaw = self.yaw;
        self.start_ground_m = ground_m;
        self.last_ground_m = ground_m;
        self.start_along_m = position.along_m;
        self.last_along_m = position.along_m;
        self.last_nearest_m = position.nearest_m;
        self.last_steering_error =
            self.steering_error(phase, self.heading_error(phase), body, position.nearest_m);
        self.energy_j = 0.0;
        self.difficulty = episode.difficulty;
        self.rate_costs_sum = 0.0;
        self.held_s = 0.0;
        self.success = false;
        self.write_metrics(&position, phase, ground_m, metrics);
    }

    /// Accounts one step: writes the unweighted-times-weight reward terms into
    /// `terms` (order of [`REWARD_TERMS`]) and the metrics into `metrics`
    /// (order of [`METRICS`]).
    pub fn update(&mut self, step: &StepEvidence, terms: &mut [f32], metrics: &mut [f32]) {
        let body = step.body;
        self.yaw += wrap_angle(body.rpy_rad[2] - self.last_raw_yaw);
        self.last_raw_yaw = body.rpy_rad[2];
        self.energy_j += step.work_j;
        let position = self.route.locate(body.position_m[0], body.position_m[1]);
        let heading_error = self.heading_error(step.phase);
        let steering_error =
            self.steering_error(step.phase, heading_error, body, position.nearest_m);
        let tracking = self.track_speed(position.along_m, step);
        self.pay(step, &position, steering_error, tracking, terms);
        self.last_along_m = position.along_m;
        self.last_nearest_m = position.nearest_m;
        self.last_steering_error = steering_error;
        self.last_ground_m = step.ground_m;
        self.hold_success(&position, heading_error, step);
        self.write_metrics(&position, step.phase, step.ground_m, metrics);
    }

    /// Target heading minus the current (unwrapped) heading, rad.
    pub fn heading_error(&self, phase: usize) -> f64 {
        self.headings[phase] - self.yaw
    }

    /// This episode's route.
    pub fn route(&self) -> &Route {
        &self.route
    }

    /// This episode's target heading of each phase, rad.
    pub fn headings(&self) -> &[f64] {
        &self.headings
    }

    /// The tracked speed of the last update (the `speed` metric), m/s.
    pub fn speed_m_s(&self) -> f64 {
        self.speed_m_s
    }

    /// The nearest route point of the last update, m ahead of and to the left
    /// of `body` in its heading frame (yaw only: it stays level on a slope).
    pub fn route_offset_m(&self, body: &BodyState) -> [f64; 2] {
        in_heading_frame(body, self.last_nearest_m)
    }
}

/// `point` as m ahead of and to the left of `body` in its heading frame (yaw
/// only: it stays level on a slope).
fn in_heading_frame(body: &BodyState, [px, py]: [f64; 2]) -> [f64; 2] {
    let [x, y, _] = body.position_m;
    let (dx, dy) = (px - x, py - y);
    let (sin, cos) = body.rpy_rad[2].sin_cos();
    [cos * dx + sin * dy, -sin * dx + cos * dy]
}
