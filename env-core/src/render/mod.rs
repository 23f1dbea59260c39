//! Headless software rendering: RGB frames of the robot on its terrain, on the
//! CPU, with no GPU, display or OpenGL.
//!
//! A [`Renderer`] draws, from a [`Camera`] that follows the body centre:
//! the ground slab with a 0.1 m checker (so that motion reads), the steps as
//! boxes (alternating colours, risers shaded apart from the treads), the body
//! box (orange, a dark plate on its front half), the 18 leg links as boxes
//! along each link's rigid-body pose (blue for the tripod {1, 3, 5}, teal for
//! {2, 4, 6}) and the six feet as small spheres. Faces are flat-shaded with
//! one directional light plus sky light; the robot casts a soft shadow on the
//! terrain (a 256 x 256 height map of the robot seen from the light); distant
//! ground fades into the sky.
//!
//! # How
//! A small z-buffered triangle rasteriser of our own, not a crate: per frame
//! the scene is about 720 triangles (620 of them the robot's, half of all
//! culled as back faces), re-read from the rapier world, and the cost is
//! filling pixels, which a rasteriser with per-pixel terrain shading does in
//! one pass. The crates that fit (tiny-skia and similar) are 2D
//! vector renderers: no depth buffer, so occlusion would mean sorting
//! triangles by hand, and no per-pixel world position for the checker and the
//! shadow. The pipeline, per triangle: cull back faces in the world, clip in
//! view space against the near plane ([`NEAR_PLANE_M`]) and a guard band,
//! project, then rasterise row spans found exactly from integer edge
//! functions (1/256 pixel, top-left fill rule), with an affine 1/depth for
//! the z-buffer. The robot is drawn first
//! (nearest), the terrain last, so that hidden terrain pixels are never shaded.
//! All arithmetic is f32; a frame allocates nothing once the first is done.
//!
//! ```
//! use env_core::render::{CameraConfig, Renderer};
//! use env_core::{gait::GaitKind, RobotConfig};
//! use env_core::physics::Hexapod;
//! use env_core::terrain::{Terrain, TerrainConfig};
//!
//! let config = RobotConfig::default();
//! let (world, terrain) = Terrain::build(&TerrainConfig::Flat, 0.7);
//! let stance = env_core::gait::GaitSchedule::single(GaitKind::Stand, &config).initial_pose();
//! let hexapod = Hexapod::new(&config, world, 0.0, &stance)?;
//! let camera = CameraConfig { width_px: 160, height_px: 120, ..CameraConfig::default() };
//! let mut renderer = Renderer::new(camera, &config)?;
//! let frame = renderer.render(&hexapod, &terrain);
//! assert_eq!(frame.shape(), [120, 160, 3]);
//! # Ok::<(), env_core::CoreError>(())
//! ```

mod camera;
mod raster;
mod scene;
mod shadow;
#[cfg(test)]
mod tests;

use rapier3d::math::Vector;

pub use camera::{Camera, CameraConfig, MAX_IMAGE_SIDE_PX, NEAR_PLANE_M};

use camera::PixelRays;

use crate::error::{CoreError, Result};
use crate::physics::Hexapod;
use crate::robot_config::RobotConfig;
use crate::terrain::Terrain;
use raster::{clip_triangle, rasterize, ClipPlane, MAX_CLIP_PLANES};
use scene::{Light, Rgb, RobotShape, Tri};
use shadow::ShadowMap;

/// Ground checker: tile side in m.
const CHECKER_TILE_M: f32 = 0.1;
/// Ground checker: brightness change of the light and dark tiles.
const CHECKER_CONTRAST: f32 = 0.07;
/// Distance in m from the camera at which the haze begins.
const FOG_START_M: f32 = 2.0;
/// Distance in m beyond the haze's start at which it is half the colour.
const FOG_HALF_M: f32 = 8.0;
/// Sky colour straight up, and at the horizon (also the haze).
const SKY_ZENITH: Rgb = [0.55, 0.70, 0.88];
const SKY_HORIZON: Rgb = [0.86, 0.90, 0.95];
/// Clipping guard band, in image half-sizes: vertices stay within this many
/// half-widths of the centre, far inside the rasteriser's fixed-point range.
const GUARD_BAND: f32 = 8.0;

