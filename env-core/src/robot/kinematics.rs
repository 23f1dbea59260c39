//! Single-leg kinematics in the paper's leg frame: forward eq. (1)-(3), inverse eq. (4).
//!
//! The leg frame is the paper's (Liu et al. 2020, section 2, "the same for legs
//! 1-6"): origin at the root (alpha) joint, x outward along the leg's mount
//! direction, y toward the walking direction, z up; mirrored for the left legs
//! (see [`crate::robot::mount`]). Angles are `[alpha, beta, gamma]` (root, hip,
//! knee) in rad; `beta > 0` raises the femur and the knee works on the
//! `gamma <= 0` branch (knee up, foot below).

use crate::error::{CoreError, Result};
use crate::validate::{field_name, require_positive};

/// Link lengths of one leg, in m (the same for all six legs).
///
/// The paper does not give them; the defaults used by `configs/robot.toml`
/// (`0.030`, `0.070`, `0.100` m) fit its 420 x 380 x 160 mm envelope and its
/// nominal foot (96, 0, -77) mm.
#[derive(Clone, Copy, Debug, PartialEq, serde::Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct LegLengths {
    /// Root link (coxa) L1 in m, from the alpha axis to the hip axis, > 0.
    pub l1_m: f64,
    /// Hip link (femur) L2 in m, from the hip axis to the knee axis, > 0.
    pub l2_m: f64,
    /// Knee link (tibia) L3 in m, from the knee axis to the foot, > 0.
    pub l3_m: f64,
}

impl LegLengths {
    /// Checks that every length is finite and > 0; errors name `{prefix}.l1_m` etc.
    pub fn validate(&self, prefix: &str) -> Result<()> {
        require_positive(&field_name(prefix, "l1_m"), self.l1_m, "m")?;
        require_positive(&field_name(prefix, "l2_m"), self.l2_m, "m")?;
        require_positive(&field_name(prefix, "l3_m"), self.l3_m, "m")
    }

    /// Inner radius |L2 - L3| in m of the knee's reachable annulus around the hip axis.
    pub fn min_reach_m(&self) -> f64 {
        (self.l2_m - self.l3_m).abs()
    }

    /// Outer radius L2 + L3 in m of the knee's reachable annulus around the hip axis.
    pub fn max_reach_m(&self) -> f64 {
        self.l2_m + self.l3_m
    }
}

/// Joint angles `[alpha, beta, gamma]` (root, hip, knee) in rad, paper eq. (1)-(4).
pub type JointAngles = [f64; 3];

/// Foot position `[x, y, z]` in m in the leg frame for joint angles `q`, eq. (2).
pub fn forward_kinematics(lengths: &LegLengths, q: JointAngles) -> [f64; 3] {
    let [alpha, beta, gamma] = q;
    let LegLengths { l1_m, l2_m, l3_m } = *lengths;
    // eq. (2): the fourth column of eq. (1).
    let reach = l1_m + l2_m * beta.cos() + l3_m * (beta + gamma).cos();
    [
        alpha.cos() * reach,
        alpha.sin() * reach,
        l2_m * beta.sin() + l3_m * (beta + gamma).sin(),
    ]
}

/// The result of [`inverse_kinematics`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IkSolution {
    /// Joint angles in rad: alpha and beta in (-pi, pi], gamma in [-pi, 0].
    pub angles: JointAngles,
    /// `true` when the target was unreachable (or not finite) and was moved
    /// onto the workspace boundary first; `angles` then reach that point.
    pub clamped: bool,
}

/// Slack in m before a target on the annulus boundary counts as clamped (rounding).
const REACH_TOLERANCE_M: f64 = 1e-12;

