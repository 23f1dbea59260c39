//! Tasks: what the robot is asked to do, how well it does it, and what it sees.
//!
//! A task ([`TaskConfig`]) fixes the terrain, the analytic gait's schedule, the
//! route and target headings, the reward weights, termination and success.
//! [`TaskTracker`] turns body states into the named reward terms
//! ([`REWARD_TERMS`]) and metrics ([`METRICS`]) of every step.

mod config;
mod file;
mod observation;
mod route;
mod snapshot;
mod validate;

pub use config::{
    ActionConfig, ActionMode, CommandConfig, CurriculumConfig, ModulationConfig, ObservationConfig,
    PhaseConfig, RandomizationConfig, ResetConfig, RewardWeights, SpeedKernel, StartConfig,
    SuccessConfig, TaskConfig, TaskKind, TerminationConfig, JOINT_ACTIONS, MODULATION_ACTIONS,
    MODULATION_NAMES,
};
pub use file::{builtin_text, task_names};
pub use observation::{ObsGroup, ObsLayout, ObsOptions};
pub use route::{Route, RoutePosition};

use std::collections::VecDeque;

use crate::gait::{GaitKind, GaitSchedule};
use crate::physics::BodyState;
use crate::robot::kinematics::wrap_angle;
use crate::terrain::LayoutChange;

/// Reward terms, in the order of the per-term buffers; `info["reward_<term>"]`.
pub const REWARD_TERMS: [&str; 11] = [
    "progress",
    "speed",
    "lateral",
    "heading",
    "height",
    "attitude",
    "energy",
    "action",
    "action_rate",
    "alive",
    "termination",
];

/// Index of the termination penalty in [`REWARD_TERMS`].
const TERMINATION: usize = REWARD_TERMS.len() - 1;

/// Indices in [`REWARD_TERMS`] of the terms paid per second (or per J): the
/// ones a fall stops, as against progress, heading and height, which pay for
/// a change of state and sum to the same whenever it is reached.
const RATE_TERMS: [usize; 7] = [1, 2, 5, 6, 7, 8, 9];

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

/// One step's entry in the tracked speed's window.
#[derive(Clone, Copy, Debug, serde::Serialize, serde::Deserialize)]
struct Sample {
    step: usize,
    gait_clock_s: f64,
    along_m: f64,
}

/// Index of `success` in [`METRICS`].
pub const SUCCESS_METRIC: usize = 6;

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
    /// episode's (1 / the period's factor; 1 without gait modulation).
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

