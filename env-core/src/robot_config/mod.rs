//! The robot's configuration (`configs/robot.toml`): every physical number, validated.
//!
//! Each section is a serde struct that rejects unknown keys; [`RobotConfig::validate`]
//! then checks ranges and that the paper's gait is reachable, and names the
//! offending field (`servo.torque_limit_nm: must be > 0 N m (got -1)`).
//! `configs/robot.toml` is the single source of the defaults: it is compiled in
//! ([`DEFAULT_ROBOT_TOML`]) and `impl Default` parses it.

use std::path::Path;
use std::sync::LazyLock;

use serde::{Deserialize, Serialize};

use crate::error::{CoreError, Result};
pub use crate::gait::GaitConfig;
use crate::gait::GaitGeometry;
use crate::robot::kinematics::{inverse_kinematics, JointLimits, LegLengths};
use crate::robot::mount::{LegMount, NUM_LEGS};
use crate::validate::{require_at_least, require_in_range, require_positive};

/// Lightest link the integrator is known to handle, kg (1 g; the defaults are 30-60 g).
pub const MIN_LINK_MASS_KG: f64 = 1e-3;
/// Lightest body, kg (10 g; the default is 1.2 kg).
pub const MIN_BODY_MASS_KG: f64 = 1e-2;
/// Thinnest link capsule, m (1 mm; the default is 10 mm).
pub const MIN_LINK_RADIUS_M: f64 = 1e-3;
/// Why the masses and the link radius have a floor: below it the links'
/// inertia is too small for the integrator (docs/RELIABILITY.md).
const TINY_INERTIA: &str = "lighter or thinner links have too little inertia to integrate \
                            stably (rapier's state blows up within a few steps)";

/// Everything physical about the robot and its simulation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotConfig {
    /// Link lengths L1, L2, L3 of eq. (1)-(4).
    pub leg: LegLengths,
    /// Joint limits, the same for all six legs (leg frame, paper's angles).
    pub joint_limits: JointLimits,
    /// The six leg mounts, legs 1..6 (RF, RM, RR, LR, LM, LF).
    pub mounts: [LegMount; 6],
    /// The body (torso) box.
    pub body: BodyConfig,
    /// Leg links (coxa, femur, tibia) and feet.
    pub links: LinkConfig,
    /// Foot-ground contact (paper Table 1).
    pub contact: ContactConfig,
    /// The 18 position-controlled servos.
    pub servo: ServoConfig,
    /// Integrator and solver settings.
    pub physics: PhysicsConfig,
    /// The two gaits of the paper (section 3).
    pub gait: GaitConfig,
}

/// The torso: a box, with its centre of mass at its centre.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodyConfig {
    /// Full box size (length x, width y, height z) in m (default `[0.32, 0.15, 0.05]`).
    pub size_m: [f64; 3],
    /// Mass in kg, servos of the root joints and electronics included, >= 0.01 (default `1.2`).
    pub mass_kg: f64,
}

/// The leg links, modelled as capsules along their length.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinkConfig {
    /// Coxa (root link, L1) mass in kg, hip servo included, >= 0.001 (default `0.06`).
    pub coxa_mass_kg: f64,
    /// Femur (hip link, L2) mass in kg, knee servo included, >= 0.001 (default `0.06`).
    pub femur_mass_kg: f64,
    /// Tibia (knee link, L3) mass in kg, foot included, >= 0.001 (default `0.03`).
    pub tibia_mass_kg: f64,
    /// Capsule radius of the links in m, for their inertia, >= 0.001 (default `0.01`).
    pub radius_m: f64,
    /// Radius of the spherical foot at the tibia's tip in m (default `0.008`).
    pub foot_radius_m: f64,
    /// Radius in m of the capsules with which coxa, femur and tibia collide with
    /// the terrain (and are drawn), in (0, foot_radius_m): thinner than the foot,
    /// so that a standing foot touches first. The tibia's capsule ends where the
    /// foot's ball begins, `foot_radius_m + collision_radius_m` short of the
    /// foot's centre (default `0.006`).
    pub collision_radius_m: f64,
}

