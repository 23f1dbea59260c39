//! Range checks of a [`TaskConfig`]: each names the offending field
//! (`action.modulation.stride_scale: must be in [0, 1] (got 1.2)`).

use super::config::{ActionMode, TaskConfig};
use crate::error::{CoreError, Result};
use crate::gait::GaitKind;
use crate::terrain::TerrainConfig;
use crate::validate::{require_in_range, require_non_negative, require_positive};

impl TaskConfig {
    /// Checks every range and names the offending field.
    pub fn validate(&self) -> Result<()> {
        require_in_range("duration_s", self.duration_s, 0.1, 3600.0)?;
        if !(1..=100).contains(&self.action_repeat) {
            return Err(CoreError::config(
                "action_repeat",
                format!("must be in [1, 100] (got {})", self.action_repeat),
            ));
        }
        self.validate_route_and_phases()?;
        self.terrain.validate("terrain")?;
        self.validate_layout()?;
        self.validate_action()?;
        self.validate_observation()?;
        self.validate_rewards()?;
        self.validate_termination()?;
        self.validate_reset()?;
        self.validate_randomization()?;
        self.validate_command()?;
        self.validate_start()?;
        let c = &self.curriculum;
        require_in_range("curriculum.start_level", c.start_level, 0.0, 1.0)?;
        require_in_range("curriculum.step", c.step, 1e-6, 1.0)?;
        require_in_range(
            "curriculum.demote_below_progress",
            c.demote_below_progress,
            0.0,
            1.0,
        )?;
        require_in_range("curriculum.promote_min_gain", c.promote_min_gain, 0.0, 1.0)
    }

    fn validate_route_and_phases(&self) -> Result<()> {
        if self.route_m.is_empty() {
            return Err(CoreError::config("route_m", "needs at least one point"));
        }
        for (i, p) in self.route_m.iter().enumerate() {
            for &c in p {
                require_in_range(&format!("route_m[{i}]"), c, -1e3, 1e3)?;
            }
        }
        if self.phases.is_empty() {
            return Err(CoreError::config("phases", "needs at least one phase"));
        }
        for (i, phase) in self.phases.iter().enumerate() {
            require_positive(&format!("phases[{i}].duration_s"), phase.duration_s, "s")?;
            require_in_range(
                &format!("phases[{i}].heading_rad"),
                phase.heading_rad,
                -10.0,
                10.0,
            )?;
        }
        Ok(())
    }

    /// A drawn corner moves the route's second point and turns the later
    /// ones and the phases from the first turn on: those must exist.
    fn validate_layout(&self) -> Result<()> {
        let TerrainConfig::Course(course) = &self.terrain else {
            return Ok(());
        };
        let has_turn = self.phases.iter().any(|p| p.gait == GaitKind::Turn);
        if course.corner_angle_range_rad.is_some() && (self.route_m.len() < 3 || !has_turn) {
            return Err(CoreError::config(
                "terrain.corner_angle_range_rad",
                "needs a route_m of 3 or more points (road, corner, stairs) \
                 and a phase with gait = \"turn\"",
            ));
        }
        if course.straight_length_range_m.is_some() && self.route_m.len() < 2 {
            return Err(CoreError::config(
                "terrain.straight_length_range_m",
                "needs a route_m of 2 or more points (road, corner)",
            ));
        }
        Ok(())
    }

    fn validate_action(&self) -> Result<()> {
        let a = &self.action;
        require_in_range("action.residual_scale_rad", a.residual_scale_rad, 0.0, 3.2)?;
        require_in_range(
            "action.foot_residual_scale_m",
            a.foot_residual_scale_m,
            0.0,
            0.2,
        )?;
        self.validate_modulation()
    }

