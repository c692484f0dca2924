//! One-line plugin registration: [`register!`](crate::register!), [`FromParams`] and [`Named`].
//!
//! ```ignore
//! impl FromParams for ApicalLineTension {
//!     type Params = LineTensionParams; // #[derive(Deserialize, JsonSchema)], documented fields
//!     fn from_params(p: LineTensionParams, at: &Params) -> Result<Self, ConfigError> { ... }
//! }
//! epivm_core::register!(Force, ApicalLineTension, "apical_line_tension", "E = λ Σ apical perimeters");
//! ```
//!
//! The line registers the plugin under its name, implements [`Named`] with that same name (so
//! `summary.json`'s `energy_terms` and every error use it), and documents the parameters from
//! `Params`'s JSON schema. It needs no `use` of `inventory` or of anything else.

use schemars::JsonSchema;
use serde::de::DeserializeOwned;

use crate::error::ConfigError;
use crate::params::Params;

/// A plugin built from a scene's `params`.
pub trait FromParams: Sized {
    /// What `params` parses into: a serde struct with `#[serde(deny_unknown_fields)]` that also
    /// derives `schemars::JsonSchema`; its field doc comments are the parameter descriptions,
    /// `#[serde(default ...)]` the defaults, `#[schemars(example = ...)]` a value for each
    /// required field (used by the registry's tests). [`NoParams`] when there are none.
    type Params: DeserializeOwned + JsonSchema;

    /// Builds the plugin from parsed parameters; `at` names fields in errors
    /// ([`Params::error`], [`Params::require_positive`], ...).
    fn from_params(params: Self::Params, at: &Params) -> Result<Self, ConfigError>;
}

/// The registered name of a plugin; implemented by [`register!`](crate::register!).
pub trait Named {
    /// The name scenes use, also the plugin's key in `summary.json` and in errors.
    fn name(&self) -> &'static str;
}

/// The parameters of a plugin that takes none: `params: ()` or `{}` only.
#[derive(Debug, Clone, Copy, Default, serde::Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct NoParams {}

/// Registers a plugin in one line:
/// `register!(Kind, Type, "name", "one-line description");`
///
/// `Kind` is `Force`, `Constraint`, `Generator`, `Solver`, `Modifier`, `Writer`, `Analysis`,
/// `BoundaryCondition::Constraint` or `BoundaryCondition::Force`; `Type` implements that trait
/// and [`FromParams`]. The line also implements [`Named`] for `Type`, so do not write `name()`.
#[macro_export]
macro_rules! register {
    (Force, $type:ty, $name:literal, $description:literal $(,)?) => {
        $crate::register!(@plugin dyn $crate::force::Force, $type, $name, $description,
            |plugin| ::std::boxed::Box::new(plugin));
    };
    (Constraint, $type:ty, $name:literal, $description:literal $(,)?) => {
        $crate::register!(@plugin dyn $crate::constraint::Constraint, $type, $name, $description,
            |plugin| ::std::boxed::Box::new(plugin));
    };
    (Generator, $type:ty, $name:literal, $description:literal $(,)?) => {
        $crate::register!(@plugin dyn $crate::generator::Generator, $type, $name, $description,
            |plugin| ::std::boxed::Box::new(plugin));
    };
    (Solver, $type:ty, $name:literal, $description:literal $(,)?) => {
        $crate::register!(@plugin dyn $crate::solver::Solver, $type, $name, $description,
            |plugin| ::std::boxed::Box::new(plugin));
    };
    (Modifier, $type:ty, $name:literal, $description:literal $(,)?) => {
        $crate::register!(@plugin dyn $crate::modifier::Modifier, $type, $name, $description,
            |plugin| ::std::boxed::Box::new(plugin));
    };
    (Writer, $type:ty, $name:literal, $description:literal $(,)?) => {
        $crate::register!(@plugin dyn $crate::writer::Writer, $type, $name, $description,
            |plugin| ::std::boxed::Box::new(plugin));
    };
    (Analysis, $type:ty, $name:literal, $description:literal $(,)?) => {
        $crate::register!(@plugin dyn $crate::analysis::Analysis, $type, $name, $description,
            |plugin| ::std::boxed::Box::new(plugin));
    };
    (BoundaryCondition::Constraint, $type:ty, $name:literal, $description:literal $(,)?) => {
        $crate::register!(@plugin $crate::boundary::BoundaryCondition, $type, $name, $description,
            |plugin| ::std::boxed::Box::new($crate::boundary::BoundaryCondition::Constraint(
                ::std::boxed::Box::new(plugin))));
    };
    (BoundaryCondition::Force, $type:ty, $name:literal, $description:literal $(,)?) => {
        $crate::register!(@plugin $crate::boundary::BoundaryCondition, $type, $name, $description,
            |plugin| ::std::boxed::Box::new($crate::boundary::BoundaryCondition::Force(
                ::std::boxed::Box::new(plugin))));
    };
    (@plugin $kind:ty, $type:ty, $name:literal, $description:literal, $wrap:expr) => {
        impl $crate::register::Named for $type {
            fn name(&self) -> &'static str {
                $name
            }
        }
        $crate::inventory::submit! {
            $crate::registry::Plugin::<$kind> {
                name: $name,
                description: $description,
                schema: $crate::params::schema_of::<<$type as $crate::register::FromParams>::Params>,
                accepted_fields:
                    $crate::params::accepted_fields::<<$type as $crate::register::FromParams>::Params>,
                build: |params| {
                    let parsed = params.parse::<<$type as $crate::register::FromParams>::Params>()?;
                    let plugin: $type =
                        <$type as $crate::register::FromParams>::from_params(parsed, params)?;
                    let wrap: fn($type) -> ::std::boxed::Box<$kind> = $wrap;
                    ::std::result::Result::Ok(wrap(plugin))
                },
            }
        }
    };
}