/// Joint angles that put the foot at `target` (m, leg frame), eq. (4), knee-up branch.
///
/// A target outside the annulus `|L2 - L3| <= d <= L2 + L3` (`d` = distance
/// from the hip axis in the leg's vertical plane) is moved radially onto it, to
/// the nearest reachable point of that plane, and `clamped` is set. The angles
/// are finite for every input; non-finite components are replaced (NaN by 0,
/// infinities by +-`f64::MAX`) and flagged as clamped.
pub fn inverse_kinematics(lengths: &LegLengths, target: [f64; 3]) -> IkSolution {
    let (target, sanitised) = sanitise(target);
    let [x, y, z] = target;
    // eq. (4), alpha = atan2(y, x): the vertical plane of the leg. atan2(0, 0) = 0.
    let alpha = y.atan2(x);
    // Hip-plane coordinates: rho horizontal from the hip axis, z vertical. hypot
    // and atan2 stay finite (or +inf for rho) where a squared sum would overflow.
    let rho = x.hypot(y) - lengths.l1_m;
    let elevation = z.atan2(rho);
    let distance = rho.hypot(z);
    let (reach, out_of_reach) = clamp_reach(lengths, distance);
    let gamma = knee_angle(lengths, reach);
    let beta = wrap_angle(elevation - knee_offset(lengths, gamma));
    IkSolution {
        angles: [alpha, beta, gamma],
        clamped: sanitised || out_of_reach,
    }
}

/// Replaces NaN by 0 and infinities by +-`f64::MAX`; `true` if anything changed.
fn sanitise(target: [f64; 3]) -> ([f64; 3], bool) {
    let finite = target.map(|v| {
        if v.is_nan() {
            0.0
        } else {
            v.clamp(f64::MIN, f64::MAX)
        }
    });
    (finite, target.iter().any(|v| !v.is_finite()))
}

/// The hip-to-foot distance moved into the annulus, and whether it had to move.
fn clamp_reach(lengths: &LegLengths, distance: f64) -> (f64, bool) {
    let (min, max) = (lengths.min_reach_m(), lengths.max_reach_m());
    let outside = distance > max + REACH_TOLERANCE_M || distance < min - REACH_TOLERANCE_M;
    // max/min rather than clamp: no panic on unvalidated (NaN) lengths.
    (distance.max(min).min(max), outside)
}

/// Knee angle gamma <= 0 for a hip-to-foot distance `reach`, eq. (4), law of cosines.
///
/// The paper prints `gamma = +arccos(...)`; with our sign convention (beta > 0
/// raises the femur) the knee-up branch is the negative root.
fn knee_angle(lengths: &LegLengths, reach: f64) -> f64 {
    let LegLengths { l2_m, l3_m, .. } = *lengths;
    let cos_gamma = (reach * reach - l2_m * l2_m - l3_m * l3_m) / (2.0 * l2_m * l3_m);
    -cos_gamma.clamp(-1.0, 1.0).acos()
}

/// Angle of the hip-to-foot line above the femur for a knee angle `gamma`.
///
/// In the hip plane `rho + i z = e^{i beta} (L2 + L3 e^{i gamma})`, so
/// `beta = atan2(z, rho) - atan2(L3 sin gamma, L2 + L3 cos gamma)`. The paper's
/// eq. (4) prints `beta = pi + arcsin(z / d) - arctan(L3 sin gamma / (L2 + L3 cos gamma))`
/// with `d = sqrt((L3 cos gamma + L2)^2 + (L3 sin gamma)^2)`, the hip-to-foot
/// distance. For `rho >= 0`, `arcsin(z / d) = atan2(z, rho)`; where
/// `L2 + L3 cos gamma < 0`, `arctan` and `atan2` differ by pi, so there
/// the printed formula equals ours (mod 2 pi), the `pi +` being that branch
/// correction. Elsewhere it is off by pi: the quadrant problem the paper's own
/// note tells us to solve with atan2, which is what this does.
fn knee_offset(lengths: &LegLengths, gamma: f64) -> f64 {
    let LegLengths { l2_m, l3_m, .. } = *lengths;
    (l3_m * gamma.sin()).atan2(l2_m + l3_m * gamma.cos())
}

/// Wraps an angle in rad into (-pi, pi].
pub(crate) fn wrap_angle(angle: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    let wrapped = (angle + PI).rem_euclid(TAU) - PI;
    if wrapped <= -PI {
        wrapped + TAU
    } else {
        wrapped
    }
}

/// Joint ranges `[min, max]` in rad, the same for all six legs, in the leg frame.
///
/// `configs/robot.toml` defaults (`[joint_limits]`): alpha
/// `[-75, 75]` deg, beta `[-20, 80]` deg, gamma `[-135, -5]` deg (the paper gives
/// none; these keep the knee-up branch and the foot off the root axis).
#[derive(Clone, Copy, Debug, PartialEq, serde::Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct JointLimits {
    /// Root joint range `[min, max]` in rad, within [-pi, pi].
    pub alpha_rad: [f64; 2],
    /// Hip joint range `[min, max]` in rad, within [-pi, pi].
    pub beta_rad: [f64; 2],
    /// Knee joint range `[min, max]` in rad, within [-pi, pi].
    pub gamma_rad: [f64; 2],
}

