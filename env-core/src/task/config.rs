//! A task's configuration (`configs/tasks/<task>.toml`): terrain, control,
//! actions, observations, reward weights, termination, reset and randomisation.

use serde::{Deserialize, Serialize};

use crate::error::{CoreError, Result};
use crate::gait::GaitKind;
use crate::robot::mount::NUM_LEGS;
use crate::terrain::TerrainConfig;

/// Actions that move joints: three per leg.
pub const JOINT_ACTIONS: usize = 3 * NUM_LEGS;
/// Actions of gait modulation: stride, lift, period, turn.
pub const MODULATION_ACTIONS: usize = 4;
/// Names of the modulation actions, in order.
pub const MODULATION_NAMES: [&str; MODULATION_ACTIONS] =
    ["stride", "step_height", "period", "turn"];

/// The four tasks of the paper's walking plan (Table 2).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TaskKind {
    /// Phase 1: walk straight along a flat road.
    Straight,
    /// Phase 2: turn 90 degrees left in place.
    Turn,
    /// Phase 3: climb stepped ground.
    Stairs,
    /// All three phases in order on the paper's course.
    Course,
}

impl TaskKind {
    /// Every task, in the order of Table 2.
    pub const ALL: [TaskKind; 4] = [
        TaskKind::Straight,
        TaskKind::Turn,
        TaskKind::Stairs,
        TaskKind::Course,
    ];

    /// The task's name as in its config file and in `gymnasium` ids.
    pub fn name(self) -> &'static str {
        match self {
            TaskKind::Straight => "straight",
            TaskKind::Turn => "turn",
            TaskKind::Stairs => "stairs",
            TaskKind::Course => "course",
        }
    }

    /// Looks a task up by name; the error lists the valid names.
    pub fn from_name(name: &str) -> Result<Self> {
        TaskKind::ALL
            .into_iter()
            .find(|k| k.name() == name)
            .ok_or_else(|| {
                CoreError::config(
                    "task",
                    format!(
                        "unknown task {name:?} (expected one of: straight, turn, stairs, course)"
                    ),
                )
            })
    }
}

/// Everything about one task.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TaskConfig {
    /// Which task this is.
    pub task: TaskKind,
    /// Episode length in s before truncation (the paper's phase duration, Table 2).
    pub duration_s: f64,
    /// Physics steps per environment step (default `2`: 25 Hz control with 20 ms physics).
    pub action_repeat: usize,
    /// The route as a polyline of world (x, y) points in m; one point = stay there.
    pub route_m: Vec<[f64; 2]>,
    /// The analytic gait's schedule; the last phase continues past its end.
    pub phases: Vec<PhaseConfig>,
    /// The ground the robot walks on.
    pub terrain: TerrainConfig,
    /// How actions become joint targets.
    pub action: ActionConfig,
    /// What the policy observes.
    pub observation: ObservationConfig,
    /// Reward weights; each term is reported as `reward_<term>`.
    pub reward: RewardWeights,
    /// When an episode ends early.
    pub termination: TerminationConfig,
    /// When the task counts as done.
    pub success: SuccessConfig,
    /// The starting state.
    pub reset: ResetConfig,
    /// Per-episode domain randomisation (all ranges `[1, 1]`: off).
    pub randomization: RandomizationConfig,
    /// A per-episode commanded forward speed (default: none).
    #[serde(default)]
    pub command: CommandConfig,
    /// A per-environment curriculum over the drawn ranges (default: off).
    #[serde(default)]
    pub curriculum: CurriculumConfig,
    /// Episodes that start part-way along the walking plan (default: off).
    #[serde(default)]
    pub start: StartConfig,
}

/// Start states along the plan (DeepMimic's reference state initialisation):
/// with `along_plan`, each episode starts at a plan time t0 drawn per episode,
/// the robot where and as the paper's gait would have it then on the
/// episode's drawn geometry (`Env::reset` says how it is placed); the plan
/// (phases, command, success, truncation at `duration_s`) runs on from t0.
/// For training only: an evaluation always starts at t = 0.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct StartConfig {
    /// Whether episodes start along the plan (default `false`: at t = 0, as before).
    pub along_plan: bool,
    /// A weight per phase, >= 0, not all 0: a phase is drawn by weight, then
    /// t0 uniformly within it (the last phase ends at `duration_s`). Empty
    /// (the default): t0 uniform over the plan's whole time. Either way t0 is
    /// on the control grid and leaves at least one control step.
    pub phase_weights: Vec<f64>,
    /// How long the placed robot settles with its joints held before t0, s
    /// (default `0.3`): the lowest collider is placed touching the ground and
    /// the rest of the stance feet drop onto it and load.
    pub settle_s: f64,
}

