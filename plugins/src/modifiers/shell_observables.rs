//! `shell_observables`: how spherical a closed shell is (paper, Fig. 5).
//!
//! R_i is the distance of cell i's centre from the shell's centre (mean of the cell centres);
//! asphericity α = ⟨(R − ⟨R⟩)²⟩ / ⟨R²⟩; the Föppl–von Kármán number γ = Y⟨R⟩²/κ with
//! Y = 3/2(Γa+Γb) and κ from main-text Eq. (5) (k_c = 1.26) at the cells' mean Γa + Γb.
//!
//! A cell's centre is `cell_centre`: `"centroid"` (default), the centre of mass of the solid
//! polyhedron, or `"vertex_mean"`, the mean of the cell's vertices, as the paper's reference
//! implementation measures it (OrganoidChaste's `MonolayerVertexMesh::GetCentroidOfElement` in
//! 3D, which its own comment calls not the true centroid). The default is the centre of mass
//! because it is the cell's position in the continuum sense (⟨R⟩ is then the mid-surface radius
//! up to O(h²/R)) and because existing scenes and summaries keep their meaning; `epivm
//! reproduce fig5` measures both. On faceted shells the two differ: a hexagonal prism whose
//! apical and basal faces are tilted has its vertex mean off its centre of mass.
//!
//! Summary keys: `asphericity`, `mean_radius`, `fvk_number` and `defect_radius_excess` =
//! (⟨R⟩_defects − ⟨R⟩)/⟨R⟩ (positive when the defects sit at the corners of a faceted shell)
//! under the chosen centre; `asphericity_centroid`, `asphericity_vertex_mean`,
//! `mean_radius_centroid`, `mean_radius_vertex_mean`, `fvk_number_centroid`,
//! `fvk_number_vertex_mean` under both, whatever the choice; `cell_centre` (the choice) and
//! `pentagons`. Cell data (chosen centre): `cell_centre`, `radius`, `cell_height`.

use epivm_core::geometry::{cell_centre_of_mass, cell_heights, cell_vertex_mean};
use epivm_core::mesh::{cell_sides, defect_cells};
use epivm_core::prelude::*;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::theory::bending::bending_rigidity;
use crate::theory::stretching::young_modulus;
use crate::theory::DEFAULT_K_C;
use crate::vertex_model::properties::{GAMMA_APICAL, GAMMA_BASAL, HEXAGONAL_SIDES};

/// Which point of a cell its radius is measured from.
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
// Variants without doc comments: schemars then lists the names as a plain string enum.
pub enum CellCentre {
    // Centre of mass of the solid polyhedron (centroid fans).
    #[default]
    Centroid,
    // Mean of the cell's vertices (OrganoidChaste's GetCentroidOfElement).
    VertexMean,
}

impl CellCentre {
    /// Both definitions, in the order of the summary's suffixed keys.
    pub const ALL: [CellCentre; 2] = [CellCentre::Centroid, CellCentre::VertexMean];

    /// The scene's name of the definition (`centroid`, `vertex_mean`).
    pub fn label(self) -> &'static str {
        match self {
            CellCentre::Centroid => "centroid",
            CellCentre::VertexMean => "vertex_mean",
        }
    }

    /// The centre of cell `c`.
    pub fn of(self, index: &MeshIndex, positions: &[Vector3<f64>], c: usize) -> Vector3<f64> {
        match self {
            CellCentre::Centroid => cell_centre_of_mass(index, positions, c),
            CellCentre::VertexMean => cell_vertex_mean(index, positions, c),
        }
    }
}

#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct ShellObservables {
    /// Non-affinity correction of kappa for the FvK number.
    pub k_c: f64,
    /// The cell centre of R_i for the unsuffixed keys and the cell data: "centroid" (centre of
    /// mass) or "vertex_mean" (mean of the vertices, the paper's code).
    #[serde(deserialize_with = "epivm_core::params::named")]
    pub cell_centre: CellCentre,
}

impl Default for ShellObservables {
    fn default() -> Self {
        Self {
            k_c: DEFAULT_K_C,
            cell_centre: CellCentre::Centroid,
        }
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
    shell_shape_from(index, positions, CellCentre::Centroid)
}

/// [`shell_shape`] with the cell centres of `centre`.
pub fn shell_shape_from(
    index: &MeshIndex,
    positions: &[Vector3<f64>],
    centre: CellCentre,
) -> ShellShape {
    let centres: Vec<Vector3<f64>> = (0..index.cell_count())
        .map(|c| centre.of(index, positions, c))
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
    /// Only on shell meshes: it measures a closed shell of many cells (radii from the cell centres).
    fn requires(&self) -> &'static [MeshShape] {
        MeshShape::SHELL
    }

    fn cell_data(&self, context: &StepContext) -> CellData {
        let shape = shell_shape_from(context.index, context.positions, self.cell_centre);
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
        let shape = shell_shape_from(context.index, context.positions, self.cell_centre);
        let ga = context
            .population
            .property_column(GAMMA_APICAL, context.index, f64::NAN);
        let gb = context
            .population
            .property_column(GAMMA_BASAL, context.index, f64::NAN);
        let g = ga.iter().zip(&gb).map(|(a, b)| a + b).sum::<f64>() / ga.len() as f64;
        let fvk_of = |r: f64| young_modulus(g) * r.powi(2) / bending_rigidity(g, self.k_c);
        let fvk = fvk_of(shape.mean_radius);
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
        o.insert("cell_centre".into(), self.cell_centre.label().into());
        for centre in CellCentre::ALL {
            let s = shell_shape_from(context.index, context.positions, centre);
            let suffix = centre.label();
            o.insert(format!("asphericity_{suffix}"), s.asphericity.into());
            o.insert(format!("mean_radius_{suffix}"), s.mean_radius.into());
            o.insert(format!("fvk_number_{suffix}"), fvk_of(s.mean_radius).into());
        }
    }
}

