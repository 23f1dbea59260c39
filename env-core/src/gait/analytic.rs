//! The analytic gait of a run: which of the paper's gaits, bound to the robot's geometry.

use std::str::FromStr;

use crate::gait::{is_tripod_a, nominal_stance, GaitConfig, JointTargets, StraightGait, TurnGait};
use crate::robot::kinematics::{JointAngles, LegLengths};
use crate::robot::mount::{LegMount, NUM_LEGS};

/// Which analytic gait to follow.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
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

/// What a gait needs to know about the robot: its legs' lengths and mounts
/// and the two gaits' parameters. [`RobotConfig`](crate::RobotConfig) is the
/// one implementation; the trait lets the gaits sit below the config in the
/// module graph (the config validates its numbers against the gaits).
pub trait GaitGeometry {
    /// Link lengths L1, L2, L3 of eq. (1)-(4).
    fn leg_lengths(&self) -> &LegLengths;
    /// The six leg mounts, legs 1..6.
    fn leg_mounts(&self) -> &[LegMount; NUM_LEGS];
    /// The straight and turning gaits' parameters.
    fn gaits(&self) -> &GaitConfig;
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
    /// The `kind` gait with the parameters and geometry of `config`
    /// (a [`RobotConfig`](crate::RobotConfig)).
    pub fn new(kind: GaitKind, config: &impl GaitGeometry) -> Self {
        let straight = config.gaits().straight;
        let lengths = *config.leg_lengths();
        AnalyticGait {
            kind,
            straight,
            turn: config.gaits().turn,
            lengths,
            mounts: *config.leg_mounts(),
            nominal: nominal_stance(&lengths, straight.foot_nominal_m),
        }
    }

    /// Which gait this is.
    pub fn kind(&self) -> GaitKind {
        self.kind
    }

    /// The gait's period in s (`None` for standing).
    pub fn period_s(&self) -> Option<f64> {
        match self.kind {
            GaitKind::Straight => Some(self.straight.period_s()),
            GaitKind::Turn => Some(self.turn.period_s),
            GaitKind::Stand => None,
        }
    }

    /// Nominal forward speed of the body in m/s: one stride per stance.
    pub fn forward_speed_m_s(&self) -> f64 {
        match self.kind {
            GaitKind::Straight => self.straight.stride_length_m / self.straight.stance_time_s,
            GaitKind::Turn | GaitKind::Stand => 0.0,
        }
    }

    /// The pose the gait starts from on its own: its t = 0 targets for the
    /// straight gait; the nominal stance for the turn (paper section 3.2:
    /// "both sets of legs are in the supporting phase in the initial
    /// position") and for standing.
    pub fn start_pose(&self) -> [JointAngles; NUM_LEGS] {
        match self.kind {
            GaitKind::Straight => self.joint_targets(0.0).angles,
            GaitKind::Turn | GaitKind::Stand => self.nominal,
        }
    }

    /// `(start, duration)` in s of `leg`'s first swing from t = 0 (`None` for standing).
    pub fn first_swing(&self, leg: usize) -> Option<(f64, f64)> {
        let (period, swing) = match self.kind {
            GaitKind::Straight => (self.straight.period_s(), self.straight.swing_time_s),
            GaitKind::Turn => (self.turn.period_s, 0.5 * self.turn.period_s),
            GaitKind::Stand => return None,
        };
        // Tripod B runs half a period ahead: its cycle restarts (with a swing) at period / 2.
        let start = if is_tripod_a(leg) { 0.0 } else { 0.5 * period };
        Some((start, swing))
    }

    /// `(start, duration)` in s of `leg`'s first swing that starts at `from_s`
    /// or later (`None` for standing): [`Self::first_swing`] from 0, exactly.
    pub fn first_swing_from(&self, leg: usize, from_s: f64) -> Option<(f64, f64)> {
        let (start, swing) = self.first_swing(leg)?;
        let period = self.period_s()?;
        // Whole periods to skip; the tolerance keeps a swing that starts at `from_s`.
        let periods = ((from_s - start) / period - 1e-9).ceil().max(0.0);
        Some((start + periods * period, swing))
    }

    /// Whether `leg` swings (its foot in the air) at time `t` in s of the gait's clock.
    pub fn in_swing(&self, leg: usize, t: f64) -> bool {
        match (self.first_swing(leg), self.period_s()) {
            (Some((start, swing)), Some(period)) => (t - start).rem_euclid(period) < swing,
            _ => false,
        }
    }

    /// The 18 joint targets at time `t` in s.
    pub fn joint_targets(&self, t: f64) -> JointTargets {
        self.modulated_joint_targets(t, &Modulation::NONE)
    }

    /// The 18 joint targets at time `t` in s of the gait with its parameters
    /// changed by `m`. [`Modulation::NONE`] multiplies them by exactly 1, so it
    /// gives the paper's gait to the bit.
    pub fn modulated_joint_targets(&self, t: f64, m: &Modulation) -> JointTargets {
        match self.kind {
            GaitKind::Straight => {
                let mut lifted = self.straight;
                lifted.step_height_m *= m.step_height_scale;
                let side = |k: f64| StraightGait {
                    stride_length_m: lifted.stride_length_m * (m.stride_scale * k),
                    ..lifted
                };
                let (left, right) = (side(1.0 - m.turn), side(1.0 + m.turn));
                StraightGait::steered_joint_targets([&left, &right], t, &self.lengths, &self.mounts)
            }
            GaitKind::Turn => {
                let turn = TurnGait {
                    root_amplitude_rad: self.turn.root_amplitude_rad * (1.0 + m.turn),
                    hip_amplitude_rad: self.turn.hip_amplitude_rad * m.step_height_scale,
                    ..self.turn
                };
                turn.joint_targets(t, &self.nominal)
            }
            GaitKind::Stand => JointTargets {
                angles: self.nominal,
                clamped: [false; NUM_LEGS],
            },
        }
    }
}

/// Changes to the analytic gait's parameters (gait modulation, PMTG): factors
/// on the straight gait's stride S and lift H (the turning gait's hip lift
/// B), and a turn k. Straight gait: the right legs stride S (1 + k), the left
/// legs S (1 - k), so k > 0 steers left; turning gait: its root amplitude A
/// becomes A (1 + k). The period is a clock's rate, not a parameter: see
/// [`GaitSchedule::modulated_joint_targets`](crate::gait::GaitSchedule::modulated_joint_targets).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Modulation {
    /// Factor on S.
    pub stride_scale: f64,
    /// Factor on H (straight) and B (turn).
    pub step_height_scale: f64,
    /// The turn k.
    pub turn: f64,
}

impl Modulation {
    /// The paper's gait: every factor 1, no turn.
    pub const NONE: Modulation = Modulation {
        stride_scale: 1.0,
        step_height_scale: 1.0,
        turn: 0.0,
    };
}
