//! The plugin registry: every component is registered by name with `inventory`.
//!
//! A plugin crate submits `Plugin<dyn Force>` (or another kind) entries; the binary must name
//! each plugin crate (`use epivm_plugins as _;`), or the linker drops their registrations.

use crate::analysis::Analysis;
use crate::boundary::BoundaryCondition;
use crate::constraint::Constraint;
use crate::error::ConfigError;
use crate::force::Force;
use crate::generator::Generator;
use crate::modifier::Modifier;
use crate::params::{ParamSpec, Params};
use crate::solver::Solver;
use crate::writer::Writer;

/// A registered component of kind `T`.
pub struct Plugin<T: ?Sized + 'static> {
    pub name: &'static str,
    /// One line shown by `epivm plugins`.
    pub description: &'static str,
    pub params: &'static [ParamSpec],
    pub build: fn(&Params) -> Result<Box<T>, ConfigError>,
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
    Generator,
    Force,
    Constraint,
    BoundaryCondition,
    Modifier,
    Solver,
    Writer,
    Analysis,
}

impl PluginKind {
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

/// Kind-erased description of a registered plugin.
#[derive(Debug, Clone, serde::Serialize)]
pub struct PluginInfo {
    pub kind: PluginKind,
    pub name: &'static str,
    pub description: &'static str,
    pub params: &'static [ParamSpec],
}

/// Registry look-ups for one kind of plugin.
pub trait Registered: 'static {
    const KIND: PluginKind;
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
        params: p.params,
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
