//! An environment's whole state as bytes: [`Env::snapshot`] and [`Env::restore`].
//!
//! A state holds everything the next step reads, so that a restored
//! environment continues bit for bit as the saved one would have:
//!
//! - the rapier world: bodies, colliders (the episode's drawn terrain and
//!   friction, mass and motor draws included), the multibody and its joints,
//!   the contact pairs with their solver warm-start impulses, the islands and
//!   the broad phase (rapier's `serde-serialize`; the pipelines are caches and
//!   start anew, as they do when a reset clones the template);
//! - the servos: set-points, gains (the drawn motor strength), last modes,
//!   laws and torques, the slip-friction law (the drawn friction) and the
//!   physics step (the drawn one);
//! - the gait's clock and phase, the modulation's lag (the factors in use), the
//!   phase's start (pose and clock), the last gait targets and the previous action;
//! - the random generator (the next push, the next episode's draws), the
//!   episode's step count and time, its command, gravity (slope) and servo latency, the
//!   curriculum's level (this episode's and the next's);
//! - the task tracker: route and headings as laid out, where along the
//!   route the episode started, the speed window, metrics, energy, the
//!   success hold;
//! - the last observation, metrics, pose and foot forces (what a fault reports);
//! - [`Bookkeeping`]: what the stepping vector env keeps for the environment
//!   (a pending NextStep reset, the running return).
//!
//! It does not hold the configuration (it is checked instead: a hash of it is
//! in the header) nor anything outside the environment: the renderer's camera,
//! the vector env's fault counters, a face's wrappers.
//!
//! # Format
//! A header, the payload ([postcard] of the fields above), a checksum:
//!
//! | bytes | content |
//! |---|---|
//! | 8 | magic `HEXAPODS` |
//! | 2 | format version, u16 LE ([`STATE_FORMAT_VERSION`]) |
//! | 1 + n | package version: its length n, then its UTF-8 (`0.2.0`) |
//! | 8 | config hash, u64 LE ([`Env::config_hash`]) |
//! | 8 | payload length, u64 LE |
//! | payload | postcard |
//! | 8 | XXH3-64 of every byte before it, u64 LE |
//!
//! A state is refused ([`CoreError::State`], naming the [`StateProblem`]) when
//! it is truncated, not a state, of another format or package version,
//! corrupted (the checksum: any flipped byte is caught), or saved under another
//! configuration; a refused state leaves the environment as it was (it is
//! decoded whole before anything is replaced).

use std::borrow::Cow;

use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use xxhash_rust::xxh3::xxh3_64;

use super::{Env, EnvConfig, NUM_METRICS, POSE_DIM};
use crate::error::{CoreError, Result, StateProblem};
use crate::gait::{Modulation, PhaseStart};
use crate::physics::{Hexapod, LegAngles};
use crate::robot::mount::NUM_LEGS;
use crate::task::{TaskTracker, MODULATION_ACTIONS};
use crate::terrain::Terrain;

/// The version of the state's layout this build writes and reads (8: whether
/// the next curriculum level was set by the caller, after 7's servo latency,
/// `randomization.action_latency_s`).
pub const STATE_FORMAT_VERSION: u16 = 8;
/// The first bytes of every state.
const MAGIC: [u8; 8] = *b"HEXAPODS";
/// The package that wrote a state: another one may step differently.
const PACKAGE_VERSION: &str = env!("CARGO_PKG_VERSION");
/// Bytes of the checksum that ends a state.
const CHECKSUM_LEN: usize = 8;

/// What the stepping vector env keeps about one environment, saved beside its state.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Bookkeeping {
    /// NextStep autoreset: the episode ended and the next step starts the next one.
    pub reset_pending: bool,
    /// The sum of the episode's rewards so far (the episode return reported at its end).
    pub running_return: f32,
}

