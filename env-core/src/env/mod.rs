//! One environment: reset, step, action composition, observation.
//!
//! [`Env`] is the unit the vector env steps in parallel. It owns a prepared
//! template robot standing on its terrain; a reset clones the template (then
//! randomises, if the task asks), so a reset costs a copy, not a rebuild.

mod actuate;
mod buffers;
mod config;
mod observe;
mod snapshot;
mod start;

use std::f64::consts::PI;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::error::{CoreError, Result};
use crate::gait::{GaitSchedule, Modulation, PhaseStart};
use crate::physics::{BodyState, Hexapod, LegAngles};
use crate::robot::mount::NUM_LEGS;
use crate::task::{
    ObsLayout, StepEvidence, TaskTracker, JOINT_ACTIONS, METRICS, MODULATION_ACTIONS, REWARD_TERMS,
    SUCCESS_METRIC,
};
use crate::terrain::{at_level, uniform, Terrain};

/// Number of actions of the default modes: one per joint. Gait modulation
/// adds [`MODULATION_ACTIONS`]; [`EnvConfig::action_dim`] is a config's count.
pub const ACTION_DIM: usize = JOINT_ACTIONS;
/// The most actions any configuration takes.
pub const MAX_ACTION_DIM: usize = JOINT_ACTIONS + MODULATION_ACTIONS;
/// Entries of the pose buffer: x, y, z (m, world), roll, pitch, yaw (rad).
pub const POSE_DIM: usize = 6;
/// Gait modulation's factors of the paper's gait: stride, lift and period x1, no turn.
const NO_MODULATION: [f64; MODULATION_ACTIONS] = [1.0, 1.0, 1.0, 0.0];
/// Gravity's direction on level ground.
const DOWN: [f64; 3] = [0.0, 0.0, -1.0];
/// A foot counts as in contact above this normal force, N.
const CONTACT_FORCE_N: f64 = 0.1;
/// Ray casts for the height scan start this far above the body centre, m.
const SCAN_CLEARANCE_M: f64 = 1.0;

/// Beyond these bounds a finite state is a physics blow-up, not a motion of
/// this 2 kg robot: each is a few times what the robot can do. The step is a
/// physics fault, as a non-finite state is.
/// Body speed, m/s: its feet move at most about 1.2 m/s (no-load speed x
/// reach), and a fall from its height lands at about 1.5 m/s.
pub const MAX_BODY_SPEED_M_S: f64 = 5.0;
/// Body angular speed, rad/s: a tumble of the 0.4 m body at those speeds turns
/// it at a few rad/s.
pub const MAX_BODY_ANGULAR_SPEED_RAD_S: f64 = 30.0;
/// Joint speed, rad/s: the servos' no-load speed is 6 rad/s, and impacts
/// back-drive them to 1.5 times that at most (env-core/tests/credibility.rs).
pub const MAX_JOINT_SPEED_RAD_S: f64 = 30.0;
/// Distance of the body from the world origin, m: the longest task is 80 s,
/// and the robot covers 100 m in it only at 1.2 m/s.
pub const MAX_DISTANCE_M: f64 = 100.0;

pub use buffers::{StepBuffers, StepOutcome, StepRecord};
pub use config::EnvConfig;
pub use snapshot::{config_hash, Bookkeeping, DecodedState, STATE_FORMAT_VERSION};

