//! Straight walking: the compound-cycloid foot trajectory of eq. (5)-(7), one tripod at a time.

use super::{tripod_phase_offset_s, wrap_phase, JointTargets};
use crate::error::Result;
use crate::robot::kinematics::{inverse_kinematics, LegLengths};
use crate::robot::mount::{is_right, LegMount, NUM_LEGS};
use crate::validate::{field_name, require_finite, require_non_negative, require_positive};
use std::f64::consts::{PI, TAU};

/// The straight tripod gait of the paper (section 3.1, eq. 5-7).
///
/// Each foot swings forward by `S` along the walking direction while lifted by
/// up to `H`, then pushes back by `S` on the ground; both halves are cycloids,
/// so the foot starts and stops with zero velocity.
#[derive(Clone, Copy, Debug, PartialEq, serde::Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct StraightGait {
    /// Stride length S in m, >= 0 (default `0.095`, paper section 3.1: 95 mm).
    pub stride_length_m: f64,
    /// Step height H in m, >= 0 (default `0.025`, paper section 3.1: 25 mm).
    pub step_height_m: f64,
    /// Swing time in s, > 0: the lifted first branch of eq. (6)-(7), which the
    /// paper writes Tt (default `2.0`, paper section 3.1).
    pub swing_time_s: f64,
    /// Stance time in s, > 0: the second, on-ground branch of eq. (6)-(7), the
    /// paper's Ts (default `2.0`, paper section 3.1). A tripod gait keeps three
    /// feet down only when it is >= `swing_time_s`.
    pub stance_time_s: f64,
    /// Nominal foot (x0, y0, z0) in m in the leg frame, where the swing starts
    /// (default `[0.096, 0.0, -0.077]`, paper section 3.1: (96, 0, -77) mm).
    pub foot_nominal_m: [f64; 3],
}

/// Where one foot should be at one phase of the straight gait, eq. (6)-(7).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FootPlan {
    /// y of eq. (6) in m: along the walking direction, y0 included (y0 .. y0 + S).
    pub along_m: f64,
    /// z of eq. (7) in m: height, z0 included (z0 .. z0 + H).
    pub height_m: f64,
    /// d(along_m)/dt in m/s.
    pub along_velocity_m_s: f64,
    /// d(height_m)/dt in m/s.
    pub height_velocity_m_s: f64,
    /// `true` in the lifted first branch (the swing), `false` in the stance.
    pub in_swing: bool,
}

impl StraightGait {
    /// Cycle period T in s: swing time + stance time (default `4.0`).
    pub fn period_s(&self) -> f64 {
        self.swing_time_s + self.stance_time_s
    }

    /// Eq. (5)-(7): the foot's position along the walking direction and its
    /// height at time `tau` in s of the leg's own cycle, wrapped into `[0, T)`
    /// (a non-finite `tau` counts as 0). Eq. (5), x = x0, is constant.
    pub fn foot_plan(&self, tau: f64) -> FootPlan {
        let tau = wrap_phase(tau, self.period_s());
        if tau < self.swing_time_s {
            self.swing(tau / self.swing_time_s)
        } else {
            self.stance((tau - self.swing_time_s) / self.stance_time_s)
        }
    }

    /// First branches of eq. (6)-(7) at the swing fraction `s` in [0, 1].
    fn swing(&self, s: f64) -> FootPlan {
        let (big_s, h, t_t) = (self.stride_length_m, self.step_height_m, self.swing_time_s);
        let [_, y0, z0] = self.foot_nominal_m;
        let (sin, cos) = (TAU * s).sin_cos();
        // eq. (6), 0 <= t <= Tt
        let along_m = big_s * (s - sin / TAU) + y0;
        // eq. (7), 0 <= t < Tt
        let height_m = 0.5 * h * (1.0 - cos) + z0;
        FootPlan {
            along_m,
            height_m,
            along_velocity_m_s: big_s / t_t * (1.0 - cos),
            height_velocity_m_s: PI * h / t_t * sin,
            in_swing: true,
        }
    }

    /// Second branches of eq. (6)-(7) at the stance fraction `s` in [0, 1].
    fn stance(&self, s: f64) -> FootPlan {
        let (big_s, t_s) = (self.stride_length_m, self.stance_time_s);
        let [_, y0, z0] = self.foot_nominal_m;
        let (sin, cos) = (TAU * s).sin_cos();
        // eq. (6), Tt < t <= T
        let along_m = big_s * (1.0 - s + sin / TAU) + y0;
        FootPlan {
            along_m,
            // eq. (7), Tt < t <= T
            height_m: z0,
            along_velocity_m_s: big_s / t_s * (cos - 1.0),
            height_velocity_m_s: 0.0,
            in_swing: false,
        }
    }

