//! `straight_edges`: each boundary of the rectangular plate stays straight, as in a movable
//! rigid frame (paper, supplement IV and the buckling section).
//!
//! The outermost lateral-edge centres p_1..p_m of a side (see [`crate::plate_edges`]), ordered
//! along it, lie in one plane with the side's initial normal n (±x or ±y) through their centre
//! of mass. That is m − 1 rows n·(p_{i+1} − p_i) = 0: the same set as n·(p_i − p̄) = 0 for all i,
//! but sparse and free of the dependent m-th row (the m differences of a closed set would sum to
//! zero). The plane may translate along n; with a fixed normal it may not turn, which also
//! removes the in-plane rotation of the plate. Rows of different sides touch different
//! vertices (the y-edge tips are not corners), and each row involves only the centre ½(a + b),
//! never the tilt a − b that `orthogonal_boundary` fixes, nor z that `simply_supported` fixes.

use epivm_core::prelude::*;
use schemars::JsonSchema;
use serde::Deserialize;

use crate::plate_edges::{parse_sides, plate_error, side_normal, LateralEdge};
use crate::tracked_plate_edges::TrackedPlateEdges;

type V3 = Vector3<f64>;

/// Keeps the outermost lateral-edge centres of each chosen side in a common plane.
#[derive(Debug)]
pub struct StraightEdges {
    sides: Vec<usize>,
    tolerance: f64,
    /// Per side: its normal and its outermost lateral edges in order along it.
    lines: Vec<(V3, Vec<LateralEdge>)>,
    /// The plate's edges, kept through topology changes.
    plate: TrackedPlateEdges,
}

/// The parameters of `straight_edges`.
#[derive(Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct StraightParams {
    /// Straight edges: "all", "x" or "y".
    sides: String,
    /// Largest distance from the plane accepted after correction.
    tolerance: f64,
}

impl Default for StraightParams {
    fn default() -> Self {
        Self {
            sides: "all".into(),
            tolerance: 1e-12,
        }
    }
}

impl StraightEdges {
    /// Per chosen side: the outward normal and the constrained lateral edges.
    pub fn lines(&self) -> &[(V3, Vec<LateralEdge>)] {
        &self.lines
    }
}

impl Constraint for StraightEdges {
    /// Only on plate meshes: it keeps the sides of a plate straight.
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
            .map_err(|e| plate_error("straight_edges", e))?;
        self.lines = self
            .sides
            .iter()
            .map(|&s| (side_normal(s), plate.outermost[s].clone()))
            .collect();
        Ok(())
    }

    fn evaluate(&self, config: &Configuration, rows: &mut ConstraintRows) {
        let x = config.positions;
        for (n, edges) in &self.lines {
            for w in edges.windows(2) {
                let residual = n.dot(&(w[1].centre(x) - w[0].centre(x)));
                rows.push(
                    residual,
                    w[1].gradient(*n).into_iter().chain(w[0].gradient(-n)),
                );
            }
        }
    }

    fn tolerance(&self) -> f64 {
        self.tolerance
    }
}

impl FromParams for StraightEdges {
    type Params = StraightParams;
    fn from_params(p: StraightParams, at: &Params) -> Result<Self, ConfigError> {
        at.require_positive("tolerance", p.tolerance)?;
        let sides = parse_sides(at, &p.sides)?;
        Ok(StraightEdges {
            sides,
            tolerance: p.tolerance,
            lines: Vec::new(),
            plate: TrackedPlateEdges::default(),
        })
    }
}

epivm_core::register!(BoundaryCondition::Constraint, StraightEdges, "straight_edges", "outermost lateral-edge centres of each plate edge kept in a common plane normal to the edge (movable rigid frame, exact)");

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tests::support::{check_rows, constraint, plate, relax, surface_tension, volumes};

    fn straight(nx: i64, ny: i64, noise: f64) -> (Population, MeshIndex, Vec<V3>, StraightEdges) {
        let (population, index, x) = plate(nx, ny, noise, 9);
        let mut bc = StraightEdges {
            sides: vec![0, 1, 2, 3],
            tolerance: 1e-12,
            lines: vec![],
            plate: TrackedPlateEdges::default(),
        };
        bc.setup(&population, &index, &x).unwrap();
        (population, index, x, bc)
    }

    /// Largest spread of n·p over each side's outermost centres.
    fn worst_spread(bc: &StraightEdges, x: &[V3]) -> f64 {
        bc.lines
            .iter()
            .map(|(n, edges)| {
                let values: Vec<f64> = edges.iter().map(|e| n.dot(&e.centre(x))).collect();
                let hi = values.iter().copied().fold(f64::MIN, f64::max);
                hi - values.iter().copied().fold(f64::MAX, f64::min)
            })
            .fold(0.0, f64::max)
    }

    #[test]
    fn unperturbed_edges_are_straight_and_rows_have_exact_gradients() {
        let (_, index, x, bc) = straight(4, 3, 0.0);
        assert!(worst_spread(&bc, &x) < 1e-12);
        let counts: Vec<usize> = bc.lines.iter().map(|l| l.1.len()).collect();
        assert_eq!(counts, [4, 2, 4, 4]);
        let (_, index_n, x_n, noisy) = straight(3, 4, 0.1);
        assert!(worst_spread(&noisy, &x_n) > 1e-3);
        assert_eq!(check_rows(&noisy, &index_n, &x_n), 4 * (4 - 1) - 2);
        assert_eq!(index.vertex_count(), x.len());
    }

    #[test]
    fn relaxed_plate_has_straight_edges() {
        let (population, _, _, bc) = straight(4, 4, 0.05);
        let relaxed = relax(
            &population,
            vec![surface_tension()],
            vec![
                constraint("straight_edges", "()"),
                constraint("orthogonal_boundary", "()"),
            ],
            400,
        );
        volumes(&relaxed.system, &relaxed.x);
        assert!(worst_spread(&bc, &relaxed.x) < 1e-10);
        relaxed.assert_relaxed();
    }
}
