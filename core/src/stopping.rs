//! The paper's stopping rule: a run has converged once no face area changed by more than a
//! cutoff over a window of simulated time (or of steps).
//!
//! OrganoidChaste's `MinimizeIcosahedralSphere` app runs forward Euler in windows and stops when
//! the largest |ΔA| of any face between the ends of two consecutive windows is below
//! `AreaDifferenceCutoff` (1e-5). This is that rule for any solver: [`AreaWatch`] snapshots the
//! face areas at the start of a window and compares at its end. A population change between
//! steps (a T1, a division) restarts the window at the new state: the faces before and after are
//! not the same set. Unlike a force threshold, the rule fires on slow dynamics as well as on an
//! equilibrium: a soft mode that creeps by less than the cutoff per window passes it.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use crate::error::ConfigError;
use crate::geometry::face;
use crate::mesh::MeshIndex;

/// The area-change rule of `solver.stop.area_change`.
#[derive(Clone, Debug, Deserialize, serde::Serialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct AreaChangeRule {
    /// Converged once the largest |ΔA| of any face over a window is below this (the paper: 1e-5).
    pub cutoff: f64,
    /// Window length in simulated time (the paper: 1e4); give this or `window_steps`.
    #[serde(default)]
    pub window_time: Option<f64>,
    /// Window length in steps; give this or `window_time`.
    #[serde(default)]
    pub window_steps: Option<usize>,
    /// The first window starts once the time reaches this (the paper's app: 200).
    #[serde(default)]
    pub start_time: f64,
    /// Length of the first window in the window's unit (default: the window; the paper's app:
    /// 800 time units, so its windows end at t = 1000, 11000, 21000, …).
    #[serde(default)]
    pub first_window: Option<f64>,
}

impl AreaChangeRule {
    /// Checks ranges; errors name `solver.stop.area_change.FIELD`.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let field = |name: &str| format!("solver.stop.area_change.{name}");
        let positive = |name: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(ConfigError::new(
                    field(name),
                    format!("must be a positive number, got {v}"),
                ))
            }
        };
        positive("cutoff", self.cutoff)?;
        match (self.window_time, self.window_steps) {
            (Some(t), None) => positive("window_time", t)?,
            (None, Some(0)) => {
                return Err(ConfigError::new(
                    field("window_steps"),
                    "must be at least 1",
                ))
            }
            (None, Some(_)) => {}
            _ => {
                return Err(ConfigError::new(
                    field("window_time"),
                    "give exactly one of window_time and window_steps",
                ))
            }
        }
        if let Some(first) = self.first_window {
            positive("first_window", first)?;
        }
        if !(self.start_time.is_finite() && self.start_time >= 0.0) {
            return Err(ConfigError::new(
                field("start_time"),
                format!("must be a non-negative number, got {}", self.start_time),
            ));
        }
        Ok(())
    }

    /// The window length in its unit.
    fn window(&self) -> f64 {
        self.window_time
            .unwrap_or_else(|| self.window_steps.unwrap_or(1) as f64)
    }
}

/// A window in progress: the face areas at its start and where it ends.
#[derive(Clone, Debug)]
struct Window {
    areas: Vec<f64>,
    end: f64,
}

/// Watches the face areas for an [`AreaChangeRule`].
#[derive(Clone, Debug)]
pub struct AreaWatch {
    rule: AreaChangeRule,
    window: Option<Window>,
    /// The largest |ΔA| of the last completed window.
    pub last_change: Option<f64>,
    /// Windows completed.
    pub windows: usize,
}

/// Areas of all faces (centroid fans), in index order.
pub fn face_areas(index: &MeshIndex, positions: &[Vector3<f64>]) -> Vec<f64> {
    let mut points = Vec::with_capacity(8);
    (0..index.face_count())
        .map(|f| {
            index.face_points(f, positions, &mut points);
            face::area(&points)
        })
        .collect()
}

/// A watch's progress for a checkpoint, exactly (each f64 as its bits).
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct SavedAreaWatch {
    /// The open window: the areas at its start and its end, as bits.
    window: Option<(Vec<u64>, u64)>,
    /// [`AreaWatch::last_change`] as bits.
    last_change: Option<u64>,
    /// [`AreaWatch::windows`].
    windows: usize,
}

impl AreaWatch {
    /// Its progress, for a checkpoint.
    pub fn save(&self) -> SavedAreaWatch {
        SavedAreaWatch {
            window: (self.window.as_ref()).map(|w| {
                (
                    w.areas.iter().map(|a| a.to_bits()).collect(),
                    w.end.to_bits(),
                )
            }),
            last_change: self.last_change.map(f64::to_bits),
            windows: self.windows,
        }
    }

    /// Continues from a checkpoint's progress ([`Self::save`]).
    pub fn restore(&mut self, saved: SavedAreaWatch) {
        self.window = saved.window.map(|(areas, end)| Window {
            areas: areas.into_iter().map(f64::from_bits).collect(),
            end: f64::from_bits(end),
        });
        self.last_change = saved.last_change.map(f64::from_bits);
        self.windows = saved.windows;
    }

    /// A watch with no window open yet.
    pub fn new(rule: AreaChangeRule) -> Self {
        Self {
            rule,
            window: None,
            last_change: None,
            windows: 0,
        }
    }

    fn clock(&self, step: usize, time: f64) -> f64 {
        if self.rule.window_time.is_some() {
            time
        } else {
            step as f64
        }
    }

    /// The population changed: the next window starts at the next step.
    pub fn restart(&mut self) {
        self.window = None;
    }

    /// After a step: opens, closes or keeps the window; true once a window closed with every
    /// |ΔA| below the cutoff.
    pub fn converged(
        &mut self,
        index: &MeshIndex,
        positions: &[Vector3<f64>],
        step: usize,
        time: f64,
    ) -> bool {
        // Times accumulate in float steps: count a window as ended within 1e-9 of a step.
        let now = self.clock(step, time);
        let slack = 1e-9 * now.abs().max(1.0);
        match &self.window {
            None => {
                if time + slack >= self.rule.start_time {
                    let length = self.rule.first_window.unwrap_or(self.rule.window());
                    self.window = Some(Window {
                        areas: face_areas(index, positions),
                        end: now + length,
                    });
                }
                false
            }
            Some(window) if now + slack >= window.end => {
                let areas = face_areas(index, positions);
                let change = areas
                    .iter()
                    .zip(&window.areas)
                    .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
                let end = window.end + self.rule.window();
                self.last_change = Some(change);
                self.windows += 1;
                self.window = Some(Window { areas, end });
                change < self.rule.cutoff
            }
            Some(_) => false,
        }
    }
}
