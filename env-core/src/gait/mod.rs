//! The paper's tripod gaits (section 3): straight compound cycloid eq. (5)-(7), turning eq. (8).
//!
//! Both gaits are tripod gaits: tripod A = legs 1, 3, 5 (indices 0, 2, 4) runs
//! its cycle from t = 0, starting with its swing; tripod B = legs 2, 4, 6
//! (indices 1, 3, 5) is half a period ahead, so with equal swing and stance
//! times it starts its stance at t = 0. Every gait gives the 18 joint targets
//! ([`JointTargets`]) at a time `t` in s; joint limits are the caller's job.

mod analytic;
mod schedule;
mod straight;
mod turn;

pub use analytic::{AnalyticGait, GaitGeometry, GaitKind, Modulation};
pub use schedule::{GaitSchedule, PhaseStart};
pub use straight::{FootPlan, StraightGait};
pub use turn::TurnGait;

use crate::robot::kinematics::{inverse_kinematics, JointAngles, LegLengths};
use crate::robot::mount::NUM_LEGS;

/// The paper's two gaits (`[gait]` of `configs/robot.toml`).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GaitConfig {
    /// Compound-cycloid tripod gait, eq. (5)-(7).
    pub straight: StraightGait,
    /// Half-wave-sine turning gait, eq. (8).
    pub turn: TurnGait,
}

/// `true` for tripod A (legs 1, 3, 5: indices 0, 2, 4), `false` for tripod B.
pub fn is_tripod_a(leg: usize) -> bool {
    leg % 2 == 0
}

/// Time in s by which `leg`'s cycle runs ahead of t: 0 for tripod A,
/// `period_s / 2` for tripod B (the paper's "each accounting for half of the
/// motion cycle", section 3).
pub fn tripod_phase_offset_s(leg: usize, period_s: f64) -> f64 {
    if is_tripod_a(leg) {
        0.0
    } else {
        0.5 * period_s
    }
}

/// The 18 joint targets of a gait at one instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointTargets {
    /// `[alpha, beta, gamma]` in rad per leg, legs 1..6 (indices 0..6), leg frame.
    pub angles: [JointAngles; NUM_LEGS],
    /// Per leg: `true` when the planned foot was outside the leg's workspace
    /// and the IK moved it onto the boundary ([`crate::robot::kinematics::IkSolution`]).
    pub clamped: [bool; NUM_LEGS],
}

/// The joint angles of the nominal stance, the same for every leg (the leg
/// frames are mirrored): IK of the nominal foot `foot_nominal_m` (m, leg frame).
pub fn nominal_stance(lengths: &LegLengths, foot_nominal_m: [f64; 3]) -> [JointAngles; NUM_LEGS] {
    [inverse_kinematics(lengths, foot_nominal_m).angles; NUM_LEGS]
}

/// `tau` in s wrapped into `[0, period_s)`; a non-finite `tau` or period gives 0.
fn wrap_phase(tau: f64, period_s: f64) -> f64 {
    let wrapped = tau.rem_euclid(period_s);
    // rem_euclid of a tiny negative tau rounds up to period_s itself.
    if wrapped.is_finite() && wrapped < period_s {
        wrapped
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tripods_are_legs_135_and_246() {
        let a: Vec<usize> = (0..NUM_LEGS)
            .filter(|&l| is_tripod_a(l))
            .map(|l| l + 1)
            .collect();
        assert_eq!(a, [1, 3, 5]);
        for leg in 0..NUM_LEGS {
            let want = if is_tripod_a(leg) { 0.0 } else { 2.0 };
            assert_eq!(tripod_phase_offset_s(leg, 4.0), want);
        }
    }

    #[test]
    fn phase_wraps_into_the_period() {
        assert_eq!(wrap_phase(5.0, 4.0), 1.0);
        assert_eq!(wrap_phase(-1.0, 4.0), 3.0);
        assert_eq!(wrap_phase(4.0, 4.0), 0.0);
        let tiny = wrap_phase(-1e-17, 4.0);
        assert!((0.0..4.0).contains(&tiny));
        assert_eq!(wrap_phase(f64::NAN, 4.0), 0.0);
        assert_eq!(wrap_phase(f64::INFINITY, 4.0), 0.0);
        assert_eq!(wrap_phase(1.0, 0.0), 0.0);
    }

    #[test]
    fn nominal_stance_is_the_ik_of_the_nominal_foot() {
        let lengths = crate::RobotConfig::default().leg;
        let foot = [0.096, 0.0, -0.077];
        let stance = nominal_stance(&lengths, foot);
        let back = crate::robot::kinematics::forward_kinematics(&lengths, stance[3]);
        assert!((0..3).all(|i| (back[i] - foot[i]).abs() < 1e-12));
        assert!(stance.iter().all(|q| q == &stance[0]));
    }
}
