//! `defect_patterning`: apico-basal tension asymmetry ΔΓ on the topological defects (cells
//! with ≠ 6 sides) and their neighbours up to `ring_depth` (supplement IV, "Spontaneous curvature
//! patterning"): Γa = Γ + ΔΓ/2, Γb = Γ − ΔΓ/2 with Γ = (Γa + Γb)/2 of the cell, so the sum, and with
//! it Y and κ, is unchanged while c0 ∝ (Γb − Γa) = −ΔΓ changes. Sets the `patterned` flag (0/1).

use epivm_core::mesh::defect_cells;
use epivm_core::prelude::*;
use schemars::JsonSchema;
use serde::Deserialize;

use crate::vertex_model::properties::{GAMMA_APICAL, GAMMA_BASAL, HEXAGONAL_SIDES};

/// Per-cell flag (1 for patterned cells, 0 otherwise).
pub const PATTERNED: &str = "patterned";

#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct DefectPatterning {
    /// Gamma_a - Gamma_b on patterned cells.
    #[schemars(example = 0.2)]
    pub delta_gamma: f64,
    /// Neighbour rings around each defect that are patterned too.
    #[serde(default = "one")]
    pub ring_depth: usize,
}

fn one() -> usize {
    1
}

impl Modifier for DefectPatterning {
    /// Only on monolayer meshes: it counts sides (lateral faces) and sets apical/basal tensions.
    fn requires(&self) -> &'static [MeshShape] {
        MeshShape::MONOLAYER
    }

    fn setup(&mut self, population: &mut Population) -> Result<(), ConfigError> {
        let index = MeshIndex::build(&population.mesh);
        let graph = NeighbourGraph::build(&index);
        let distance = graph.distances_from(&defect_cells(&index, HEXAGONAL_SIDES));
        for (c, &handle) in index.cell_handles.iter().enumerate() {
            let patterned = distance[c] <= self.ring_depth;
            let p = &mut population.properties;
            p.set(PATTERNED, handle, if patterned { 1.0 } else { 0.0 });
            if !patterned {
                continue;
            }
            let (ga, gb) = match (p.get(GAMMA_APICAL, handle), p.get(GAMMA_BASAL, handle)) {
                (Some(a), Some(b)) => (a, b),
                _ => return Err(ConfigError::new("modifiers.defect_patterning", "cells have no gamma_apical/gamma_basal: use it with a 3D vertex model generator")),
            };
            let mean = 0.5 * (ga + gb);
            let (na, nb) = (mean + 0.5 * self.delta_gamma, mean - 0.5 * self.delta_gamma);
            if na <= 0.0 || nb <= 0.0 {
                return Err(ConfigError::new(
                    "modifiers.defect_patterning.params.delta_gamma",
                    format!(
                        "|ΔΓ| = {} must stay below 2Γ = {} so both tensions stay positive",
                        self.delta_gamma.abs(),
                        2.0 * mean
                    ),
                ));
            }
            p.set(GAMMA_APICAL, handle, na);
            p.set(GAMMA_BASAL, handle, nb);
        }
        Ok(())
    }
}

impl FromParams for DefectPatterning {
    type Params = Self;
    fn from_params(p: Self, at: &Params) -> Result<Self, ConfigError> {
        if !p.delta_gamma.is_finite() {
            return Err(at.error("delta_gamma", "must be finite"));
        }
        Ok(p)
    }
}

epivm_core::register!(Modifier, DefectPatterning, "defect_patterning", "apico-basal tension asymmetry dGamma = Ga - Gb (sum unchanged) on defect cells and their neighbours up to ring_depth");

#[cfg(test)]
mod tests {
    use super::*;
    use crate::generators::caspar_klug::generator::CasparKlug;

    #[test]
    fn defects_and_first_ring_are_patterned_with_the_sum_unchanged() {
        let shell = CasparKlug {
            h: 5,
            k: 0,
            gamma_apical: 1.1,
            gamma_basal: 1.1,
            gamma_lateral: 1.0,
            start_radius: Default::default(),
        };
        let mut population = shell.generate(0).unwrap();
        let mut modifier = DefectPatterning {
            delta_gamma: 0.2,
            ring_depth: 1,
        };
        modifier.setup(&mut population).unwrap();
        let index = MeshIndex::build(&population.mesh);
        let patterned: Vec<CellHandle> = index
            .cell_handles
            .iter()
            .copied()
            .filter(|&c| population.properties.get(PATTERNED, c) == Some(1.0))
            .collect();
        // 12 pentagons, each with 5 distinct hexagonal neighbours (defects are far apart at (5,0)).
        assert_eq!(patterned.len(), 12 * 6);
        for c in patterned {
            let (a, b) = (
                population.properties.get(GAMMA_APICAL, c).unwrap(),
                population.properties.get(GAMMA_BASAL, c).unwrap(),
            );
            assert!((a - 1.2).abs() < 1e-15 && (b - 1.0).abs() < 1e-15);
        }
    }
}
