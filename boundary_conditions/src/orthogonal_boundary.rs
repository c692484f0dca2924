//! `orthogonal_boundary`: lateral edges on the free boundary stay parallel to the averaged
//! apico-basal normal of the cells they belong to (paper, supplement IV, "Edge forces and
//! boundary conditions").
//!
//! For a boundary lateral edge u = a − b (basal vertex b to apical twin a) and
//! N = Σ_cells (n̂_apical − n̂_basal) (outward unit normals, so N points basal → apical),
//! the condition u ∥ N is two scalar constraints g_k = t_k·u, with t_1, t_2 an orthonormal basis
//! of N⊥ taken at the current configuration. Each row's gradient is the exact gradient of
//! φ_k(x) = t_k·(u − (u·N̂)N̂) for that frozen basis: t_k·δu − (u·N̂)/|N| · t_k·δN, with the
//! normals' dependence on every vertex of the apical and basal faces included. Core enforces
//! the rows exactly together with the volume constraint.

use std::collections::BTreeSet;

use epivm_core::geometry::face::{unit_normal, unit_normal_directional_gradient};
use epivm_core::prelude::*;
use schemars::JsonSchema;
use serde::Deserialize;

type V3 = Vector3<f64>;

mod hessian;

/// One constrained lateral edge: apical vertex, basal vertex, and the apical/basal faces of its
/// cells with the sign that turns the face's stored normal into the apico-basal direction.
#[derive(Debug, Clone)]
struct BoundaryEdge {
    apical: u32,
    basal: u32,
    faces: Vec<(usize, f64)>,
}

/// Keeps boundary lateral edges parallel to the local apico-basal axis.
#[derive(Debug, Default)]
pub struct OrthogonalBoundary {
    edges: Vec<BoundaryEdge>,
    tolerance: f64,
}

/// The parameters of `orthogonal_boundary`.
#[derive(Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct OrthogonalParams {
    /// Largest perpendicular edge component accepted after correction.
    tolerance: f64,
}

impl Default for OrthogonalParams {
    fn default() -> Self {
        Self { tolerance: 1e-12 }
    }
}

/// An orthonormal basis of the plane perpendicular to the unit vector `n` (deterministic).
fn perpendicular_basis(n: &V3) -> [V3; 2] {
    let helper = if n.x.abs() < 0.9 { V3::x() } else { V3::y() };
    let t1 = (helper - n * n.dot(&helper)).normalize();
    [t1, n.cross(&t1)]
}

impl OrthogonalBoundary {
    /// Number of constrained lateral edges.
    pub fn edge_count(&self) -> usize {
        self.edges.len()
    }

    fn axis(&self, config: &Configuration, edge: &BoundaryEdge) -> V3 {
        self.axis_with(config, edge, &mut Vec::with_capacity(6))
    }

    /// [`Self::axis`] with the caller's buffer for the face points (no allocation).
    fn axis_with(&self, config: &Configuration, edge: &BoundaryEdge, points: &mut Vec<V3>) -> V3 {
        edge.faces
            .iter()
            .map(|&(f, sign)| {
                config.index.face_points(f, config.positions, points);
                unit_normal(points) * sign
            })
            .sum()
    }

    /// The two rows of one edge for the basis `basis` (perpendicular to the axis).
    fn rows(
        &self,
        config: &Configuration,
        edge: &BoundaryEdge,
        basis: &[V3; 2],
    ) -> [(f64, Vec<(u32, V3)>); 2] {
        let x = config.positions;
        let u = x[edge.apical as usize] - x[edge.basal as usize];
        let axis = self.axis(config, edge);
        let norm = axis.norm();
        let along = u.dot(&(axis / norm));
        let mut points = Vec::with_capacity(6);
        let mut local = vec![V3::zeros(); 8];
        basis.map(|t| {
            let mut gradient = vec![(edge.apical, t), (edge.basal, -t)];
            for &(f, sign) in &edge.faces {
                config.index.face_points(f, x, &mut points);
                local.resize(points.len(), V3::zeros());
                unit_normal_directional_gradient(&points, &t, &mut local);
                let scale = -along / norm * sign;
                gradient.extend(
                    config
                        .index
                        .face_vertices(f)
                        .iter()
                        .zip(&local)
                        .map(|(&v, g)| (v, g * scale)),
                );
            }
            (t.dot(&u), gradient)
        })
    }
}