/// What covers a pixel.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
enum Layer {
    Sky = 0,
    Terrain = 1,
    Robot = 2,
}

/// One RGB image, row-major: `rgb[(row * width_px + col) * 3 + channel]`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Frame {
    /// Image width in pixels.
    pub width_px: usize,
    /// Image height in pixels.
    pub height_px: usize,
    /// `height_px * width_px * 3` bytes, red, green, blue per pixel.
    pub rgb: Vec<u8>,
}

impl Frame {
    /// `[height, width, 3]`, numpy's shape for this image.
    pub fn shape(&self) -> [usize; 3] {
        [self.height_px, self.width_px, 3]
    }

    /// The colour of pixel (`col`, `row`); panics outside the image.
    pub fn pixel(&self, col: usize, row: usize) -> [u8; 3] {
        assert!(col < self.width_px && row < self.height_px);
        let i = 3 * (row * self.width_px + col);
        [self.rgb[i], self.rgb[i + 1], self.rgb[i + 2]]
    }
}

/// Draws a [`Hexapod`] on its [`Terrain`] into RGB frames.
///
/// Rendering is a pure function of the state: the same robot and terrain give
/// the same bytes, and nothing in the simulation changes. Rendering is off
/// unless this is called; the step path never touches it.
#[derive(Clone, Debug)]
pub struct Renderer {
    config: CameraConfig,
    shape: RobotShape,
    light: Light,
    camera: Camera,
    shadow: ShadowMap,
    /// 1 / depth per pixel (0: nothing drawn).
    depth: Vec<f32>,
    layers: Vec<Layer>,
    robot: Vec<Tri>,
    terrain: Vec<Tri>,
}

impl Renderer {
    /// A renderer for the robot of `robot` seen by `camera`; both are validated
    /// (camera errors name `camera.<field>`).
    pub fn new(camera: CameraConfig, robot: &RobotConfig) -> Result<Self> {
        camera.validate("camera")?;
        robot.validate()?;
        let shape = RobotShape::new(robot);
        let light = Light::default();
        let pixels = camera.width_px * camera.height_px;
        Ok(Renderer {
            camera: Camera::new(&camera, [0.0; 3]),
            shadow: ShadowMap::new(light.to_light, shape.reach_m * 1.1),
            shape,
            light,
            depth: vec![0.0; pixels],
            layers: vec![Layer::Sky; pixels],
            robot: Vec::new(),
            terrain: Vec::new(),
            config: camera,
        })
    }

    /// The camera settings.
    pub fn camera_config(&self) -> &CameraConfig {
        &self.config
    }

    /// The camera of the last frame (before any frame: aimed at the origin).
    pub fn camera(&self) -> &Camera {
        &self.camera
    }

    /// Where `world_point_m` lands in the last frame, in pixel coordinates
    /// (see [`Camera::project`]).
    pub fn project(&self, world_point_m: [f64; 3]) -> Option<(f32, f32)> {
        self.camera.project(world_point_m)
    }

    /// Bytes in one frame: `height_px * width_px * 3`.
    pub fn frame_len(&self) -> usize {
        self.config.width_px * self.config.height_px * 3
    }

    /// A new frame of `hexapod` on `terrain` (the terrain whose colliders are
    /// in the hexapod's world).
    pub fn render(&mut self, hexapod: &Hexapod, terrain: &Terrain) -> Frame {
        let mut rgb = vec![0; self.frame_len()];
        self.draw(hexapod, terrain, &mut rgb);
        Frame {
            width_px: self.config.width_px,
            height_px: self.config.height_px,
            rgb,
        }
    }

