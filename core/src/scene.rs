//! Scenes: RON files naming every component of a run. Nothing a scene does not name runs.
//!
//! ```ron
//! Scene(
//!     name: "plate",
//!     seed: 1,
//!     output: "output/plate",
//!     generator: (name: "hex_plate", params: {"nx": 10, "ny": 10}),
//!     forces: [(name: "surface_tension")],
//!     constraints: [(name: "volume_constraint")],
//!     boundary_conditions: [(name: "orthogonal_boundary")],
//!     solver: (name: "overdamped_euler", params: {"dt": 0.1},
//!              stop: (max_force: 1e-6, max_steps: 20000)),
//!     writers: [(name: "vtk", every: 200)],
//! )
//! ```

use std::path::{Path, PathBuf};

use serde::Deserialize;

pub use crate::checkpoint::CheckpointSpec;
use crate::error::ConfigError;
use crate::params::Params;
pub use crate::stability::StabilitySpec;
pub use crate::stopping::AreaChangeRule;

/// The schema of a component's `params` as `epivm scene-help` shows it: the plugin's own
/// parameters (`epivm plugins`), written as a RON struct.
type ParamsSchema = std::collections::BTreeMap<String, serde_json::Value>;

fn empty_map() -> ron::Value {
    ron::Value::Map(ron::Map::new())
}

/// A named component and its parameters.
#[derive(Clone, Debug, Deserialize, serde::Serialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ComponentSpec {
    /// The registered plugin name.
    pub name: String,
    /// The plugin's parameters as written, a struct (absent: all defaults; `epivm plugins` lists
    /// each plugin's).
    #[serde(default = "empty_map")]
    #[schemars(with = "ParamsSchema")]
    pub params: ron::Value,
}

impl ComponentSpec {
    /// The parameters, with `field` (e.g. `forces[0]`) as the path errors name.
    pub fn params(&self, field: &str) -> Params {
        Params::new(self.params.clone(), format!("{field}.params"))
    }
}

/// When a run stops.
#[derive(Clone, Debug, Deserialize, serde::Serialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct StoppingRule {
    /// Converged once the largest projected vertex force is below this.
    pub max_force: f64,
    /// Or once |ΔE| per step falls below this (absolute; disabled when absent).
    pub energy_change: Option<f64>,
    /// Give up (not converged) after this many steps.
    pub max_steps: usize,
    /// Stop once the population has at least this many cells (growth runs; absent: never).
    pub max_cells: Option<usize>,
    /// Or converged once no face area changed by more than a cutoff over a window (the paper's
    /// rule; disabled when absent).
    pub area_change: Option<AreaChangeRule>,
    /// Give up (not converged) once the simulated time reaches this (disabled when absent).
    pub max_time: Option<f64>,
}

impl Default for StoppingRule {
    fn default() -> Self {
        Self {
            max_force: 1e-6,
            energy_change: None,
            max_steps: 100_000,
            max_cells: None,
            area_change: None,
            max_time: None,
        }
    }
}

/// The solver and its stopping rule.
#[derive(Clone, Debug, Deserialize, serde::Serialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SolverSpec {
    /// The registered solver name.
    pub name: String,
    /// The solver's parameters as written, a struct (absent: all defaults; `epivm plugins`).
    #[serde(default = "empty_map")]
    #[schemars(with = "ParamsSchema")]
    pub params: ron::Value,
    /// When the run stops.
    #[serde(default)]
    pub stop: StoppingRule,
}

/// How the processes (modifiers' population hooks: growth, division, T1s, ...) interleave with
/// the solver. Both run the same processes; they differ in when and on which clock.
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Deserialize, serde::Serialize, schemars::JsonSchema,
)]
#[serde(deny_unknown_fields)]
pub enum Dynamics {
    /// The processes run after every solver step on the solver's clock (the overdamped Euler's
    /// Σ dt): growth and relaxation happen together, as in the paper's time stepping.
    #[default]
    Overdamped,
    /// The processes run only once the solver has met the stopping rule (`max_force`, or
    /// `energy_change`): each such stage advances the processes' clock by `increment`, then the
    /// population changes (grow, divide, T1s) and the solver relaxes again. The run ends when a
    /// stage changes nothing and nothing is pending, or at `max_steps` / `max_cells`.
    QuasiStatic {
        /// Process time per stage (the growth increment).
        increment: f64,
    },
}

/// A writer and its cadence.
#[derive(Clone, Debug, Deserialize, serde::Serialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct WriterSpec {
    /// The registered writer name.
    pub name: String,
    /// Write every `every` steps (0: only the first and the final state).
    #[serde(default)]
    pub every: usize,
    /// The writer's parameters as written, a struct (absent: all defaults; `epivm plugins`).
    #[serde(default = "empty_map")]
    #[schemars(with = "ParamsSchema")]
    pub params: ron::Value,
}