/// The saved fields, borrowed when saving and owned when restoring.
#[derive(Serialize, Deserialize)]
struct EnvState<'a> {
    hexapod: Cow<'a, Hexapod>,
    terrain: Cow<'a, Terrain>,
    tracker: Cow<'a, TaskTracker>,
    rng: Cow<'a, ChaCha8Rng>,
    steps: usize,
    start_step: usize,
    previous_action: Cow<'a, [f32]>,
    gait_clock_offset_s: f64,
    gait_clock_phase: usize,
    last_gait_targets: LegAngles,
    phase_start: Option<PhaseStart>,
    modulation_in_use: [f64; MODULATION_ACTIONS],
    step_modulation: [Modulation; 2],
    tripod_swinging: [bool; 2],
    command_m_s: Option<f64>,
    latency_steps: usize,
    gravity_direction: [f64; 3],
    last_obs: Cow<'a, [f32]>,
    last_metrics: [f32; NUM_METRICS],
    last_pose: [f32; POSE_DIM],
    last_foot_forces: [f32; NUM_LEGS],
    next_difficulty: f64,
    difficulty: f64,
    difficulty_set: bool,
    bookkeeping: Bookkeeping,
}

/// A state decoded and checked against an environment, ready for [`Env::apply_state`].
pub struct DecodedState(EnvState<'static>);

impl DecodedState {
    /// The vector env's bookkeeping saved with the state.
    pub fn bookkeeping(&self) -> Bookkeeping {
        self.0.bookkeeping
    }
}

/// The hash of a configuration a state's header carries: XXH3-64 of the
/// postcard encoding of the robot and task configs (every field, in order).
pub fn config_hash(config: &EnvConfig) -> u64 {
    let bytes = postcard::to_allocvec(&(&config.robot, &config.task))
        .expect("configs are plain data with known lengths");
    xxh3_64(&bytes)
}

fn refused(problem: StateProblem, detail: String) -> CoreError {
    CoreError::State { problem, detail }
}

impl Env {
    /// The hash of this environment's configuration, which its states carry.
    pub fn config_hash(&self) -> u64 {
        self.config_hash
    }

    /// The whole state of the environment as bytes (see the module docs for
    /// what it holds); [`Env::restore`] on an environment of the same
    /// configuration continues from it bit for bit.
    pub fn snapshot(&self) -> Vec<u8> {
        self.snapshot_with(Bookkeeping::default())
    }

    /// [`Env::snapshot`] with the stepping vector env's `bookkeeping` of it.
    pub fn snapshot_with(&self, bookkeeping: Bookkeeping) -> Vec<u8> {
        // Every field named (no `..`): a new field of `Env` must be sorted here,
        // saved or said to be fixed by the configuration.
        let Env {
            config: _,
            config_hash,
            layout: _,
            template: _,
            template_terrain: _,
            schedule: _,
            hexapod,
            terrain,
            tracker,
            rng,
            steps,
            start_step,
            previous_action,
            gait_clock_offset_s,
            gait_clock_phase,
            last_gait_targets,
            phase_start,
            modulation_in_use,
            step_modulation,
            tripod_swinging,
            command_m_s,
            latency_steps,
            gravity_direction,
            last_obs,
            last_metrics,
            last_pose,
            last_foot_forces,
            next_difficulty,
            difficulty,
            difficulty_set,
            panic_at_next_step: _,
        } = self;
        let state = EnvState {
            hexapod: Cow::Borrowed(hexapod),
            terrain: Cow::Borrowed(terrain),
            tracker: Cow::Borrowed(tracker),
            rng: Cow::Borrowed(rng),
            steps: *steps,
            start_step: *start_step,
            previous_action: Cow::Borrowed(previous_action),
            gait_clock_offset_s: *gait_clock_offset_s,
            gait_clock_phase: *gait_clock_phase,
            last_gait_targets: *last_gait_targets,
            phase_start: *phase_start,
            modulation_in_use: *modulation_in_use,
            step_modulation: *step_modulation,
            tripod_swinging: *tripod_swinging,
            command_m_s: *command_m_s,
            latency_steps: *latency_steps,
            gravity_direction: *gravity_direction,
            last_obs: Cow::Borrowed(last_obs),
            last_metrics: *last_metrics,
            last_pose: *last_pose,
            last_foot_forces: *last_foot_forces,
            next_difficulty: *next_difficulty,
            difficulty: *difficulty,
            difficulty_set: *difficulty_set,
            bookkeeping,
        };
        let mut bytes = Vec::with_capacity(96 * 1024);
        bytes.extend_from_slice(&MAGIC);
        bytes.extend_from_slice(&STATE_FORMAT_VERSION.to_le_bytes());
        bytes.push(PACKAGE_VERSION.len() as u8);
        bytes.extend_from_slice(PACKAGE_VERSION.as_bytes());
        bytes.extend_from_slice(&config_hash.to_le_bytes());
        let length_at = bytes.len();
        bytes.extend_from_slice(&[0; 8]);
        let payload_at = bytes.len();
        let mut bytes =
            postcard::to_extend(&state, bytes).expect("the state is plain data with known lengths");
        let payload_len = (bytes.len() - payload_at) as u64;
        bytes[length_at..payload_at].copy_from_slice(&payload_len.to_le_bytes());
        let checksum = xxh3_64(&bytes);
        bytes.extend_from_slice(&checksum.to_le_bytes());
        bytes
    }

    /// Replaces the whole state with the one `bytes` holds (from
    /// [`Env::snapshot`] of an environment of the same configuration, in this
    /// process or another); returns the vector env's bookkeeping saved with it.
    ///
    /// Errors ([`CoreError::State`]): truncated or corrupted bytes, another
    /// format or package version, another configuration; the environment is
    /// then as it was.
    pub fn restore(&mut self, bytes: &[u8]) -> Result<Bookkeeping> {
        let state = self.decode_state(bytes)?;
        Ok(self.apply_state(state))
    }

    /// Decodes `bytes` and checks them against this environment, changing nothing.
    pub fn decode_state(&self, bytes: &[u8]) -> Result<DecodedState> {
        let payload = check_header(bytes, self.config_hash)?;
        let state: EnvState<'static> = postcard::from_bytes(payload).map_err(|e| {
            refused(
                StateProblem::Corrupted,
                format!("state corrupted: its payload does not decode ({e})"),
            )
        })?;
        let fits = state.previous_action.len() == self.action_dim()
            && state.last_obs.len() == self.layout.dim();
        if !fits {
            return Err(refused(
                StateProblem::Corrupted,
                format!(
                    "state corrupted: {} actions and {} observation entries, this env has {} and {}",
                    state.previous_action.len(),
                    state.last_obs.len(),
                    self.action_dim(),
                    self.layout.dim()
                ),
            ));
        }
        Ok(DecodedState(state))
    }

    /// Replaces the state with a decoded one (which cannot fail); returns its bookkeeping.
    pub fn apply_state(&mut self, state: DecodedState) -> Bookkeeping {
        let EnvState {
            hexapod,
            terrain,
            tracker,
            rng,
            steps,
            start_step,
            previous_action,
            gait_clock_offset_s,
            gait_clock_phase,
            last_gait_targets,
            phase_start,
            modulation_in_use,
            step_modulation,
            tripod_swinging,
            command_m_s,
            latency_steps,
            gravity_direction,
            last_obs,
            last_metrics,
            last_pose,
            last_foot_forces,
            next_difficulty,
            difficulty,
            difficulty_set,
            bookkeeping,
        } = state.0;
        let mut hexapod = hexapod.into_owned();
        hexapod.adopt_config(&mut self.hexapod);
        self.hexapod = hexapod;
        self.terrain = terrain.into_owned();
        let mut tracker = tracker.into_owned();
        tracker.adopt_config(&mut self.tracker);
        self.tracker = tracker;
        self.rng = rng.into_owned();
        self.steps = steps;
        self.start_step = start_step;
        self.previous_action = previous_action.into_owned();
        self.gait_clock_offset_s = gait_clock_offset_s;
        self.gait_clock_phase = gait_clock_phase;
        self.last_gait_targets = last_gait_targets;
        self.phase_start = phase_start;
        self.modulation_in_use = modulation_in_use;
        self.step_modulation = step_modulation;
        self.tripod_swinging = tripod_swinging;
        self.command_m_s = command_m_s;
        self.latency_steps = latency_steps;
        self.gravity_direction = gravity_direction;
        self.last_obs = last_obs.into_owned();
        self.last_metrics = last_metrics;
        self.last_pose = last_pose;
        self.last_foot_forces = last_foot_forces;
        self.next_difficulty = next_difficulty;
        self.difficulty = difficulty;
        self.difficulty_set = difficulty_set;
        bookkeeping
    }

    /// The last observation (of the reset, the last step, or a restored state).
    pub fn last_observation(&self) -> &[f32] {
        &self.last_obs
    }
}