    /// Draws the frame into `out`, row-major RGB, which must hold exactly
    /// [`Self::frame_len`] bytes (an error names `out` otherwise).
    pub fn render_into(
        &mut self,
        hexapod: &Hexapod,
        terrain: &Terrain,
        out: &mut [u8],
    ) -> Result<()> {
        if out.len() != self.frame_len() {
            return Err(CoreError::config(
                "out",
                format!(
                    "must hold height x width x 3 = {} x {} x 3 = {} bytes (got {})",
                    self.config.height_px,
                    self.config.width_px,
                    self.frame_len(),
                    out.len()
                ),
            ));
        }
        self.draw(hexapod, terrain, out);
        Ok(())
    }

    fn draw(&mut self, hexapod: &Hexapod, terrain: &Terrain, out: &mut [u8]) {
        let body = hexapod.body_state();
        self.camera = Camera::new(&self.config, body.position_m);
        scene::robot_triangles(&self.shape, hexapod, &self.light, &mut self.robot);
        scene::terrain_triangles(terrain, hexapod.world(), &self.light, &mut self.terrain);
        let centre = body.position_m.map(|c| c as f32);
        self.shadow
            .draw(Vector::new(centre[0], centre[1], centre[2]), &self.robot);

        self.fill_sky(out);
        self.depth.fill(0.0);
        self.layers.fill(Layer::Sky);
        let planes = clip_planes(&self.camera);
        let mut target = Target {
            camera: &self.camera,
            planes: &planes,
            rgb: out,
            depth: &mut self.depth,
            layers: &mut self.layers,
        };
        for tri in &self.robot {
            let colour = to_bytes(fog(tri.lit, target.distance_to(tri)));
            target.draw(tri, |_, _, _| colour, Layer::Robot);
        }
        let shading = TerrainShading {
            eye: self.camera.eye,
            rays: self.camera.pixel_rays(),
            focal_px: self.camera.focal_px,
            shadow: &self.shadow,
        };
        for tri in &self.terrain {
            target.draw(
                tri,
                |col, row, inv_z| shading.colour(tri, col, row, inv_z),
                Layer::Terrain,
            );
        }
    }

    /// Sky gradient by each row's elevation (the haze colour at the horizon).
    fn fill_sky(&self, out: &mut [u8]) {
        let width = self.config.width_px;
        let centre_col = width as f32 / 2.0;
        for (row, pixels) in out.chunks_exact_mut(3 * width).enumerate() {
            let ray = self.camera.ray(centre_col, row as f32 + 0.5);
            let up = (ray.z / ray.length()).clamp(0.0, 1.0).sqrt();
            let colour = to_bytes(lerp(SKY_HORIZON, SKY_ZENITH, up));
            for pixel in pixels.chunks_exact_mut(3) {
                pixel.copy_from_slice(&colour);
            }
        }
    }
}

/// Near plane, and a guard band around the view frustum's sides.
fn clip_planes(camera: &Camera) -> [ClipPlane; MAX_CLIP_PLANES] {
    let half_w = GUARD_BAND * camera.centre_px[0] / camera.focal_px;
    let half_h = GUARD_BAND * camera.centre_px[1] / camera.focal_px;
    let side = |x: f32, y: f32, z: f32| ClipPlane {
        normal: Vector::new(x, y, z),
        offset: 0.0,
    };
    [
        ClipPlane {
            normal: Vector::Z,
            offset: -NEAR_PLANE_M,
        },
        side(-1.0, 0.0, half_w), // x <= half_w z
        side(1.0, 0.0, half_w),
        side(0.0, -1.0, half_h),
        side(0.0, 1.0, half_h),
    ]
}

/// The image being drawn and its depth buffer.
struct Target<'a> {
    camera: &'a Camera,
    planes: &'a [ClipPlane],
    rgb: &'a mut [u8],
    depth: &'a mut [f32],
    layers: &'a mut [Layer],
}

