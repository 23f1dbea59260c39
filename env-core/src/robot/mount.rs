//! Where each leg sits on the body, and the mirrored leg frames of the paper.
//!
//! Legs are numbered 1-6 clockwise seen from above, starting right-front
//! (1 RF, 2 RM, 3 RR, 4 LR, 5 LM, 6 LF); in code `leg` is the 0-based index and
//! `leg < 3` is the right side. Body frame: x forward, y left, z up, origin at
//! the body centre. A leg frame (see [`crate::robot::kinematics`]) has x
//! outward, y toward the walking direction, z up: right-handed on the right
//! side, left-handed (mirrored) on the left, so the same joint angles mean the
//! same motion on both sides.

use crate::error::{CoreError, Result};
use crate::validate::{field_name, require_finite};

/// Number of legs.
pub const NUM_LEGS: usize = 6;

/// `true` for the right legs 1-3 (indices 0..3), `false` for the left legs 4-6.
pub fn is_right(leg: usize) -> bool {
    debug_assert!(leg < NUM_LEGS, "leg index {leg} out of range");
    leg < 3
}

/// Pose of one leg's root (alpha) joint on the body.
#[derive(Clone, Copy, Debug, PartialEq, serde::Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct LegMount {
    /// Root joint position in the body frame, in m (defaults: [`default_mounts`]).
    pub position_m: [f64; 3],
    /// Angle in rad of the leg's outward x axis away from the body's lateral
    /// direction, positive toward the front on both sides (mirrored), |yaw| < pi/2
    /// (defaults: +30 deg front, 0 middle, -30 deg rear legs).
    pub yaw_rad: f64,
}

impl LegMount {
    /// The leg frame's axes `[u, v, z]` (x, y, z of the leg) in body coordinates.
    ///
    /// Right: u = (sin yaw, -cos yaw, 0), v = (cos yaw, sin yaw, 0);
    /// left: u = (sin yaw, cos yaw, 0), v = (cos yaw, -sin yaw, 0); z = (0, 0, 1).
    pub fn leg_axes(&self, leg: usize) -> [[f64; 3]; 3] {
        let (sin, cos) = self.yaw_rad.sin_cos();
        let side = if is_right(leg) { -1.0 } else { 1.0 };
        [
            [sin, side * cos, 0.0],
            [cos, -side * sin, 0.0],
            [0.0, 0.0, 1.0],
        ]
    }

    /// A point given in the leg frame (m), in body coordinates (m).
    pub fn leg_to_body(&self, leg: usize, p_leg: [f64; 3]) -> [f64; 3] {
        let d = self.direction_leg_to_body(leg, p_leg);
        [0, 1, 2].map(|i| self.position_m[i] + d[i])
    }

    /// A point given in body coordinates (m), in the leg frame (m).
    pub fn body_to_leg(&self, leg: usize, p_body: [f64; 3]) -> [f64; 3] {
        let d = [0, 1, 2].map(|i| p_body[i] - self.position_m[i]);
        self.direction_body_to_leg(leg, d)
    }

    /// A direction (free vector) given in the leg frame, in body coordinates.
    pub fn direction_leg_to_body(&self, leg: usize, d_leg: [f64; 3]) -> [f64; 3] {
        let axes = self.leg_axes(leg);
        [0, 1, 2].map(|i| (0..3).map(|k| d_leg[k] * axes[k][i]).sum())
    }

    /// A direction (free vector) given in body coordinates, in the leg frame.
    pub fn direction_body_to_leg(&self, leg: usize, d_body: [f64; 3]) -> [f64; 3] {
        self.leg_axes(leg).map(|axis| dot(axis, d_body))
    }

    /// The root joint's rotation axis in body coordinates: +z for right legs,
    /// -z for left legs, so that positive alpha turns the foot from u toward v
    /// (outward toward the walking direction) on both sides.
    pub fn alpha_axis_body(&self, leg: usize) -> [f64; 3] {
        let sign = if is_right(leg) { 1.0 } else { -1.0 };
        [0.0, 0.0, sign]
    }

    /// Checks that the position is finite and |yaw| < pi/2; errors name
    /// `{prefix}.position_m` / `{prefix}.yaw_rad`.
    pub fn validate(&self, prefix: &str) -> Result<()> {
        require_finite(&field_name(prefix, "position_m"), &self.position_m, "m")?;
        let half_pi = std::f64::consts::FRAC_PI_2;
        if self.yaw_rad.is_finite() && self.yaw_rad.abs() < half_pi {
            return Ok(());
        }
        Err(CoreError::config(
            field_name(prefix, "yaw_rad"),
            format!(
                "must be finite with |yaw| < pi/2 rad (got {})",
                self.yaw_rad
            ),
        ))
    }
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::kinematics::{forward_kinematics, LegLengths};

    /// The shipped mounts (`configs/robot.toml`; the paper gives no numbers).
    fn default_mounts() -> [LegMount; NUM_LEGS] {
        crate::RobotConfig::default().mounts
    }

    fn close(a: [f64; 3], b: [f64; 3], tol: f64) -> bool {
        (0..3).all(|i| (a[i] - b[i]).abs() < tol)
    }

    const POINTS: [[f64; 3]; 4] = [
        [0.0, 0.0, 0.0],
        [0.096, 0.0, -0.077],
        [0.1, 0.05, -0.02],
        [-0.3, 0.2, 0.4],
    ];

