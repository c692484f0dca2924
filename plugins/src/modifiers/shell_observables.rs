//! `shell_observables`: how spherical a closed shell is (paper, Fig. 5).
//!
//! R_i is the distance of cell i's centre of mass from the shell's centre (mean of the cell
//! centres); asphericity α = ⟨(R − ⟨R⟩)²⟩ / ⟨R²⟩; the Föppl–von Kármán number γ = Y⟨R⟩²/κ with
//! Y = 3/2(Γa+Γb) and κ from main-text Eq. (5) (k_c = 1.26) at the cells' mean Γa + Γb.
//! Summary keys: `asphericity`, `mean_radius`, `fvk_number`, `pentagons`, and
//! `defect_radius_excess` = (⟨R⟩_defects − ⟨R⟩)/⟨R⟩, positive when the defects sit at the corners
//! of a faceted shell. Cell data:
//! `cell_centre`, `radius`, `cell_height`.

use epivm_core::geometry::{cell_centre_of_mass, cell_heights};
use epivm_core::mesh::{cell_sides, defect_cells};
use epivm_core::prelude::*;
use serde::Deserialize;

use crate::theory::bending::bending_rigidity;
use crate::theory::stretching::young_modulus;
use crate::theory::DEFAULT_K_C;
use crate::vertex_model::properties::{GAMMA_APICAL, GAMMA_BASAL, HEXAGONAL_SIDES};

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ShellObservables {
    /// Non-affinity correction of κ used for the FvK number.
    pub k_c: f64,
}

impl Default for ShellObservables {
    fn default() -> Self {
        Self { k_c: DEFAULT_K_C }
    }
}

/// Shape measures of a shell.
#[derive(Debug, Clone, PartialEq)]
pub struct ShellShape {
    pub centres: Vec<Vector3<f64>>,
    pub radii: Vec<f64>,
    pub mean_radius: f64,
    pub asphericity: f64,
}

/// Cell centres of mass, their distances to the shell centre, ⟨R⟩ and α.
pub fn shell_shape(index: &MeshIndex, positions: &[Vector3<f64>]) -> ShellShape {
    let centres: Vec<Vector3<f64>> = (0..index.cell_count())
        .map(|c| cell_centre_of_mass(index, positions, c))
        .collect();
    let n = centres.len() as f64;
    let centre = centres.iter().sum::<Vector3<f64>>() / n;
    let radii: Vec<f64> = centres.iter().map(|p| (p - centre).norm()).collect();
    let mean = radii.iter().sum::<f64>() / n;
    let mean_square = radii.iter().map(|r| r * r).sum::<f64>() / n;
    let variance = radii.iter().map(|r| (r - mean).powi(2)).sum::<f64>() / n;
    ShellShape {
        centres,
        radii,
        mean_radius: mean,
        asphericity: variance / mean_square,
    }
}

impl Modifier for ShellObservables {
    fn name(&self) -> &str {
        "shell_observables"
    }

    fn cell_data(&self, context: &StepContext) -> CellData {
        let shape = shell_shape(context.index, context.positions);
        vec![
            (
                "cell_centre".into(),
                CellValues::Vector(shape.centres.iter().map(|p| [p.x, p.y, p.z]).collect()),
            ),
            ("radius".into(), CellValues::Scalar(shape.radii)),
            (
                "cell_height".into(),
                CellValues::Scalar(cell_heights(context.index, context.positions)),
            ),
        ]
    }

    fn at_end(&mut self, context: &StepContext, summary: &mut Summary) {
        let shape = shell_shape(context.index, context.positions);
        let ga = context
            .population
            .property_column(GAMMA_APICAL, context.index, f64::NAN);
        let gb = context
            .population
            .property_column(GAMMA_BASAL, context.index, f64::NAN);
        let g = ga.iter().zip(&gb).map(|(a, b)| a + b).sum::<f64>() / ga.len() as f64;
        let fvk = young_modulus(g) * shape.mean_radius.powi(2) / bending_rigidity(g, self.k_c);
        let pentagons = cell_sides(context.index)
            .iter()
            .filter(|&&s| s == 5)
            .count();
        let defects: Vec<f64> = defect_cells(context.index, HEXAGONAL_SIDES)
            .into_iter()
            .map(|c| shape.radii[c])
            .collect();
        let o = &mut summary.observables;
        if !defects.is_empty() {
            let mean_defect = defects.iter().sum::<f64>() / defects.len() as f64;
            let excess = (mean_defect - shape.mean_radius) / shape.mean_radius;
            o.insert("defect_radius_excess".into(), excess.into());
        }
        o.insert("asphericity".into(), shape.asphericity.into());
        o.insert("mean_radius".into(), shape.mean_radius.into());
        o.insert("fvk_number".into(), fvk.into());
        o.insert("pentagons".into(), pentagons.into());
    }
}

inventory::submit! {
    Plugin::<dyn Modifier> {
        name: "shell_observables",
        description: "asphericity, mean radius, FvK number and pentagon count of a closed shell (summary), cell centres/radii/heights (VTK)",
        params: &[ParamSpec { name: "k_c", kind: "f64", default: Some("1.26"), description: "non-affinity correction of kappa for the FvK number" }],
        build: |params| {
            let p: ShellObservables = params.parse()?;
            params.require_positive("k_c", p.k_c)?;
            Ok(Box::new(p))
        },
    }
}

use epivm_core::inventory;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::generators::caspar_klug::generator::CasparKlug;

    #[test]
    fn asphericity_is_zero_for_equal_radii_and_matches_its_definition_otherwise() {
        let shell = CasparKlug {
            h: 3,
            k: 1,
            gamma_apical: 1.0,
            gamma_basal: 1.0,
            gamma_lateral: 1.0,
        };
        let population = shell.generate(0).unwrap();
        let index = MeshIndex::build(&population.mesh);
        let x = index.gather_positions(&population.mesh);
        let round = shell_shape(&index, &x);
        // Generated cells are not identical (pentagons), so α is small but not exactly 0.
        assert!(round.asphericity < 1e-3);
        // Stretch along z by 20 %: α must grow and equal the definition computed directly.
        let y: Vec<Vector3<f64>> = x
            .iter()
            .map(|p| Vector3::new(p.x, p.y, 1.2 * p.z))
            .collect();
        let stretched = shell_shape(&index, &y);
        let n = stretched.radii.len() as f64;
        let mean = stretched.radii.iter().sum::<f64>() / n;
        let direct = stretched
            .radii
            .iter()
            .map(|r| (r - mean).powi(2))
            .sum::<f64>()
            / stretched.radii.iter().map(|r| r * r).sum::<f64>();
        assert!((stretched.asphericity - direct).abs() < 1e-15);
        assert!(stretched.asphericity > 10.0 * round.asphericity);
    }
}