/// One hexapod doing one task.
#[derive(Clone)]
pub struct Env {
    config: EnvConfig,
    /// [`config_hash`] of `config`, which the states this env saves carry.
    config_hash: u64,
    layout: ObsLayout,
    template: Hexapod,
    template_terrain: Terrain,
    hexapod: Hexapod,
    terrain: Terrain,
    schedule: GaitSchedule,
    tracker: TaskTracker,
    rng: ChaCha8Rng,
    /// Control steps taken in this episode.
    steps: usize,
    /// The plan's control step this episode started at (0 unless
    /// `start.along_plan`): the plan's time is `start_step + steps` steps.
    start_step: usize,
    /// The previous step's action, [`EnvConfig::action_dim`] entries.
    previous_action: Vec<f32>,
    /// Gait modulation's clock: how far the gait's time runs ahead of the
    /// episode's within the current phase (0 without modulation), and that phase.
    gait_clock_offset_s: f64,
    gait_clock_phase: usize,
    /// The gait's last targets (before the residual): where a phase that
    /// ends modulated left the legs.
    last_gait_targets: LegAngles,
    /// How the current phase started when the previous one ended modulated:
    /// its pose and the gait's clock (None: the plan's pose at clock 0, which
    /// the paper's whole periods end on exactly).
    phase_start: Option<PhaseStart>,
    /// Gait modulation's factors in use, which follow the action's smoothly:
    /// stride, lift and period factors and the turn ([`NO_MODULATION`] at a reset).
    modulation_in_use: [f64; MODULATION_ACTIONS],
    /// Under `per_step`: the modulation each tripod (A, B) lifted off with
    /// last, which it walks until its next lift-off ([`Modulation::NONE`] at a
    /// reset), and whether it was in the air at the last physics step.
    step_modulation: [Modulation; 2],
    tripod_swinging: [bool; 2],
    /// This episode's commanded forward speed, m/s (None without a command).
    command_m_s: Option<f64>,
    /// This episode's servo latency in physics steps
    /// (`task.randomization.action_latency_s`): the first this many physics
    /// steps of each control step drive the previous action's joint residual.
    latency_steps: usize,
    /// This episode's gravity, a unit vector in the world frame ([`DOWN`]
    /// but on a randomised slope).
    gravity_direction: [f64; 3],
    last_obs: Vec<f32>,
    last_metrics: [f32; METRICS.len()],
    /// The pose and foot forces of the last sound state: a faulted step reports
    /// these, as it reports the last sound observation (the broken state has none).
    last_pose: [f32; POSE_DIM],
    last_foot_forces: [f32; NUM_LEGS],
    /// The curriculum's level in [0, 1] for the episodes from the next reset
    /// ([`Env::set_difficulty`]); 1, the task's full ranges, by default.
    next_difficulty: f64,
    /// The level this episode was drawn at (its pushes too).
    difficulty: f64,
    /// `next_difficulty` was set by [`Env::set_difficulty`] since this episode's
    /// reset: the next episode is drawn at it, the curriculum's rule leaves it.
    difficulty_set: bool,
    /// Test hook: the next step panics (see [`Env::panic_at_next_step_for_testing`]).
    panic_at_next_step: bool,
}

impl Env {
    /// Builds the environment (terrain, template robot) and resets it with `seed`.
    pub fn new(config: EnvConfig, seed: u64) -> Result<Self> {
        config.validate()?;
        let phases: Vec<_> = config
            .task
            .phases
            .iter()
            .map(|p| (p.gait, p.duration_s))
            .collect();
        let schedule = GaitSchedule::new(&phases, &config.robot);
        let (world, terrain) =
            Terrain::build(&config.task.terrain, config.robot.contact.static_friction);
        let initial = schedule.initial_pose();
        let template = Hexapod::new(&config.robot, world, terrain.height_at(0.0, 0.0), &initial)?;
        let layout = config.obs_layout();
        let tracker = TaskTracker::new(&config.task);
        let mut env = Env {
            hexapod: template.clone(),
            terrain: terrain.clone(),
            template,
            template_terrain: terrain,
            schedule,
            tracker,
            rng: ChaCha8Rng::seed_from_u64(seed),
            steps: 0,
            start_step: 0,
            previous_action: vec![0.0; config.action_dim()],
            gait_clock_offset_s: 0.0,
            gait_clock_phase: 0,
            last_gait_targets: initial,
            phase_start: None,
            modulation_in_use: NO_MODULATION,
            step_modulation: [Modulation::NONE; 2],
            tripod_swinging: [false; 2],
            command_m_s: None,
            latency_steps: 0,
            gravity_direction: DOWN,
            last_obs: vec![0.0; layout.dim()],
            last_metrics: [0.0; METRICS.len()],
            last_pose: [0.0; POSE_DIM],
            last_foot_forces: [0.0; NUM_LEGS],
            next_difficulty: if config.task.curriculum.enabled {
                config.task.curriculum.start_level
            } else {
                1.0
            },
            difficulty: 1.0,
            difficulty_set: false,
            panic_at_next_step: false,
            config_hash: config_hash(&config),
            layout,
            config,
        };
        let mut obs = vec![0.0; env.layout.dim()];
        env.reset(None, &mut obs);
        Ok(env)
    }

