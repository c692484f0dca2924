//! The plugin registry: every component is registered by name with `inventory`.
//!
//! A plugin crate registers each plugin with one [`register!`](crate::register!) line, which
//! submits a `Plugin<dyn Force>` (or another kind) entry; the binary must name each plugin crate
//! (`use epivm_plugins as _;`), or the linker drops their registrations.

use crate::analysis::Analysis;
use crate::boundary::BoundaryCondition;
use crate::constraint::Constraint;
use crate::error::ConfigError;
use crate::force::Force;
use crate::generator::Generator;
use crate::modifier::Modifier;
use crate::params::{param_specs, AcceptedField, ParamSpec, Params};
use crate::scene::ComponentSpec;
use crate::solver::Solver;
use crate::writer::Writer;

/// A registered component of kind `T`; written by [`register!`](crate::register!).
pub struct Plugin<T: ?Sized + 'static> {
    /// The name scenes use.
    pub name: &'static str,
    /// One line shown by `epivm plugins`.
    pub description: &'static str,
    /// The JSON schema of the parameter type (the documentation of its parameters).
    pub schema: fn() -> schemars::Schema,
    /// The fields the parameter type's `Deserialize` accepts (compared with `schema` in tests).
    pub accepted_fields: fn() -> Vec<AcceptedField>,
    /// Parses the parameters and builds the component.
    pub build: fn(&Params) -> Result<Box<T>, ConfigError>,
}

impl<T: ?Sized + 'static> Plugin<T> {
    /// The documented parameters, in declaration order.
    pub fn params(&self) -> Vec<ParamSpec> {
        let order: Vec<&str> = (self.accepted_fields)().iter().map(|f| f.name).collect();
        param_specs(&(self.schema)(), &order)
    }
}

inventory::collect!(Plugin<dyn Force>);
inventory::collect!(Plugin<dyn Constraint>);
inventory::collect!(Plugin<BoundaryCondition>);
inventory::collect!(Plugin<dyn Generator>);
inventory::collect!(Plugin<dyn Solver>);
inventory::collect!(Plugin<dyn Modifier>);
inventory::collect!(Plugin<dyn Writer>);
inventory::collect!(Plugin<dyn Analysis>);

/// The kinds of plugins, as named in scenes and in `epivm plugins`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum PluginKind {
    /// Builds the initial population.
    Generator,
    /// An energy and its gradient.
    Force,
    /// An exact constraint.
    Constraint,
    /// A constraint or a load at the tissue's boundary.
    BoundaryCondition,
    /// A hook into the simulation loop.
    Modifier,
    /// A relaxation or dynamics method.
    Solver,
    /// An output format.
    Writer,
    /// Analyses the final state.
    Analysis,
}

impl PluginKind {
    /// The kind's name in scenes and in `epivm plugins`.
    pub fn as_str(self) -> &'static str {
        match self {
            PluginKind::Generator => "generator",
            PluginKind::Force => "force",
            PluginKind::Constraint => "constraint",
            PluginKind::BoundaryCondition => "boundary_condition",
            PluginKind::Modifier => "modifier",
            PluginKind::Solver => "solver",
            PluginKind::Writer => "writer",
            PluginKind::Analysis => "analysis",
        }
    }
}

/// Kind-erased description of a registered plugin (one entry of `epivm plugins --json`).
#[derive(Debug, Clone, serde::Serialize)]
pub struct PluginInfo {
    /// Its kind.
    pub kind: PluginKind,
    /// Its registered name.
    pub name: &'static str,
    /// One line.
    pub description: &'static str,
    /// Its parameters, from `schema`.
    pub params: Vec<ParamSpec>,
    /// The JSON schema of its parameter type.
    pub schema: schemars::Schema,
    /// The fields its parameter type's `Deserialize` accepts, with the type each reads.
    #[serde(skip)]
    pub accepted_fields: Vec<AcceptedField>,
}

impl PluginInfo {
    /// Parses `params` and builds the plugin, dropping it: whether a scene's `params` is accepted.
    pub fn try_build(&self, params: &Params) -> Result<(), ConfigError> {
        let name = self.name;
        match self.kind {
            PluginKind::Generator => build::<dyn Generator>(name, params, "name").map(drop),
            PluginKind::Force => build::<dyn Force>(name, params, "name").map(drop),
            PluginKind::Constraint => build::<dyn Constraint>(name, params, "name").map(drop),
            PluginKind::BoundaryCondition => {
                build::<BoundaryCondition>(name, params, "name").map(drop)
            }
            PluginKind::Modifier => build::<dyn Modifier>(name, params, "name").map(drop),
            PluginKind::Solver => build::<dyn Solver>(name, params, "name").map(drop),
            PluginKind::Writer => build::<dyn Writer>(name, params, "name").map(drop),
            PluginKind::Analysis => build::<dyn Analysis>(name, params, "name").map(drop),
        }
    }
}

