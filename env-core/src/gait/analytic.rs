//! The analytic gait of a run: which of the paper's gaits, bound to the robot's geometry.

use std::str::FromStr;

use crate::config::RobotConfig;
use crate::gait::{nominal_stance, JointTargets, StraightGait, TurnGait};
use crate::robot::kinematics::{JointAngles, LegLengths};
use crate::robot::mount::{LegMount, NUM_LEGS};

/// Which analytic gait to follow.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GaitKind {
    /// The compound-cycloid tripod gait, eq. (5)-(7).
    Straight,
    /// The in-place half-wave-sine left turn, eq. (8).
    Turn,
    /// Standing still in the nominal stance.
    Stand,
}

impl GaitKind {
    /// The phase's duration in s in the paper's walking plan (Table 2); 10 s for standing.
    pub fn paper_duration_s(self) -> f64 {
        match self {
            GaitKind::Straight => 24.0,
            GaitKind::Turn => 12.0,
            GaitKind::Stand => 10.0,
        }
    }
}

impl FromStr for GaitKind {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "straight" => Ok(GaitKind::Straight),
            "turn" => Ok(GaitKind::Turn),
            "stand" => Ok(GaitKind::Stand),
            other => Err(format!(
                "unknown gait {other:?} (expected straight, turn or stand)"
            )),
        }
    }
}

/// One of the paper's gaits with everything it needs to give joint targets.
#[derive(Clone, Debug, PartialEq)]
pub struct AnalyticGait {
    kind: GaitKind,
    straight: StraightGait,
    turn: TurnGait,
    lengths: LegLengths,
    mounts: [LegMount; NUM_LEGS],
    nominal: [JointAngles; NUM_LEGS],
}

impl AnalyticGait {
    /// The `kind` gait with the parameters and geometry of `config`.
    pub fn new(kind: GaitKind, config: &RobotConfig) -> Self {
        let straight = config.gait.straight;
        AnalyticGait {
            kind,
            straight,
            turn: config.gait.turn,
            lengths: config.leg,
            mounts: config.mounts,
            nominal: nominal_stance(&config.leg, straight.foot_nominal_m),
        }
    }

    /// Which gait this is.
    pub fn kind(&self) -> GaitKind {
        self.kind
    }

    /// The 18 joint targets at time `t` in s.
    pub fn joint_targets(&self, t: f64) -> JointTargets {
        match self.kind {
            GaitKind::Straight => self.straight.joint_targets(t, &self.lengths, &self.mounts),
            GaitKind::Turn => self.turn.joint_targets(t, &self.nominal),
            GaitKind::Stand => JointTargets {
                angles: self.nominal,
                clamped: [false; NUM_LEGS],
            },
        }
    }
}
