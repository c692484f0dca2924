//! `triangulated_shell`: the 10T + 2 Caspar–Klug points of (h, k) on a sphere, triangulated by
//! the spherical Delaunay hull (20T outward triangles), scaled so the mean edge is 1, as one
//! closed cell (all faces `Apical`, all vertices `Side::Apical`). The cell carries `stiffness`,
//! `rigidity`, `rest_length` = 1 and `target_volume` (the initial enclosed volume); `noise` displaces every vertex uniformly in
//! [−noise, noise]³ (units of the mean edge), seeded.

use epivm_core::geometry::cell_volume;
use epivm_core::mesh::MeshKind;
use epivm_core::prelude::*;
use epivm_core::rng::SplitMix64;
use schemars::JsonSchema;
use serde::Deserialize;

use super::topology::edges;
use super::{REST_LENGTH, RIGIDITY, STIFFNESS};
use crate::generators::caspar_klug::generator::checked_indices;
use crate::generators::caspar_klug::{icosadeltahedral_points, spherical_delaunay};
use crate::vertex_model::properties::TARGET_VOLUME;

/// Largest triangulation number accepted from a scene (~10⁵ vertices).
const MAX_SCENE_T: u64 = 10_000;

#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct TriangulatedShell {
    /// Caspar-Klug index h.
    #[schemars(example = 3)]
    pub h: i64,
    /// Caspar-Klug index k.
    #[serde(default)]
    pub k: i64,
    /// Spring constant epsilon (Y = 2 epsilon / sqrt 3)
    #[serde(default = "one")]
    pub stiffness: f64,
    /// Dihedral bending constant (kappa = sqrt 3 rigidity / 2)
    #[serde(default = "one")]
    pub rigidity: f64,
    /// Seeded random vertex displacement, in units of the mean edge.
    #[serde(default)]
    pub noise: f64,
}

fn one() -> f64 {
    1.0
}

/// The unperturbed shell: unit-sphere points, outward triangles and the scale to mean edge 1.
pub struct ShellGeometry {
    pub points: Vec<Vector3<f64>>,
    pub triangles: Vec<[u32; 3]>,
    /// Radius of the sphere the points lie on once the mean edge is 1.
    pub radius: f64,
}

/// The Caspar–Klug triangulation of (h, k), `(h, k) != (0, 0)`.
pub fn shell_geometry(h: u32, k: u32) -> Result<ShellGeometry, String> {
    let points = icosadeltahedral_points(h, k);
    let triangles = spherical_delaunay(&points)
        .map_err(|e| e.to_string())?
        .triangles;
    let list = edges(&triangles);
    let mean_edge = list
        .iter()
        .map(|([i, j], _)| (points[*i as usize] - points[*j as usize]).norm())
        .sum::<f64>()
        / list.len() as f64;
    Ok(ShellGeometry {
        points,
        triangles,
        radius: 1.0 / mean_edge,
    })
}

impl TriangulatedShell {
    pub fn new(h: u32, k: u32, stiffness: f64, rigidity: f64, noise: f64) -> Self {
        Self {
            h: h.into(),
            k: k.into(),
            stiffness,
            rigidity,
            noise,
        }
    }

    fn validate(&self, params: &Params) -> Result<(), ConfigError> {
        checked_indices(params, self.h, self.k, MAX_SCENE_T)?;
        params.require_positive("stiffness", self.stiffness)?;
        params.require_non_negative("rigidity", self.rigidity)?;
        params.require_non_negative("noise", self.noise)?;
        if self.noise >= 0.25 {
            return Err(params.error(
                "noise",
                format!("{} could fold triangles; use less than 0.25", self.noise),
            ));
        }
        Ok(())
    }
}

impl Generator for TriangulatedShell {
    fn generate(&self, seed: u64) -> Result<Population, ConfigError> {
        let geometry = shell_geometry(self.h as u32, self.k as u32)
            .map_err(|e| ConfigError::new("generator.params", e))?;
        let mut rng = SplitMix64::new(seed);
        // A plain closed surface: held to the generic validity rules, not a monolayer's.
        let mut mesh = Mesh::with_kind(MeshKind::Surface);
        let vertices: Vec<VertexHandle> = geometry
            .points
            .iter()
            .map(|p| {
                let mut x = p * geometry.radius;
                if self.noise > 0.0 {
                    x += rng.vector(self.noise);
                }
                mesh.add_vertex(x, Side::Apical)
            })
            .collect();
        let faces = geometry
            .triangles
            .iter()
            .map(|t| OrientedFace {
                face: mesh.add_face(FaceKind::Apical, t.map(|v| vertices[v as usize]).to_vec()),
                reversed: false,
            })
            .collect();
        let cell = mesh.add_cell(faces);
        // The enclosed volume as `target_volume`: a `volume_constraint`, if a scene names one,
        // keeps it (and reports `max_volume_error`).
        let index = MeshIndex::build(&mesh);
        let volume = cell_volume(&index, &index.gather_positions(&mesh), 0);
        let mut population = Population::new(mesh);
        let properties = &mut population.properties;
        properties.set(TARGET_VOLUME, cell, volume);
        properties.set(STIFFNESS, cell, self.stiffness);
        properties.set(RIGIDITY, cell, self.rigidity);
        properties.set(REST_LENGTH, cell, 1.0);
        Ok(population)
    }
}