    /// Foot target in m in `leg`'s frame at time `t` in s.
    ///
    /// The stride runs along the body's walking direction (+x body) whatever
    /// the mount's yaw: the target is (x0, y0, z(t)) + (y(t) - y0) f, with f the
    /// body's +x in the leg frame. For yaw 0, f = (0, 1, 0): exactly eq. (5)-(7).
    pub fn foot_target_leg(&self, t: f64, leg: usize, mount: &LegMount) -> [f64; 3] {
        let plan = self.foot_plan(t + tripod_phase_offset_s(leg, self.period_s()));
        let forward = mount.direction_body_to_leg(leg, [1.0, 0.0, 0.0]);
        let [x0, y0, _] = self.foot_nominal_m;
        let stride = plan.along_m - y0;
        [
            x0 + stride * forward[0],
            y0 + stride * forward[1],
            plan.height_m + stride * forward[2],
        ]
    }

    /// The 18 joint targets at time `t` in s: [`Self::foot_target_leg`] then the
    /// IK, eq. (4). Not clamped to joint limits; IK workspace clamping is reported.
    pub fn joint_targets(
        &self,
        t: f64,
        lengths: &LegLengths,
        mounts: &[LegMount; NUM_LEGS],
    ) -> JointTargets {
        Self::steered_joint_targets([self, self], t, lengths, mounts)
    }

    /// [`Self::joint_targets`] with the left legs 4-6 following `left` and the
    /// right legs 1-3 `right`: two strides steer the body (gait modulation's turn).
    pub fn steered_joint_targets(
        [left, right]: [&StraightGait; 2],
        t: f64,
        lengths: &LegLengths,
        mounts: &[LegMount; NUM_LEGS],
    ) -> JointTargets {
        let mut targets = JointTargets {
            angles: [[0.0; 3]; NUM_LEGS],
            clamped: [false; NUM_LEGS],
        };
        for (leg, mount) in mounts.iter().enumerate() {
            let gait = if is_right(leg) { right } else { left };
            let ik = inverse_kinematics(lengths, gait.foot_target_leg(t, leg, mount));
            targets.angles[leg] = ik.angles;
            targets.clamped[leg] = ik.clamped;
        }
        targets
    }

    /// Checks S, H >= 0, both times > 0 and a finite nominal foot; errors name
    /// `{prefix}.stride_length_m` etc. Reachability needs the leg: see the config.
    pub fn validate(&self, prefix: &str) -> Result<()> {
        let field = |name| field_name(prefix, name);
        require_non_negative(&field("stride_length_m"), self.stride_length_m, "m")?;
        require_non_negative(&field("step_height_m"), self.step_height_m, "m")?;
        require_positive(&field("swing_time_s"), self.swing_time_s, "s")?;
        require_positive(&field("stance_time_s"), self.stance_time_s, "s")?;
        require_finite(&field("foot_nominal_m"), &self.foot_nominal_m, "m")
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::CoreError;
    use crate::gait::nominal_stance;
    use std::sync::LazyLock;

    const DEG: f64 = PI / 180.0;
    /// The shipped robot (`configs/robot.toml`); tests may use any layer.
    static ROBOT: LazyLock<crate::RobotConfig> = LazyLock::new(crate::RobotConfig::default);
    static LENGTHS: LazyLock<LegLengths> = LazyLock::new(|| ROBOT.leg);

    fn default_mounts() -> [LegMount; NUM_LEGS] {
        ROBOT.mounts
    }

    fn gait() -> StraightGait {
        ROBOT.gait.straight
    }

    fn assert_same_position(a: FootPlan, b: FootPlan, tol: f64) {
        assert!((a.along_m - b.along_m).abs() < tol, "{a:?} vs {b:?}");
        assert!((a.height_m - b.height_m).abs() < tol, "{a:?} vs {b:?}");
    }

    /// `n` phases evenly spread over one period.
    fn phases(g: &StraightGait, n: usize) -> impl Iterator<Item = f64> + '_ {
        (0..n).map(move |k| g.period_s() * k as f64 / n as f64)
    }