impl Default for StartConfig {
    fn default() -> Self {
        StartConfig {
            along_plan: false,
            phase_weights: Vec::new(),
            settle_s: 0.3,
        }
    }
}

/// A terrain curriculum, legged_gym's rule: each environment's level moves up
/// by `step` after an episode that succeeded (having covered at least
/// `promote_min_gain` of the way to its goal itself) and down by `step` after
/// one that fell early (short of `demote_below_progress` of the way), and
/// the level draws the task's ranges from their easy end (0) to the whole range
/// (1; `Env::set_difficulty` says what each range's easy end is). For training
/// only: an evaluation runs with it off, on the whole ranges.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CurriculumConfig {
    /// Whether the level moves (default `false`: every episode at level 1).
    pub enabled: bool,
    /// Every environment's first level, in [0, 1] (default `0`).
    pub start_level: f64,
    /// The level's move after an episode, in (0, 1] (default `0.1`).
    pub step: f64,
    /// A fall lowers the level only if the episode got less than this fraction
    /// of the way along the route to its goal (the stairs' landing, else the
    /// route's end), in [0, 1] (default `1`: every fall short of the goal;
    /// legged_gym's is half). A robot that falls near the top stays at its level.
    pub demote_below_progress: f64,
    /// A success raises the level only if the episode itself covered at least
    /// this fraction of the route's way to its goal (its progress at the end
    /// less its progress at the start, both from the route's start), in [0, 1]
    /// (default `0`: every success). With start states along the plan, an
    /// episode started on the last steps reaches the landing without a climb;
    /// legged_gym, whose episodes start at a terrain's origin, promotes for a
    /// walk of half the terrain. An episode started past `1 - promote_min_gain`
    /// of the way cannot promote; on a route without length (a turn in place)
    /// the gain is 0, so any value above 0 stops every promotion.
    pub promote_min_gain: f64,
}

impl Default for CurriculumConfig {
    fn default() -> Self {
        CurriculumConfig {
            enabled: false,
            start_level: 0.0,
            step: 0.1,
            demote_below_progress: 1.0,
            promote_min_gain: 0.0,
        }
    }
}

impl CurriculumConfig {
    /// The level after an episode at `level` that ended as `succeeded` or
    /// `fell`, `progress` of the way to its goal, `gain` of it covered since
    /// its start.
    pub fn next_level(
        &self,
        level: f64,
        succeeded: bool,
        fell: bool,
        progress: f64,
        gain: f64,
    ) -> f64 {
        if succeeded {
            // At 0 every success counts, even one that drifted back from a start on the goal.
            if self.promote_min_gain <= 0.0 || gain >= self.promote_min_gain {
                (level + self.step).min(1.0)
            } else {
                level
            }
        } else if fell && progress < self.demote_below_progress {
            (level - self.step).max(0.0)
        } else {
            level
        }
    }
}

/// One phase of the walking plan (a row of Table 2).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PhaseConfig {
    /// The analytic gait of the phase (`straight` or `turn`; `stand` holds the stance).
    pub gait: GaitKind,
    /// Duration in s.
    pub duration_s: f64,
    /// Target heading during the phase, rad from world +x, counter-clockwise.
    pub heading_rad: f64,
}

/// How the 18 actions in [-1, 1] (22 with gait modulation) become joint targets.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ActionConfig {
    /// `joint_residual` (default), `foot_residual` or `joint_absolute`.
    pub mode: ActionMode,
    /// `joint_residual`: target = gait + scale * action, in rad (default `0.3`).
    pub residual_scale_rad: f64,
    /// `foot_residual`: foot target = gait foot + scale * action per axis, in m (default `0.03`).
    pub foot_residual_scale_m: f64,
    /// Gait modulation (PMTG): 4 more actions change the analytic gait's
    /// parameters under the residual (default off).
    #[serde(default)]
    pub modulation: ModulationConfig,
}

