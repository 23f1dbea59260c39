//! The camera that follows the robot: its config and its pinhole projection.

use rapier3d::math::Vector;
use serde::{Deserialize, Serialize};

use crate::error::{CoreError, Result};
use crate::validate::{field_name, require_finite, require_in_range};

/// Nearest distance in m at which anything is drawn (the near clipping plane).
pub const NEAR_PLANE_M: f32 = 0.01;
/// Largest image side in pixels [`CameraConfig::validate`] accepts.
pub const MAX_IMAGE_SIDE_PX: usize = 8192;

/// Where the camera looks from, and the image it makes.
///
/// The camera aims at the body's centre from `distance_m` away. Its viewing
/// direction is fixed in the world (it does not turn with the robot), so a
/// turn is seen as a turn: `azimuth_rad` is that direction's heading,
/// counter-clockwise from world +x (0 looks along the straight road from
/// behind the start, pi/2 looks along +y from the robot's right), and
/// `elevation_rad` is how far it looks down.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CameraConfig {
    /// Distance in m from the camera to the body centre, in [0.1, 50] (default `1.0`).
    pub distance_m: f64,
    /// Heading of the viewing direction in rad, counter-clockwise from world +x,
    /// any finite value (default `0.785`, 45 deg: from behind and to the right).
    pub azimuth_rad: f64,
    /// Angle in rad of the viewing direction below the horizontal, in
    /// [-1.5, 1.5] (default `0.5236`, 30 deg down).
    pub elevation_rad: f64,
    /// Vertical field of view in rad, in [0.1, 3.0] (default `0.7854`, 45 deg).
    pub vertical_fov_rad: f64,
    /// Image width in pixels, in [1, 8192] (default `640`).
    pub width_px: usize,
    /// Image height in pixels, in [1, 8192] (default `480`).
    pub height_px: usize,
}

impl Default for CameraConfig {
    fn default() -> Self {
        CameraConfig {
            distance_m: 1.0,
            azimuth_rad: std::f64::consts::FRAC_PI_4,
            elevation_rad: std::f64::consts::FRAC_PI_6,
            vertical_fov_rad: std::f64::consts::FRAC_PI_4,
            width_px: 640,
            height_px: 480,
        }
    }
}

impl CameraConfig {
    /// Checks every field's range; errors name the field as `prefix.field`
    /// (`camera.distance_m: must be in [0.1, 50] (got -1)`).
    pub fn validate(&self, prefix: &str) -> Result<()> {
        let field = |name| field_name(prefix, name);
        require_in_range(&field("distance_m"), self.distance_m, 0.1, 50.0)?;
        require_finite(&field("azimuth_rad"), &[self.azimuth_rad], "rad")?;
        require_in_range(&field("elevation_rad"), self.elevation_rad, -1.5, 1.5)?;
        require_in_range(&field("vertical_fov_rad"), self.vertical_fov_rad, 0.1, 3.0)?;
        for (name, side) in [("width_px", self.width_px), ("height_px", self.height_px)] {
            if !(1..=MAX_IMAGE_SIDE_PX).contains(&side) {
                return Err(CoreError::config(
                    field(name),
                    format!("must be in [1, {MAX_IMAGE_SIDE_PX}] (got {side})"),
                ));
            }
        }
        Ok(())
    }
}

/// A pinhole camera placed by a [`CameraConfig`] around a target point.
///
/// Pixel coordinates: x to the right, y down, from the image's top-left
/// corner; pixel `(col, row)` covers `[col, col + 1) x [row, row + 1)`, so its
/// centre is at `(col + 0.5, row + 0.5)`. Pixels are square.
#[derive(Clone, Debug, PartialEq)]
pub struct Camera {
    pub(crate) eye: Vector,
    pub(crate) forward: Vector,
    pub(crate) right: Vector,
    pub(crate) up: Vector,
    /// Focal length in pixels.
    pub(crate) focal_px: f32,
    /// The image centre in pixel coordinates.
    pub(crate) centre_px: [f32; 2],
    pub(crate) width_px: usize,
    pub(crate) height_px: usize,
}