    #[test]
    fn foot_is_continuous_at_every_phase_boundary() {
        let g = gait();
        // Branch ends meet exactly: swing -> stance and stance -> swing.
        assert_same_position(g.swing(1.0), g.stance(0.0), 1e-12);
        assert_same_position(g.stance(1.0), g.swing(0.0), 1e-12);
        // And through foot_plan, including the wrap at the period.
        let eps = 1e-10;
        let tt = g.swing_time_s;
        assert_same_position(g.foot_plan(tt - eps), g.foot_plan(tt), 1e-9);
        assert_same_position(g.foot_plan(g.period_s() - eps), g.foot_plan(0.0), 1e-9);
        assert_same_position(g.foot_plan(g.period_s()), g.foot_plan(0.0), 1e-15);
        assert_same_position(g.foot_plan(-eps), g.foot_plan(0.0), 1e-9);
    }

    #[test]
    fn vertical_velocity_is_zero_at_lift_off_and_touch_down() {
        let g = gait();
        let tt = g.swing_time_s;
        for plan in [
            g.foot_plan(0.0),
            g.swing(1.0),
            g.foot_plan(tt),
            g.foot_plan(g.period_s()),
        ] {
            assert!(plan.height_velocity_m_s.abs() < 1e-12, "{plan:?}");
            // The cycloid also starts and stops along the stride.
            assert!(plan.along_velocity_m_s.abs() < 1e-12, "{plan:?}");
        }
        // A tight finite difference agrees just inside each boundary.
        let h = 1e-7;
        for tau in [h, tt - h, tt + h, g.period_s() - h] {
            let dz = (g.foot_plan(tau + h).height_m - g.foot_plan(tau - h).height_m) / (2.0 * h);
            assert!(dz.abs() < 1e-6, "tau {tau}: {dz}");
        }
    }

    #[test]
    fn analytic_velocities_match_finite_differences() {
        let g = gait();
        let h = 1e-6;
        for tau in phases(&g, 40).map(|t| t + 0.013) {
            let (lo, hi) = (g.foot_plan(tau - h), g.foot_plan(tau + h));
            let plan = g.foot_plan(tau);
            let along = (hi.along_m - lo.along_m) / (2.0 * h);
            let height = (hi.height_m - lo.height_m) / (2.0 * h);
            assert!((along - plan.along_velocity_m_s).abs() < 1e-8, "tau {tau}");
            assert!(
                (height - plan.height_velocity_m_s).abs() < 1e-8,
                "tau {tau}"
            );
        }
    }

    #[test]
    fn stride_is_s_and_lift_is_h() {
        let g = gait();
        let [_, y0, z0] = g.foot_nominal_m;
        let (start, top, end) = (g.foot_plan(0.0), g.foot_plan(1.0), g.foot_plan(2.0));
        assert!((end.along_m - start.along_m - g.stride_length_m).abs() < 1e-9);
        assert!((top.height_m - z0 - g.step_height_m).abs() < 1e-9);
        let plans: Vec<FootPlan> = phases(&g, 4000).map(|t| g.foot_plan(t)).collect();
        let max_along = plans.iter().map(|p| p.along_m).fold(f64::MIN, f64::max);
        let min_along = plans.iter().map(|p| p.along_m).fold(f64::MAX, f64::min);
        let max_height = plans.iter().map(|p| p.height_m).fold(f64::MIN, f64::max);
        let min_height = plans.iter().map(|p| p.height_m).fold(f64::MAX, f64::min);
        assert!((max_along - min_along - g.stride_length_m).abs() < 1e-9);
        assert!((min_along - y0).abs() < 1e-12);
        assert!((max_height - z0 - g.step_height_m).abs() < 1e-9);
        assert!((min_height - z0).abs() < 1e-12);
        assert!(plans.iter().all(|p| p.in_swing || p.height_m == z0));
    }

    #[test]
    fn negative_and_late_times_wrap_into_the_period() {
        let g = gait();
        for tau in [0.3, 1.7, 2.5, 3.9] {
            let plan = g.foot_plan(tau);
            assert_same_position(g.foot_plan(tau - g.period_s()), plan, 1e-12);
            assert_same_position(g.foot_plan(tau + 10.0 * g.period_s()), plan, 1e-12);
        }
    }

