//! The body's pose and velocity, with the quaternion helpers the observation needs.

use rapier3d::prelude::*;

/// Body pose and velocity in the world frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BodyState {
    /// Position of the torso's centre (its centre of mass) in m.
    pub position_m: [f64; 3],
    /// Roll, pitch, yaw in rad (yaw about world z, then pitch, then roll).
    pub rpy_rad: [f64; 3],
    /// Linear velocity in m/s, world frame.
    pub linvel_m_s: [f64; 3],
    /// Angular velocity in rad/s, world frame.
    pub angvel_rad_s: [f64; 3],
    /// Orientation as a unit quaternion `[x, y, z, w]`.
    pub rotation_xyzw: [f64; 4],
}

impl BodyState {
    /// `v` (world frame) expressed in the body frame.
    pub fn world_to_body(&self, v: [f64; 3]) -> [f64; 3] {
        let [x, y, z, w] = self.rotation_xyzw;
        // Rotate by the conjugate quaternion: v' = v + w t + r x t, t = 2 r x v, r = -(x, y, z).
        let r = [-x, -y, -z];
        let t = cross(r, v).map(|c| 2.0 * c);
        let rt = cross(r, t);
        [0, 1, 2].map(|i| v[i] + w * t[i] + rt[i])
    }

    /// Angle in rad between the body's up axis and world up.
    pub fn tilt_rad(&self) -> f64 {
        let up = self.world_to_body([0.0, 0.0, 1.0]);
        up[2].clamp(-1.0, 1.0).acos()
    }

    /// Whether every number is finite.
    pub fn is_finite(&self) -> bool {
        let vectors = [self.position_m, self.linvel_m_s, self.angvel_rad_s];
        vectors
            .iter()
            .flatten()
            .chain(&self.rotation_xyzw)
            .all(|v| v.is_finite())
    }
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

pub(super) fn to_vector(v: [f64; 3]) -> Vector {
    Vector::new(v[0] as Real, v[1] as Real, v[2] as Real)
}

pub(super) fn to_array(v: Vector) -> [f64; 3] {
    [v.x as f64, v.y as f64, v.z as f64]
}
