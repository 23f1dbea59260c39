//! Turning on the spot: the half-wave-sine joint trajectories of eq. (8).

use super::{tripod_phase_offset_s, wrap_phase, JointTargets};
use crate::error::{CoreError, Result};
use crate::robot::kinematics::JointAngles;
use crate::robot::mount::{is_right, NUM_LEGS};
use crate::validate::{field_name, require_positive};
use std::f64::consts::{FRAC_PI_2, PI};

/// The turning tripod gait of the paper (section 3.2, eq. 8), turning left.
///
/// Joint-space offsets added to the nominal stance: in the first half of a
/// leg's cycle (lifted) the root swings out to `A` and the hip lifts by up to
/// `B`; in the second half the root returns to 0 with the foot on the ground,
/// and that turns the body.
#[derive(Clone, Copy, Debug, PartialEq, serde::Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct TurnGait {
    /// Root amplitude A in rad, |A| <= pi/2 (default `5 pi / 27`, paper
    /// section 3.2); positive turns left, negative turns right.
    pub root_amplitude_rad: f64,
    /// Hip amplitude B in rad, in [0, pi/2] (default `pi / 6`, paper section 3.2).
    pub hip_amplitude_rad: f64,
    /// Cycle period pi / omega in s, > 0: one swing and one stance of a tripod.
    /// The paper gives no omega. Its turn starts from the nominal stance with
    /// one swing of legs 1, 3, 5 that turns nothing, then every half period a
    /// tripod in stance turns the body, about 15 deg each with our geometry:
    /// 90 deg in Table 2's 12 s takes 1 + 6 half periods, so the default is
    /// `24 / 7` s (`3.4286`).
    pub period_s: f64,
}

impl TurnGait {
    /// Eq. (8): offsets `[alpha, beta, gamma]` in rad added to the nominal
    /// stance at time `tau` in s of the leg's own cycle, wrapped into
    /// `[0, period)` (a non-finite `tau` counts as 0).
    ///
    /// The side sign: positive alpha moves the foot toward the walking
    /// direction on both sides (mirrored leg frames). While the body turns left
    /// (+yaw), the feet on the ground move relative to the body clockwise about
    /// its centre: backward on the right side, forward on the left. In stance
    /// alpha runs from `s A` back to 0, so the right feet (s = +1) go backward
    /// and the left feet (s = -1) go forward. In body terms every root turns by
    /// the same `+A |sin|` about body +z (the left alpha axis is -z).
    pub fn joint_offsets(&self, tau: f64, right_side: bool) -> [f64; 3] {
        let phase = PI * wrap_phase(tau, self.period_s) / self.period_s;
        let side = if right_side { 1.0 } else { -1.0 };
        // eq. (8), omega = pi / period, omega tau in [0, pi)
        let alpha = side * self.root_amplitude_rad * phase.sin().abs();
        let beta = if phase < FRAC_PI_2 {
            self.hip_amplitude_rad * (2.0 * phase).sin()
        } else {
            0.0
        };
        [alpha, beta, 0.0]
    }

    /// The 18 joint targets at time `t` in s: `nominal` (rad per leg, legs
    /// 1..6, e.g. [`crate::gait::nominal_stance`]) plus [`Self::joint_offsets`],
    /// tripod B half a period ahead. No IK is involved, so `clamped` is all
    /// `false`; joint limits are the caller's job.
    pub fn joint_targets(&self, t: f64, nominal: &[JointAngles; NUM_LEGS]) -> JointTargets {
        let mut angles = *nominal;
        for (leg, q) in angles.iter_mut().enumerate() {
            let tau = t + tripod_phase_offset_s(leg, self.period_s);
            let offsets = self.joint_offsets(tau, is_right(leg));
            for (angle, offset) in q.iter_mut().zip(offsets) {
                *angle += offset;
            }
        }
        JointTargets {
            angles,
            clamped: [false; NUM_LEGS],
        }
    }

    /// Checks |A| <= pi/2, B in [0, pi/2] and period > 0; errors name
    /// `{prefix}.root_amplitude_rad` etc.
    pub fn validate(&self, prefix: &str) -> Result<()> {
        let a = self.root_amplitude_rad;
        if !(-FRAC_PI_2..=FRAC_PI_2).contains(&a) {
            let reason = format!("must be in [-pi/2, pi/2] rad (got {a})");
            return Err(CoreError::config(
                field_name(prefix, "root_amplitude_rad"),
                reason,
            ));
        }
        let b = self.hip_amplitude_rad;
        if !(0.0..=FRAC_PI_2).contains(&b) {
            let reason = format!("must be in [0, pi/2] rad (got {b})");
            return Err(CoreError::config(
                field_name(prefix, "hip_amplitude_rad"),
                reason,
            ));
        }
        require_positive(&field_name(prefix, "period_s"), self.period_s, "s")
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gait::nominal_stance;
    use crate::robot::kinematics::{forward_kinematics, LegLengths};
    use crate::robot::mount::LegMount;
    use std::sync::LazyLock;

    /// The shipped robot (`configs/robot.toml`); tests may use any layer.
    static ROBOT: LazyLock<crate::RobotConfig> = LazyLock::new(crate::RobotConfig::default);
    static LENGTHS: LazyLock<LegLengths> = LazyLock::new(|| ROBOT.leg);

    fn default_mounts() -> [LegMount; NUM_LEGS] {
        ROBOT.mounts
    }
    const FOOT: [f64; 3] = [0.096, 0.0, -0.077];

    /// `n` times evenly spread over one period.
    fn times(g: &TurnGait, n: usize) -> impl Iterator<Item = f64> + '_ {
        (0..n).map(move |k| g.period_s * k as f64 / n as f64)
    }