impl Camera {
    /// The camera of `config` aimed at `target_m` (world frame, m).
    /// `config` should have passed [`CameraConfig::validate`].
    pub fn new(config: &CameraConfig, target_m: [f64; 3]) -> Self {
        let (az, el) = (config.azimuth_rad as f32, config.elevation_rad as f32);
        let forward = Vector::new(el.cos() * az.cos(), el.cos() * az.sin(), -el.sin());
        let right = forward.cross(Vector::Z).normalize();
        let up = right.cross(forward);
        let target = Vector::new(target_m[0] as f32, target_m[1] as f32, target_m[2] as f32);
        let half_fov = config.vertical_fov_rad as f32 / 2.0;
        Camera {
            eye: target - forward * config.distance_m as f32,
            forward,
            right,
            up,
            focal_px: config.height_px as f32 / 2.0 / half_fov.tan(),
            centre_px: [config.width_px as f32 / 2.0, config.height_px as f32 / 2.0],
            width_px: config.width_px,
            height_px: config.height_px,
        }
    }

    /// The camera's position in the world, m.
    pub fn eye_m(&self) -> [f64; 3] {
        [self.eye.x, self.eye.y, self.eye.z].map(f64::from)
    }

    /// Pixel coordinates `(x, y)` where `world_point_m` lands, or None if it is
    /// not in front of the near plane ([`NEAR_PLANE_M`]). Points outside the
    /// field of view give coordinates outside `[0, width) x [0, height)`.
    pub fn project(&self, world_point_m: [f64; 3]) -> Option<(f32, f32)> {
        let p = Vector::new(
            world_point_m[0] as f32,
            world_point_m[1] as f32,
            world_point_m[2] as f32,
        );
        let v = self.to_view(p);
        (v.z >= NEAR_PLANE_M).then(|| {
            let [x, y, _] = self.view_to_screen(v);
            (x, y)
        })
    }

    /// World point in view coordinates: x right, y up, z along the view (depth).
    pub(crate) fn to_view(&self, p: Vector) -> Vector {
        let d = p - self.eye;
        Vector::new(d.dot(self.right), d.dot(self.up), d.dot(self.forward))
    }

    /// View point (z >= near) to `[x_px, y_px, 1 / depth]`.
    pub(crate) fn view_to_screen(&self, v: Vector) -> [f32; 3] {
        let inv_z = 1.0 / v.z;
        [
            self.centre_px[0] + self.focal_px * v.x * inv_z,
            self.centre_px[1] - self.focal_px * v.y * inv_z,
            inv_z,
        ]
    }

    /// Direction (not unit: its component along the view is 1) of the ray
    /// through pixel coordinates `(x, y)`; the point at depth z is `eye + z * ray`.
    pub(crate) fn ray(&self, x: f32, y: f32) -> Vector {
        let inv_f = 1.0 / self.focal_px;
        self.forward + self.right * ((x - self.centre_px[0]) * inv_f)
            - self.up * ((y - self.centre_px[1]) * inv_f)
    }

    /// The rays of every pixel centre: the ray of pixel (col, row) is
    /// `first + col * per_col + row * per_row` (see [`Self::ray`]).
    pub(crate) fn pixel_rays(&self) -> PixelRays {
        let inv_f = 1.0 / self.focal_px;
        PixelRays {
            first: self.ray(0.5, 0.5),
            per_col: self.right * inv_f,
            per_row: -self.up * inv_f,
        }
    }
}

/// See [`Camera::pixel_rays`].
#[derive(Clone, Copy, Debug)]
pub(crate) struct PixelRays {
    first: Vector,
    per_col: Vector,
    per_row: Vector,
}