/// Foot-ground contact. See `configs/robot.toml` for how Table 1 maps onto rapier.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContactConfig {
    /// Coulomb coefficient while a foot sticks, in [0, 2] (default `0.7`, paper Table 1).
    pub static_friction: f64,
    /// Coulomb coefficient while a foot slides, in [0, static] (default `0.55`, paper Table 1).
    pub kinetic_friction: f64,
    /// Slip speed in m/s up to which the static coefficient applies (default `0.1`,
    /// ADAMS's default stiction transition velocity).
    pub stiction_velocity_m_s: f64,
    /// Slip speed in m/s from which the kinetic coefficient applies; linear blend
    /// between the two (default `1.0`, ADAMS's default friction transition velocity).
    pub friction_velocity_m_s: f64,
    /// Natural frequency in Hz of rapier's contact position correction (default `30`).
    pub natural_frequency_hz: f64,
    /// Damping ratio of rapier's contact position correction (default `5`).
    pub damping_ratio: f64,
}

/// Position-controlled servos: a proportional-derivative controller driving a DC
/// motor, which obeys the motor's linear torque-speed line.
///
/// The controller's drive is `clamp(stiffness * (target - angle) - (damping -
/// b) * velocity, +/- torque_limit_nm)` (the voltage it can apply), and the
/// motor's back-EMF takes `b * velocity` from it, with `b = torque_limit_nm /
/// speed_limit_rad_s`: the torque is the stall torque at rest and zero at the
/// no-load speed, `|torque + b * velocity| <= torque_limit_nm`. While the drive
/// does not saturate, the servo is the PD law `stiffness * (target - angle) -
/// damping * velocity`. The target itself moves toward the commanded angle no
/// faster than `speed_limit_rad_s`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ServoConfig {
    /// Proportional gain in N m/rad (default `20`).
    pub stiffness_nm_per_rad: f64,
    /// Damping while the drive does not saturate, N m s/rad: the motor's back-EMF
    /// `b = torque_limit_nm / speed_limit_rad_s` plus the controller's derivative
    /// gain, so physically at least b (default `0.5`: b = 0.333 and 0.167).
    pub damping_nms_per_rad: f64,
    /// Stall torque in N m: the torque at zero speed (default `2.0`, a 20 kg cm hobby servo).
    pub torque_limit_nm: f64,
    /// No-load speed in rad/s: the speed at which the torque falls to zero
    /// (default `6.0`, about 0.17 s per 60 deg).
    pub speed_limit_rad_s: f64,
    /// The speed limiter's margin: beyond the no-load speed the controller
    /// brakes, reaching the stall torque at `(1 + margin)` times it, in (0, 1]
    /// (default `0.1`).
    pub overspeed_margin: f64,
    /// Rotor inertia reflected through the gearbox, kg m^2 per joint (default `0.005`).
    pub armature_kgm2: f64,
}

impl ServoConfig {
    /// The motor's back-EMF damping, N m s/rad: the slope of its torque-speed line.
    pub fn back_emf_nms_per_rad(&self) -> f64 {
        self.torque_limit_nm / self.speed_limit_rad_s
    }
}

/// Integrator and solver settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PhysicsConfig {
    /// Physics step in s, in [1e-4, 0.02] (default `0.02`).
    pub dt_s: f64,
    /// Solver substeps per step, rapier's `num_solver_iterations`, in [1, 32] (default `1`).
    pub substeps: usize,
    /// Gravity in m/s^2 along -z, in [0, 100] (default `9.81`).
    pub gravity_m_s2: f64,
    /// rapier's `length_unit` in m: scales its tolerances, in [0.001, 1] (default `0.1`,
    /// the robot's size class; above 1 m the tolerances swallow the robot's feet).
    pub length_unit_m: f64,
}

