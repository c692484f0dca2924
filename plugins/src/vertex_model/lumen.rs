//! The lumen of a closed shell: the region its apical sheet encloses (the apical side is the
//! lumen side; `sheet: "basal"` takes the basal sheet instead, for a shell turned inside out).
//!
//! - `lumen_volume` (constraint): one exact row g = V_L − V_L⁰ beside the cell volumes, its
//!   gradient ∇V_L over every vertex of the sheet (`epivm_core::geometry::enclosed`); V_L⁰ is
//!   `volume`, or the lumen volume when the constraint is first set up.
//! - `lumen_pressure` (force): E = −P·V_L, a pressure P pushing the sheet outwards (P > 0
//!   inflates, P < 0 sucks in); its force is P ∇V_L.

use epivm_core::geometry::enclosed::{enclosed_volume, enclosed_volume_with_gradient, is_closed};
use epivm_core::prelude::*;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// Which sheet bounds the lumen.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "lowercase")]
// Variants without doc comments: schemars then lists the names as a plain string enum.
pub enum LumenSheet {
    // The apical sheet (the lumen side of a generated shell).
    #[default]
    Apical,
    // The basal sheet.
    Basal,
}

impl LumenSheet {
    fn kind(self) -> FaceKind {
        match self {
            LumenSheet::Apical => FaceKind::Apical,
            LumenSheet::Basal => FaceKind::Basal,
        }
    }
}

fn require_closed(index: &MeshIndex, who: &str) -> Result<(), ConfigError> {
    if is_closed(index) {
        Ok(())
    } else {
        Err(ConfigError::new(
            who,
            "needs a closed shell: this mesh has a free edge, so it encloses no lumen",
        ))
    }
}

/// The parameters of `lumen_volume`.
#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct LumenVolumeParams {
    /// The lumen volume to keep (absent: its volume when first set up).
    volume: Option<f64>,
    /// "apical" (default) or "basal": the sheet bounding the lumen.
    #[serde(deserialize_with = "epivm_core::params::named")]
    sheet: LumenSheet,
    /// Largest |V_L − V_L⁰| accepted after each correction.
    tolerance: f64,
}

impl Default for LumenVolumeParams {
    fn default() -> Self {
        Self {
            volume: None,
            sheet: LumenSheet::Apical,
            tolerance: 1e-11,
        }
    }
}

/// A fixed lumen volume, exactly (one constraint row).
#[derive(Debug, Clone)]
pub struct LumenVolume {
    target: Option<f64>,
    sheet: LumenSheet,
    tolerance: f64,
}

impl LumenVolume {
    /// Keeps the lumen bounded by `sheet` at `volume` (`None`: its volume at first set-up).
    pub fn new(volume: Option<f64>, sheet: LumenSheet) -> Self {
        Self {
            target: volume,
            sheet,
            tolerance: LumenVolumeParams::default().tolerance,
        }
    }

    /// The lumen volume kept (after set-up).
    pub fn target(&self) -> Option<f64> {
        self.target
    }
}

impl Constraint for LumenVolume {
    fn setup(
        &mut self,
        _: &Population,
        index: &MeshIndex,
        positions: &[Vector3<f64>],
    ) -> Result<(), ConfigError> {
        require_closed(index, "constraints.lumen_volume")?;
        if self.target.is_none() {
            self.target = Some(enclosed_volume(index, positions, self.sheet.kind()));
        }
        Ok(())
    }

    fn evaluate(&self, config: &Configuration, rows: &mut ConstraintRows) {
        let mut gradient = vec![Vector3::zeros(); config.positions.len()];
        let volume = enclosed_volume_with_gradient(
            config.index,
            config.positions,
            self.sheet.kind(),
            1.0,
            &mut gradient,
        );
        let side = match self.sheet {
            LumenSheet::Apical => Side::Apical,
            LumenSheet::Basal => Side::Basal,
        };
        let entries = (0..gradient.len())
            .filter(|&v| config.index.vertex_side[v] == side)
            .map(|v| (v as u32, gradient[v]));
        rows.push(volume - self.target.unwrap_or(volume), entries);
    }

    fn tolerance(&self) -> f64 {
        self.tolerance
    }

    /// `lumen_volume` and `lumen_volume_error`.
    fn observables(&self, config: &Configuration) -> Vec<(String, serde_json::Value)> {
        let volume = enclosed_volume(config.index, config.positions, self.sheet.kind());
        let error = (volume - self.target.unwrap_or(volume)).abs();
        vec![
            ("lumen_volume".into(), volume.into()),
            ("lumen_volume_error".into(), error.into()),
        ]
    }

    fn requires(&self) -> &'static [MeshShape] {
        MeshShape::SHELL
    }
}

impl FromParams for LumenVolume {
    type Params = LumenVolumeParams;
    fn from_params(p: LumenVolumeParams, params: &Params) -> Result<Self, ConfigError> {
        if let Some(v) = p.volume {
            params.require_positive("volume", v)?;
        }
        params.require_positive("tolerance", p.tolerance)?;
        Ok(Self {
            target: p.volume,
            sheet: p.sheet,
            tolerance: p.tolerance,
        })
    }
}

epivm_core::register!(Constraint, LumenVolume, "lumen_volume", "exact lumen volume of a closed shell (the volume its apical sheet encloses), one constraint row");

/// The parameters of `lumen_pressure`.
#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct LumenPressureParams {
    /// The lumen pressure P (E = −P·V_L; positive inflates).
    #[schemars(example = 0.05)]
    pressure: f64,
    /// "apical" (default) or "basal": the sheet bounding the lumen.
    #[serde(default, deserialize_with = "epivm_core::params::named")]
    sheet: LumenSheet,
}

/// A lumen pressure: E = −P·V_L.
#[derive(Debug, Clone)]
pub struct LumenPressure {
    pressure: f64,
    sheet: LumenSheet,
}

impl LumenPressure {
    /// A pressure `pressure` in the lumen bounded by `sheet`.
    pub fn new(pressure: f64, sheet: LumenSheet) -> Self {
        Self { pressure, sheet }
    }
}

impl Force for LumenPressure {
    fn setup(&mut self, _: &Population, index: &MeshIndex) -> Result<(), ConfigError> {
        require_closed(index, "forces.lumen_pressure")
    }

    fn energy_and_gradient(&self, config: &Configuration, gradient: &mut [Vector3<f64>]) -> f64 {
        let kind = self.sheet.kind();
        let p = self.pressure;
        -p * enclosed_volume_with_gradient(config.index, config.positions, kind, -p, gradient)
    }

    fn energy(&self, config: &Configuration) -> f64 {
        -self.pressure * enclosed_volume(config.index, config.positions, self.sheet.kind())
    }

    /// `lumen_volume` under the pressure.
    fn observables(&self, config: &Configuration) -> Vec<(String, serde_json::Value)> {
        let volume = enclosed_volume(config.index, config.positions, self.sheet.kind());
        vec![("lumen_volume".into(), volume.into())]
    }

    fn requires(&self) -> &'static [MeshShape] {
        MeshShape::SHELL
    }
}

impl FromParams for LumenPressure {
    type Params = LumenPressureParams;
    fn from_params(p: LumenPressureParams, params: &Params) -> Result<Self, ConfigError> {
        if !p.pressure.is_finite() {
            return Err(params.error("pressure", "must be a finite number"));
        }
        Ok(Self::new(p.pressure, p.sheet))
    }
}

epivm_core::register!(
    Force,
    LumenPressure,
    "lumen_pressure",
    "lumen pressure of a closed shell: E = -P V_lumen (the volume its apical sheet encloses)"
);
