//! The paper's course (Figure 1, Table 2): a straight road, a left turn, stairs.
//!
//! Phase 1 walks `straight_length_m` along +x from the origin; phase 2 turns
//! 90 deg left in place near `(straight_length_m, 0)`; phase 3 climbs stairs
//! that rise along +y, centred on `x = straight_length_m`, their first riser at
//! `y = stairs.start_m`. The road and the turn pad are the flat ground at z = 0.

use serde::{Deserialize, Serialize};

use std::f64::consts::PI;

use super::stairs::{require_ordered, whole, StairsAxis, StairsConfig, StairsGeometry};
use super::GROUND_HALF_SIZE_M;
use crate::error::{CoreError, Result};
use crate::validate::{field_name, require_in_range, require_positive};

/// The whole walking plan's terrain (paper Table 2).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CourseConfig {
    /// Length in m of the phase-1 road along +x, > 0 (default `1.2`, Table 2's 1200 mm).
    pub straight_length_m: f64,
    /// The phase-3 stairs, rising along +y after the left turn and centred on
    /// `x = straight_length_m`; `stairs.start_m` is the first riser's y.
    pub stairs: StairsConfig,
    /// Per-episode random road length `[lo, hi]` in m, each > 0, lo <= hi,
    /// drawn uniformly by [`super::Terrain::randomize_layout`]: the corner, the
    /// stairs and the route's later points move along the road with it
    /// (default: absent, `straight_length_m`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub straight_length_range_m: Option<[f64; 2]>,
    /// Per-episode random direction `[lo, hi]` of the stairs in rad from +x,
    /// each in [0, pi], lo <= hi, drawn uniformly by
    /// [`super::Terrain::randomize_layout`] (default: absent, pi/2 = the 90 deg
    /// left turn). The stairs and the route after the corner turn about the
    /// corner with it, and the phases from the first turn on take the drawn
    /// angle's difference from pi/2 on their heading. Ranges far from pi/2 bring
    /// a wide flight's near side over the road: keep
    /// `start_m > (width_m / 2) * sin(|angle - pi/2|)` plus the robot's half width.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub corner_angle_range_rad: Option<[f64; 2]>,
}

impl Default for CourseConfig {
    fn default() -> Self {
        CourseConfig {
            straight_length_m: 1.2,
            stairs: StairsConfig::default(),
            straight_length_range_m: None,
            corner_angle_range_rad: None,
        }
    }
}

impl CourseConfig {
    /// Checks every field's range; errors name the field as `prefix.field`
    /// (`terrain.stairs.step_rise_m`).
    pub fn validate(&self, prefix: &str) -> Result<()> {
        let length_field = field_name(prefix, "straight_length_m");
        require_positive(&length_field, self.straight_length_m, "m")?;
        self.stairs.validate(&field_name(prefix, "stairs"))?;
        let mut longest = self.straight_length_m;
        if let Some([lo, hi]) = self.straight_length_range_m {
            let name = field_name(prefix, "straight_length_range_m");
            require_positive(&name, lo, "m")?;
            require_positive(&name, hi, "m")?;
            require_ordered(&name, lo, hi)?;
            longest = longest.max(hi);
        }
        if let Some([lo, hi]) = self.corner_angle_range_rad {
            let name = field_name(prefix, "corner_angle_range_rad");
            require_in_range(&name, lo, 0.0, PI)?;
            require_in_range(&name, hi, 0.0, PI)?;
            require_ordered(&name, lo, hi)?;
        }
        // A turned flight may reach as far as its far corner.
        let reach = match self.corner_angle_range_rad {
            Some(_) => self.stairs.longest_m().hypot(self.stairs.width_m / 2.0),
            None => self.stairs.width_m / 2.0,
        };
        let far_side = longest + reach;
        if far_side > GROUND_HALF_SIZE_M as f64 {
            return Err(CoreError::config(
                whole(prefix),
                format!(
                    "the stairs reach x = {far_side} m (straight_length_m + stairs.width_m / 2, \
                     or the turned flight's far corner), beyond the ground's {GROUND_HALF_SIZE_M} m half size"
                ),
            ));
        }
        Ok(())
    }

    /// The stairs' geometry in the world: origin `(straight_length_m, 0)`, rising along +y.
    pub(crate) fn stairs_geometry(&self) -> StairsGeometry {
        StairsGeometry::new(
            &self.stairs,
            [self.straight_length_m, 0.0],
            StairsAxis::PlusY,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_follow_table_2() {
        let c = CourseConfig::default();
        assert_eq!(c.straight_length_m, 1.2);
        assert_eq!(c.stairs, StairsConfig::default());
        assert!(c.validate("terrain").is_ok());
    }

    #[test]
    fn course_stairs_rise_along_y_centred_on_the_road_end() {
        let g = CourseConfig::default().stairs_geometry();
        assert_eq!(g.axis, StairsAxis::PlusY);
        // Before the first riser: the turn pad.
        assert_eq!(g.height_at(1.2, 0.34), None);
        assert!((g.height_at(1.2, 0.36).unwrap() - 0.02).abs() < 1e-12);
        // Centred on x = 1.2 with the 1 m width.
        assert!(g.height_at(0.71, 0.36).is_some() && g.height_at(1.69, 0.36).is_some());
        assert_eq!(g.height_at(0.69, 0.36), None);
        assert_eq!(g.height_at(1.71, 0.36), None);
        // The landing.
        assert!((g.height_at(1.2, 0.35 + 1.6 + 0.4).unwrap() - 0.16).abs() < 1e-12);
    }

    #[test]
    fn validate_names_nested_fields() {
        let c = CourseConfig {
            straight_length_m: 0.0,
            ..Default::default()
        };
        let message = c.validate("terrain").unwrap_err().to_string();
        assert!(
            message.starts_with("terrain.straight_length_m: must be > 0"),
            "{message}"
        );
        let mut c = CourseConfig::default();
        c.stairs.step_rise_m = 0.5;
        let message = c.validate("terrain").unwrap_err().to_string();
        assert!(
            message.starts_with("terrain.stairs.step_rise_m: must be > 0 m and <= 0.1 m"),
            "{message}"
        );
        let c = CourseConfig {
            straight_length_m: 19.8,
            ..Default::default()
        };
        let message = c.validate("terrain").unwrap_err().to_string();
        assert!(
            message.starts_with("terrain: the stairs reach x = 20.3 m"),
            "{message}"
        );
    }
}
