//! The `[terrain]` table of a task config: which terrain, its fields, their
//! ranges, with errors that name the key.

use serde::{Deserialize, Serialize};

use super::layout::LayoutRanges;
use super::stairs::{StairsAxis, StairsGeometry};
use super::{CourseConfig, StairsConfig};
use crate::error::Result;

/// What the robot walks on (the `[terrain]` table of a task config, chosen by `kind`).
///
/// Unknown keys are rejected for every kind, `flat` included (serde alone would
/// ignore keys beside the tag of a unit variant). Reading goes through a
/// table and then the variant's own fields ([`TryFrom<toml::Table>`]), so an
/// error names the key at fault (`terrain.step_rise_m: invalid type: ...`):
/// serde's internally tagged enums lose the key's path.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(
    tag = "kind",
    rename_all = "snake_case",
    deny_unknown_fields,
    try_from = "toml::Table"
)]
pub enum TerrainConfig {
    /// Flat ground at z = 0: the straight road and the turn pad (`kind = "flat"`).
    Flat,
    /// Stepped ground ahead of the robot, rising along +x from the origin,
    /// centred on y = 0 (`kind = "stairs"`).
    Stairs(StairsConfig),
    /// The paper's Figure 1 / Table 2 course (`kind = "course"`).
    Course(CourseConfig),
}

/// A table that must be empty.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct NoFields {}

impl TryFrom<toml::Table> for TerrainConfig {
    type Error = String;

    /// Reads the table's fields as a TOML document of their own: the parser's
    /// error then points at the key, which the message names.
    fn try_from(mut table: toml::Table) -> std::result::Result<Self, String> {
        let kind = match table.remove("kind") {
            Some(toml::Value::String(kind)) => kind,
            Some(other) => return Err(format!("terrain.kind: expected a string, got {other}")),
            None => return Err("missing field `kind`".to_owned()),
        };
        let text = toml::to_string(&table).map_err(|e| e.to_string())?;
        let named = |e: toml::de::Error| match e.span().and_then(|span| key_at(&text, span.start)) {
            Some(key) => format!("terrain.{key}: {}", e.message().trim_end()),
            None => e.message().trim_end().to_owned(),
        };
        match kind.as_str() {
            "flat" => toml::from_str::<NoFields>(&text).map(|NoFields {}| TerrainConfig::Flat),
            "stairs" => toml::from_str(&text).map(TerrainConfig::Stairs),
            "course" => toml::from_str(&text).map(TerrainConfig::Course),
            other => {
                return Err(format!(
                    "unknown variant `{other}`, expected one of `flat`, `stairs`, `course`"
                ))
            }
        }
        .map_err(named)
    }
}

/// The dotted key whose value starts at byte `at` of a TOML document
/// (`stairs.step_rise_m` under a `[stairs]` header).
fn key_at(text: &str, at: usize) -> Option<String> {
    let before = text.get(..at)?;
    let line = before.rsplit('\n').next()?;
    let (key, _) = line.split_once('=')?;
    let header = before
        .lines()
        .rev()
        .find_map(|l| l.trim().strip_prefix('[')?.strip_suffix(']'));
    let key = key.trim();
    Some(match header {
        Some(table) => format!("{table}.{key}"),
        None => key.to_owned(),
    })
}

impl TerrainConfig {
    /// Checks every field's range; errors name the field as `prefix.field`
    /// (`terrain.step_rise_m: must be > 0 m and <= 0.1 m (got 0.2)`).
    pub fn validate(&self, prefix: &str) -> Result<()> {
        match self {
            TerrainConfig::Flat => Ok(()),
            TerrainConfig::Stairs(stairs) => stairs.validate(prefix),
            TerrainConfig::Course(course) => course.validate(prefix),
        }
    }

    /// The steps' geometry as configured, the rise range and the layout
    /// ranges; `None` for flat ground.
    pub(super) fn stairs_geometry(
        &self,
    ) -> Option<(StairsGeometry, Option<[f64; 2]>, LayoutRanges)> {
        match self {
            TerrainConfig::Flat => None,
            TerrainConfig::Stairs(stairs) => Some((
                StairsGeometry::new(stairs, [0.0, 0.0], StairsAxis::PlusX),
                stairs.rise_range_m,
                LayoutRanges::of_stairs(stairs),
            )),
            TerrainConfig::Course(course) => Some((
                course.stairs_geometry(),
                course.stairs.rise_range_m,
                LayoutRanges::of_course(course),
            )),
        }
    }

    /// The most steps any episode has (0 for flat ground).
    pub(super) fn max_step_count(&self) -> usize {
        match self {
            TerrainConfig::Flat => 0,
            TerrainConfig::Stairs(stairs) => stairs.max_step_count(),
            TerrainConfig::Course(course) => course.stairs.max_step_count(),
        }
    }
}
