//! `apical_line_tension`: E = Σ_cells λ_c · P_c, P_c the perimeter of cell c's apical face.
//!
//! λ_c is the cell property named by `property` where a cell has it, `lambda` elsewhere. With
//! e = x_{k+1} − x_k and u = e/|e| along the face's boundary, ∂|e|/∂x_{k+1} = u = −∂|e|/∂x_k,
//! so vertex k of a face feels λ (u_{k−1,k} − u_{k,k+1}).

use epivm_core::parallel::{sum_ordered, Scatter};
use epivm_core::prelude::*;
use schemars::JsonSchema;
use serde::Deserialize;

/// The parameters of `apical_line_tension`.
#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct LineTensionParams {
    /// Line tension λ of the cells without the per-cell property (energy per unit length).
    pub lambda: f64,
    /// Cell property holding a per-cell λ; a cell with it uses its own value.
    pub property: String,
}

impl Default for LineTensionParams {
    fn default() -> Self {
        Self {
            lambda: 0.1,
            property: "line_tension".into(),
        }
    }
}

/// A line tension along every apical cell boundary.
#[derive(Debug, Default)]
pub struct ApicalLineTension {
    params: LineTensionParams,
    /// The apical faces (one per cell) and the λ of their cell, in index order.
    faces: Vec<(usize, f64)>,
    /// Where each face's gradient entries go: a fixed order, whatever the thread count.
    scatter: Scatter,
}

impl ApicalLineTension {
    /// Perimeter of the closed polygon `points`.
    pub fn perimeter(points: &[Vector3<f64>]) -> f64 {
        let n = points.len();
        (0..n)
            .map(|k| (points[(k + 1) % n] - points[k]).norm())
            .sum()
    }

    /// λ·P of the polygon `points`; writes ∂(λP)/∂points into `out` (zeroed, one per point).
    fn line_energy(points: &[Vector3<f64>], lambda: f64, out: &mut [Vector3<f64>]) -> f64 {
        let n = points.len();
        let mut total = 0.0;
        for k in 0..n {
            let e = points[(k + 1) % n] - points[k];
            let length = e.norm();
            total += length;
            out[(k + 1) % n] += e * (lambda / length);
            out[k] -= e * (lambda / length);
        }
        lambda * total
    }

    fn scatter_for(&self, index: &MeshIndex) -> Scatter {
        let faces = &self.faces;
        // Keyed on the topology version: a T1 keeps the counts but not the layout.
        Scatter::new(
            index.topology_version,
            index.vertex_count(),
            faces.len(),
            |i| index.face_vertices(faces[i].0),
        )
    }

    /// The corners of face `face` at positions `x`, into `out`.
    pub fn points(index: &MeshIndex, face: usize, x: &[Vector3<f64>], out: &mut Vec<Vector3<f64>>) {
        out.clear();
        out.extend(index.face_vertices(face).iter().map(|&v| x[v as usize]));
    }
}

impl FromParams for ApicalLineTension {
    type Params = LineTensionParams;
    fn from_params(p: LineTensionParams, at: &Params) -> Result<Self, ConfigError> {
        at.require_non_negative("lambda", p.lambda)?;
        Ok(Self {
            params: p,
            ..Self::default()
        })
    }
}

impl Force for ApicalLineTension {
    fn setup(&mut self, population: &Population, index: &MeshIndex) -> Result<(), ConfigError> {
        let mut faces = Vec::with_capacity(index.cell_count());
        for (c, &cell) in index.cell_handles.iter().enumerate() {
            let Some((face, _)) = index.cell_face_of_kind(c, FaceKind::Apical) else {
                continue;
            };
            let lambda = population.properties.get(&self.params.property, cell);
            let lambda = lambda.unwrap_or(self.params.lambda);
            if !(lambda.is_finite() && lambda >= 0.0) {
                return Err(ConfigError::new(
                    format!("cell property {}", self.params.property),
                    format!("cell {c} has line tension {lambda}; it must be finite and >= 0"),
                ));
            }
            faces.push((face, lambda));
        }
        self.faces = faces;
        self.scatter = self.scatter_for(index);
        Ok(())
    }