    /// The configuration.
    pub fn config(&self) -> &EnvConfig {
        &self.config
    }

    /// The observation layout.
    pub fn obs_layout(&self) -> &ObsLayout {
        &self.layout
    }

    /// Control steps taken in this episode.
    pub fn episode_steps(&self) -> usize {
        self.steps
    }

    /// This episode's physics step, s: the robot's `physics.dt_s`, or the draw
    /// of `task.randomization.physics_dt_s`.
    pub fn physics_dt_s(&self) -> f64 {
        self.hexapod.dt_s()
    }

    /// The plan time this episode started at, s (0 unless `start.along_plan`).
    pub fn start_time_s(&self) -> f64 {
        self.start_step as f64 * self.config.control_dt_s()
    }

    /// The simulated robot.
    pub fn hexapod(&self) -> &Hexapod {
        &self.hexapod
    }

    /// The analytic gait's schedule: the walking plan's phases.
    pub fn schedule(&self) -> &GaitSchedule {
        &self.schedule
    }

    /// The task's bookkeeping: this episode's route and target headings.
    pub fn tracker(&self) -> &TaskTracker {
        &self.tracker
    }

    /// The current episode's terrain.
    pub fn terrain(&self) -> &Terrain {
        &self.terrain
    }

    /// Writes the feet's normal forces in N (legs 1..6) into `forces`.
    pub fn write_foot_forces(&self, forces: &mut [f32]) {
        for (slot, force) in forces.iter_mut().zip(self.hexapod.foot_forces_n()) {
            *slot = force as f32;
        }
    }

    /// Writes the body pose (x, y, z in m, roll, pitch, yaw in rad) into `pose`.
    pub fn write_pose(&self, pose: &mut [f32]) {
        write_pose(&self.hexapod.body_state(), pose);
    }

    /// The metrics of the last step (or of the reset), [`METRICS`] order.
    pub fn metrics(&self) -> &[f32] {
        &self.last_metrics
    }

    /// Sets the curriculum's level for the episodes from the next reset on: in
    /// [0, 1], from the easy end of each of the task's drawn ranges (0) to the
    /// whole range (1, the default; held-out evaluation always draws there).
    ///
    /// Each per-episode draw is made as at level 1 and then moved toward its
    /// range's easy end ([`crate::terrain::at_level`]): the stairs' rise (to
    /// the range's low end), step count (fewest) and tread (longest), the
    /// course's road length (the configured one) and corner (a right angle);
    /// friction, body mass and motor strength scales toward 1, the slope and
    /// the pushes toward none. The command is drawn from its whole range at
    /// every level. Errors on a level outside [0, 1] and leave the level as it was.
    ///
    /// With `task.curriculum.enabled` the level set wins over the rule for the
    /// episode in flight: the next episode is drawn at `level` however this one
    /// ends, and the rule moves the level from there on.
    pub fn set_difficulty(&mut self, level: f64) -> Result<()> {
        check_difficulty("difficulty", level)?;
        self.next_difficulty = level;
        self.difficulty_set = true;
        Ok(())
    }

    /// The curriculum's level the current episode was drawn at ([`Env::set_difficulty`]).
    pub fn difficulty(&self) -> f64 {
        self.difficulty
    }

    /// The curriculum's level for the episodes from the next reset.
    pub fn next_difficulty(&self) -> f64 {
        self.next_difficulty
    }