impl Target<'_> {
    /// Distance in m from the camera to the triangle's centre.
    fn distance_to(&self, tri: &Tri) -> f32 {
        let middle = (tri.points[0] + tri.points[1] + tri.points[2]) / 3.0;
        (middle - self.camera.eye).length()
    }

    /// Draws `tri` where it is nearer than what is there, colouring each
    /// pixel with `colour(col, row, 1 / depth)`.
    fn draw(
        &mut self,
        tri: &Tri,
        mut colour: impl FnMut(usize, usize, f32) -> [u8; 3],
        layer: Layer,
    ) {
        let camera = self.camera;
        if tri.normal.dot(tri.points[0] - camera.eye) >= 0.0 {
            return; // seen from behind
        }
        let polygon = clip_triangle(tri.points.map(|p| camera.to_view(p)), self.planes);
        let vertices = polygon.vertices();
        if vertices.len() < 3 {
            return;
        }
        let (width, height) = (camera.width_px, camera.height_px);
        let first = camera.view_to_screen(vertices[0]);
        for pair in vertices[1..].windows(2) {
            let screen = [
                first,
                camera.view_to_screen(pair[0]),
                camera.view_to_screen(pair[1]),
            ];
            rasterize(screen, width, height, |col, row, inv_z| {
                let i = row * width + col;
                if inv_z > self.depth[i] {
                    self.depth[i] = inv_z;
                    self.layers[i] = layer;
                    self.rgb[3 * i..3 * i + 3].copy_from_slice(&colour(col, row, inv_z));
                }
            });
        }
    }
}

/// What terrain pixels need to know to shade themselves.
struct TerrainShading<'a> {
    eye: Vector,
    rays: PixelRays,
    focal_px: f32,
    shadow: &'a ShadowMap,
}

impl TerrainShading<'_> {
    /// A terrain pixel: its face's colour, lit or in the robot's shadow, the
    /// checker on faces looking up (faded out where tiles get smaller than
    /// pixels), and haze.
    fn colour(&self, tri: &Tri, col: usize, row: usize, inv_z: f32) -> [u8; 3] {
        let ray = self.rays.at(col, row);
        let depth = 1.0 / inv_z;
        let point = self.eye + ray * depth;
        let ray_length_sq = ray.length_squared();
        let mut colour = lerp(tri.lit, tri.unlit, self.shadow.occlusion(point));
        if tri.checker {
            // Ground metres per pixel: depth / focal, stretched by the grazing angle.
            let footprint = depth * ray_length_sq / (self.focal_px * ray.z.abs().max(1e-3));
            let fade = (1.0 - footprint * (2.0 / CHECKER_TILE_M)).clamp(0.0, 1.0);
            let tile =
                floor(point.x * (1.0 / CHECKER_TILE_M)) + floor(point.y * (1.0 / CHECKER_TILE_M));
            let sign = if tile & 1 == 0 { 1.0 } else { -1.0 };
            let gain = 1.0 + sign * CHECKER_CONTRAST * fade;
            colour = colour.map(|c| c * gain);
        }
        let distance_sq = depth * depth * ray_length_sq;
        if distance_sq > FOG_START_M * FOG_START_M {
            colour = fog(colour, distance_sq.sqrt());
        }
        to_bytes(colour)
    }
}

/// `x.floor()` as an integer, without the library call baseline x86-64 makes
/// for `f32::floor` (|x| must stay below 2^31; terrain coordinates do).
fn floor(x: f32) -> i32 {
    let truncated = x as i32;
    truncated - i32::from((truncated as f32) > x)
}

/// `colour` seen through `distance_m` of haze.
fn fog(colour: Rgb, distance_m: f32) -> Rgb {
    let d = (distance_m - FOG_START_M).max(0.0);
    let amount = d * d / (d * d + FOG_HALF_M * FOG_HALF_M);
    lerp(colour, SKY_HORIZON, amount)
}

fn lerp(a: Rgb, b: Rgb, t: f32) -> Rgb {
    [0, 1, 2].map(|i| a[i] + (b[i] - a[i]) * t)
}

/// To 8 bits per channel (float-to-int `as` saturates: no clamp needed).
fn to_bytes(colour: Rgb) -> [u8; 3] {
    colour.map(|c| (c * 255.0 + 0.5) as u8)
}