const DEG: f64 = std::f64::consts::PI / 180.0;

/// `configs/robot.toml`, compiled in: the one place the robot's defaults are written.
pub const DEFAULT_ROBOT_TOML: &str = include_str!("../../../configs/robot.toml");

impl Default for RobotConfig {
    /// The shipped `configs/robot.toml` ([`DEFAULT_ROBOT_TOML`]), parsed once.
    fn default() -> Self {
        static DEFAULT: LazyLock<RobotConfig> = LazyLock::new(|| {
            RobotConfig::from_toml_str(DEFAULT_ROBOT_TOML, "configs/robot.toml")
                .expect("the shipped robot.toml is valid (tested)")
        });
        DEFAULT.clone()
    }
}

impl GaitGeometry for RobotConfig {
    fn leg_lengths(&self) -> &LegLengths {
        &self.leg
    }

    fn leg_mounts(&self) -> &[LegMount; NUM_LEGS] {
        &self.mounts
    }

    fn gaits(&self) -> &GaitConfig {
        &self.gait
    }
}

impl RobotConfig {
    /// Parses and validates a TOML document; `source_name` prefixes every error.
    pub fn from_toml_str(text: &str, source_name: &str) -> Result<Self> {
        let config: RobotConfig = toml::from_str(text).map_err(|e| CoreError::Parse {
            source_name: source_name.to_owned(),
            message: e.to_string(),
        })?;
        config.validate().map_err(|e| e.in_file(source_name))?;
        Ok(config)
    }