/// Gait modulation (PMTG, Iscen et al. 2018): with `enabled`, actions 18-21
/// set the analytic gait's stride length S, lift height H, period T and a
/// turn, each within its bounds. Action 0 is the paper's value (scale 1, no
/// turn); -1 and +1 are the bounds, linear on each side of 0.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ModulationConfig {
    /// Append the 4 modulation actions (default `false`).
    pub enabled: bool,
    /// Bounds of the factor on S, the straight gait's stride (default `[0.5, 1.5]`).
    pub stride_scale: [f64; 2],
    /// Bounds of the factor on H, the straight gait's lift, and on B, the
    /// turning gait's hip lift (default `[0.5, 2.0]`).
    pub step_height_scale: [f64; 2],
    /// Bounds of the factor on the gait's period T: the gait's clock runs at
    /// 1 / factor (default `[0.5, 2.0]`).
    pub period_scale: [f64; 2],
    /// Largest turn k, in [0, 1] (default `0.5`). Straight gait: the right
    /// legs' stride becomes S (1 + k), the left legs' S (1 - k), so k > 0
    /// steers left. Turning gait: its root amplitude A becomes A (1 + k).
    pub turn: f64,
    /// The factors in use follow the action's through a first-order lag of
    /// this time constant, s (default `0.5`; `0`: at once). A new stride or
    /// turn each control step would move every foot's target at once, by up
    /// to the change times the foot's place in its stride (docs/RESULTS.md:
    /// exploration noise on them alone cost 70 times the gait's energy).
    pub time_constant_s: f64,
    /// Modulation per step: each tripod takes the stride, lift and turn in
    /// use when it lifts off and walks them until its next lift-off, its
    /// swing and the stance after it; the period's factor, the clock, stays
    /// live (default `false`: every leg follows the factors in use at once).
    /// The gait places a foot at the stride times its place in the stride, so
    /// a stride or turn changed mid-stance drags the feet that carry the
    /// robot, and one changed mid-swing jerks the swinging leg: noise on the
    /// stride, lift and turn costs 3.3 times the gait's energy live and 1.05
    /// times per step (env-core/tests/modulation.rs).
    pub per_step: bool,
}

impl Default for ModulationConfig {
    fn default() -> Self {
        ModulationConfig {
            enabled: false,
            stride_scale: [0.5, 1.5],
            step_height_scale: [0.5, 2.0],
            period_scale: [0.5, 2.0],
            turn: 0.5,
            time_constant_s: 0.5,
            per_step: false,
        }
    }
}

/// A per-episode forward-speed command (the `[command]` table). Without
/// `forward_speed_m_s` there is none: the observation's command is the
/// gait's nominal speed and the `speed` reward term is 0.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CommandConfig {
    /// Range of the commanded speed along the route in m/s, drawn uniformly
    /// per episode (default: no command).
    pub forward_speed_m_s: Option<[f64; 2]>,
    /// The tracked speed is the route progress over this last window of the
    /// gait's clock, s (default `4.0`, one period of the paper's gait, and so
    /// one period at any period factor: the body's speed swings between 0 and
    /// twice the mean within each half period). It restarts with each phase.
    pub speed_window_s: f64,
    /// Width of the `speed` reward's kernel as a fraction of the command
    /// (default `0.25`): exp(-((speed - command) / (width * command))^2).
    pub speed_tolerance: f64,
    /// Shape of the `speed` reward's kernel (default `gaussian`).
    pub speed_kernel: SpeedKernel,
    /// Width of a second, narrow Gaussian in the `speed` reward, a fraction of
    /// the command (default `0`: none). When set, the reward pays half the
    /// kernel above and half exp(-(e / width)^2): the wide half still tells a
    /// walk far off the command which way to go, the narrow one makes the last
    /// percent pay where the success bar is (at width 0.07, 0.60 of its most at
    /// a 5 % error and 0.13 at 10 %, where the Gaussian of 0.25 pays 0.96 and 0.85).
    pub speed_precision: f64,
    /// Instead of a drawn command, pace each walking phase by its route
    /// (default `false`): its command is the route it has to walk over its
    /// duration. A walking phase before a turn walks to the route point where
    /// that turn stands (the k-th turn at the k-th corner), the last one to
    /// the goal (the stairs' landing's middle, else the route's end), each from
    /// where the phase before it was to end. A policy that tracks the command
    /// arrives where each phase ends, when it ends.
    pub paced_by_route: bool,
    /// Pace the gait's clock by the command (default `false`): in a walking
    /// phase with a command the clock runs at the command over the gait's own
    /// speed, so the zero action walks the command on level ground, and the
    /// period's factor of gait modulation scales that paced clock. The pace is
    /// held within what the period's factor alone reaches (1 / `period_scale`):
    /// a command beyond it walks at the bound's speed. Only the
    /// period changes, not the stride: a new period changes when the feet
    /// move, not where, and costs the servos the least of the gait's
    /// parameters (docs/experiments/straight_random.md, "where the energy goes").
    pub paces_gait: bool,
}

