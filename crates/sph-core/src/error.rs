//! The one error of a configuration value: its field, the value and what is allowed.

/// A configuration value out of its allowed range.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("invalid {field} = {value}: allowed {allowed}")]
pub struct ConfigError {
    /// Dotted field name, e.g. `scene.nu`.
    pub field: &'static str,
    pub value: String,
    pub allowed: &'static str,
}

impl ConfigError {
    /// `Ok` if `ok`, otherwise the error for `field` at `value`.
    pub fn check(
        ok: bool,
        field: &'static str,
        value: impl ToString,
        allowed: &'static str,
    ) -> Result<(), ConfigError> {
        if ok {
            Ok(())
        } else {
            Err(ConfigError {
                field,
                value: value.to_string(),
                allowed,
            })
        }
    }
}