impl JointLimits {
    /// The three ranges in joint order, with their field names.
    fn named_ranges(&self) -> [(&'static str, [f64; 2]); 3] {
        [
            ("alpha_rad", self.alpha_rad),
            ("beta_rad", self.beta_rad),
            ("gamma_rad", self.gamma_rad),
        ]
    }

    /// The three ranges `[alpha, beta, gamma]`, each `[min, max]` in rad.
    pub fn ranges(&self) -> [[f64; 2]; 3] {
        [self.alpha_rad, self.beta_rad, self.gamma_rad]
    }

    /// `q` with each angle clamped into its range, and whether any angle moved.
    ///
    /// A NaN angle becomes the range's lower bound (and counts as clamped).
    pub fn clamp(&self, q: JointAngles) -> (JointAngles, bool) {
        let ranges = self.named_ranges();
        let mut clamped = false;
        let mut out = q;
        for (angle, (_, [min, max])) in out.iter_mut().zip(ranges) {
            // max/min rather than clamp: no panic on unvalidated (reversed, NaN) limits.
            let inside = if angle.is_nan() {
                min
            } else {
                angle.max(min).min(max)
            };
            clamped |= inside != *angle;
            *angle = inside;
        }
        (out, clamped)
    }

    /// `true` if every angle of `q` lies in its range (bounds included).
    pub fn contains(&self, q: JointAngles) -> bool {
        self.ranges()
            .iter()
            .zip(q)
            .all(|([min, max], angle)| (*min..=*max).contains(&angle))
    }

    /// Checks that each range is finite, inside [-pi, pi] and has min <= max.
    pub fn validate(&self, prefix: &str) -> Result<()> {
        use std::f64::consts::PI;
        for (name, [min, max]) in self.named_ranges() {
            let field = field_name(prefix, name);
            for bound in [min, max] {
                if !(-PI..=PI).contains(&bound) {
                    let reason =
                        format!("bounds must be finite and in [-pi, pi] rad (got {bound})");
                    return Err(CoreError::config(field, reason));
                }
            }
            if min > max {
                let reason = format!("must be [min, max] with min <= max (got [{min}, {max}])");
                return Err(CoreError::config(field, reason));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const DEG: f64 = std::f64::consts::PI / 180.0;
    use std::sync::LazyLock;

    /// The shipped robot's legs (`configs/robot.toml`); tests may use any layer.
    static LENGTHS: LazyLock<LegLengths> = LazyLock::new(|| crate::RobotConfig::default().leg);
    static LIMITS: LazyLock<JointLimits> =
        LazyLock::new(|| crate::RobotConfig::default().joint_limits);

    /// `n + 1` evenly spaced values from `a` to `b`.
    fn grid(a: f64, b: f64, n: usize) -> impl Iterator<Item = f64> + Clone {
        (0..=n).map(move |i| a + (b - a) * i as f64 / n as f64)
    }

    fn distance(a: [f64; 3], b: [f64; 3]) -> f64 {
        (0..3).map(|i| (a[i] - b[i]).powi(2)).sum::<f64>().sqrt()
    }

    /// (rho, z) of a leg-frame point: the hip plane.
    fn hip_plane(p: [f64; 3]) -> (f64, f64) {
        (p[0].hypot(p[1]) - LENGTHS.l1_m, p[2])
    }

    #[test]
    fn fk_matches_eq2_at_simple_poses() {
        let straight = forward_kinematics(&LENGTHS, [0.0, 0.0, 0.0]);
        assert!(distance(straight, [0.2, 0.0, 0.0]) < 1e-15);
        let knee_down = forward_kinematics(&LENGTHS, [90.0 * DEG, 0.0, -90.0 * DEG]);
        assert!(distance(knee_down, [0.0, 0.1, -0.1]) < 1e-15);
    }

    #[test]
    fn fk_of_ik_recovers_points_inside_the_workspace() {
        let mut checked = 0;
        let axis = grid(-0.2, 0.2, 24);
        for x in axis.clone() {
            for y in axis.clone() {
                for z in axis.clone() {
                    let p = [x, y, z];
                    let (rho, z_hip) = hip_plane(p);
                    let d = rho.hypot(z_hip);
                    let inside =
                        d > LENGTHS.min_reach_m() + 1e-4 && d < LENGTHS.max_reach_m() - 1e-4;
                    if !inside {
                        continue;
                    }
                    let ik = inverse_kinematics(&LENGTHS, p);
                    assert!(!ik.clamped, "{p:?} flagged clamped");
                    let back = forward_kinematics(&LENGTHS, ik.angles);
                    assert!(distance(back, p) < 1e-6, "{p:?} -> {back:?}");
                    checked += 1;
                }
            }
        }
        assert!(checked > 2000, "grid too sparse: {checked}");
    }

    #[test]
    fn ik_of_fk_recovers_angles_inside_the_limits() {
        let mut checked = 0;
        for alpha in grid(LIMITS.alpha_rad[0], LIMITS.alpha_rad[1], 10) {
            for beta in grid(LIMITS.beta_rad[0], LIMITS.beta_rad[1], 30) {
                for gamma in grid(LIMITS.gamma_rad[0], LIMITS.gamma_rad[1], 30) {
                    // No skip: the limits keep the foot off the alpha axis
                    // (RobotConfig::validate checks it), where atan2 would pick
                    // the other, equivalent solution.
                    let q = [alpha, beta, gamma];
                    let ik = inverse_kinematics(&LENGTHS, forward_kinematics(&LENGTHS, q));
                    assert!(!ik.clamped, "{q:?} flagged clamped");
                    for (got, want) in ik.angles.iter().zip(q) {
                        assert!((got - want).abs() < 1e-9, "{q:?} -> {:?}", ik.angles);
                    }
                    checked += 1;
                }
            }
        }
        assert_eq!(checked, 11 * 31 * 31);
    }

    /// Targets beyond the annulus land on its boundary, in the target's direction.
    fn assert_clamped_onto(target: [f64; 3], radius: f64) {
        let ik = inverse_kinematics(&LENGTHS, target);
        assert!(ik.clamped, "{target:?} not flagged");
        assert!(ik.angles.iter().all(|a| a.is_finite()));
        let foot = forward_kinematics(&LENGTHS, ik.angles);
        let (rho, z) = hip_plane(target);
        let d = rho.hypot(z);
        let want_rho = rho / d * radius;
        let want_z = z / d * radius;
        let want_reach = LENGTHS.l1_m + want_rho;
        let alpha = target[1].atan2(target[0]);
        let want = [alpha.cos() * want_reach, alpha.sin() * want_reach, want_z];
        assert!(
            distance(foot, want) < 1e-9,
            "{target:?} -> {foot:?}, want {want:?}"
        );
    }

    #[test]
    fn unreachable_targets_are_clamped_onto_the_boundary() {
        let far = LENGTHS.max_reach_m();
        let near = LENGTHS.min_reach_m();
        for target in [
            [0.5, 0.0, 0.0],
            [0.1, 0.2, -0.3],
            [-0.2, 0.1, 0.4],
            [0.03, -0.01, -0.5],
        ] {
            assert_clamped_onto(target, far);
        }
        for target in [
            [0.04, 0.0, 0.0],
            [0.035, 0.02, -0.01],
            [0.0, 0.045, 0.005],
            [0.05, 0.0, -0.01],
        ] {
            assert_clamped_onto(target, near);
        }
    }

    #[test]
    fn ik_is_finite_for_extreme_inputs() {
        let values = [
            0.0,
            -0.0,
            f64::MIN_POSITIVE,
            1e-300,
            -1e-12,
            0.03,
            -0.03,
            1.0,
            -1.0,
            1e10,
            -1e154,
            1e300,
            f64::MAX,
            f64::MIN,
        ];
        for &x in &values {
            for &y in &values {
                for &z in &values {
                    let ik = inverse_kinematics(&LENGTHS, [x, y, z]);
                    assert!(
                        ik.angles.iter().all(|a| a.is_finite()),
                        "{x} {y} {z}: {ik:?}"
                    );
                }
            }
        }
        // On the alpha axis, and on the hip axis (d = 0).
        for p in [[0.0, 0.0, -0.1], [0.0, 0.0, 0.0], [0.03, 0.0, 0.0]] {
            let ik = inverse_kinematics(&LENGTHS, p);
            assert!(ik.angles.iter().all(|a| a.is_finite()), "{p:?}: {ik:?}");
        }
    }

    #[test]
    fn ik_of_non_finite_input_is_finite_and_clamped() {
        for v in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            for p in [[v, 0.0, 0.0], [0.1, v, -0.05], [0.1, 0.0, v], [v, v, v]] {
                let ik = inverse_kinematics(&LENGTHS, p);
                assert!(ik.clamped, "{p:?}");
                assert!(ik.angles.iter().all(|a| a.is_finite()), "{p:?}: {ik:?}");
            }
        }
    }

    #[test]
    fn ik_at_equal_links_reaches_the_hip_axis() {
        let equal = LegLengths {
            l1_m: 0.03,
            l2_m: 0.08,
            l3_m: 0.08,
        };
        let ik = inverse_kinematics(&equal, [0.03, 0.0, 0.0]);
        assert!(!ik.clamped);
        assert!(ik.angles.iter().all(|a| a.is_finite()));
        assert!(distance(forward_kinematics(&equal, ik.angles), [0.03, 0.0, 0.0]) < 1e-9);
    }

    #[test]
    fn nominal_foot_is_reachable_and_inside_the_limits() {
        let foot = [0.096, 0.0, -0.077];
        let ik = inverse_kinematics(&LENGTHS, foot);
        assert!(!ik.clamped);
        assert!(
            LIMITS.contains(ik.angles),
            "{:?}",
            ik.angles.map(|a| a / DEG)
        );
        assert!(distance(forward_kinematics(&LENGTHS, ik.angles), foot) < 1e-12);
    }

    #[test]
    fn joint_limits_clamp_and_contain() {
        let inside = [0.0, 0.3, -1.0];
        assert!(LIMITS.contains(inside));
        assert_eq!(LIMITS.clamp(inside), (inside, false));
        let (clamped, moved) = LIMITS.clamp([2.0, -2.0, 0.0]);
        assert!(moved);
        assert_eq!(clamped, [75.0 * DEG, -20.0 * DEG, -5.0 * DEG]);
        assert!(LIMITS.contains(clamped));
        assert!(!LIMITS.contains([0.0, 0.0, f64::NAN]));
        let (from_nan, moved) = LIMITS.clamp([f64::NAN, 0.0, -1.0]);
        assert!(moved && LIMITS.contains(from_nan));
    }

    #[test]
    fn validation_names_the_field() {
        assert_eq!(LENGTHS.validate("leg"), Ok(()));
        let bad = LegLengths {
            l2_m: -0.01,
            ..*LENGTHS
        };
        assert_eq!(
            bad.validate("leg"),
            Err(CoreError::config("leg.l2_m", "must be > 0 m (got -0.01)"))
        );
        let nan = LegLengths {
            l3_m: f64::NAN,
            ..*LENGTHS
        };
        assert!(
            matches!(nan.validate("leg"), Err(CoreError::Config { field, .. }) if field == "leg.l3_m")
        );
        assert_eq!(LIMITS.validate("joint_limits"), Ok(()));
        let reversed = JointLimits {
            beta_rad: [1.0, -1.0],
            ..*LIMITS
        };
        assert!(matches!(reversed.validate("joint_limits"),
            Err(CoreError::Config { field, .. }) if field == "joint_limits.beta_rad"));
        let huge = JointLimits {
            gamma_rad: [-4.0, 0.0],
            ..*LIMITS
        };
        assert!(
            matches!(huge.validate(""), Err(CoreError::Config { field, .. }) if field == "gamma_rad")
        );
    }

    #[test]
    fn wrap_angle_lands_in_half_open_interval() {
        use std::f64::consts::PI;
        for a in [-3.0 * PI, -PI, 0.0, PI, 2.5 * PI, 7.0] {
            let w = wrap_angle(a);
            assert!(w > -PI && w <= PI, "{a} -> {w}");
            let turns = (a - w) / (2.0 * PI);
            assert!((turns - turns.round()).abs() < 1e-12, "{a} -> {w}");
        }
    }
}