impl PixelRays {
    /// The ray through the centre of pixel (`col`, `row`).
    pub fn at(&self, col: usize, row: usize) -> Vector {
        self.first + self.per_col * col as f32 + self.per_row * row as f32
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_target_lands_on_the_image_centre() {
        let config = CameraConfig::default();
        let camera = Camera::new(&config, [0.3, -0.2, 0.1]);
        let (x, y) = camera.project([0.3, -0.2, 0.1]).unwrap();
        assert!(
            (x - 320.0).abs() < 1e-3 && (y - 240.0).abs() < 1e-3,
            "{x} {y}"
        );
        let eye = camera.eye_m();
        let distance = (0..3)
            .map(|i| (eye[i] - [0.3, -0.2, 0.1][i]).powi(2))
            .sum::<f64>();
        assert!((distance.sqrt() - 1.0).abs() < 1e-5);
    }

    #[test]
    fn up_is_up_and_right_is_right_in_the_image() {
        let config = CameraConfig {
            azimuth_rad: 0.0,
            ..CameraConfig::default()
        };
        // Looking along +x: world +y (left) lands left, +z lands higher.
        let camera = Camera::new(&config, [0.0; 3]);
        let (x_left, _) = camera.project([0.0, 0.1, 0.0]).unwrap();
        let (_, y_up) = camera.project([0.0, 0.0, 0.1]).unwrap();
        assert!(x_left < 320.0, "{x_left}");
        assert!(y_up < 240.0, "{y_up}");
    }

    #[test]
    fn the_field_of_view_spans_the_image_height() {
        let config = CameraConfig {
            elevation_rad: 0.0,
            azimuth_rad: 0.0,
            ..CameraConfig::default()
        };
        let camera = Camera::new(&config, [0.0; 3]);
        // Eye at x = -1; a point at the top edge of the view at x = 0.
        let top = (config.vertical_fov_rad / 2.0).tan();
        let (_, y) = camera.project([0.0, 0.0, top]).unwrap();
        assert!(y.abs() < 1e-3, "{y}");
    }

    #[test]
    fn points_behind_the_camera_do_not_project() {
        let camera = Camera::new(&CameraConfig::default(), [0.0; 3]);
        let behind = camera.eye_m().map(|e| 2.0 * e);
        assert_eq!(camera.project(behind), None);
    }

    #[test]
    fn rays_pass_through_their_pixels() {
        let camera = Camera::new(&CameraConfig::default(), [0.1, 0.2, 0.3]);
        let ray = camera.ray(100.5, 400.25);
        let p = camera.eye + ray * 2.0;
        let (x, y) = camera.project([p.x, p.y, p.z].map(f64::from)).unwrap();
        assert!(
            (x - 100.5).abs() < 1e-2 && (y - 400.25).abs() < 1e-2,
            "{x} {y}"
        );
        let grid = camera.pixel_rays().at(100, 400);
        assert!((grid - camera.ray(100.5, 400.5)).length() < 1e-6);
    }

    #[test]
    fn invalid_values_are_rejected_naming_the_field() {
        type Change = fn(&mut CameraConfig);
        let cases: [(Change, &str); 10] = [
            (|c| c.distance_m = 0.0, "camera.distance_m"),
            (|c| c.distance_m = f64::NAN, "camera.distance_m"),
            (|c| c.azimuth_rad = f64::INFINITY, "camera.azimuth_rad"),
            (|c| c.elevation_rad = 1.6, "camera.elevation_rad"),
            (|c| c.vertical_fov_rad = 0.0, "camera.vertical_fov_rad"),
            (|c| c.vertical_fov_rad = 3.2, "camera.vertical_fov_rad"),
            (|c| c.width_px = 0, "camera.width_px"),
            (|c| c.width_px = 10_000, "camera.width_px"),
            (|c| c.height_px = 0, "camera.height_px"),
            (|c| c.height_px = 9000, "camera.height_px"),
        ];
        for (change, field) in cases {
            let mut config = CameraConfig::default();
            change(&mut config);
            let err = config.validate("camera").unwrap_err();
            assert_eq!(err.field(), Some(field), "{err}");
            assert!(err.to_string().starts_with(field), "{err}");
        }
        assert!(CameraConfig::default().validate("camera").is_ok());
    }

    #[test]
    fn a_partial_toml_table_keeps_the_other_defaults() {
        let config: CameraConfig = toml::from_str("width_px = 320\ndistance_m = 2.0").unwrap();
        assert_eq!(config.width_px, 320);
        assert_eq!(config.distance_m, 2.0);
        assert_eq!(config.height_px, CameraConfig::default().height_px);
        assert!(toml::from_str::<CameraConfig>("zoom = 2.0").is_err());
    }
}