/// A whole run.
#[derive(Clone, Debug, Deserialize, serde::Serialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// The run's name (`summary.json`'s `scene`).
    pub name: String,
    /// Seed of every random choice (generator noise, Lanczos start vectors).
    #[serde(default)]
    pub seed: u64,
    /// Output folder, relative to the working directory.
    #[serde(default = "default_output")]
    pub output: PathBuf,
    /// The generator of the initial population.
    pub generator: ComponentSpec,
    /// Forces (at least one, counting boundary loads).
    #[serde(default)]
    pub forces: Vec<ComponentSpec>,
    /// Exact constraints, enforced by projection.
    #[serde(default)]
    pub constraints: Vec<ComponentSpec>,
    /// Boundary conditions: each becomes a constraint or a force.
    #[serde(default)]
    pub boundary_conditions: Vec<ComponentSpec>,
    /// Hooks at set-up, after each step and at the end, in this order.
    #[serde(default)]
    pub modifiers: Vec<ComponentSpec>,
    /// The solver and its stopping rule.
    pub solver: SolverSpec,
    /// When the processes run: after every step (default) or at relaxed stages.
    #[serde(default)]
    pub dynamics: Dynamics,
    /// Output formats and cadences.
    #[serde(default)]
    pub writers: Vec<WriterSpec>,
    /// Analyses of the final state, run in this order after the solver (not after a diverged
    /// run).
    #[serde(default)]
    pub analyses: Vec<ComponentSpec>,
    /// Eigen-analysis of the final state (absent: none): shorthand for the `stability` analysis,
    /// run before the ones in `analyses`.
    #[serde(default)]
    pub stability: Option<StabilitySpec>,
    /// Checkpoints for `epivm run --resume` (absent: none), e.g. `checkpoint: (every: 100)`.
    #[serde(default)]
    pub checkpoint: Option<CheckpointSpec>,
}

fn default_output() -> PathBuf {
    PathBuf::from("output")
}