/// How the `speed` reward pays a relative speed error e = (speed - command) /
/// command, at width w ([`CommandConfig::speed_tolerance`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SpeedKernel {
    /// exp(-(e / w)^2): flat at its peak, so the last few percent of error
    /// earn almost nothing (0.85 of the most at e = w / 2.5).
    #[default]
    Gaussian,
    /// exp(-|e| / w): as steep near e = 0 as anywhere, so every percent of
    /// error costs; at w = 0.15 its tail at e = 0.5 pays about what the
    /// Gaussian of width 0.25 does (0.036 and 0.018), so a walk far off the
    /// command still learns which way to go.
    Laplacian,
}

impl SpeedKernel {
    /// What the kernel pays for relative error `error` at width `width`, in (0, 1].
    pub fn pay(self, error: f64, width: f64) -> f64 {
        match self {
            SpeedKernel::Gaussian => (-(error / width).powi(2)).exp(),
            SpeedKernel::Laplacian => (-(error / width).abs()).exp(),
        }
    }
}

impl Default for CommandConfig {
    fn default() -> Self {
        CommandConfig {
            forward_speed_m_s: None,
            speed_window_s: 4.0,
            speed_tolerance: 0.25,
            speed_kernel: SpeedKernel::Gaussian,
            speed_precision: 0.0,
            paced_by_route: false,
            paces_gait: false,
        }
    }
}

/// The three action modes (the Action Space section of `HexapodEnv`'s docs).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ActionMode {
    /// Joint-space residual on the analytic gait; a zero action is the paper's gait.
    JointResidual,
    /// Leg-frame foot offsets on the gait's foot positions, through the IK.
    FootResidual,
    /// No gait: the action spans each joint's limits (the ablation).
    JointAbsolute,
}

/// Optional parts of the observation and its noise.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObservationConfig {
    /// Append the nearest point of the route in the body's heading frame
    /// (default `false`): where the road is, beside the heading error.
    pub route_offset: bool,
    /// Append terrain heights ahead of the robot, sampled by ray casts (default `false`).
    pub height_scan: bool,
    /// Append the tracked speed, m/s (the `speed` metric: route progress per s
    /// over the last gait period; default `false`). It is what the `speed`
    /// reward compares with the command, and a robot's odometry knows it;
    /// without it that reward depends on a window the policy cannot see.
    #[serde(default)]
    pub tracked_speed: bool,
    /// Append the time left in the plan's current phase, s (default `false`):
    /// the plan runs on the clock, so how much of a turn or a climb is left is
    /// part of the task's state, which one step's observation cannot tell.
    #[serde(default)]
    pub phase_time_left: bool,
    /// Scan points along the body's heading, m ahead of the body centre.
    pub scan_forward_m: Vec<f64>,
    /// Scan points across the heading, m to the left of the body centre.
    pub scan_lateral_m: Vec<f64>,
    /// Gaussian noise std on joint angles in rad (default `0`).
    pub joint_angle_noise_rad: f64,
    /// Gaussian noise std on joint velocities in rad/s (default `0`).
    pub joint_velocity_noise_rad_s: f64,
    /// Gaussian noise std on body angular velocity in rad/s (default `0`).
    pub angular_velocity_noise_rad_s: f64,
    /// Gaussian noise std on projected gravity, unitless (default `0`).
    pub gravity_noise: f64,
}