    fn validate_modulation(&self) -> Result<()> {
        let m = &self.action.modulation;
        if m.enabled && self.action.mode == ActionMode::JointAbsolute {
            return Err(CoreError::config(
                "action.modulation.enabled",
                "modulates the analytic gait, which action mode joint_absolute does not follow \
                 (use joint_residual or foot_residual)",
            ));
        }
        // Each range holds 1, the paper's value, which the zero action gives.
        let ranges = [
            ("action.modulation.stride_scale", m.stride_scale, 0.0, 2.0),
            (
                "action.modulation.step_height_scale",
                m.step_height_scale,
                0.0,
                3.0,
            ),
            ("action.modulation.period_scale", m.period_scale, 0.25, 4.0),
        ];
        for (field, [lo, hi], min, max) in ranges {
            require_in_range(field, lo, min, 1.0)?;
            require_in_range(field, hi, 1.0, max)?;
        }
        require_in_range("action.modulation.turn", m.turn, 0.0, 1.0)?;
        require_in_range(
            "action.modulation.time_constant_s",
            m.time_constant_s,
            0.0,
            60.0,
        )
    }

    fn validate_observation(&self) -> Result<()> {
        let o = &self.observation;
        let scan = o.scan_forward_m.iter().chain(&o.scan_lateral_m);
        for (i, &x) in scan.enumerate() {
            require_in_range(&format!("observation.scan point {i}"), x, -5.0, 5.0)?;
        }
        if o.height_scan && (o.scan_forward_m.is_empty() || o.scan_lateral_m.is_empty()) {
            return Err(CoreError::config(
                "observation.height_scan",
                "needs at least one scan_forward_m and one scan_lateral_m point",
            ));
        }
        require_non_negative(
            "observation.joint_angle_noise_rad",
            o.joint_angle_noise_rad,
            "rad",
        )?;
        require_non_negative(
            "observation.joint_velocity_noise_rad_s",
            o.joint_velocity_noise_rad_s,
            "rad/s",
        )?;
        require_non_negative(
            "observation.angular_velocity_noise_rad_s",
            o.angular_velocity_noise_rad_s,
            "rad/s",
        )?;
        require_non_negative("observation.gravity_noise", o.gravity_noise, "")
    }

    fn validate_rewards(&self) -> Result<()> {
        let w = &self.reward;
        let weights = [
            ("progress", w.progress),
            ("lateral", w.lateral),
            ("heading", w.heading),
            ("height", w.height),
            ("attitude", w.attitude),
            ("energy", w.energy),
            ("action", w.action),
            ("action_rate", w.action_rate),
            ("speed", w.speed),
            ("on_course", w.on_course),
            ("alive", w.alive),
            ("success", w.success),
            ("termination", w.termination),
        ];
        for (name, weight) in weights {
            require_non_negative(&format!("reward.{name}"), weight, "")?;
        }
        require_non_negative("reward.heading_lookahead_m", w.heading_lookahead_m, "m")?;
        require_non_negative("reward.fall_pace_floor_m", w.fall_pace_floor_m, "m")?;
        require_in_range(
            "reward.energy_reference_speed_m_s",
            w.energy_reference_speed_m_s,
            0.0,
            0.5,
        )
    }

    fn validate_termination(&self) -> Result<()> {
        let t = &self.termination;
        require_in_range("termination.min_height_m", t.min_height_m, 0.0, 0.5)?;
        require_in_range(
            "termination.max_tilt_rad",
            t.max_tilt_rad,
            0.05,
            std::f64::consts::PI,
        )?;
        let s = &self.success;
        require_non_negative("success.distance_m", s.distance_m, "m")?;
        require_positive(
            "success.heading_tolerance_rad",
            s.heading_tolerance_rad,
            "rad",
        )?;
        require_positive("success.max_deviation_m", s.max_deviation_m, "m")?;
        require_non_negative("success.hold_s", s.hold_s, "s")?;
        require_in_range("success.max_speed_error", s.max_speed_error, 0.0, 10.0)
    }