    /// Starts a new episode, reseeding first if `seed` is given, and writes the
    /// first observation into `obs`.
    ///
    /// With `start.along_plan` the episode starts at a plan time t0 drawn
    /// last ([`crate::task::StartConfig`]): the body on this episode's route
    /// where the plan has it at t0, at the plan's heading, the joints at the
    /// gait's targets (the reset's noise on both, as at t = 0), lowered until
    /// its first collider touches the terrain and settled `start.settle_s`
    /// with the joints held; the gait's clock at t0 (with `command.paces_gait`
    /// where the paced walk from t = 0 has it, each phase's hand-over to the
    /// next included: [`Env::zero_action_clock_at`]) and unmodulated (a zero
    /// action's state); the phases, the command, success and truncation at
    /// `duration_s` go on from t0. A draw of t0 = 0 starts as without the option.
    pub fn reset(&mut self, seed: Option<u64>, obs: &mut [f32]) {
        if let Some(seed) = seed {
            self.rng = ChaCha8Rng::seed_from_u64(seed);
        }
        self.hexapod = self.template.clone();
        self.terrain = self.template_terrain.clone();
        self.difficulty = self.next_difficulty;
        self.difficulty_set = false;
        let (layout, noise) = self.randomize_episode();
        self.steps = 0;
        self.start_step = self.draw_start_step();
        self.previous_action.fill(0.0);
        self.gait_clock_offset_s = 0.0;
        self.gait_clock_phase = 0;
        self.last_gait_targets = self.schedule.initial_pose();
        self.phase_start = None;
        self.modulation_in_use = NO_MODULATION;
        self.step_modulation = [Modulation::NONE; 2];
        self.tripod_swinging = [false; 2];
        let mut episode = crate::task::EpisodeStart {
            ground_m: 0.0,
            top_height_m: self.terrain.top_height_m(),
            command_m_s: self.command_m_s,
            goal_m: self.terrain.landing_middle_m(),
            layout,
            difficulty: self.difficulty,
            start_s: 0.0,
            phase: 0,
        };
        if self.start_step > 0 {
            let physics_steps = (self.start_step * self.physics_steps_per_action()) as u64;
            let t0_s = physics_steps as f64 * self.hexapod.dt_s();
            self.tracker.lay_out_episode(&episode);
            let planned = self.tracker.planned_pose(t0_s, &self.schedule);
            // A paced clock has run ahead (or behind) of the plan's by t0.
            (self.gait_clock_offset_s, self.phase_start) = self.zero_action_clock_at(physics_steps);
            self.last_gait_targets = self.place_along_plan(physics_steps, &planned, &noise);
            self.gait_clock_phase = planned.phase;
            episode.start_s = t0_s;
            episode.phase = planned.phase;
        }
        let body = self.hexapod.body_state();
        episode.ground_m = self.ground_under(&body);
        self.tracker.start(&body, &episode, &mut self.last_metrics);
        self.write_observation(&body, obs);
        self.last_obs.copy_from_slice(obs);
        self.remember_pose_and_forces(&body);
    }

    /// Physics steps per action this episode: `action_repeat`, or more or fewer
    /// at a drawn physics step (`task.randomization.physics_dt_s`).
    fn physics_steps_per_action(&self) -> usize {
        self.config.physics_steps_per_action(self.hexapod.dt_s())
    }

    /// Keeps the pose and foot forces of a sound state for [`Env::fault`].
    fn remember_pose_and_forces(&mut self, body: &BodyState) {
        write_pose(body, &mut self.last_pose);
        let mut forces = [0.0; NUM_LEGS];
        self.write_foot_forces(&mut forces);
        self.last_foot_forces = forces;
    }

    /// Number of actions this environment takes ([`EnvConfig::action_dim`]).
    pub fn action_dim(&self) -> usize {
        self.previous_action.len()
    }

    /// Checks an action without stepping: [`Env::action_dim`] finite numbers.
    pub fn check_action(&self, action: &[f32]) -> Result<()> {
        let dim = self.action_dim();
        if action.len() != dim {
            let what = if dim == JOINT_ACTIONS {
                "6 legs x alpha, beta, gamma"
            } else {
                "6 legs x alpha, beta, gamma, then stride, step_height, period, turn"
            };
            return Err(CoreError::Action(format!(
                "expected {dim} values ({what}), got {}",
                action.len()
            )));
        }
        if let Some(i) = action.iter().position(|a| !a.is_finite()) {
            return Err(CoreError::Action(format!(
                "entry {i} is {} (actions must be finite)",
                action[i]
            )));
        }
        Ok(())
    }