impl FromParams for TriangulatedShell {
    type Params = Self;
    fn from_params(p: Self, at: &Params) -> Result<Self, ConfigError> {
        p.validate(at)?;
        Ok(p)
    }
}

epivm_core::register!(Generator, TriangulatedShell, "triangulated_shell", "closed triangulated elastic shell on the Caspar-Klug (h, k) points, 10T+2 vertices and 20T triangles, mean edge 1, as one cell");

#[cfg(test)]
mod tests {
    use super::*;
    use epivm_core::mesh::validate;

    #[test]
    fn shells_are_valid_closed_cells_with_the_caspar_klug_counts() {
        for (h, k, noise) in [(1, 0, 0.0), (2, 1, 0.1), (5, 0, 0.01)] {
            let population = TriangulatedShell::new(h, k, 1.0, 1.0, noise)
                .generate(5)
                .unwrap();
            let index = MeshIndex::build(&population.mesh);
            let x = index.gather_positions(&population.mesh);
            assert_eq!(validate(&index, &x), Ok(()), "({h},{k})");
            let t = (h * h + h * k + k * k) as usize;
            assert_eq!(
                (index.vertex_count(), index.face_count()),
                (10 * t + 2, 20 * t)
            );
            assert_eq!(index.cell_count(), 1);
            // Volume of the polyhedron: below the sphere's (4π/3)R³ (chords cut inside), above
            // 90 % of it for these sizes; positive means outward.
            let r = shell_geometry(h, k).unwrap().radius;
            let v = cell_volume(&index, &x, 0) / (4.0 / 3.0 * std::f64::consts::PI * r.powi(3));
            assert!(v > 0.6 && v < 1.05, "({h},{k}): {v}");
        }
    }

    #[test]
    fn mean_edge_is_one_and_properties_are_set() {
        let population = TriangulatedShell::new(4, 2, 2.0, 0.5, 0.0)
            .generate(0)
            .unwrap();
        let index = MeshIndex::build(&population.mesh);
        let x = index.gather_positions(&population.mesh);
        let mut total = 0.0;
        let mut count = 0;
        for f in 0..index.face_count() {
            let v = index.face_vertices(f);
            for e in 0..3 {
                // Each undirected edge appears in two faces: the mean over both is the same.
                total += (x[v[e] as usize] - x[v[(e + 1) % 3] as usize]).norm();
                count += 1;
            }
        }
        assert!((total / count as f64 - 1.0).abs() < 1e-12);
        let cell = index.cell_handles[0];
        assert_eq!(population.properties.get(STIFFNESS, cell), Some(2.0));
        assert_eq!(population.properties.get(RIGIDITY, cell), Some(0.5));
    }

    #[test]
    fn bad_parameters_name_the_field() {
        // Through a scene, as a user meets it (the crate has no RON dependency of its own).
        let build = |params: &str| {
            let text = format!(
                "Scene(name: \"t\", generator: (name: \"triangulated_shell\", params: {params}), \
                 forces: [(name: \"harmonic_springs\")], solver: (name: \"lbfgs\"))"
            );
            let scene = epivm_core::scene::Scene::from_ron(&text, "test").unwrap();
            match epivm_core::simulation::Simulation::build(scene) {
                Ok(_) => String::new(),
                Err(e) => e.to_string(),
            }
        };
        assert_eq!(build("(h: 3)"), "");
        for (text, field) in [
            ("(h: 0, k: 0)", "generator.params.h"),
            ("(h: -1)", "generator.params.h"),
            ("(h: 2, k: -3)", "generator.params.k"),
            ("(h: 2, stiffness: 0.0)", "generator.params.stiffness"),
            ("(h: 2, rigidity: -1.0)", "generator.params.rigidity"),
            ("(h: 2, noise: -0.1)", "generator.params.noise"),
            ("(h: 2, noise: 0.5)", "generator.params.noise"),
        ] {
            let message = build(text);
            assert!(message.contains(field), "{text}: {message}");
        }
        assert!(build("(k: 2)").contains("generator.params"));
    }
}