impl Scene {
    /// Parses a scene; the error gives line and column.
    pub fn from_ron(text: &str, origin: &str) -> Result<Self, ConfigError> {
        // `energy_change: 1e-9` as well as `Some(1e-9)`: optional fields take the bare value.
        let scene: Scene = ron::Options::default()
            .with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME)
            .from_str(text)
            .map_err(|e| {
                if let ron::Error::ExpectedDifferentStructName { found, .. } = &e.code {
                    if found == "Sweep" {
                        return ConfigError::new(
                            origin,
                            "this is a sweep file (`Sweep(...)`), not a scene: run it with \
                             `epivm sweep FILE`",
                        );
                    }
                }
                ConfigError::new(origin, format!("malformed scene: {e}"))
            })?;
        scene.check_stopping_rule()?;
        scene.check_dynamics()?;
        scene.check_stability()?;
        if scene.checkpoint.as_ref().is_some_and(|c| c.every == 0) {
            return Err(ConfigError::new(
                "checkpoint.every",
                "must be at least 1 (steps between checkpoints); leave `checkpoint` out for none",
            ));
        }
        Ok(scene)
    }

    /// Reads and parses a scene file.
    pub fn from_file(path: &Path) -> Result<Self, ConfigError> {
        let text = std::fs::read_to_string(path).map_err(|e| {
            ConfigError::new(
                path.display().to_string(),
                format!("cannot read scene: {e}"),
            )
        })?;
        Self::from_ron(&text, &path.display().to_string())
    }

    fn check_stability(&self) -> Result<(), ConfigError> {
        let Some(spec) = &self.stability else {
            return Ok(());
        };
        spec.validate(&Params::empty("stability"))?;
        if let Some(i) = self.analyses.iter().position(|a| a.name == "stability") {
            return Err(ConfigError::new(
                format!("analyses[{i}].name"),
                "`stability` is already requested by the scene's `stability` field; give it once",
            ));
        }
        Ok(())
    }

    fn check_dynamics(&self) -> Result<(), ConfigError> {
        if let Dynamics::QuasiStatic { increment } = self.dynamics {
            if !(increment.is_finite() && increment > 0.0) {
                return Err(ConfigError::new(
                    "dynamics.increment",
                    format!("must be a positive number, got {increment}"),
                ));
            }
        }
        Ok(())
    }

    fn check_stopping_rule(&self) -> Result<(), ConfigError> {
        let stop = &self.solver.stop;
        if !(stop.max_force.is_finite() && stop.max_force > 0.0) {
            return Err(ConfigError::new(
                "solver.stop.max_force",
                format!("must be a positive number, got {}", stop.max_force),
            ));
        }
        if let Some(rule) = &stop.area_change {
            rule.validate()?;
        }
        if let Some(t) = stop.max_time {
            if !(t.is_finite() && t > 0.0) {
                return Err(ConfigError::new(
                    "solver.stop.max_time",
                    format!("must be a positive number, got {t}"),
                ));
            }
        }
        if let Some(de) = stop.energy_change {
            if !(de.is_finite() && de > 0.0) {
                return Err(ConfigError::new(
                    "solver.stop.energy_change",
                    format!("must be a positive number, got {de}"),
                ));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const MINIMAL: &str = r#"Scene(
        name: "t",
        generator: (name: "g", params: {"nx": 3, "gamma": 1.5}),
        solver: (name: "s", stop: (max_force: 1e-5)),
        writers: [(name: "w", every: 10)],
    )"#;

    #[derive(Deserialize, Debug)]
    #[serde(deny_unknown_fields)]
    struct GeneratorParams {
        nx: u32,
        gamma: f64,
    }

    #[test]
    fn a_minimal_scene_parses_with_defaults() {
        let scene = Scene::from_ron(MINIMAL, "test").unwrap();
        assert_eq!(scene.solver.stop.max_force, 1e-5);
        assert_eq!(scene.solver.stop.max_steps, 100_000);
        assert_eq!(scene.writers[0].every, 10);
        assert!(scene.forces.is_empty());
        let params: GeneratorParams = scene.generator.params("generator").parse().unwrap();
        assert_eq!(params.nx, 3);
        assert_eq!(params.gamma, 1.5);
    }

    #[test]
    fn struct_syntax_params_parse_too() {
        let text = MINIMAL.replace(r#"{"nx": 3, "gamma": 1.5}"#, "(nx: 3, gamma: 1.5)");
        let scene = Scene::from_ron(&text, "test").unwrap();
        let params: GeneratorParams = scene.generator.params("generator").parse().unwrap();
        assert_eq!(params.nx, 3);
    }

    #[test]
    fn unknown_parameter_names_the_field() {
        let text = MINIMAL.replace("gamma", "gama");
        let scene = Scene::from_ron(&text, "test").unwrap();
        let err = scene
            .generator
            .params("generator")
            .parse::<GeneratorParams>()
            .unwrap_err();
        // The path to the offending key, through serde_path_to_error.
        assert_eq!(err.field, "generator.params.gama");
        assert!(err.message.contains("gama"), "{err}");
    }

    #[test]
    fn malformed_scene_is_an_error_with_position() {
        let err = Scene::from_ron("Scene(name: \"x\", generator: (", "bad.ron").unwrap_err();
        assert_eq!(err.field, "bad.ron");
        assert!(err.message.contains("malformed scene"), "{err}");
    }

    #[test]
    fn a_stability_analysis_is_optional_and_checked() {
        assert!(Scene::from_ron(MINIMAL, "t").unwrap().stability.is_none());
        let with =
            |spec: &str| MINIMAL.replace("writers:", &format!("stability: {spec}, writers:"));
        let scene = Scene::from_ron(&with("Some((modes: 2))"), "t").unwrap();
        assert_eq!(scene.stability.unwrap().modes, 2);
        let err = Scene::from_ron(&with("Some((modes: 0))"), "t").unwrap_err();
        assert_eq!(err.field, "stability.modes");
        let err = Scene::from_ron(&with("Some((tolerance: -1.0))"), "t").unwrap_err();
        assert_eq!(err.field, "stability.tolerance");
    }

    #[test]
    fn the_stability_shorthand_and_a_named_stability_analysis_cannot_both_be_given() {
        let text = MINIMAL.replace(
            "writers:",
            r#"stability: Some(()), analyses: [(name: "stability")], writers:"#,
        );
        let err = Scene::from_ron(&text, "t").unwrap_err();
        assert_eq!(err.field, "analyses[0].name");
        let text = MINIMAL.replace("writers:", r#"analyses: [(name: "stability")], writers:"#);
        assert_eq!(
            Scene::from_ron(&text, "t").unwrap().analyses[0].name,
            "stability"
        );
    }

    #[test]
    fn dynamics_default_to_overdamped_and_a_quasi_static_increment_must_be_positive() {
        assert_eq!(
            Scene::from_ron(MINIMAL, "t").unwrap().dynamics,
            Dynamics::Overdamped
        );
        let with = |d: &str| MINIMAL.replace("writers:", &format!("dynamics: {d}, writers:"));
        let scene = Scene::from_ron(&with("QuasiStatic(increment: 0.5)"), "t").unwrap();
        assert_eq!(scene.dynamics, Dynamics::QuasiStatic { increment: 0.5 });
        let err = Scene::from_ron(&with("QuasiStatic(increment: 0.0)"), "t").unwrap_err();
        assert_eq!(err.field, "dynamics.increment");
    }

    #[test]
    fn non_positive_force_tolerance_is_rejected() {
        let text = MINIMAL.replace("1e-5", "-1.0");
        let err = Scene::from_ron(&text, "t").unwrap_err();
        assert_eq!(err.field, "solver.stop.max_force");
    }
}