    /// Advances one control step (`action_repeat` physics steps, or the
    /// episode's drawn step's count in the same period) with
    /// `action`, clipped to [-1, 1] (the outcome counts the clipped entries),
    /// and fills `out`. Errors (wrong length, non-finite entries) leave the
    /// environment untouched.
    pub fn step(&mut self, action: &[f32], out: StepBuffers) -> Result<StepOutcome> {
        self.check_action(action)?;
        if std::mem::take(&mut self.panic_at_next_step) {
            panic!("test hook: panic_at_next_step_for_testing");
        }
        let action_clipped = action.iter().filter(|a| a.abs() > 1.0).count() as u32;
        let mut clipped = [0.0; MAX_ACTION_DIM];
        for (slot, a) in clipped.iter_mut().zip(action) {
            *slot = a.clamp(-1.0, 1.0);
        }
        let action = &clipped[..action.len()];
        self.push_if_due();
        let (modulation, clock_rate) = self.modulation(action);
        let (work_j, finite) = self.simulate(action, &modulation, clock_rate);
        self.steps += 1;
        if !finite {
            return Ok(self.fault(out, action_clipped));
        }
        let body = self.hexapod.body_state();
        let ground = self.ground_under(&body);
        let evidence = StepEvidence {
            body: &body,
            ground_m: ground,
            phase: self.schedule.phase_at(self.hexapod.time_s()),
            work_j,
            action,
            previous_action: &self.previous_action,
            dt_s: self.config.control_dt_s(),
            clock_rate,
        };
        self.tracker.update(&evidence, out.terms, out.metrics);
        self.previous_action.copy_from_slice(action);
        self.write_observation(&body, out.obs);
        let fallen = self.has_fallen(&body, ground);
        // At the plan's end, wherever along it the episode started.
        let truncated = self.start_step + self.steps >= self.config.max_episode_steps();
        if fallen {
            let dt_s = self.config.control_dt_s();
            self.tracker.end_with_fall(dt_s, out.terms, out.metrics);
        } else if (self.tracker.goal_held() || truncated) && out.metrics[SUCCESS_METRIC] == 1.0 {
            self.tracker.end_with_success(out.terms);
        }
        let reward: f32 = out.terms.iter().sum();
        let mut outputs = out
            .obs
            .iter()
            .chain(out.terms.iter())
            .chain(out.metrics.iter());
        if !reward.is_finite() || !outputs.all(|v| v.is_finite()) {
            // Finite physics can still overflow f32 or a reward term: a fault too.
            return Ok(self.fault(out, action_clipped));
        }
        self.remember_pose_and_forces(&body);
        out.pose.copy_from_slice(&self.last_pose);
        out.foot_forces.copy_from_slice(&self.last_foot_forces);
        self.last_obs.copy_from_slice(out.obs);
        self.last_metrics.copy_from_slice(out.metrics);
        let terminated = fallen || self.tracker.goal_held();
        if terminated || truncated {
            self.move_curriculum(out.metrics[SUCCESS_METRIC] == 1.0, fallen);
        }
        Ok(StepOutcome {
            reward,
            terminated,
            truncated,
            physics_error: false,
            action_clipped,
        })
    }

    /// With `task.curriculum.enabled`, moves the level for the next episodes
    /// after one that ended as `succeeded` or `fell`, from its progress to the
    /// goal and its gain since its start
    /// ([`crate::task::CurriculumConfig::next_level`]); a level set during
    /// the episode ([`Env::set_difficulty`]) stays as set.
    fn move_curriculum(&mut self, succeeded: bool, fell: bool) {
        let curriculum = &self.config.task.curriculum;
        if curriculum.enabled && !self.difficulty_set {
            let (progress, gain) = (self.tracker.goal_progress(), self.tracker.goal_gain());
            self.next_difficulty =
                curriculum.next_level(self.difficulty, succeeded, fell, progress, gain);
        }
    }

    /// Test hook: corrupts the physics state, as a blow-up would.
    #[doc(hidden)]
    pub fn corrupt_state_for_testing(&mut self) {
        self.hexapod.corrupt_state_for_testing();
    }

    /// Test hook: sets the body's velocity to `linvel_m_s` (finite but, when
    /// large, beyond what the robot can do), as a blow-up would.
    #[doc(hidden)]
    pub fn kick_for_testing(&mut self, linvel_m_s: [f64; 3]) {
        self.hexapod.set_body_linvel_for_testing(linvel_m_s);
    }

    /// Test hook: no joint speed cap in this or later episodes
    /// ([`Hexapod::disable_speed_cap_for_testing`]).
    #[doc(hidden)]
    pub fn disable_speed_cap_for_testing(&mut self) {
        self.template.disable_speed_cap_for_testing();
        self.hexapod.disable_speed_cap_for_testing();
    }