    #[test]
    fn yaw_zero_is_exactly_eq_5_to_7() {
        let g = gait();
        let mount = default_mounts()[1];
        for t in phases(&g, 50) {
            let plan = g.foot_plan(t + 2.0); // leg 2 is tripod B
            let target = g.foot_target_leg(t, 1, &mount);
            let want = [g.foot_nominal_m[0], plan.along_m, plan.height_m];
            assert!(
                (0..3).all(|i| (target[i] - want[i]).abs() < 1e-15),
                "{target:?}"
            );
        }
    }

    #[test]
    fn stride_runs_along_body_x_for_yawed_legs() {
        let g = gait();
        let mounts = default_mounts();
        for leg in [0, 2, 3, 5] {
            let mount = &mounts[leg];
            let nominal = mount.leg_to_body(leg, g.foot_nominal_m);
            let mut min_x = f64::MAX;
            let mut max_x = f64::MIN;
            for t in phases(&g, 400) {
                let body = mount.leg_to_body(leg, g.foot_target_leg(t, leg, mount));
                assert!(
                    (body[1] - nominal[1]).abs() < 1e-12,
                    "leg {leg} drifts sideways"
                );
                let lift = body[2] - nominal[2];
                assert!((-1e-12..=g.step_height_m + 1e-12).contains(&lift));
                min_x = min_x.min(body[0]);
                max_x = max_x.max(body[0]);
            }
            assert!((min_x - nominal[0]).abs() < 1e-12, "leg {leg}");
            assert!(
                (max_x - min_x - g.stride_length_m).abs() < 1e-6,
                "leg {leg}"
            );
        }
    }

    #[test]
    fn tripods_run_half_a_period_apart() {
        let g = gait();
        let mounts = default_mounts();
        let half = 0.5 * g.period_s();
        // B leg = A leg's mirror partner: 6 <-> 1 (yaw +30), 2 <-> 5 (0), 4 <-> 3 (-30).
        for (b, a) in [(5, 0), (1, 4), (3, 2)] {
            for t in phases(&g, 37) {
                let tb = g.joint_targets(t, &LENGTHS, &mounts).angles[b];
                let ta = g.joint_targets(t + half, &LENGTHS, &mounts).angles[a];
                assert!(
                    (0..3).all(|i| (tb[i] - ta[i]).abs() < 1e-12),
                    "legs {a}/{b} at {t}"
                );
            }
        }
        // At t = 0 tripod A lifts off, tripod B touches down at the front.
        let front = g.foot_nominal_m[1] + g.stride_length_m;
        assert!(g.foot_plan(tripod_phase_offset_s(0, g.period_s())).in_swing);
        let b = g.foot_plan(tripod_phase_offset_s(1, g.period_s()));
        assert!(!b.in_swing && (b.along_m - front).abs() < 1e-12);
    }

    #[test]
    fn tripod_a_starts_at_the_nominal_stance() {
        let g = gait();
        let targets = g.joint_targets(0.0, &LENGTHS, &default_mounts());
        let nominal = nominal_stance(&LENGTHS, g.foot_nominal_m);
        for leg in [0, 2, 4] {
            assert!((0..3).all(|i| (targets.angles[leg][i] - nominal[leg][i]).abs() < 1e-12));
        }
    }

    #[test]
    fn default_gait_stays_reachable_and_inside_default_limits() {
        let g = gait();
        let limits = ROBOT.joint_limits;
        for t in phases(&g, 200) {
            let targets = g.joint_targets(t, &LENGTHS, &default_mounts());
            assert_eq!(targets.clamped, [false; NUM_LEGS], "t {t}");
            for q in targets.angles {
                assert!(limits.contains(q), "t {t}: {:?}", q.map(|a| a / DEG));
            }
        }
    }

    #[test]
    fn validation_names_the_field() {
        assert_eq!(gait().validate("gait.straight"), Ok(()));
        let backwards = StraightGait {
            stride_length_m: -0.01,
            ..gait()
        };
        assert_eq!(
            backwards.validate("gait.straight"),
            Err(CoreError::config(
                "gait.straight.stride_length_m",
                "must be >= 0 m (got -0.01)"
            ))
        );
        let instant = StraightGait {
            stance_time_s: 0.0,
            ..gait()
        };
        assert!(matches!(instant.validate("g"),
            Err(CoreError::Config { field, .. }) if field == "g.stance_time_s"));
        let lost = StraightGait {
            foot_nominal_m: [0.1, f64::INFINITY, 0.0],
            ..gait()
        };
        assert!(matches!(lost.validate("g"),
            Err(CoreError::Config { field, .. }) if field == "g.foot_nominal_m"));
    }
}