    #[test]
    fn body_leg_round_trips() {
        for (leg, mount) in default_mounts().iter().enumerate() {
            for p in POINTS {
                let there_and_back = mount.body_to_leg(leg, mount.leg_to_body(leg, p));
                assert!(close(there_and_back, p, 1e-15), "leg {leg}: {p:?}");
                let back_and_there = mount.leg_to_body(leg, mount.body_to_leg(leg, p));
                assert!(close(back_and_there, p, 1e-15), "leg {leg}: {p:?}");
                let dir = mount.direction_leg_to_body(leg, mount.direction_body_to_leg(leg, p));
                assert!(close(dir, p, 1e-15), "leg {leg}: {p:?}");
            }
        }
    }

    #[test]
    fn axes_are_orthonormal_right_handed_on_the_right_mirrored_on_the_left() {
        for (leg, mount) in default_mounts().iter().enumerate() {
            let [u, v, z] = mount.leg_axes(leg);
            for (a, b) in [(u, v), (v, z), (z, u)] {
                assert!(dot(a, b).abs() < 1e-15);
            }
            for a in [u, v, z] {
                assert!((dot(a, a) - 1.0).abs() < 1e-15);
            }
            let handedness = u[0] * v[1] - u[1] * v[0];
            let want = if is_right(leg) { 1.0 } else { -1.0 };
            assert!((handedness - want).abs() < 1e-15, "leg {leg}");
        }
    }

    #[test]
    fn left_legs_mirror_the_right_legs() {
        let mounts = default_mounts();
        // Leg 1 <-> 6, 2 <-> 5, 3 <-> 4.
        for right in 0..3 {
            let left = 5 - right;
            let (r, l) = (mounts[right], mounts[left]);
            assert_eq!(r.yaw_rad, l.yaw_rad);
            let mirror = |p: [f64; 3]| [p[0], -p[1], p[2]];
            assert_eq!(mirror(r.position_m), l.position_m);
            for p in POINTS {
                let want = mirror(r.leg_to_body(right, p));
                assert!(
                    close(l.leg_to_body(left, p), want, 1e-15),
                    "legs {right}/{left}"
                );
            }
        }
    }

    #[test]
    fn yaw_zero_right_leg_points_outward_and_walks_forward() {
        let mount = default_mounts()[1];
        let [u, v, z] = mount.leg_axes(1);
        assert!(close(u, [0.0, -1.0, 0.0], 1e-15));
        assert!(close(v, [1.0, 0.0, 0.0], 1e-15));
        assert_eq!(z, [0.0, 0.0, 1.0]);
        let [u, v, _] = default_mounts()[4].leg_axes(4);
        assert!(close(u, [0.0, 1.0, 0.0], 1e-15));
        assert!(close(v, [1.0, 0.0, 0.0], 1e-15));
    }

    #[test]
    fn positive_yaw_turns_the_leg_toward_the_front() {
        let mounts = default_mounts();
        for leg in [0, 5] {
            assert!(mounts[leg].leg_axes(leg)[0][0] > 0.4, "leg {leg} front");
        }
        for leg in [2, 3] {
            assert!(mounts[leg].leg_axes(leg)[0][0] < -0.4, "leg {leg} rear");
        }
    }

    #[test]
    fn positive_alpha_moves_the_foot_about_the_alpha_axis_toward_v() {
        let lengths = LegLengths {
            l1_m: 0.03,
            l2_m: 0.07,
            l3_m: 0.1,
        };
        let step = 1e-6;
        for (leg, mount) in default_mounts().iter().enumerate() {
            let foot = |alpha: f64| {
                mount.leg_to_body(leg, forward_kinematics(&lengths, [alpha, 0.3, -1.8]))
            };
            let (p0, p1) = (foot(0.0), foot(step));
            let moved = [0, 1, 2].map(|i| (p1[i] - p0[i]) / step);
            let axis = mount.alpha_axis_body(leg);
            let lever = [0, 1, 2].map(|i| p0[i] - mount.position_m[i]);
            let want = [
                axis[1] * lever[2] - axis[2] * lever[1],
                axis[2] * lever[0] - axis[0] * lever[2],
                axis[0] * lever[1] - axis[1] * lever[0],
            ];
            assert!(close(moved, want, 1e-6), "leg {leg}: {moved:?} vs {want:?}");
            let v = mount.leg_axes(leg)[1];
            assert!(dot(moved, v) > 0.0, "leg {leg}");
        }
    }

    #[test]
    fn validation_rejects_bad_mounts() {
        for (i, mount) in default_mounts().iter().enumerate() {
            assert_eq!(mount.validate(&format!("mounts[{i}]")), Ok(()));
        }
        let sideways = LegMount {
            position_m: [0.0; 3],
            yaw_rad: 2.0,
        };
        assert!(matches!(sideways.validate("mounts[0]"),
            Err(CoreError::Config { field, .. }) if field == "mounts[0].yaw_rad"));
        let lost = LegMount {
            position_m: [0.0, f64::NAN, 0.0],
            yaw_rad: 0.0,
        };
        assert!(matches!(lost.validate("mounts[2]"),
            Err(CoreError::Config { field, .. }) if field == "mounts[2].position_m"));
    }
}