/// Weights of the reward terms. Rewards are per environment step.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RewardWeights {
    /// Per m of progress along the route (`reward_progress`).
    pub progress: f64,
    /// Per s of tracking the commanded speed, exp(-(error / width)^2)
    /// (`reward_speed`; 0 without a command). Default `0`.
    #[serde(default)]
    pub speed: f64,
    /// Per m s of distance from the route (`reward_lateral`, a penalty).
    pub lateral: f64,
    /// Per rad of heading error removed (`reward_heading`).
    pub heading: f64,
    /// Not a weight: with a length > 0, m, the `heading` term aims a walk at
    /// the road this far ahead (the heading error plus the bearing of the
    /// nearest route point from this far behind it), so that turning back
    /// towards the road pays, not only turning parallel to it. Default `0`.
    #[serde(default)]
    pub heading_lookahead_m: f64,
    /// Per m of terrain height gained under the body (`reward_height`).
    pub height: f64,
    /// Per rad^2 s of roll^2 + pitch^2 (`reward_attitude`, a penalty).
    pub attitude: f64,
    /// Per J of mechanical work sum |torque * joint speed| dt (`reward_energy`, a penalty).
    pub energy: f64,
    /// Not a weight: with a speed > 0, m/s, a commanded walk's `energy` term
    /// charges each J times this speed over the command, so that a walk pays
    /// the same per metre at any command (the cost of transport, J/m, is what
    /// is judged): at twice this speed a J costs half. Default `0`, off.
    #[serde(default)]
    pub energy_reference_speed_m_s: f64,
    /// Per s of mean squared action (`reward_action`, a penalty).
    pub action: f64,
    /// Per s of mean squared action change (`reward_action_rate`, a penalty).
    pub action_rate: f64,
    /// Per s on course (`reward_on_course`): within success's distance of the
    /// route (`success.max_deviation_m`) and of the phase's heading
    /// (`success.heading_tolerance_rad`). The `lateral` and `heading` terms
    /// charge a drift in proportion, so that a walk ending just off the road
    /// (a failure) costs little more than one just on it; this term pays the
    /// bounds that success judges, each second they hold. Default `0`.
    #[serde(default)]
    pub on_course: f64,
    /// Per s alive (`reward_alive`).
    pub alive: f64,
    /// Once, on the step an episode ends as a success (`reward_success`): the
    /// stairs' hold on the top, the others' last step. Progress and height
    /// pay a near miss almost all a success earns, so without it a walk that
    /// times out one tread short and on the road's centre can out-earn a
    /// climb that wanders within success's bounds. Default `0`.
    #[serde(default)]
    pub success: f64,
    /// Per fall or body contact, on the step that ends the episode
    /// (`reward_termination`, a penalty), the fixed part: what a fall loses
    /// beside the costs it stops. To it the fall adds the per-second terms'
    /// costs so far (their gains left out), per s, times the time left in the
    /// episode (see `TaskTracker::end_with_fall`): a fall then saves no cost that the rest of
    /// the episode would have charged at the episode's pace, under any weights.
    pub termination: f64,
    /// m, not a weight: > 0 charges a fall the time left at no less than
    /// `lateral` x this per s, what a walk this far off the road pays. The
    /// pace alone has seen nothing of an episode that falls at its start, and
    /// a flailing walk's cost on the road grows with its drift. Default `0`, off.
    #[serde(default)]
    pub fall_pace_floor_m: f64,
}

/// Early termination: a fall.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TerminationConfig {
    /// Fall if the body centre is lower than this above the terrain, m (default `0.04`).
    pub min_height_m: f64,
    /// Fall if the body tilts more than this from upright, rad (default `0.8`, 46 deg).
    pub max_tilt_rad: f64,
    /// Fall if the body box touches the terrain (default `true`).
    pub body_contact: bool,
}