    fn validate_reset(&self) -> Result<()> {
        require_in_range(
            "reset.joint_noise_rad",
            self.reset.joint_noise_rad,
            0.0,
            0.5,
        )?;
        require_in_range(
            "reset.yaw_noise_rad",
            self.reset.yaw_noise_rad,
            0.0,
            std::f64::consts::PI,
        )
    }

    fn validate_start(&self) -> Result<()> {
        let s = &self.start;
        require_in_range("start.settle_s", s.settle_s, 0.0, 10.0)?;
        let weights = &s.phase_weights;
        if weights.is_empty() {
            return Ok(());
        }
        if weights.len() != self.phases.len() {
            return Err(CoreError::config(
                "start.phase_weights",
                format!(
                    "needs one weight per phase ({} phases, got {} weights), or none",
                    self.phases.len(),
                    weights.len()
                ),
            ));
        }
        for (i, &w) in weights.iter().enumerate() {
            require_in_range(&format!("start.phase_weights[{i}]"), w, 0.0, 1e6)?;
        }
        if weights.iter().sum::<f64>() <= 0.0 {
            return Err(CoreError::config(
                "start.phase_weights",
                "needs a weight above 0",
            ));
        }
        Ok(())
    }

    fn validate_randomization(&self) -> Result<()> {
        let r = &self.randomization;
        let ranges = [
            ("randomization.friction_scale", r.friction_scale, 0.0, 3.0),
            (
                "randomization.body_mass_scale",
                r.body_mass_scale,
                0.1,
                10.0,
            ),
            (
                "randomization.motor_strength_scale",
                r.motor_strength_scale,
                0.1,
                10.0,
            ),
        ];
        for (field, [lo, hi], min, max) in ranges {
            require_in_range(field, lo, min, max)?;
            require_in_range(field, hi, lo, max)?;
        }
        require_in_range("randomization.push_speed_m_s", r.push_speed_m_s, 0.0, 1.0)?;
        require_in_range(
            "randomization.push_yaw_rate_rad_s",
            r.push_yaw_rate_rad_s,
            0.0,
            5.0,
        )?;
        require_in_range("randomization.slope_rad", r.slope_rad, 0.0, 0.35)?;
        for &dt_s in &r.physics_dt_s {
            require_in_range("randomization.physics_dt_s", dt_s, 1e-4, 0.02)?;
        }
        let [lo, hi] = r.action_latency_s;
        require_in_range("randomization.action_latency_s", lo, 0.0, 1.0)?;
        require_in_range("randomization.action_latency_s", hi, lo, 1.0)?;
        require_in_range(
            "randomization.push_interval_s",
            r.push_interval_s,
            0.1,
            3600.0,
        )
    }

    fn validate_command(&self) -> Result<()> {
        let c = &self.command;
        if let Some([lo, hi]) = c.forward_speed_m_s {
            // Above 0: the kernel's width is a fraction of the command.
            require_in_range("command.forward_speed_m_s", lo, 0.001, 0.5)?;
            require_in_range("command.forward_speed_m_s", hi, lo, 0.5)?;
        }
        if c.paced_by_route && c.forward_speed_m_s.is_some() {
            return Err(CoreError::config(
                "command.paced_by_route",
                "paces the command by the route: it cannot be set with command.forward_speed_m_s",
            ));
        }
        if c.paces_gait && c.forward_speed_m_s.is_none() && !c.paced_by_route {
            return Err(CoreError::config(
                "command.paces_gait",
                "paces the gait's clock by the command: it needs command.forward_speed_m_s \
                 or command.paced_by_route",
            ));
        }
        require_in_range("command.speed_window_s", c.speed_window_s, 0.04, 60.0)?;
        require_in_range("command.speed_tolerance", c.speed_tolerance, 0.01, 10.0)?;
        if c.speed_precision != 0.0 {
            // 0 is "none"; a set width is narrower than the kernel's (or it adds nothing).
            require_in_range(
                "command.speed_precision",
                c.speed_precision,
                0.01,
                c.speed_tolerance,
            )?;
        }
        Ok(())
    }
}