/// Checks a state's header and checksum against this build and `config_hash`;
/// returns its payload.
fn check_header(bytes: &[u8], config_hash: u64) -> Result<&[u8]> {
    let truncated = |needed: usize, what: &str| {
        refused(
            StateProblem::Truncated,
            format!("state truncated: {} bytes, {what} {needed}", bytes.len()),
        )
    };
    let prefix = MAGIC.len() + 2 + 1;
    if bytes.len() < prefix {
        return Err(truncated(prefix, "a state's header takes at least"));
    }
    if bytes[..MAGIC.len()] != MAGIC {
        return Err(refused(
            StateProblem::NotAState,
            format!(
                "not a hexapod-gym state: it starts with {:?}, a state with {:?}",
                String::from_utf8_lossy(&bytes[..MAGIC.len()]),
                String::from_utf8_lossy(&MAGIC)
            ),
        ));
    }
    let format = u16::from_le_bytes([bytes[8], bytes[9]]);
    if format != STATE_FORMAT_VERSION {
        return Err(refused(
            StateProblem::FormatVersion,
            format!("state format version {format}, this build reads {STATE_FORMAT_VERSION}"),
        ));
    }
    let version_len = bytes[10] as usize;
    let header_len = prefix + version_len + 16;
    if bytes.len() < header_len + CHECKSUM_LEN {
        return Err(truncated(
            header_len + CHECKSUM_LEN,
            "its header and checksum take",
        ));
    }
    let version = &bytes[prefix..prefix + version_len];
    if version != PACKAGE_VERSION.as_bytes() {
        return Err(refused(
            StateProblem::PackageVersion,
            format!(
                "state was saved by hexapod-gym {}, this is {PACKAGE_VERSION} (a state is \
                 restored by the version that saved it)",
                String::from_utf8_lossy(version)
            ),
        ));
    }
    let word = |at: usize| {
        let mut w = [0; 8];
        w.copy_from_slice(&bytes[at..at + 8]);
        u64::from_le_bytes(w)
    };
    let saved_hash = word(prefix + version_len);
    let payload_len = word(prefix + version_len + 8);
    let expected = (header_len as u64)
        .saturating_add(payload_len)
        .saturating_add(CHECKSUM_LEN as u64);
    if (bytes.len() as u64) < expected {
        return Err(truncated(expected as usize, "its header says"));
    }
    if (bytes.len() as u64) > expected {
        return Err(refused(
            StateProblem::Corrupted,
            format!(
                "state corrupted: {} bytes, its header says {expected}",
                bytes.len()
            ),
        ));
    }
    let body = bytes.len() - CHECKSUM_LEN;
    let checksum = word(body);
    let actual = xxh3_64(&bytes[..body]);
    if checksum != actual {
        return Err(refused(
            StateProblem::Corrupted,
            format!(
                "state corrupted: its checksum is {checksum:016x}, its bytes hash to {actual:016x}"
            ),
        ));
    }
    if saved_hash != config_hash {
        return Err(refused(
            StateProblem::Config,
            format!(
                "state was saved under a different config (hash {saved_hash:016x}), this \
                 env's is {config_hash:016x}"
            ),
        ));
    }
    Ok(&bytes[header_len..body])
}
