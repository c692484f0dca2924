//! `simply_supported`: the centres of the outermost lateral edges of the loaded edges stay on
//! the initial mid-plane (paper, supplement IV): one row ½(z_a + z_b) − z₀ = 0 per lateral edge.
//!
//! Outermost lateral edges are those of the protruding cell column of each x-edge (see
//! [`crate::plate_edges`]); with `sides: "all"` the tips of the y-edge zigzags are supported too
//! (the paper's post-buckling mode vanishes on all four edges). z₀ is the initial mean vertex
//! height, h/2 for the generated plate. The rows are linear with constant gradients ẑ/2 on
//! distinct vertices, so they are independent of each other; the tilt of the lateral edges stays
//! free (a hinge, not a clamp).

use epivm_core::prelude::*;
use schemars::JsonSchema;
use serde::Deserialize;

use crate::plate_edges::{parse_sides, plate_centre, plate_error, LateralEdge};
use crate::tracked_plate_edges::TrackedPlateEdges;

type V3 = Vector3<f64>;

/// Holds the outermost lateral-edge centres of the chosen sides on z = z₀.
#[derive(Debug)]
pub struct SimplySupported {
    sides: Vec<usize>,
    tolerance: f64,
    edges: Vec<LateralEdge>,
    height: f64,
    /// The plate's edges, kept through topology changes.
    plate: TrackedPlateEdges,
}

/// The parameters of `simply_supported`.
#[derive(Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct SupportParams {
    /// Supported edges: "x" (the loaded x-edges), "y" or "all".
    sides: String,
    /// Largest height error accepted after correction.
    tolerance: f64,
}

impl Default for SupportParams {
    fn default() -> Self {
        Self {
            sides: "x".into(),
            tolerance: 1e-12,
        }
    }
}

impl SimplySupported {
    /// The supported lateral edges (after set-up).
    pub fn edges(&self) -> &[LateralEdge] {
        &self.edges
    }
    /// The mid-plane height z₀.
    pub fn height(&self) -> f64 {
        self.height
    }
}

impl Constraint for SimplySupported {
    /// Only on plate meshes: it supports the sides of a plate.
    fn requires(&self) -> &'static [MeshShape] {
        MeshShape::PLATE
    }

    /// Its plate edges are found once and followed by vertex ([`TrackedPlateEdges`]).
    fn follows_free_boundary(&self) -> bool {
        true
    }

    fn setup(&mut self, _: &Population, index: &MeshIndex, x: &[V3]) -> Result<(), ConfigError> {
        let plate = (self.plate)
            .analyse(index, x)
            .map_err(|e| plate_error("simply_supported", e))?;
        self.edges = self
            .sides
            .iter()
            .flat_map(|&s| plate.outermost[s].iter().copied())
            .collect();
        self.height = plate_centre(x).z;
        Ok(())
    }

    fn evaluate(&self, config: &Configuration, rows: &mut ConstraintRows) {
        for e in &self.edges {
            rows.push(
                e.centre(config.positions).z - self.height,
                e.gradient(V3::z()),
            );
        }
    }

    fn tolerance(&self) -> f64 {
        self.tolerance
    }
}

impl FromParams for SimplySupported {
    type Params = SupportParams;
    fn from_params(p: SupportParams, at: &Params) -> Result<Self, ConfigError> {
        at.require_positive("tolerance", p.tolerance)?;
        let sides = parse_sides(at, &p.sides)?;
        Ok(SimplySupported {
            sides,
            tolerance: p.tolerance,
            edges: Vec::new(),
            height: 0.0,
            plate: TrackedPlateEdges::default(),
        })
    }
}

epivm_core::register!(BoundaryCondition::Constraint, SimplySupported, "simply_supported", "centres of the outermost lateral edges of the x-edges (or all edges) held on the initial mid-plane z = h/2 (exact)");

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tests::support::{check_rows, constraint, plate, relax, surface_tension, volumes};

    fn supported(
        sides: &str,
        nx: i64,
        ny: i64,
        noise: f64,
    ) -> (Population, MeshIndex, Vec<V3>, SimplySupported) {
        let (population, index, x) = plate(nx, ny, noise, 5);
        let mut bc = SimplySupported {
            sides: vec![],
            tolerance: 1e-12,
            edges: vec![],
            height: 0.0,
            plate: TrackedPlateEdges::default(),
        };
        bc.sides = match sides {
            "x" => vec![0, 1],
            _ => vec![0, 1, 2, 3],
        };
        bc.setup(&population, &index, &x).unwrap();
        (population, index, x, bc)
    }

    #[test]
    fn supports_the_protruding_column_of_each_x_edge_at_half_height() {
        for (nx, ny) in [(3, 3), (4, 4), (2, 1)] {
            let (_, index, x, bc) = supported("x", nx, ny, 0.0);
            let ny = ny as usize;
            let expected = if ny == 1 { 4 } else { 2 * ny };
            assert_eq!(bc.edges.len(), expected, "({nx}, {ny})");
            let h = x.iter().map(|p| p.z).fold(0.0, f64::max);
            assert!((bc.height - h / 2.0).abs() < 1e-14);
            // The protruding columns are the extreme ones (the plate is centred on x = 0).
            let xmax = x.iter().map(|p| p.x).fold(0.0, f64::max);
            assert!(bc
                .edges
                .iter()
                .all(|e| (e.centre(&x).x.abs() - xmax).abs() < 1e-12));
            assert!(index.vertex_count() > bc.edges.len());
            let (_, _, _, all) = supported("all", nx, ny as i64, 0.0);
            assert_eq!(all.edges.len(), expected + 2 * nx as usize);
        }
    }

    #[test]
    fn rows_have_exact_gradients() {
        let (_, index, x, bc) = supported("all", 3, 4, 0.1);
        assert_eq!(check_rows(&bc, &index, &x), bc.edges.len());
    }

    #[test]
    fn relaxed_plate_keeps_its_supported_edges_on_the_mid_plane() {
        let (population, _, _, _) = supported("x", 4, 3, 0.05);
        let relaxed = relax(
            &population,
            vec![surface_tension()],
            vec![
                constraint("simply_supported", "(sides: \"all\")"),
                constraint("orthogonal_boundary", "()"),
            ],
            400,
        );
        volumes(&relaxed.system, &relaxed.x);
        let (_, index, x0, bc) = supported("all", 4, 3, 0.05);
        assert_eq!(index.vertex_count(), x0.len());
        for e in bc.edges() {
            let z = e.centre(&relaxed.x).z;
            assert!((z - bc.height()).abs() < 1e-10, "z = {z}");
        }
        relaxed.assert_relaxed();
    }
}