    /// Test hook: a push of `delta_m_s` (world frame) now, as `push_speed_m_s` gives.
    #[doc(hidden)]
    pub fn push_body_for_testing(&mut self, delta_m_s: [f64; 3]) {
        self.hexapod.push_body(delta_m_s, 0.0);
    }

    /// Test hook: the next [`Env::step`] with a valid action panics (before
    /// touching the state), as a bug inside the simulation would.
    #[doc(hidden)]
    pub fn panic_at_next_step_for_testing(&mut self) {
        self.panic_at_next_step = true;
    }

    /// Whether the state is finite and within the physical bounds ([`MAX_BODY_SPEED_M_S`]...).
    fn is_sound(&self) -> bool {
        if !self.hexapod.is_finite() {
            return false;
        }
        let body = self.hexapod.body_state();
        let norm = |v: [f64; 3]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
        norm(body.linvel_m_s) <= MAX_BODY_SPEED_M_S
            && norm(body.angvel_rad_s) <= MAX_BODY_ANGULAR_SPEED_RAD_S
            && norm(body.position_m) <= MAX_DISTANCE_M
            && self
                .hexapod
                .joint_velocities()
                .iter()
                .flatten()
                .all(|w| w.abs() <= MAX_JOINT_SPEED_RAD_S)
    }