    #[test]
    fn offsets_are_continuous() {
        let g = ROBOT.gait.turn;
        let n = 100_000;
        let dt = g.period_s / n as f64;
        // |d/dt| <= omega A and 2 omega B; allow a margin.
        let omega = PI / g.period_s;
        let bound = 1.01 * dt * omega * (g.root_amplitude_rad + 2.0 * g.hip_amplitude_rad);
        for right in [true, false] {
            for k in 0..=n {
                let t = k as f64 * dt;
                let (a, b) = (g.joint_offsets(t, right), g.joint_offsets(t + dt, right));
                assert!(
                    (0..3).all(|i| (a[i] - b[i]).abs() <= bound),
                    "t {t}: {a:?} {b:?}"
                );
            }
        }
        // Exactly at the swing/stance boundary and at the wrap.
        let half = g.joint_offsets(0.5 * g.period_s, true);
        let before = g.joint_offsets(0.5 * g.period_s - 1e-12, true);
        assert!((0..3).all(|i| (half[i] - before[i]).abs() < 1e-9));
        let end = g.joint_offsets(g.period_s - 1e-12, false);
        assert!(end.iter().all(|v| v.abs() < 1e-9));
    }

    #[test]
    fn root_stays_within_a_with_the_side_sign_and_hip_lifts_only_in_swing() {
        let g = ROBOT.gait.turn;
        let a = g.root_amplitude_rad;
        for t in times(&g, 1000) {
            let right = g.joint_offsets(t, true);
            let left = g.joint_offsets(t, false);
            assert!((0.0..=a).contains(&right[0]), "t {t}");
            assert!((-a..=0.0).contains(&left[0]), "t {t}");
            assert_eq!(right[0], -left[0]);
            assert_eq!((right[1], right[2]), (left[1], left[2]));
            if t < 0.5 * g.period_s {
                assert!(right[1] >= 0.0 && right[1] <= g.hip_amplitude_rad);
            } else {
                assert_eq!(right[1], 0.0, "t {t}: lifted in stance");
            }
            assert_eq!(right[2], 0.0);
        }
        let top = g.joint_offsets(0.5 * g.period_s, true);
        assert!((top[0] - a).abs() < 1e-12);
        let lift = g.joint_offsets(0.25 * g.period_s, true);
        assert!((lift[1] - g.hip_amplitude_rad).abs() < 1e-12);
    }

    #[test]
    fn tripod_a_starts_at_the_nominal_stance() {
        let g = ROBOT.gait.turn;
        let nominal = nominal_stance(&LENGTHS, FOOT);
        let targets = g.joint_targets(0.0, &nominal);
        for leg in [0, 2, 4] {
            assert_eq!(targets.angles[leg], nominal[leg]);
        }
        // Tripod B starts its stance, root out at +-A.
        for leg in [1, 3, 5] {
            let want = if is_right(leg) { 1.0 } else { -1.0 } * g.root_amplitude_rad;
            assert!((targets.angles[leg][0] - nominal[leg][0] - want).abs() < 1e-12);
        }
        assert_eq!(targets.clamped, [false; NUM_LEGS]);
    }

    /// z of r x dr/dt for `leg`'s foot about the body centre (body frame) at time t.
    fn foot_yaw_rate(g: &TurnGait, leg: usize, t: f64) -> f64 {
        let mounts = default_mounts();
        let nominal = nominal_stance(&LENGTHS, FOOT);
        let foot = |t: f64| {
            let q = g.joint_targets(t, &nominal).angles[leg];
            mounts[leg].leg_to_body(leg, forward_kinematics(&LENGTHS, q))
        };
        let dt = 1e-6;
        let (r, next) = (foot(t), foot(t + dt));
        r[0] * (next[1] - r[1]) / dt - r[1] * (next[0] - r[0]) / dt
    }

    #[test]
    fn stance_feet_sweep_clockwise_so_the_body_turns_left() {
        let g = ROBOT.gait.turn;
        let mut checked = 0;
        for leg in 0..NUM_LEGS {
            for t in times(&g, 40) {
                let tau = wrap_phase(t + tripod_phase_offset_s(leg, g.period_s), g.period_s);
                // Stance only (the touch-down instant excluded): in swing the
                // hip's lift also moves the foot.
                if tau > 0.5 * g.period_s + 0.01 {
                    let rate = foot_yaw_rate(&g, leg, t);
                    assert!(
                        rate < 0.0,
                        "leg {} at t {t}: stance foot turns {rate}",
                        leg + 1
                    );
                    checked += 1;
                }
            }
        }
        assert_eq!(checked, 6 * 19);
    }

    #[test]
    fn validation_names_the_field() {
        let g = ROBOT.gait.turn;
        assert_eq!(g.validate("gait.turn"), Ok(()));
        let cases = [
            (
                TurnGait {
                    root_amplitude_rad: 2.0,
                    ..g
                },
                "gait.turn.root_amplitude_rad",
            ),
            (
                TurnGait {
                    root_amplitude_rad: f64::NAN,
                    ..g
                },
                "gait.turn.root_amplitude_rad",
            ),
            (
                TurnGait {
                    hip_amplitude_rad: -0.1,
                    ..g
                },
                "gait.turn.hip_amplitude_rad",
            ),
            (TurnGait { period_s: 0.0, ..g }, "gait.turn.period_s"),
        ];
        for (bad, want) in cases {
            assert!(
                matches!(bad.validate("gait.turn"),
                Err(CoreError::Config { field, .. }) if field == want),
                "{bad:?}"
            );
        }
    }
}
