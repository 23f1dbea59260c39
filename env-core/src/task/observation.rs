//! The observation's named layout: groups in a fixed order, a name per entry.

use std::ops::Range;

use super::config::MODULATION_NAMES;
use crate::robot::mount::NUM_LEGS;

/// One contiguous group of the observation vector.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ObsGroup {
    /// Group name, e.g. `joint_angles`.
    pub name: &'static str,
    /// Index range in the observation vector.
    pub range: Range<usize>,
    /// Unit of every entry, e.g. `rad`.
    pub unit: &'static str,
}

/// The observation layout, in order (the Observation Space table of `HexapodEnv`'s docs).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ObsLayout {
    groups: Vec<ObsGroup>,
    names: Vec<String>,
}

const JOINTS: [&str; 3] = ["alpha", "beta", "gamma"];

fn per_joint(prefix: &str) -> Vec<String> {
    (1..=NUM_LEGS)
        .flat_map(|leg| JOINTS.map(|j| format!("{prefix}_leg{leg}_{j}")))
        .collect()
}

fn per_axis(prefix: &str) -> Vec<String> {
    ["x", "y", "z"].map(|a| format!("{prefix}_{a}")).to_vec()
}

/// The optional parts of an observation layout.
#[derive(Clone, Copy, Debug, Default)]
pub struct ObsOptions {
    /// The route's nearest point (2 entries).
    pub route_offset: bool,
    /// Terrain heights ahead (0 for none).
    pub scan_points: usize,
    /// Gait modulation: 4 more previous actions, and the factors in use.
    pub modulation: bool,
    /// The tracked speed (1 entry).
    pub tracked_speed: bool,
    /// The time left in the plan's phase (1 entry).
    pub phase_time_left: bool,
}

impl ObsLayout {
    /// The layout with, at the end, the route offset, the terrain heights,
    /// the factors in use of gait modulation, the tracked speed and the time
    /// left in the phase, each when `options` asks for it; with modulation,
    /// the previous action has its 4 entries too.
    pub fn new(options: &ObsOptions) -> Self {
        let &ObsOptions {
            route_offset,
            scan_points,
            modulation,
            tracked_speed,
            phase_time_left,
        } = options;
        let mut previous_action = per_joint("previous_action");
        if modulation {
            previous_action.extend(MODULATION_NAMES.map(|m| format!("previous_action_{m}")));
        }
        let mut groups: Vec<(&'static str, &'static str, Vec<String>)> = vec![
            (
                "gait_phase",
                "",
                vec!["gait_phase_sin".into(), "gait_phase_cos".into()],
            ),
            ("projected_gravity", "", per_axis("projected_gravity")),
            ("linear_velocity", "m/s", per_axis("linear_velocity")),
            ("angular_velocity", "rad/s", per_axis("angular_velocity")),
            ("height", "m", vec!["height".into()]),
            ("joint_angles", "rad", per_joint("joint_angle")),
            ("joint_velocities", "rad/s", per_joint("joint_velocity")),
            ("previous_action", "", previous_action),
            (
                "foot_contacts",
                "",
                (1..=NUM_LEGS)
                    .map(|leg| format!("foot_contact_leg{leg}"))
                    .collect(),
            ),
            (
                "command",
                "",
                vec![
                    "command_forward_speed".into(),
                    "command_heading_error".into(),
                ],
            ),
        ];
        if route_offset {
            groups.push((
                "route_offset",
                "m",
                vec!["route_offset_forward".into(), "route_offset_left".into()],
            ));
        }
        if scan_points > 0 {
            let names = (0..scan_points)
                .map(|i| format!("height_scan_{i}"))
                .collect();
            groups.push(("height_scan", "m", names));
        }
        if modulation {
            // The factors in use, which lag the action's (last, so the other
            // groups keep their places).
            let names = MODULATION_NAMES.map(|m| format!("gait_modulation_{m}"));
            groups.push(("gait_modulation", "", names.to_vec()));
        }
        if tracked_speed {
            groups.push(("tracked_speed", "m/s", vec!["tracked_speed".into()]));
        }
        if phase_time_left {
            groups.push(("phase_time_left", "s", vec!["phase_time_left".into()]));
        }
        let mut layout = ObsLayout {
            groups: Vec::new(),
            names: Vec::new(),
        };
        for (name, unit, entries) in groups {
            let start = layout.names.len();
            layout.names.extend(entries);
            layout.groups.push(ObsGroup {
                name,
                range: start..layout.names.len(),
                unit,
            });
        }
        layout
    }

