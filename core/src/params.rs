//! Plugin parameters: a RON value from the scene, parsed into the plugin's own serde struct.

use serde::de::DeserializeOwned;

use crate::error::ConfigError;

/// One documented parameter of a plugin (its schema entry).
#[derive(Debug, Clone, Copy, serde::Serialize)]
pub struct ParamSpec {
    /// The field name in the scene.
    pub name: &'static str,
    /// `f64`, `u32`, `bool`, `string`, `[f64; 3]`, ...
    pub kind: &'static str,
    /// Default as written in a scene, or `None` when required.
    pub default: Option<&'static str>,
    /// One line on what it does and its range.
    pub description: &'static str,
}

/// The raw parameters of one scene component, with the field path used in errors.
#[derive(Debug, Clone)]
pub struct Params {
    value: ron::Value,
    field: String,
}

impl Params {
    /// Parameters `value` found at `field` (`params: ()` counts as none).
    pub fn new(value: ron::Value, field: impl Into<String>) -> Self {
        // `params: ()` reads as the unit value; it means "no parameters", like `{}`.
        let value = match value {
            ron::Value::Unit => ron::Value::Map(ron::Map::new()),
            other => other,
        };
        Self {
            value,
            field: field.into(),
        }
    }

    /// Empty parameters (every field takes its default).
    pub fn empty(field: impl Into<String>) -> Self {
        Self::new(ron::Value::Map(ron::Map::new()), field)
    }

    /// The path of these parameters in the scene, e.g. `forces[0].params`.
    pub fn field(&self) -> &str {
        &self.field
    }

    /// Deserialises into `T`; unknown or mistyped fields give an error naming the field.
    pub fn parse<T: DeserializeOwned>(&self) -> Result<T, ConfigError> {
        self.value.clone().into_rust::<T>().map_err(|e| {
            let mut message = e.to_string();
            // A bare identifier (`action: stop`) reaches here as the unit value.
            if message.contains("unit value") {
                message += " (write named options as strings, e.g. action: \"stop\")";
            }
            ConfigError::new(self.field.clone(), message)
        })
    }

    /// An error about one parameter of this component.
    pub fn error(&self, name: &str, message: impl Into<String>) -> ConfigError {
        ConfigError::new(format!("{}.{name}", self.field), message)
    }

    /// Checks that `value` is finite and strictly positive.
    pub fn require_positive(&self, name: &str, value: f64) -> Result<(), ConfigError> {
        if value.is_finite() && value > 0.0 {
            Ok(())
        } else {
            Err(self.error(name, format!("must be a positive number, got {value}")))
        }
    }

    /// Checks that `value` is finite and non-negative.
    pub fn require_non_negative(&self, name: &str, value: f64) -> Result<(), ConfigError> {
        if value.is_finite() && value >= 0.0 {
            Ok(())
        } else {
            Err(self.error(name, format!("must be a non-negative number, got {value}")))
        }
    }
}