/// Registry look-ups for one kind of plugin.
pub trait Registered: 'static {
    /// The kind.
    const KIND: PluginKind;
    /// Every registered plugin of this kind, sorted by name.
    fn plugins() -> Vec<&'static Plugin<Self>>;
}

macro_rules! registered {
    ($t:ty, $kind:expr) => {
        impl Registered for $t {
            const KIND: PluginKind = $kind;
            fn plugins() -> Vec<&'static Plugin<Self>> {
                let mut all: Vec<_> = inventory::iter::<Plugin<$t>>.into_iter().collect();
                all.sort_by_key(|p| p.name);
                all
            }
        }
    };
}

registered!(dyn Force, PluginKind::Force);
registered!(dyn Constraint, PluginKind::Constraint);
registered!(BoundaryCondition, PluginKind::BoundaryCondition);
registered!(dyn Generator, PluginKind::Generator);
registered!(dyn Solver, PluginKind::Solver);
registered!(dyn Modifier, PluginKind::Modifier);
registered!(dyn Writer, PluginKind::Writer);
registered!(dyn Analysis, PluginKind::Analysis);

/// Finds a plugin of kind `T` by name; the error names the field and suggests the nearest name.
pub fn find<T: Registered + ?Sized>(
    name: &str,
    field: &str,
) -> Result<&'static Plugin<T>, ConfigError> {
    let plugins = T::plugins();
    if let Some(p) = plugins.iter().find(|p| p.name == name) {
        return Ok(p);
    }
    let nearest = plugins
        .iter()
        .map(|p| (strsim::damerau_levenshtein(name, p.name), p.name))
        .min();
    let known: Vec<_> = plugins.iter().map(|p| p.name).collect();
    let hint = match nearest {
        Some((d, n)) if d <= 3.max(name.len() / 3) => format!("; did you mean `{n}`?"),
        _ => String::new(),
    };
    Err(ConfigError::new(
        field,
        format!(
            "unknown {} `{name}`{hint} (known: {})",
            T::KIND.as_str(),
            known.join(", ")
        ),
    ))
}

/// Builds a plugin of kind `T` from its name and parameters.
pub fn build<T: Registered + ?Sized>(
    name: &str,
    params: &Params,
    field: &str,
) -> Result<Box<T>, ConfigError> {
    (find::<T>(name, field)?.build)(params)
}

fn infos<T: Registered + ?Sized>() -> impl Iterator<Item = PluginInfo> {
    T::plugins().into_iter().map(|p| PluginInfo {
        kind: T::KIND,
        name: p.name,
        description: p.description,
        params: p.params(),
        schema: (p.schema)(),
        accepted_fields: (p.accepted_fields)(),
    })
}

/// Every registered plugin, grouped by kind and sorted by name.
pub fn all_plugins() -> Vec<PluginInfo> {
    let mut all = Vec::new();
    all.extend(infos::<dyn Generator>());
    all.extend(infos::<dyn Force>());
    all.extend(infos::<dyn Constraint>());
    all.extend(infos::<BoundaryCondition>());
    all.extend(infos::<dyn Modifier>());
    all.extend(infos::<dyn Solver>());
    all.extend(infos::<dyn Writer>());
    all.extend(infos::<dyn Analysis>());
    all
}

/// Builds the plugins of kind `T` a scene lists under `field` (`forces`, `writers`, ...) from
/// their (name, params); errors name `field[i].name` or `field[i].params`.
pub(crate) fn build_all<'a, T: Registered + ?Sized>(
    field: &str,
    specs: impl IntoIterator<Item = (&'a str, &'a ron::Value)>,
) -> Result<Vec<Box<T>>, ConfigError> {
    let build = |(i, (name, params)): (usize, (&str, &ron::Value))| {
        let params = Params::new(params.clone(), format!("{field}[{i}].params"));
        build::<T>(name, &params, &format!("{field}[{i}].name"))
    };
    specs.into_iter().enumerate().map(build).collect()
}

/// The (name, params) of each component spec.
pub(crate) fn named(specs: &[ComponentSpec]) -> impl Iterator<Item = (&str, &ron::Value)> {
    specs.iter().map(|s| (s.name.as_str(), &s.params))
}
