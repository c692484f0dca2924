//! Plugin parameters: a RON value from the scene, parsed into the plugin's own serde struct.
//!
//! The struct is also the parameters' documentation: [`schema`] derives each plugin's table
//! from its `schemars::JsonSchema`, and [`fields`] reads the fields its `Deserialize` accepts,
//! so that tests can prove the two agree.

use serde::de::{DeserializeOwned, Deserializer, IntoDeserializer};
use serde::Deserialize;

/// The fields a parameter type's `Deserialize` accepts, and the type each reads.
pub mod fields;
/// Parameter tables derived from a parameter type's JSON schema.
pub mod schema;

pub use fields::{accepted_fields, AcceptedField};
pub use schema::{param_specs, schema_of, ParamSpec};

use crate::error::ConfigError;

/// The raw parameters of one scene component, with the field path used in errors.
#[derive(Debug, Clone)]
pub struct Params {
    value: ron::Value,
    field: String,
}

impl Params {
    /// Wraps a scene value; `field` is its path in the scene, used in errors.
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
        // serde_path_to_error tracks where in the value the error arose, so a mistyped field is
        // named (`generator.params.h`), not only its block (`generator.params`).
        serde_path_to_error::deserialize::<_, T>(self.value.clone()).map_err(|e| {
            let path = e.path().to_string();
            let mut message = e.into_inner().to_string();
            // A bare identifier (`action: stop`) reaches here as the unit value.
            if message.contains("unit value") {
                message += " (write named options as strings, e.g. action: \"stop\")";
            }
            let field = match path.as_str() {
                "" | "." => self.field.clone(),
                inner => format!("{}.{inner}", self.field),
            };
            ConfigError::new(field, message)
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

/// Reads an option written as a string in scenes (`action: "stop"`) into an enum of unit
/// variants: use as `#[serde(deserialize_with = "epivm_core::params::named")]` on the field.
///
/// RON's untyped values lose bare enum names, so the enum cannot be read directly; its own
/// `Deserialize` (with `#[serde(rename_all = ...)]`) still decides the names, and its
/// `JsonSchema` lists them, so the documented and accepted names are one list.
pub fn named<'de, D, T>(deserializer: D) -> Result<T, D::Error>
where
    D: Deserializer<'de>,
    T: DeserializeOwned + schemars::JsonSchema,
{
    let name = String::deserialize(deserializer)?;
    let parsed: Result<T, serde::de::value::Error> =
        T::deserialize(name.as_str().into_deserializer());
    parsed.map_err(|_| {
        let schema = schema_of::<T>();
        let names: Vec<&str> = schema
            .get("enum")
            .and_then(serde_json::Value::as_array)
            .map(|names| names.iter().filter_map(serde_json::Value::as_str).collect())
            .unwrap_or_default();
        serde::de::Error::custom(format!(
            "unknown option `{name}`: expected {}",
            names.join(" | ")
        ))
    })
}