/// Where and how the walking plan has the body at one time ([`TaskTracker::planned_pose`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlannedPose {
    /// The route point, world (x, y) in m.
    pub position_m: [f64; 2],
    /// Its arc length along the route, m.
    pub along_m: f64,
    /// The heading, rad from world +x.
    pub heading_rad: f64,
    /// The plan's phase.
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
    last_along_m: f64,
    last_nearest_m: [f64; 2],
    /// The heading error the `heading` term removes ([`Self::steering_error`]).
    last_steering_error: f64,
    last_ground_m: f64,
    yaw: f64,
    last_raw_yaw: f64,
    energy_j: f64,
    difficulty: f64,
    /// The per-second terms' sum this episode (speed, lateral, attitude,
    /// energy, action, action_rate, alive): its rate is what a fall stops.
    rate_terms_sum: f64,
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
            last_along_m: 0.0,
            last_nearest_m: [0.0; 2],
            last_steering_error: 0.0,
            last_ground_m: 0.0,
            yaw: 0.0,
            last_raw_yaw: 0.0,
            energy_j: 0.0,
            difficulty: 1.0,
            rate_terms_sum: 0.0,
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
        self.last_along_m = position.along_m;
        self.last_nearest_m = position.nearest_m;
        self.last_steering_error =
            self.steering_error(phase, self.heading_error(phase), body, position.nearest_m);
        self.energy_j = 0.0;
        self.difficulty = episode.difficulty;
        self.rate_terms_sum = 0.0;
        self.held_s = 0.0;
        self.success = false;
        self.write_metrics(&position, phase, ground_m, metrics);
    }

    /// This episode's route, headings and commands from `episode`'s layout,
    /// command and goal (what [`Self::start`] does first; before it, for
    /// [`Self::planned_pose`]).
    pub fn lay_out_episode(&mut self, episode: &EpisodeStart) {
        match &episode.layout {
            Some(change) => self.lay_out(change),
            // Back to the config's, should an earlier episode have been drawn.
            None if self.laid_out => self.lay_out(&LayoutChange::default()),
            None => {}
        }
        self.top_height_m = episode.top_height_m;
        self.commands_m_s = if self.config.command.paced_by_route {
            self.paced_commands(episode.goal_m)
        } else {
            self.drawn_commands(episode.command_m_s)
        };
    }

    /// Where and how the plan has the body at plan time `t_s`, on this
    /// episode's route ([`Self::lay_out_episode`] first): a walking phase
    /// walks along the route at its command (else at its gait's nominal
    /// speed, `schedule`'s) and faces the phase's heading; a turn stays where
    /// the walk before it stopped, its heading linear in time from the one
    /// before (0, the start's, before the first phase) to its own; a stand
    /// stays. With `command.paced_by_route` each walk ends where its phase
    /// ends on the route (at the corner, on the landing's middle).
    pub fn planned_pose(&self, t_s: f64, schedule: &GaitSchedule) -> PlannedPose {
        let phases = &self.config.phases;
        let (mut along_m, mut from_heading, mut start_s) = (0.0, 0.0, 0.0);
        for (phase, config) in phases.iter().enumerate() {
            let last = phase + 1 == phases.len();
            let in_phase = last || t_s < start_s + config.duration_s;
            let tau = if in_phase {
                (t_s - start_s).max(0.0)
            } else {
                config.duration_s
            };
            let target = self.headings[phase];
            let heading_rad = match config.gait {
                GaitKind::Straight => {
                    let speed = self.commands_m_s[phase]
                        .unwrap_or_else(|| schedule.gait(phase).forward_speed_m_s());
                    along_m += speed * tau;
                    target
                }
                GaitKind::Turn => {
                    from_heading + (target - from_heading) * (tau / config.duration_s).min(1.0)
                }
                GaitKind::Stand => target,
            };
            if in_phase {
                return PlannedPose {
                    position_m: self.route.point_at(along_m),
                    along_m,
                    heading_rad,
                    phase,
                };
            }
            from_heading = target;
            start_s += config.duration_s;
        }
        unreachable!("the last phase holds every later time (a task has a phase)")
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

    /// Lays the route and headings out as the terrain is this episode: the
    /// phases from the first turn on turn with the stairs.
    fn lay_out(&mut self, change: &LayoutChange) {
        self.laid_out = true;
        self.route = Route::laid_out(&self.config.route_m, change);
        let first_turn = self
            .config
            .phases
            .iter()
            .position(|p| p.gait == GaitKind::Turn);
        for (i, (heading, phase)) in self
            .headings
            .iter_mut()
            .zip(&self.config.phases)
            .enumerate()
        {
            let turned = first_turn.is_some_and(|t| i >= t);
            *heading = phase.heading_rad + if turned { change.turn_rad } else { 0.0 };
        }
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

    /// The heading error the `heading` term pays to remove: `heading_error`,
    /// or with `reward.heading_lookahead_m` > 0 in a walking phase, the
    /// heading error plus the bearing of the road that far ahead (`nearest_m`
    /// the nearest route point): a walk pushed off the road is paid for
    /// turning back to it, as a steering rule would.
    fn steering_error(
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
        let w = &self.config.reward;
        let [roll, pitch, _] = body.rpy_rad;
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
            w.alive * step.dt_s,
            0.0, // termination: see `end_with_fall`
        ];
        for (term, value) in terms.iter_mut().zip(values) {
            *term = value as f32;
        }
        self.rate_terms_sum += RATE_TERMS.iter().map(|&t| values[t]).sum::<f64>();
        self.last_along_m = position.along_m;
        self.last_nearest_m = position.nearest_m;
        self.last_steering_error = steering_error;
        self.last_ground_m = step.ground_m;
        let achieved = self.is_achieved(&position, heading_error, step.ground_m);
        self.held_s = if achieved {
            self.held_s + step.dt_s
        } else {
            0.0
        };
        let hold_s = self.config.success.hold_s;
        // A small tolerance: the held time is a sum of control periods.
        self.success = achieved && self.held_s >= hold_s - 1e-9;
        self.write_metrics(&position, step.phase, step.ground_m, metrics);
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

    /// The command in effect in `phase`: the episode's, or with
    /// `command.paced_by_route` the phase's own; only in a walking phase (a
    /// command is for walking: a turn in place or a stand has none).
    pub fn command_in(&self, phase: usize) -> Option<f64> {
        self.commands_m_s[phase]
    }

    /// Whether this episode has a command (in some phase).
    fn has_command(&self) -> bool {
        self.commands_m_s.iter().any(Option::is_some)
    }

    fn is_walking(&self, phase: usize) -> bool {
        self.config.phases[phase].gait == GaitKind::Straight
    }

    /// The drawn `command` in every walking phase.
    fn drawn_commands(&self, command_m_s: Option<f64>) -> Vec<Option<f64>> {
        (0..self.config.phases.len())
            .map(|phase| command_m_s.filter(|_| self.is_walking(phase)))
            .collect()
    }

    /// Each walking phase's route length over its duration
    /// ([`CommandConfig::paced_by_route`]), on this episode's route; the last
    /// walking phase ends at `goal_m` (projected on the route), else at the
    /// route's end.
    fn paced_commands(&self, goal_m: Option<[f64; 2]>) -> Vec<Option<f64>> {
        let corners_m = self.route.vertex_arc_lengths_m();
        let last_walk = (0..self.config.phases.len()).rfind(|&p| self.is_walking(p));
        let mut turns = 0;
        let mut from_m = 0.0;
        let mut commands = vec![None; self.config.phases.len()];
        for (phase, config) in self.config.phases.iter().enumerate() {
            if config.gait == GaitKind::Turn {
                turns += 1;
            }
            if !self.is_walking(phase) {
                continue;
            }
            let to_m = if Some(phase) == last_walk {
                goal_m.map_or(corners_m[corners_m.len() - 1], |[x, y]| {
                    self.route.locate(x, y).along_m
                })
            } else {
                corners_m[(turns + 1).min(corners_m.len() - 1)]
            };
            // A phase with nothing to walk has no command (it is relative).
            commands[phase] = Some((to_m - from_m) / config.duration_s).filter(|&c| c > 0.0);
            from_m = to_m;
        }
        commands
    }

    /// Starts the tracked speed's window afresh at progress `along_m`.
    fn restart_speed_window(&mut self, along_m: f64) {
        self.recent.clear();
        self.recent.push_back(Sample {
            step: self.steps,
            gait_clock_s: self.gait_clock_s,
            along_m,
        });
    }

    /// Updates the tracked speed with this step's progress `along_m` and
    /// returns what the tracking kernel ([`SpeedKernel`]) pays, 0 without a command.
    ///
    /// The window is `speed_window_s` of the gait's clock, not of the
    /// episode's: the body's speed swings within each gait period, so only a
    /// window of whole periods reads a steady walk as steady, at any period
    /// factor. It restarts with each phase (a turn's progress is not a walk's).
    fn track_speed(&mut self, along_m: f64, step: &StepEvidence) -> f64 {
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
        c.speed_kernel.pay(error, c.speed_tolerance)
    }

    /// RMS of (speed - command) / command over the walking steps with a full
    /// window so far; 0 before the first.
    fn speed_error(&self) -> f64 {
        if self.speed_error_steps == 0 {
            return 0.0;
        }
        (self.speed_error_sq_sum / self.speed_error_steps as f64).sqrt()
    }

    /// Whether the episode ends here as a success: the condition has held for
    /// `success.hold_s` (tasks with a hold only).
    pub fn goal_held(&self) -> bool {
        self.config.success.hold_s > 0.0 && self.success
    }

    /// A physics fault cut the episode short: no success.
    pub fn end_with_fault(&mut self, metrics: &mut [f32]) {
        self.success = false;
        metrics[SUCCESS] = 0.0;
    }

    /// The step ended the episode with a fall: the termination penalty goes
    /// into `terms` and success is cleared in `metrics`. `dt_s` is the control
    /// period.
    ///
    /// The penalty is `reward.termination` plus the costs the fall stops: the
    /// per-second terms' net cost per s so far this episode (0 if they paid
    /// on balance) times the time left. Under weights that make a flailing
    /// second cost more than the fixed part (straight_random trains with 120 x
    /// the default energy weight), a fixed penalty alone would pay a policy to
    /// fall; this one charges the fall what the rest of the episode would have
    /// cost at the pace it was going.
    pub fn end_with_fall(&mut self, dt_s: f64, terms: &mut [f32], metrics: &mut [f32]) {
        terms[TERMINATION] = -self.termination_penalty(dt_s) as f32;
        self.success = false;
        metrics[SUCCESS] = 0.0;
    }

    /// What a fall at this step costs: see [`Self::end_with_fall`].
    ///
    /// Both times count this episode: the pace is this episode's costs over
    /// its own elapsed time, and the time left runs to the time limit, the
    /// plan's `duration_s` (an episode started along the plan at t0 has
    /// `duration_s - t0` in all, and that is what a fall cuts short).
    pub fn termination_penalty(&self, dt_s: f64) -> f64 {
        let elapsed_s = self.steps as f64 * dt_s;
        let left_s = (self.config.duration_s - self.start_s - elapsed_s).max(0.0);
        let cost_per_s = if elapsed_s > 0.0 {
            (-self.rate_terms_sum / elapsed_s).max(0.0)
        } else {
            0.0
        };
        self.config.reward.termination + cost_per_s * left_s
    }

    fn write_metrics(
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

    fn is_achieved(&self, position: &RoutePosition, heading_error: f64, ground_m: f64) -> bool {
        let s = &self.config.success;
        let on_route = position.deviation_m <= s.max_deviation_m;
        let heading_held = heading_error.abs() <= s.heading_tolerance_rad;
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

/// Index of `success` in [`METRICS`].
const SUCCESS: usize = 6;

fn mean_square(values: impl ExactSizeIterator<Item = f64>) -> f64 {
    let n = values.len().max(1) as f64;
    values.map(|v| v * v).sum::<f64>() / n
}

/// `point` as m ahead of and to the left of `body` in its heading frame (yaw
/// only: it stays level on a slope).
fn in_heading_frame(body: &BodyState, [px, py]: [f64; 2]) -> [f64; 2] {
    let [x, y, _] = body.position_m;
    let (dx, dy) = (px - x, py - y);
    let (sin, cos) = body.rpy_rad[2].sin_cos();
    [cos * dx + sin * dy, -sin * dx + cos * dy]
}