    /// Reads, parses and validates a TOML file.
    pub fn load(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|e| CoreError::Io {
            path: path.to_owned(),
            message: e.to_string(),
        })?;
        Self::from_toml_str(&text, &path.display().to_string())
    }

    /// Total mass in kg: body and the 18 links.
    pub fn total_mass_kg(&self) -> f64 {
        let l = &self.links;
        self.body.mass_kg + 6.0 * (l.coxa_mass_kg + l.femur_mass_kg + l.tibia_mass_kg)
    }

    /// Checks every range, then that both gaits stay inside the workspace and the limits.
    pub fn validate(&self) -> Result<()> {
        self.leg.validate("leg")?;
        self.joint_limits.validate("joint_limits")?;
        for (i, mount) in self.mounts.iter().enumerate() {
            let field = format!("mounts[{i}]");
            mount.validate(&field)?;
            // Legs 1-3 are on the right (y < 0), 4-6 on the left.
            let y = mount.position_m[1];
            if (i < 3 && y >= 0.0) || (i >= 3 && y <= 0.0) {
                let side = if i < 3 {
                    "right (y < 0)"
                } else {
                    "left (y > 0)"
                };
                return Err(CoreError::config(
                    format!("{field}.position_m"),
                    format!("leg {} is on the {side} side (got y = {y} m)", i + 1),
                ));
            }
        }
        self.validate_body()?;
        self.validate_links()?;
        self.validate_contact()?;
        self.validate_servo()?;
        self.validate_physics()?;
        self.gait.straight.validate("gait.straight")?;
        self.gait.turn.validate("gait.turn")?;
        self.validate_limits_keep_foot_ahead()?;
        self.validate_stance_reachable()?;
        self.validate_gaits_reachable()
    }

    /// Every pose inside the limits must keep the foot off the root (alpha)
    /// axis: L1 + L2 cos(beta) + L3 cos(beta + gamma) > 0, checked on a grid.
    fn validate_limits_keep_foot_ahead(&self) -> Result<()> {
        let [_, [b0, b1], [g0, g1]] = self.joint_limits.ranges();
        let LegLengths { l1_m, l2_m, l3_m } = self.leg;
        const N: usize = 64;
        for i in 0..=N {
            let beta = b0 + (b1 - b0) * i as f64 / N as f64;
            for j in 0..=N {
                let gamma = g0 + (g1 - g0) * j as f64 / N as f64;
                let reach = l1_m + l2_m * beta.cos() + l3_m * (beta + gamma).cos();
                if reach <= 0.0 {
                    return Err(CoreError::config(
                        "joint_limits.gamma_rad",
                        format!(
                            "with beta = {:.1} deg and gamma = {:.1} deg the foot crosses the \
                             root axis (reach {:.1} mm); narrow beta_rad or gamma_rad",
                            beta / DEG,
                            gamma / DEG,
                            reach * 1e3
                        ),
                    ));
                }
            }
        }
        Ok(())
    }

    fn validate_body(&self) -> Result<()> {
        for (axis, &size) in ["x", "y", "z"].iter().zip(&self.body.size_m) {
            require_positive(&format!("body.size_m.{axis}"), size, "m")?;
        }
        require_at_least(
            "body.mass_kg",
            self.body.mass_kg,
            MIN_BODY_MASS_KG,
            "kg",
            TINY_INERTIA,
        )
    }

    fn validate_links(&self) -> Result<()> {
        let l = &self.links;
        let masses = [
            ("links.coxa_mass_kg", l.coxa_mass_kg),
            ("links.femur_mass_kg", l.femur_mass_kg),
            ("links.tibia_mass_kg", l.tibia_mass_kg),
        ];
        for (field, mass) in masses {
            require_at_least(field, mass, MIN_LINK_MASS_KG, "kg", TINY_INERTIA)?;
        }
        require_at_least(
            "links.radius_m",
            l.radius_m,
            MIN_LINK_RADIUS_M,
            "m",
            TINY_INERTIA,
        )?;
        require_positive("links.foot_radius_m", l.foot_radius_m, "m")?;
        if !(l.collision_radius_m > 0.0 && l.collision_radius_m < l.foot_radius_m) {
            return Err(CoreError::config(
                "links.collision_radius_m",
                format!(
                    "must be in (0, links.foot_radius_m = {} m) so that a foot touches \
                     before its tibia (got {})",
                    l.foot_radius_m, l.collision_radius_m
                ),
            ));
        }
        // Standing, the body centre is |z0| + foot radius up: its box must clear the ground.
        let standing_height = -self.gait.straight.foot_nominal_m[2] + l.foot_radius_m;
        let half_height = self.body.size_m[2] / 2.0;
        if half_height >= standing_height {
            return Err(CoreError::config(
                "body.size_m.z",
                format!(
                    "must be below twice the standing height of the body centre, \
                     2 x {standing_height} m (got {}): the box would touch the ground",
                    self.body.size_m[2]
                ),
            ));
        }
        Ok(())
    }

    fn validate_contact(&self) -> Result<()> {
        let c = &self.contact;
        require_in_range("contact.static_friction", c.static_friction, 0.0, 2.0)?;
        require_in_range(
            "contact.kinetic_friction",
            c.kinetic_friction,
            0.0,
            c.static_friction,
        )?;
        require_positive(
            "contact.stiction_velocity_m_s",
            c.stiction_velocity_m_s,
            "m/s",
        )?;
        if c.friction_velocity_m_s.is_nan() || c.friction_velocity_m_s <= c.stiction_velocity_m_s {
            return Err(CoreError::config(
                "contact.friction_velocity_m_s",
                format!(
                    "must be > contact.stiction_velocity_m_s = {} m/s (got {})",
                    c.stiction_velocity_m_s, c.friction_velocity_m_s
                ),
            ));
        }
        require_positive("contact.natural_frequency_hz", c.natural_frequency_hz, "Hz")?;
        require_positive("contact.damping_ratio", c.damping_ratio, "")
    }

    fn validate_servo(&self) -> Result<()> {
        let s = &self.servo;
        require_positive(
            "servo.stiffness_nm_per_rad",
            s.stiffness_nm_per_rad,
            "N m/rad",
        )?;
        require_positive("servo.torque_limit_nm", s.torque_limit_nm, "N m")?;
        require_positive("servo.speed_limit_rad_s", s.speed_limit_rad_s, "rad/s")?;
        require_in_range("servo.overspeed_margin", s.overspeed_margin, 1e-3, 1.0)?;
        require_in_range(
            "servo.damping_nms_per_rad",
            s.damping_nms_per_rad,
            0.0,
            f64::MAX,
        )?;
        require_in_range("servo.armature_kgm2", s.armature_kgm2, 0.0, f64::MAX)
    }

    fn validate_physics(&self) -> Result<()> {
        let p = &self.physics;
        // Longer steps are untested against the paper's figures.
        require_in_range("physics.dt_s", p.dt_s, 1e-4, 0.02)?;
        if !(1..=32).contains(&p.substeps) {
            return Err(CoreError::config(
                "physics.substeps",
                format!("must be in [1, 32] (got {})", p.substeps),
            ));
        }
        require_in_range("physics.gravity_m_s2", p.gravity_m_s2, 0.0, 100.0)?;
        require_in_range("physics.length_unit_m", p.length_unit_m, 1e-3, 1.0)
    }

    /// The nominal foot (x0, y0, z0) must be reachable and inside the joint limits.
    fn validate_stance_reachable(&self) -> Result<()> {
        let p = self.gait.straight.foot_nominal_m;
        let ik = inverse_kinematics(&self.leg, p);
        if ik.clamped || !self.joint_limits.contains(ik.angles) {
            return Err(CoreError::config(
                "gait.straight.foot_nominal_m",
                format!(
                    "nominal stance {p:?} m is outside the leg's workspace or joint limits \
                     (reach {} m, {})",
                    self.leg.l2_m + self.leg.l3_m,
                    describe_angles(ik.angles)
                ),
            ));
        }
        Ok(())
    }

    /// Samples both gait cycles: every target must be reachable inside the joint limits.
    fn validate_gaits_reachable(&self) -> Result<()> {
        let straight = &self.gait.straight;
        let period = straight.period_s();
        for k in 0..64 {
            let t = period * k as f64 / 64.0;
            let targets = straight.joint_targets(t, &self.leg, &self.mounts);
            for leg in 0..6 {
                if targets.clamped[leg] || !self.joint_limits.contains(targets.angles[leg]) {
                    return Err(CoreError::config(
                        "gait.straight.stride_length_m",
                        format!(
                            "leg {} cannot follow the stride at t = {t:.3} s ({}); \
                             shorten the stride or the step height",
                            leg + 1,
                            describe_angles(targets.angles[leg])
                        ),
                    ));
                }
            }
        }
        let nominal = crate::gait::nominal_stance(&self.leg, straight.foot_nominal_m);
        let turn = &self.gait.turn;
        for k in 0..64 {
            let t = turn.period_s * k as f64 / 64.0;
            let targets = turn.joint_targets(t, &nominal);
            for leg in 0..6 {
                let (_, clamped) = self.joint_limits.clamp(targets.angles[leg]);
                if clamped {
                    let [alpha, beta, _] = self.joint_limits.ranges();
                    let q = targets.angles[leg];
                    let field = if (alpha[0]..=alpha[1]).contains(&q[0]) {
                        if (beta[0]..=beta[1]).contains(&q[1]) {
                            "gait.turn"
                        } else {
                            "gait.turn.hip_amplitude_rad"
                        }
                    } else {
                        "gait.turn.root_amplitude_rad"
                    };
                    return Err(CoreError::config(
                        field,
                        format!(
                            "leg {} leaves its joint limits at t = {t:.3} s ({})",
                            leg + 1,
                            describe_angles(q)
                        ),
                    ));
                }
            }
        }
        Ok(())
    }
}

fn describe_angles(q: [f64; 3]) -> String {
    let d = 180.0 / std::f64::consts::PI;
    format!(
        "alpha {:.1} deg, beta {:.1} deg, gamma {:.1} deg",
        q[0] * d,
        q[1] * d,
        q[2] * d
    )
}

#[cfg(test)]
mod tests;