impl Constraint for OrthogonalBoundary {
    /// Only on plate meshes: it acts on the lateral edges of a free edge.
    fn requires(&self) -> &'static [MeshShape] {
        MeshShape::PLATE
    }

    fn setup(&mut self, _: &Population, index: &MeshIndex, _: &[V3]) -> Result<(), ConfigError> {
        let mut vertex_cells: Vec<Vec<usize>> = vec![Vec::new(); index.vertex_count()];
        for c in 0..index.cell_count() {
            for &v in index.cell_vertices(c) {
                vertex_cells[v as usize].push(c);
            }
        }
        let boundary: BTreeSet<u32> = (0..index.face_count())
            .filter(|&f| index.face_kind[f] == FaceKind::Lateral && index.face_cell_count(f) == 1)
            .flat_map(|f| index.face_vertices(f).iter().copied())
            .filter(|&v| index.vertex_side[v as usize] == Side::Apical)
            .collect();
        self.edges = boundary
            .into_iter()
            .map(|a| {
                let faces = vertex_cells[a as usize]
                    .iter()
                    .flat_map(|&c| index.cell_faces(c))
                    .filter_map(|(f, reversed)| {
                        let orientation = if reversed { -1.0 } else { 1.0 };
                        match index.face_kind[f] {
                            FaceKind::Apical => Some((f, orientation)),
                            FaceKind::Basal => Some((f, -orientation)),
                            FaceKind::Lateral => None,
                        }
                    })
                    .collect();
                BoundaryEdge {
                    apical: a,
                    basal: index.vertex_twin[a as usize],
                    faces,
                }
            })
            .collect();
        if let Some(e) = self.edges.iter().find(|e| e.basal == NO_TWIN) {
            return Err(ConfigError::new(
                "boundary_conditions.orthogonal_boundary",
                format!("boundary vertex {} has no basal twin", e.apical),
            ));
        }
        Ok(())
    }

    fn evaluate(&self, config: &Configuration, rows: &mut ConstraintRows) {
        for edge in &self.edges {
            let axis = self.axis(config, edge);
            let basis = perpendicular_basis(&axis.normalize());
            for (residual, gradient) in self.rows(config, edge, &basis) {
                rows.push(residual, gradient);
            }
        }
    }

    /// By central differences of the exact row gradients over each edge's vertices (see
    /// `orthogonal_boundary/hessian.rs`).
    fn add_hessian(
        &self,
        config: &Configuration,
        weights: &[f64],
        hessian: &mut SparseHessian,
    ) -> bool {
        self.add_row_hessians(config, weights, hessian);
        true
    }

    fn tolerance(&self) -> f64 {
        self.tolerance
    }
}

impl FromParams for OrthogonalBoundary {
    type Params = OrthogonalParams;
    fn from_params(p: OrthogonalParams, at: &Params) -> Result<Self, ConfigError> {
        at.require_positive("tolerance", p.tolerance)?;
        Ok(OrthogonalBoundary {
            edges: Vec::new(),
            tolerance: p.tolerance,
        })
    }
}

epivm_core::register!(BoundaryCondition::Constraint, OrthogonalBoundary, "orthogonal_boundary", "free-edge lateral edges kept parallel to the averaged apico-basal normal of their cells (exact)");

#[cfg(test)]
mod tests {
    use super::*;
    use epivm_core::testing::{check_gradient, SplitMix64};
    use epivm_plugins::prelude::HexPlate;

    fn perturbed_plate(seed: u64) -> (MeshIndex, Vec<V3>, OrthogonalBoundary) {
        let plate = HexPlate::new(3, 3, 1.0);
        let population = plate.generate(0).unwrap();
        let index = MeshIndex::build(&population.mesh);
        let mut rng = SplitMix64::new(seed);
        let x: Vec<V3> = index
            .gather_positions(&population.mesh)
            .iter()
            .map(|p| p + rng.vector(0.08))
            .collect();
        let mut bc = OrthogonalBoundary {
            edges: Vec::new(),
            tolerance: 1e-12,
        };
        bc.setup(&population, &index, &x).unwrap();
        (index, x, bc)
    }

    #[test]
    fn exactly_the_apical_vertices_shared_by_fewer_than_three_cells_are_constrained() {
        let (index, _, bc) = perturbed_plate(1);
        let mut cells_per_vertex = vec![0; index.vertex_count()];
        for c in 0..index.cell_count() {
            for &v in index.cell_vertices(c) {
                cells_per_vertex[v as usize] += 1;
            }
        }
        let expected: Vec<u32> = (0..index.vertex_count() as u32)
            .filter(|&v| {
                index.vertex_side[v as usize] == Side::Apical && cells_per_vertex[v as usize] < 3
            })
            .collect();
        let constrained: Vec<u32> = bc.edges.iter().map(|e| e.apical).collect();
        assert_eq!(constrained, expected);
        // Each edge sees the apical and the basal face of each of its (1 or 2) cells.
        assert!(bc
            .edges
            .iter()
            .all(|e| e.faces.len() == 2 * cells_per_vertex[e.apical as usize]));
    }

    #[test]
    fn rows_are_exact_gradients_for_a_frozen_basis() {
        for seed in 0..4 {
            let (index, x, bc) = perturbed_plate(seed);
            for edge in bc.edges.iter().step_by(3) {
                let config = Configuration {
                    index: &index,
                    positions: &x,
                };
                let basis = perpendicular_basis(&bc.axis(&config, edge).normalize());
                for k in 0..2 {
                    let phi = |p: &[V3]| {
                        let config = Configuration {
                            index: &index,
                            positions: p,
                        };
                        let axis = bc.axis(&config, edge).normalize();
                        let u = p[edge.apical as usize] - p[edge.basal as usize];
                        basis[k].dot(&(u - axis * u.dot(&axis)))
                    };
                    check_gradient(&x, phi, |p, g| {
                        let config = Configuration {
                            index: &index,
                            positions: p,
                        };
                        g.fill(V3::zeros());
                        for (v, d) in &bc.rows(&config, edge, &basis)[k].1 {
                            g[*v as usize] += d;
                        }
                    });
                }
            }
        }
    }
}