    /// Runs the physics steps of one control step, the gait modulated by
    /// `modulation` on a clock at `clock_rate`; returns the servos' work in
    /// J and whether the state stayed finite and physical ([`Env::is_sound`]).
    /// A panic inside rapier (it can meet a non-finite multibody) counts as a
    /// fault too: the episode is over and the next reset replaces the whole world.
    fn simulate(
        &mut self,
        action: &[f32],
        modulation: &Modulation,
        clock_rate: f64,
    ) -> (f64, bool) {
        let dt = self.hexapod.dt_s();
        let mut work_j = 0.0;
        for step in 0..self.physics_steps_per_action() {
            // Checked before each physics step too: a state broken between
            // steps must not reach rapier's solver.
            if !self.is_sound() {
                return (work_j, false);
            }
            let targets = if step < self.latency_steps {
                // The servos have not heard of this action yet.
                let previous = std::mem::take(&mut self.previous_action);
                let targets = self.joint_targets(&previous, modulation);
                self.previous_action = previous;
                targets
            } else {
                self.joint_targets(action, modulation)
            };
            let hexapod = &mut self.hexapod;
            let stepped =
                std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| hexapod.step(&targets)));
            if stepped.is_err() {
                return (work_j, false);
            }
            work_j += self.hexapod.mechanical_power_w() * dt;
            // The gait's clock gains (rate - 1) dt on the episode's: exactly 0
            // at the paper's period.
            self.gait_clock_offset_s += (clock_rate - 1.0) * dt;
        }
        (work_j, self.is_sound())
    }

    /// A physics fault: the episode is cut short (truncated, not a terminal
    /// state of the task: the simulator failed, not the robot) with reward 0
    /// (every term 0) and no success; the observation, pose and foot forces are
    /// those of the last sound state.
    fn fault(&mut self, out: StepBuffers, action_clipped: u32) -> StepOutcome {
        out.obs.copy_from_slice(&self.last_obs);
        out.terms.fill(0.0);
        out.metrics.copy_from_slice(&self.last_metrics);
        self.tracker.end_with_fault(out.metrics);
        out.pose.copy_from_slice(&self.last_pose);
        out.foot_forces.copy_from_slice(&self.last_foot_forces);
        StepOutcome {
            reward: 0.0,
            terminated: false,
            truncated: true,
            physics_error: true,
            action_clipped,
        }
    }

    /// Terrain height under the body centre, m.
    fn ground_under(&self, body: &BodyState) -> f64 {
        self.terrain
            .height_at(body.position_m[0], body.position_m[1])
    }

    fn has_fallen(&self, body: &BodyState, ground: f64) -> bool {
        let t = &self.config.task.termination;
        body.position_m[2] - ground < t.min_height_m
            || body.tilt_rad() > t.max_tilt_rad
            || (t.body_contact && self.hexapod.body_touches_terrain())
    }

    /// Per-episode randomisation: terrain, friction, mass, motors, start pose.
    /// Returns the drawn layout (None unless the terrain has layout ranges)
    /// and the reset's noise on the joints and the yaw (zeros without it).
    fn randomize_episode(&mut self) -> (Option<crate::terrain::LayoutChange>, start::StartNoise) {
        let task = &self.config.task;
        let level = self.difficulty;
        self.terrain
            .randomize(self.hexapod.world_mut(), &mut self.rng, level);
        let r = &task.randomization;
        if r.is_active() {
            let [friction, mass, motor] =
                [r.friction_scale, r.body_mass_scale, r.motor_strength_scale].map(|range| {
                    let drawn = uniform(&mut self.rng, range);
                    at_level(drawn, 1.0_f64.clamp(range[0], range[1]), level)
                });
            self.hexapod.set_friction_scale(friction);
            self.hexapod.set_body_mass_scale(mass);
            self.hexapod.set_motor_strength_scale(motor);
        }
        self.gravity_direction = DOWN;
        if r.slope_rad > 0.0 {
            // Ground rising by `slope` towards `uphill`: gravity tilts away from it.
            let slope = at_level(self.rng.random_range(0.0..=r.slope_rad), 0.0, level);
            let uphill = self.rng.random_range(-PI..PI);
            let (sin, cos) = slope.sin_cos();
            self.gravity_direction = [-sin * uphill.cos(), -sin * uphill.sin(), -cos];
            self.hexapod.set_gravity_direction(self.gravity_direction);
        }
        let reset = &task.reset;
        let mut noise = ([[0.0; 3]; NUM_LEGS], 0.0);
        if reset.joint_noise_rad > 0.0 || reset.yaw_noise_rad > 0.0 {
            let mut angles = self.schedule.initial_pose();
            let (joint, yaw) = (reset.joint_noise_rad, reset.yaw_noise_rad);
            for (q, n) in angles
                .iter_mut()
                .flatten()
                .zip(noise.0.iter_mut().flatten())
            {
                *n = self.rng.random_range(-joint..=joint);
                *q += *n;
            }
            noise.1 = self.rng.random_range(-yaw..=yaw);
            let ground = self.terrain.height_at(0.0, 0.0);
            self.hexapod.set_pose(&angles, noise.1, ground);
        }
        // Drawn last, and only with a command: the other tasks' episodes stay as they were.
        self.command_m_s = task
            .command
            .forward_speed_m_s
            .map(|range| uniform(&mut self.rng, range));
        // The layout (corner, step count, tread) after everything else, for the same reason.
        let layout = self
            .terrain
            .randomize_layout(self.hexapod.world_mut(), &mut self.rng, level);
        // The physics step last of all: without choices nothing is drawn.
        let steps = &self.config.task.randomization.physics_dt_s;
        if !steps.is_empty() {
            let dt_s = steps[self.rng.random_range(0..steps.len())];
            self.hexapod.set_dt_s(dt_s);
        }
        // The latency after the step it is counted in; nothing drawn without one.
        let latency = self.config.task.randomization.action_latency_s;
        self.latency_steps = if latency[1] > 0.0 {
            (uniform(&mut self.rng, latency) / self.hexapod.dt_s()).round() as usize
        } else {
            0
        };
        (layout, noise)
    }
}

/// A curriculum level must be in [0, 1]: else an error naming `field`.
pub(crate) fn check_difficulty(field: &str, level: f64) -> Result<()> {
    if (0.0..=1.0).contains(&level) {
        return Ok(());
    }
    Err(CoreError::config(
        field,
        format!("must be in [0, 1] (got {level})"),
    ))
}

fn write_pose(body: &BodyState, pose: &mut [f32]) {
    let [x, y, z] = body.position_m;
    let [roll, pitch, yaw] = body.rpy_rad;
    for (slot, value) in pose.iter_mut().zip([x, y, z, roll, pitch, yaw]) {
        *slot = value as f32;
    }
}

/// Reward-term and metric counts, for buffer sizes.
pub const NUM_TERMS: usize = REWARD_TERMS.len();
/// Number of metrics.
pub const NUM_METRICS: usize = METRICS.len();