impl FromParams for ShellObservables {
    type Params = Self;
    fn from_params(p: Self, at: &Params) -> Result<Self, ConfigError> {
        at.require_positive("k_c", p.k_c)?;
        Ok(p)
    }
}

epivm_core::register!(Modifier, ShellObservables, "shell_observables", "asphericity, mean radius, FvK number and pentagon count of a closed shell (summary), cell centres/radii/heights (VTK)");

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
            start_radius: Default::default(),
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

    /// The (1, 0) shell: 12 pentagonal prisms on a regular dodecahedron, apical vertices on the
    /// sphere of radius R_a, basal ones on R_b (the generator's radii). At Γ = 0.7: cells of
    /// Γ = 1 are too tall to close 12 cells (the generator refuses them).
    fn dodecahedral_shell() -> (MeshIndex, Vec<Vector3<f64>>, f64, f64) {
        let shell = CasparKlug {
            h: 1,
            k: 0,
            gamma_apical: 0.7,
            gamma_basal: 0.7,
            gamma_lateral: 1.0,
            start_radius: Default::default(),
        };
        let population = shell.generate(0).unwrap();
        let index = MeshIndex::build(&population.mesh);
        let x = index.gather_positions(&population.mesh);
        let (inner, outer) = shell.radii(12);
        (index, x, inner, outer)
    }

    #[test]
    fn vertex_mean_centres_match_a_hand_computation_on_the_dodecahedral_shell() {
        let (index, x, ra, rb) = dodecahedral_shell();
        assert_eq!(index.cell_count(), 12);
        // Each cell's 5 apical and 5 basal vertices sit at angle θ from the cell's axis, with
        // cos θ = inradius / circumradius of the dodecahedron; their mean lies on the axis at
        // ((R_a + R_b)/2) cos θ.
        let s5 = 5f64.sqrt();
        let cos_theta = ((25.0 + 11.0 * s5) / 10.0).sqrt() / 2.0 / (3f64.sqrt() * (1.0 + s5) / 4.0);
        let by_hand = 0.5 * (ra + rb) * cos_theta;
        let round = shell_shape_from(&index, &x, CellCentre::VertexMean);
        assert!(
            (round.mean_radius - by_hand).abs() < 1e-12 * by_hand,
            "{} vs {by_hand}",
            round.mean_radius
        );
        assert!(round.asphericity < 1e-24, "{}", round.asphericity);
        for (c, centre) in round.centres.iter().enumerate() {
            let vertices = index.cell_vertices(c);
            assert_eq!(vertices.len(), 10);
            assert!((centre.norm() - by_hand).abs() < 1e-12 * by_hand);
        }

        // Push apical vertex 0 radially out by δ: the vertex mean of each of its three cells moves
        // by δ n̂ / 10, the shell centre by 3 δ n̂ / 120; the other nine centres stay.
        let delta = 0.05;
        let n = x[0].normalize();
        let mut y = x.clone();
        y[0] += delta * n;
        let moved = shell_shape_from(&index, &y, CellCentre::VertexMean);
        let owners: Vec<usize> = (0..12)
            .filter(|&c| index.cell_vertices(c).contains(&0))
            .collect();
        assert_eq!(owners.len(), 3);
        let shift = delta * n / 10.0;
        let hand_centres: Vec<Vector3<f64>> = (0..12)
            .map(|c| {
                round.centres[c]
                    + if owners.contains(&c) {
                        shift
                    } else {
                        Vector3::zeros()
                    }
            })
            .collect();
        let shell_centre = 3.0 * shift / 12.0;
        let radii: Vec<f64> = hand_centres
            .iter()
            .map(|p| (p - shell_centre).norm())
            .collect();
        let mean = radii.iter().sum::<f64>() / 12.0;
        let variance = radii.iter().map(|r| (r - mean).powi(2)).sum::<f64>() / 12.0;
        let mean_square = radii.iter().map(|r| r * r).sum::<f64>() / 12.0;
        for (c, (got, want)) in moved.centres.iter().zip(&hand_centres).enumerate() {
            assert!((got - want).norm() < 1e-13, "cell {c}");
        }
        assert!((moved.mean_radius - mean).abs() < 1e-13);
        assert!((moved.asphericity - variance / mean_square).abs() < 1e-15);
        assert!(
            moved.asphericity > 1e-7,
            "the push is visible: {}",
            moved.asphericity
        );
        // The centre of mass is another point: on the round shell it lies on the same axis but
        // at another radius (the prism's mass is not at its vertices' mean height).
        let com = shell_shape_from(&index, &x, CellCentre::Centroid);
        assert!((com.mean_radius - round.mean_radius).abs() > 1e-3 * by_hand);
    }

    #[test]
    fn cell_centre_option_parses_both_names_and_lists_them_on_error() {
        let parse = |text: &str| {
            Params::new(ron::from_str(text).unwrap(), "modifiers[0].params")
                .parse::<ShellObservables>()
        };
        assert_eq!(
            parse("(cell_centre: \"vertex_mean\")").unwrap().cell_centre,
            CellCentre::VertexMean
        );
        assert_eq!(parse("()").unwrap().cell_centre, CellCentre::Centroid);
        let error = parse("(cell_centre: \"volume\")").unwrap_err().to_string();
        assert!(error.contains("centroid | vertex_mean"), "{error}");
    }
}