    /// Length of the observation vector.
    pub fn dim(&self) -> usize {
        self.names.len()
    }

    /// The name of every entry, in order.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// The groups, in order.
    pub fn groups(&self) -> &[ObsGroup] {
        &self.groups
    }

    /// The index range of group `name`, if the layout has it.
    pub fn range(&self, name: &str) -> Option<Range<usize>> {
        self.groups
            .iter()
            .find(|g| g.name == name)
            .map(|g| g.range.clone())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layout_is_contiguous_and_named() {
        let layout = ObsLayout::new(&ObsOptions {
            route_offset: true,
            scan_points: 12,
            ..ObsOptions::default()
        });
        let mut next = 0;
        for group in layout.groups() {
            assert_eq!(group.range.start, next, "{}", group.name);
            next = group.range.end;
        }
        assert_eq!(next, layout.dim());
        assert_eq!(
            layout.dim(),
            2 + 3 + 3 + 3 + 1 + 18 + 18 + 18 + 6 + 2 + 2 + 12
        );
        assert_eq!(layout.range("route_offset"), Some(74..76));
        assert_eq!(
            layout.names()[layout.range("joint_angles").unwrap().start],
            "joint_angle_leg1_alpha"
        );
        assert_eq!(layout.names().last().unwrap(), "height_scan_11");
    }

    #[test]
    fn route_offset_and_scan_are_optional() {
        let plain = ObsLayout::new(&ObsOptions::default());
        assert_eq!(plain.range("route_offset"), None);
        assert_eq!(plain.range("height_scan"), None);
        assert_eq!(plain.dim(), 74);
        assert_eq!(
            ObsLayout::new(&ObsOptions {
                scan_points: 12,
                ..ObsOptions::default()
            })
            .range("height_scan"),
            Some(74..86)
        );
    }

    #[test]
    fn modulation_adds_four_previous_actions_and_the_factors_in_use() {
        let layout = ObsLayout::new(&ObsOptions {
            modulation: true,
            ..ObsOptions::default()
        });
        assert_eq!(layout.dim(), 82);
        let previous = layout.range("previous_action").unwrap();
        assert_eq!(previous.len(), 22);
        assert_eq!(layout.names()[previous.end - 1], "previous_action_turn");
        assert_eq!(layout.range("gait_modulation"), Some(78..82));
        assert_eq!(layout.names()[81], "gait_modulation_turn");
    }

    #[test]
    fn the_tracked_speed_comes_last() {
        let layout = ObsLayout::new(&ObsOptions {
            modulation: true,
            tracked_speed: true,
            ..ObsOptions::default()
        });
        assert_eq!(layout.range("tracked_speed"), Some(82..83));
        assert_eq!(layout.names()[82], "tracked_speed");
    }

    #[test]
    fn the_time_left_in_the_phase_follows_the_tracked_speed() {
        let layout = ObsLayout::new(&ObsOptions {
            modulation: true,
            tracked_speed: true,
            phase_time_left: true,
            ..ObsOptions::default()
        });
        assert_eq!(layout.range("phase_time_left"), Some(83..84));
        assert_eq!(layout.dim(), 84);
        let alone = ObsLayout::new(&ObsOptions {
            phase_time_left: true,
            ..ObsOptions::default()
        });
        assert_eq!(alone.range("phase_time_left"), Some(74..75));
    }
}
