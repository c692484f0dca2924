//! Error types shared by the framework. Messages name the offending field.

use std::path::PathBuf;

/// A bad parameter or scene entry; `field` is a path such as `generator.params.nx`.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}{field}: {message}", .location.as_ref().map(|l| format!("{l}: ")).unwrap_or_default())]
pub struct ConfigError {
    /// Where in the scene: `forces[0].params.gamma`, `solver.name`, ...
    pub field: String,
    /// What is wrong with it (one line).
    pub message: String,
    /// Where `field` is written in the scene file (`file:line:column`), once known: see
    /// [`ConfigError::located`]. Printed before the field.
    pub location: Option<crate::source_location::SourceLocation>,
}

impl ConfigError {
    /// An error about `field`.
    pub fn new(field: impl Into<String>, message: impl Into<String>) -> Self {
        Self {
            field: field.into(),
            message: message.into(),
            location: None,
        }
    }
    /// Prefixes the field path, e.g. `nx` inside `generator.params` becomes `generator.params.nx`.
    pub fn within(mut self, prefix: &str) -> Self {
        self.field = if self.field.is_empty() {
            prefix.to_owned()
        } else {
            format!("{prefix}.{}", self.field)
        };
        self
    }
    /// Adds where the field is written in `text`, the scene file `file`
    /// ([`crate::source_location::locate`]: the field's value, or its deepest written entry).
    /// Unchanged when the field is not a path in the scene (e.g. it names the file itself).
    pub fn located(mut self, file: &str, text: &str) -> Self {
        if self.location.is_none() && self.field != file {
            if let Some((line, column)) = crate::source_location::locate(text, &self.field) {
                self.location = Some(crate::source_location::SourceLocation {
                    file: file.to_owned(),
                    line,
                    column,
                });
            }
        }
        self
    }
}

/// What stopped a run before convergence. `step` is always the step being attempted.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Diagnosis {
    /// A NaN or infinity appeared.
    #[error("non-finite {what} at step {step}")]
    NonFinite {
        /// The quantity that went non-finite.
        what: &'static str,
        /// The step being attempted.
        step: usize,
    },
    /// A face turned over (its normal points into its cell).
    #[error("face {face} of cell {cell} inverted at step {step}")]
    InvertedFace {
        /// Dense index of the cell.
        cell: usize,
        /// Dense index of the face.
        face: usize,
        /// The step being attempted.
        step: usize,
    },
    /// Restoration could not bring a constraint back within its tolerance.
    #[error("constraint `{constraint}` row {row} drifted by {residual:.3e} (tolerance {tolerance:.1e}) at step {step}")]
    ConstraintDrift {
        /// The constraint's plugin name.
        constraint: String,
        /// The row within that constraint (e.g. the cell for a volume).
        row: usize,
        /// The residual left.
        residual: f64,
        /// The constraint's tolerance.
        tolerance: f64,
        /// The step being attempted.
        step: usize,
    },
    /// A modifier (or solver) ended the run on purpose.
    #[error("stopped by {by} at step {step}: {reason}")]
    Stopped {
        /// Who stopped it (plugin name).
        by: String,
        /// Why, in one line.
        reason: String,
        /// The step being attempted.
        step: usize,
    },
    /// A descent step raised the energy beyond round-off.
    #[error("energy rose by {rise:.3e} at step {step} (step too large)")]
    EnergyRose {
        /// The energy increase.
        rise: f64,
        /// The step being attempted.
        step: usize,
    },
    /// The Gram matrix of the constraint gradients is not positive definite.
    #[error("the constraint system is singular (dependent or degenerate constraints): {0}")]
    SingularConstraints(String),
    /// A trial step was rejected for a reason other than an energy rise (e.g. a trust-region
    /// step that lowered the energy far less than its model predicted).
    #[error("step {step} rejected: {reason}")]
    Rejected {
        /// Why, in one line.
        reason: String,
        /// The step being attempted.
        step: usize,
    },
    /// A line search (L-BFGS) halved its step below the smallest length it tries.
    #[error("the line search found no acceptable step longer than {length:.1e} at step {step}; last problem: {last}")]
    LineSearchFailed {
        /// The shortest step length tried.
        length: f64,
        /// The step being attempted.
        step: usize,
        /// Why the last trial was rejected.
        last: Box<Diagnosis>,
    },
    /// A trust region (Newton) shrank after repeated rejections.
    #[error("the trust radius shrank to {radius:.1e} after repeated rejections at step {step}; last problem: {last}")]
    TrustRegionCollapse {
        /// The radius reached.
        radius: f64,
        /// The step being attempted.
        step: usize,
        /// Why the last trial was rejected.
        last: Box<Diagnosis>,
    },
    /// Rejections shrank the step below its minimum.
    #[error("time step shrank below {dt_min:.1e} after repeated rejections at step {step}; last problem: {last}")]
    StepCollapse {
        /// The smallest step allowed.
        dt_min: f64,
        /// The step being attempted.
        step: usize,
        /// Why the last trial was rejected.
        last: Box<Diagnosis>,
    },
}

/// Any error of a run.
#[derive(Debug, thiserror::Error)]
pub enum EpivmError {
    /// Bad input (exit code 2).
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// The run diverged (exit code 3 from `run`).
    #[error("simulation diverged: {0}")]
    Diverged(#[from] Diagnosis),
    /// The generated mesh broke a structural rule.
    #[error("invalid mesh: {0}")]
    InvalidMesh(#[from] crate::mesh::ValidityError),
    /// Reading or writing a file failed.
    #[error("{path}: {message}")]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// The operating system's message.
        message: String,
    },
}

impl EpivmError {
    /// A configuration error with where its field is written in the scene file `file` (see
    /// [`ConfigError::located`]); other errors unchanged.
    pub fn located(self, file: &str, text: &str) -> Self {
        match self {
            Self::Config(e) => Self::Config(e.located(file, text)),
            other => other,
        }
    }

    /// An I/O error at `path`.
    pub fn io(path: impl Into<PathBuf>, error: impl std::fmt::Display) -> Self {
        Self::Io {
            path: path.into(),
            message: error.to_string(),
        }
    }
}