    fn energy_and_gradient(&self, config: &Configuration, gradient: &mut [Vector3<f64>]) -> f64 {
        // Each face writes only its own entries; `Scatter` adds them to the vertices in face
        // order, so the sum is bitwise the same for any thread count.
        let kernel = |i: usize, points: &mut Vec<Vector3<f64>>, out: &mut [Vector3<f64>]| {
            let (face, lambda) = self.faces[i];
            Self::points(config.index, face, config.positions, points);
            Self::line_energy(points, lambda, out)
        };
        let vertices = config.index.vertex_count();
        let version = config.index.topology_version;
        if self.scatter.fits(version, self.faces.len(), vertices) {
            self.scatter.accumulate(gradient, kernel)
        } else {
            self.scatter_for(config.index).accumulate(gradient, kernel)
        }
    }

    fn energy(&self, config: &Configuration) -> f64 {
        sum_ordered(self.faces.len(), |i, points| {
            let (face, lambda) = self.faces[i];
            Self::points(config.index, face, config.positions, points);
            lambda * Self::perimeter(points)
        })
    }
}

epivm_core::register!(Force, ApicalLineTension, "apical_line_tension", "line tension lambda along every apical cell boundary, E = sum_c lambda_c P_c (per-cell lambda from a cell property, else global)");

#[cfg(test)]
mod tests {
    use super::*;
    use epivm_core::testing::{check_gradient, SplitMix64};
    use epivm_plugins::generators::hex_plate::HexPlate;

    fn plate(nx: i64, ny: i64) -> (Population, MeshIndex, Vec<Vector3<f64>>) {
        let population = HexPlate::new(nx, ny, 1.0).generate(0).unwrap();
        let index = MeshIndex::build(&population.mesh);
        let x = index.gather_positions(&population.mesh);
        (population, index, x)
    }

    fn force(population: &Population, index: &MeshIndex, lambda: f64) -> ApicalLineTension {
        let params = LineTensionParams {
            lambda,
            ..LineTensionParams::default()
        };
        let mut force = ApicalLineTension::from_params(params, &Params::empty("test")).unwrap();
        force.setup(population, index).unwrap();
        force
    }

    fn evaluate(force: &ApicalLineTension, index: &MeshIndex, x: &[Vector3<f64>]) -> f64 {
        let config = Configuration {
            index,
            positions: x,
        };
        force.energy(&config)
    }

    /// A regular hexagon of edge s has perimeter 6s: E = λ · 6s per cell.
    #[test]
    fn the_energy_of_a_regular_plate_is_lambda_times_six_edges_per_cell() {
        let (population, index, x) = plate(3, 2);
        let force = force(&population, &index, 0.3);
        let (face, _) = index.cell_face_of_kind(0, FaceKind::Apical).unwrap();
        let v = index.face_vertices(face);
        let s = (x[v[1] as usize] - x[v[0] as usize]).norm();
        let expected = 0.3 * 6.0 * s * 6.0;
        assert!((evaluate(&force, &index, &x) - expected).abs() < 1e-12 * expected);
    }

    #[test]
    fn the_gradient_matches_finite_differences_with_per_cell_tensions() {
        let (mut population, index, x) = plate(4, 3);
        let mut rng = SplitMix64::new(7);
        for &c in index.cell_handles.iter().step_by(2) {
            let value = 0.5 + rng.symmetric(0.3);
            population.properties.set("line_tension", c, value);
        }
        let force = force(&population, &index, 0.2);
        let y: Vec<Vector3<f64>> = x.iter().map(|p| p + rng.vector(0.1)).collect();
        check_gradient(
            &y,
            |p| evaluate(&force, &index, p),
            |p, g| {
                g.fill(Vector3::zeros());
                let config = Configuration {
                    index: &index,
                    positions: p,
                };
                force.energy_and_gradient(&config, g);
            },
        );
    }

    /// 400 cells: above the parallel threshold, so the faces really run on several threads.
    #[test]
    fn energy_and_gradient_are_bitwise_the_same_for_any_thread_count() {
        let (population, index, x) = plate(20, 20);
        let force = force(&population, &index, 0.7);
        let mut rng = SplitMix64::new(3);
        let y: Vec<Vector3<f64>> = x.iter().map(|p| p + rng.vector(0.05)).collect();
        let run = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let mut gradient = vec![Vector3::zeros(); y.len()];
            let config = Configuration {
                index: &index,
                positions: &y,
            };
            let energy = pool.install(|| force.energy_and_gradient(&config, &mut gradient));
            (energy.to_bits(), gradient)
        };
        let one = run(1);
        for threads in [2, 3, 4] {
            assert_eq!(run(threads), one, "{threads} threads");
        }
    }
}