/// When the task is achieved (`info["success"]`): at the episode's end, or
/// once the condition has held for `hold_s`, which then ends the episode.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SuccessConfig {
    /// Distance along the route, m (straight: 90 % of Table 2's 1200 mm).
    pub distance_m: f64,
    /// Heading error tolerance at the target heading, rad (turn: 10 deg).
    pub heading_tolerance_rad: f64,
    /// Largest distance of the body centre from the route, m.
    pub max_deviation_m: f64,
    /// 0: success is the condition at the episode's last step. Above 0: success
    /// once the condition has held this long, s, and the episode ends there
    /// (terminated, no penalty; stairs: standing on the top). Default `0`.
    #[serde(default)]
    pub hold_s: f64,
    /// With a speed command, the straight task asks for the speed tracked
    /// instead of `distance_m`: the episode's RMS speed error, as a fraction
    /// of the command (the `speed_error` metric), at most this (default `0.1`).
    #[serde(default = "default_max_speed_error")]
    pub max_speed_error: f64,
}

fn default_max_speed_error() -> f64 {
    0.1
}

/// The starting state.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ResetConfig {
    /// Uniform noise half-width on every starting joint angle, rad (default `0`).
    pub joint_noise_rad: f64,
    /// Uniform noise half-width on the starting heading, rad (default `0`).
    pub yaw_noise_rad: f64,
}

/// Per-episode domain randomisation: uniform scale factors in `[lo, hi]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RandomizationConfig {
    /// Scale on both friction coefficients (default `[1, 1]`).
    pub friction_scale: [f64; 2],
    /// Scale on the body's mass (default `[1, 1]`).
    pub body_mass_scale: [f64; 2],
    /// Scale on servo stiffness and torque limit (default `[1, 1]`).
    pub motor_strength_scale: [f64; 2],
    /// Pushes: every `push_interval_s` the body's horizontal velocity changes
    /// by up to this much, in m/s, in a random direction (default `0`: none).
    #[serde(default)]
    pub push_speed_m_s: f64,
    /// ... and its yaw rate by up to this much, rad/s, either way (default `0`).
    #[serde(default)]
    pub push_yaw_rate_rad_s: f64,
    /// Time between pushes, s (default `4.0`).
    #[serde(default = "default_push_interval_s")]
    pub push_interval_s: f64,
    /// Largest slope of the ground, rad: per episode a slope up to this,
    /// rising in a random direction, as gravity tilted the other way
    /// (default `0`: level). The observed gravity is the tilted one.
    #[serde(default)]
    pub slope_rad: f64,
    /// Physics steps to draw from per episode, s, each dividing the control
    /// period (default `[]`: the robot's `physics.dt_s` in every episode).
    /// The control period stays: an episode at 5 ms takes four physics steps
    /// per action where one at 20 ms takes one. Training across steps keeps a
    /// policy from leaning on one step's contact dynamics (sim-to-sim).
    #[serde(default)]
    pub physics_dt_s: Vec<f64>,
    /// The servos' latency, s: per episode a delay drawn from this range, rounded
    /// to whole physics steps, before each action reaches the servos (the gait's
    /// targets under it move on; the previous action holds meanwhile), within the
    /// control period (default `[0, 0]`: none). A policy trained across latencies
    /// cannot lean on how quickly one physics step's servos answer: at 20 ms the
    /// integrator answers a set-point about 10 ms sooner than at 5 ms.
    #[serde(default)]
    pub action_latency_s: [f64; 2],
}

fn default_push_interval_s() -> f64 {
    4.0
}

impl RandomizationConfig {
    /// Whether the body is pushed during episodes.
    pub fn pushes(&self) -> bool {
        self.push_speed_m_s > 0.0 || self.push_yaw_rate_rad_s > 0.0
    }

    /// Whether any scale can differ from 1.
    pub fn is_active(&self) -> bool {
        [
            self.friction_scale,
            self.body_mass_scale,
            self.motor_strength_scale,
        ]
        .iter()
        .any(|&range| range != [1.0, 1.0])
    }
}

impl TaskConfig {
    /// Number of actions: 18 joints, plus 4 with gait modulation.
    pub fn action_dim(&self) -> usize {
        JOINT_ACTIONS
            + if self.action.modulation.enabled {
                MODULATION_ACTIONS
            } else {
                0
            }
    }

    /// Number of control steps before truncation.
    pub fn max_episode_steps(&self, physics_dt_s: f64) -> usize {
        (self.duration_s / (physics_dt_s * self.action_repeat as f64)).round() as usize
    }
}
