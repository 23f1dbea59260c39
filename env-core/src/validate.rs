//! Range checks shared by every config section; each error names its field.

use crate::error::{CoreError, Result};

/// `prefix.name`, or `name` alone for an empty prefix.
pub(crate) fn field_name(prefix: &str, name: &str) -> String {
    if prefix.is_empty() {
        name.to_owned()
    } else {
        format!("{prefix}.{name}")
    }
}

/// " m" for "m", nothing for a dimensionless value.
fn with_unit(unit: &str) -> String {
    if unit.is_empty() {
        String::new()
    } else {
        format!(" {unit}")
    }
}

/// Err unless `value` is finite and > 0; `unit` goes into the message.
pub(crate) fn require_positive(field: &str, value: f64, unit: &str) -> Result<()> {
    if value.is_finite() && value > 0.0 {
        return Ok(());
    }
    let unit = with_unit(unit);
    Err(CoreError::config(
        field,
        format!("must be > 0{unit} (got {value})"),
    ))
}

/// Err unless `value` is finite and >= 0; `unit` goes into the message.
pub(crate) fn require_non_negative(field: &str, value: f64, unit: &str) -> Result<()> {
    if value.is_finite() && value >= 0.0 {
        return Ok(());
    }
    let unit = with_unit(unit);
    Err(CoreError::config(
        field,
        format!("must be >= 0{unit} (got {value})"),
    ))
}

/// Err unless `value` is finite and >= `min`; `why` says what goes wrong below it.
pub(crate) fn require_at_least(
    field: &str,
    value: f64,
    min: f64,
    unit: &str,
    why: &str,
) -> Result<()> {
    if value.is_finite() && value >= min {
        return Ok(());
    }
    let unit = with_unit(unit);
    Err(CoreError::config(
        field,
        format!("must be >= {min}{unit} (got {value}): {why}"),
    ))
}

/// Err unless `value` is finite and in `[lo, hi]`.
pub(crate) fn require_in_range(field: &str, value: f64, lo: f64, hi: f64) -> Result<()> {
    if value.is_finite() && (lo..=hi).contains(&value) {
        return Ok(());
    }
    Err(CoreError::config(
        field,
        format!("must be in [{lo}, {hi}] (got {value})"),
    ))
}

/// Err unless every component of `value` is finite.
pub(crate) fn require_finite(field: &str, value: &[f64], unit: &str) -> Result<()> {
    if value.iter().all(|v| v.is_finite()) {
        return Ok(());
    }
    let unit = with_unit(unit);
    Err(CoreError::config(
        field,
        format!("must be finite{unit} (got {value:?})"),
    ))
}
