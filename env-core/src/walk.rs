//! The analytic gait walking on flat ground: the paper's experiment, as used by
//! the `walk` example, the reproduction tests and the benches.

use crate::error::Result;
use crate::gait::{GaitKind, GaitSchedule};
use crate::physics::{BodyState, Hexapod};
use crate::robot::kinematics::wrap_angle;
use crate::robot_config::RobotConfig;
use crate::terrain;

/// Settling time in s excluded from the attitude ranges (the first touch-down).
pub const SETTLE_TIME_S: f64 = 1.0;

/// A hexapod following one analytic gait, with the figures the paper reports.
pub struct Walk {
    hexapod: Hexapod,
    gait: GaitSchedule,
    start: BodyState,
    yaw_change_rad: f64,
    last_yaw_rad: f64,
    roll_range_rad: [f64; 2],
    pitch_range_rad: [f64; 2],
    max_offset_m: f64,
    max_lateral_m: f64,
}

/// What a walk achieved so far.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WalkSummary {
    /// Body displacement since the start in m (world x, y, z).
    pub displacement_m: [f64; 3],
    /// Unwrapped yaw change since the start in rad (positive = left).
    pub yaw_change_rad: f64,
    /// Smallest and largest roll in rad after [`SETTLE_TIME_S`].
    pub roll_range_rad: [f64; 2],
    /// Smallest and largest pitch in rad after [`SETTLE_TIME_S`].
    pub pitch_range_rad: [f64; 2],
    /// Largest horizontal distance of the body centre from its start, m.
    pub max_offset_m: f64,
    /// Largest sideways (world y) distance of the body centre from its start, m.
    pub max_lateral_m: f64,
}

impl Walk {
    /// The robot of `config` standing on flat ground in the gait's starting pose.
    pub fn on_flat_ground(config: &RobotConfig, kind: GaitKind) -> Result<Self> {
        let world = terrain::flat_ground(config.contact.static_friction);
        let gait = GaitSchedule::single(kind, config);
        let initial = gait.initial_pose();
        let hexapod = Hexapod::new(config, world, 0.0, &initial)?;
        let start = hexapod.body_state();
        Ok(Walk {
            hexapod,
            gait,
            start,
            yaw_change_rad: 0.0,
            last_yaw_rad: start.rpy_rad[2],
            roll_range_rad: [f64::INFINITY, f64::NEG_INFINITY],
            pitch_range_rad: [f64::INFINITY, f64::NEG_INFINITY],
            max_offset_m: 0.0,
            max_lateral_m: 0.0,
        })
    }

    /// One physics step with the gait's targets at the current time.
    pub fn step(&mut self) {
        let targets = self.gait.joint_targets(self.hexapod.time_s());
        self.hexapod.step(&targets);
        self.record();
    }

    /// Steps for `seconds` of simulated time.
    pub fn run_for(&mut self, seconds: f64) {
        let steps = (seconds / self.hexapod.dt_s()).round() as usize;
        for _ in 0..steps {
            self.step();
        }
    }

    /// The simulated robot.
    pub fn hexapod(&self) -> &Hexapod {
        &self.hexapod
    }

    /// The pose the walk started from.
    pub fn start(&self) -> &BodyState {
        &self.start
    }

    /// Displacement, yaw and attitude ranges so far.
    pub fn summary(&self) -> WalkSummary {
        let now = self.hexapod.body_state();
        WalkSummary {
            displacement_m: [0, 1, 2].map(|i| now.position_m[i] - self.start.position_m[i]),
            yaw_change_rad: self.yaw_change_rad,
            roll_range_rad: self.roll_range_rad,
            pitch_range_rad: self.pitch_range_rad,
            max_offset_m: self.max_offset_m,
            max_lateral_m: self.max_lateral_m,
        }
    }

    fn record(&mut self) {
        let state = self.hexapod.body_state();
        let yaw = state.rpy_rad[2];
        self.yaw_change_rad += wrap_angle(yaw - self.last_yaw_rad);
        self.last_yaw_rad = yaw;
        let dx = state.position_m[0] - self.start.position_m[0];
        let dy = state.position_m[1] - self.start.position_m[1];
        self.max_offset_m = self.max_offset_m.max(dx.hypot(dy));
        self.max_lateral_m = self.max_lateral_m.max(dy.abs());
        if self.hexapod.time_s() > SETTLE_TIME_S {
            widen(&mut self.roll_range_rad, state.rpy_rad[0]);
            widen(&mut self.pitch_range_rad, state.rpy_rad[1]);
        }
    }
}

fn widen(range: &mut [f64; 2], value: f64) {
    range[0] = range[0].min(value);
    range[1] = range[1].max(value);
}
