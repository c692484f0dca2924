//! Which edges a `t1_transitions` pass swaps, and in which order.
//!
//! Every lateral face stands on one apical edge p–q and its basal twin p'–q'. An edge is short
//! when the chosen measure of its length ([`LengthMeasure`]) is below the threshold. Short edges
//! are taken shortest first, ties broken by vertex handles, so the order never depends on hash
//! order or thread count. The T1s of one pass touch disjoint cells: an edge whose cells an
//! earlier T1 of the pass already changed is deferred to the next pass, when its length is
//! measured again on relaxed geometry.

use epivm_core::mesh::{FaceKind, MeshIndex, Side, VertexHandle};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// Which length of an apical edge and its basal twin is compared with the threshold.
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "lowercase")]
// Variants without doc comments: schemars then lists the names as a plain string enum.
pub enum LengthMeasure {
    // The apical edge alone.
    Apical,
    // The basal edge alone.
    Basal,
    // Both: each of the two is below the threshold (OrganoidChaste's rule).
    #[default]
    Both,
    // The mean of the two.
    Mean,
}

impl LengthMeasure {
    /// The measured length from the apical and basal lengths; for `Both`, the larger of the two
    /// (below the threshold exactly when both are).
    pub fn measure(self, apical: f64, basal: f64) -> f64 {
        match self {
            LengthMeasure::Apical => apical,
            LengthMeasure::Basal => basal,
            LengthMeasure::Both => apical.max(basal),
            LengthMeasure::Mean => 0.5 * (apical + basal),
        }
    }
}

/// A candidate for a T1: apical ends (p, q) with the lengths of the edge and of its twin.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShortEdge {
    /// The apical end with the smaller handle.
    pub p: VertexHandle,
    /// The other apical end.
    pub q: VertexHandle,
    /// Length of the apical edge p–q.
    pub apical: f64,
    /// Length of the basal edge p'–q'.
    pub basal: f64,
    /// The measured length compared with the threshold.
    pub measured: f64,
}

/// The edges whose measured length is below `threshold`, shortest first, ties by handles.
///
/// Reads the dense index and the solver's positions, so a pass that finds nothing short needs
/// no copy of the positions into the mesh.
pub fn short_edges(
    index: &MeshIndex,
    positions: &[Vector3<f64>],
    threshold: f64,
    measure: LengthMeasure,
) -> Vec<ShortEdge> {
    let mut edges: Vec<ShortEdge> = (0..index.face_count())
        .filter(|&f| index.face_kind[f] == FaceKind::Lateral)
        .filter_map(|f| {
            let mut ends = index
                .face_vertices(f)
                .iter()
                .map(|&v| v as usize)
                .filter(|&v| index.vertex_side[v] == Side::Apical);
            let (a, b) = (ends.next()?, ends.next()?);
            let twin = |v: usize| Some(index.vertex_twin[v]).filter(|&t| t != u32::MAX);
            let (ta, tb) = (twin(a)? as usize, twin(b)? as usize);
            let apical = (positions[a] - positions[b]).norm();
            let basal = (positions[ta] - positions[tb]).norm();
            let measured = measure.measure(apical, basal);
            let (ha, hb) = (index.vertex_handles[a], index.vertex_handles[b]);
            (measured < threshold).then_some(ShortEdge {
                p: ha.min(hb),
                q: ha.max(hb),
                apical,
                basal,
                measured,
            })
        })
        .collect();
    edges.sort_by(|x, y| {
        x.measured
            .total_cmp(&y.measured)
            .then_with(|| (x.p, x.q).cmp(&(y.p, y.q)))
    });
    edges
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::generators::hex_plate::HexPlate;
    use epivm_core::prelude::*;

    #[test]
    fn measures_follow_their_names() {
        assert_eq!(LengthMeasure::Apical.measure(1.0, 3.0), 1.0);
        assert_eq!(LengthMeasure::Basal.measure(1.0, 3.0), 3.0);
        assert_eq!(LengthMeasure::Both.measure(1.0, 3.0), 3.0);
        assert_eq!(LengthMeasure::Mean.measure(1.0, 3.0), 2.0);
    }

    /// On a regular plate every edge has length s: none is short below s, all are below 1.01 s;
    /// after shortening two apical edges only those are short by the apical (and mean) measure,
    /// shortest first, and none by `both` or `basal` (their basal twins are still s long).
    #[test]
    fn short_edges_are_found_by_their_measure_shortest_first() {
        let plate = HexPlate::new(3, 3, 1.0);
        let s = plate.reference_edge();
        let population = plate.generate(0).unwrap();
        let index = MeshIndex::build(&population.mesh);
        let mut x = index.gather_positions(&population.mesh);
        let laterals = (0..index.face_count())
            .filter(|&f| index.face_kind[f] == FaceKind::Lateral)
            .count();
        let short = |x: &[Vector3<f64>], t, m| short_edges(&index, x, t, m);
        assert!(short(&x, 0.999 * s, LengthMeasure::Both).is_empty());
        assert_eq!(short(&x, 1.001 * s, LengthMeasure::Both).len(), laterals);

        // Two apical edges without a common vertex, shortened by moving one end along each
        // (the other edges at that end get longer).
        let all = short(&x, 1.001 * s, LengthMeasure::Apical);
        let first = all[0];
        let second = *all
            .iter()
            .find(|e| ![first.p, first.q].iter().any(|&v| v == e.p || v == e.q))
            .unwrap();
        for (edge, factor) in [(first, 0.5), (second, 0.25)] {
            let (p, q) = (
                index.vertex_id(edge.p).unwrap(),
                index.vertex_id(edge.q).unwrap(),
            );
            x[q] = x[p] + factor * (x[q] - x[p]);
        }
        let found = short(&x, 0.9 * s, LengthMeasure::Apical);
        assert_eq!(found.len(), 2);
        assert_eq!(
            (found[0].p, found[0].q),
            (second.p, second.q),
            "shortest first"
        );
        assert!((found[0].apical - 0.25 * s).abs() < 1e-12);
        assert!((found[0].basal - s).abs() < 1e-12);
        assert!(short(&x, 0.9 * s, LengthMeasure::Both).is_empty());
        assert!(short(&x, 0.9 * s, LengthMeasure::Basal).is_empty());
        assert_eq!(short(&x, 0.9 * s, LengthMeasure::Mean).len(), 2);
    }
}
