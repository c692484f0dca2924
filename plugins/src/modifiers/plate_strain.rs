//! `plate_strain`: measured strains, mid-plane area and energy density of a rectangular
//! `hex_plate` (paper, main text "Stretching and bending of a flat sheet", Figs. 2 and 3).
//!
//! Nodes are lateral edges (an apical vertex and its basal twin), located by their centres. The
//! measured nodes of each side are its *edge nodes* at the initial (generated) geometry, the
//! nodes `edge_stress` loads: the free boundary is the set of lateral faces with one cell, with
//! in-plane outward direction n̂ (face centre minus cell vertex mean, z dropped); a face with
//! |n̂_x| ≥ cos 30° is a vertical side of an x-edge cell (both its lateral edges are x-edge
//! nodes, two per cell row), the other faces pointing to ±y whose centre lies within 0.75 s of
//! the extreme one are the zigzag faces of a y-edge (their 2nx + 1 lateral edges, corners
//! included). s = √(A_mid/(N ζ)) from the initial mid-plane area of the N cells. (The one-cell
//! tips alone, the simply-supported nodes, give a Poisson ratio diluted by the boundary row:
//! under uniaxial tension the tips contract less than the plate, ν ≈ 0.44 on a (10, 10) plate.)
//!
//! L_x is the distance between the mean x of the x-max and of the x-min nodes, L_y likewise in y:
//! `strain_xx` = L_x/L_x0 − 1 and `strain_yy` = L_y/L_y0 − 1 (L_0 at the initial geometry);
//! `length_x`, `length_y`, `initial_length_x`, `initial_length_y` are the lengths themselves.
//! `midplane_area` is Σ_cells the area of the polygon of the cell's lateral-edge centres (each
//! triangulated around its centroid, so it is the curved area of a bent plate) and
//! `initial_midplane_area` the same at the initial geometry (= N ζ s² = L_x L_y of supplement IV
//! for the generated plate). `energy_density` = (energy − the `edge_stress` load potential) /
//! `initial_midplane_area`: the plate's own energy per undeformed area.

use epivm_core::geometry::{area, cell_vertex_mean};
use epivm_core::prelude::*;
use serde::Deserialize;

use crate::theory::ZETA;

type V3 = Vector3<f64>;

/// A lateral edge by its vertex handles (robust to the index being rebuilt).
type Node = (VertexHandle, VertexHandle);

/// A free lateral face: centre, in-plane outward direction, lateral edges (dense ids).
type BoundaryFace = (V3, V3, Vec<(usize, usize)>);

/// The edge nodes of the four sides (x-min, x-max, y-min, y-max) and the initial lengths.
#[derive(Debug, Default)]
pub struct PlateStrain {
    sides: [Vec<Node>; 4],
    initial_lengths: (f64, f64),
    initial_area: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct NoParams {}

/// Σ_cells the area of the polygon of the lateral-edge centres of the cell's apical face.
pub fn midplane_area(index: &MeshIndex, x: &[V3]) -> f64 {
    let mut points = Vec::new();
    (0..index.cell_count())
        .filter_map(|c| {
            let (f, _) = index.cell_face_of_kind(c, FaceKind::Apical)?;
            points.clear();
            for &v in index.face_vertices(f) {
                let twin = index.vertex_twin[v as usize];
                if twin == NO_TWIN {
                    return None;
                }
                points.push((x[v as usize] + x[twin as usize]) * 0.5);
            }
            Some(area(&points))
        })
        .sum()
}

fn centre(index: &MeshIndex, x: &[V3], node: &Node) -> Option<V3> {
    let (a, b) = (index.vertex_id(node.0)?, index.vertex_id(node.1)?);
    Some((x[a] + x[b]) * 0.5)
}

impl PlateStrain {
    /// Finds the edge nodes and the initial lengths at the geometry `x`.
    pub fn prepare(&mut self, index: &MeshIndex, x: &[V3]) -> Result<(), String> {
        if index.cell_count() == 0 {
            return Err("the mesh has no cells".into());
        }
        self.initial_area = midplane_area(index, x);
        let s = (self.initial_area / (index.cell_count() as f64 * ZETA)).sqrt();
        // (centre, outward direction, lateral edges) of every free lateral face.
        let mut faces: Vec<BoundaryFace> = Vec::new();
        for f in 0..index.face_count() {
            if index.face_kind[f] != FaceKind::Lateral || index.face_cell_count(f) != 1 {
                continue;
            }
            let vertices = index.face_vertices(f);
            let centre =
                vertices.iter().map(|&v| x[v as usize]).sum::<V3>() / vertices.len() as f64;
            let cell = index.face_cells[f].iter().find(|&&c| c != NO_CELL);
            let mut outward =
                centre - cell_vertex_mean(index, x, *cell.expect("one cell") as usize);
            outward.z = 0.0;
            let edges = vertices
                .iter()
                .map(|&v| v as usize)
                .filter(|&v| {
                    index.vertex_side[v] == Side::Apical && index.vertex_twin[v] != NO_TWIN
                })
                .map(|v| (v, index.vertex_twin[v] as usize))
                .collect();
            faces.push((centre, outward.normalize(), edges));
        }
        let is_x = |n: &V3| n.x.abs() >= 30f64.to_radians().cos();
        for (side, (k, sign)) in [(0, -1.0), (0, 1.0), (1, -1.0), (1, 1.0)]
            .into_iter()
            .enumerate()
        {
            let candidates: Vec<_> = faces
                .iter()
                .filter(|(_, n, _)| (k == 0) == is_x(n) && sign * n[k] > 0.0)
                .collect();
            let extreme = candidates
                .iter()
                .map(|(c, _, _)| sign * c[k])
                .fold(f64::MIN, f64::max);
            let mut nodes: Vec<(usize, usize)> = candidates
                .iter()
                .filter(|(c, _, _)| k == 0 || sign * c[k] > extreme - 0.75 * s)
                .flat_map(|(_, _, e)| e.iter().copied())
                .collect();
            nodes.sort_unstable();
            nodes.dedup();
            self.sides[side] = nodes
                .into_iter()
                .map(|(a, b)| (index.vertex_handles[a], index.vertex_handles[b]))
                .collect();
            if self.sides[side].is_empty() {
                return Err("a side of the plate has no edge nodes (not a plate)".into());
            }
        }
        self.initial_lengths = self
            .lengths(index, x)
            .ok_or("the plate's edge nodes are missing")?;
        Ok(())
    }

    /// (L_x, L_y) at the geometry `x`.
    pub fn lengths(&self, index: &MeshIndex, x: &[V3]) -> Option<(f64, f64)> {
        let mean = |side: usize, k: usize| -> Option<f64> {
            let nodes = &self.sides[side];
            let sum = nodes
                .iter()
                .map(|n| centre(index, x, n).map(|c| c[k]))
                .sum::<Option<f64>>()?;
            (!nodes.is_empty()).then(|| sum / nodes.len() as f64)
        };
        Some((mean(1, 0)? - mean(0, 0)?, mean(3, 1)? - mean(2, 1)?))
    }

    /// (L_x0, L_y0) and the mid-plane area at the initial geometry.
    pub fn initial(&self) -> ((f64, f64), f64) {
        (self.initial_lengths, self.initial_area)
    }

    /// The edge nodes of each side (x-min, x-max, y-min, y-max).
    pub fn sides(&self) -> &[Vec<Node>; 4] {
        &self.sides
    }
}

impl Modifier for PlateStrain {
    fn name(&self) -> &str {
        "plate_strain"
    }

    fn setup(&mut self, population: &mut Population) -> Result<(), ConfigError> {
        let index = MeshIndex::build(&population.mesh);
        self.prepare(&index, &index.gather_positions(&population.mesh))
            .map_err(|e| ConfigError::new("modifiers.plate_strain", e))
    }

    fn at_end(&mut self, context: &StepContext, summary: &mut Summary) {
        let ((lx0, ly0), a0) = self.initial();
        let (lx, ly) = self
            .lengths(context.index, context.positions)
            .unwrap_or((f64::NAN, f64::NAN));
        let load = summary
            .energy_terms
            .get("edge_stress")
            .copied()
            .unwrap_or(0.0);
        let area = midplane_area(context.index, context.positions);
        let values = [
            ("strain_xx", lx / lx0 - 1.0),
            ("strain_yy", ly / ly0 - 1.0),
            ("length_x", lx),
            ("length_y", ly),
            ("initial_length_x", lx0),
            ("initial_length_y", ly0),
            ("midplane_area", area),
            ("initial_midplane_area", a0),
            ("energy_density", (summary.energy - load) / a0),
        ];
        for (key, value) in values {
            summary.observables.insert(key.into(), value.into());
        }
    }
}

inventory::submit! {
    Plugin::<dyn Modifier> {
        name: "plate_strain",
        description: "strains from the edge nodes of a rectangular plate, its mid-plane area and energy per initial mid-plane area (summary)",
        params: &[],
        build: |params| {
            let _: NoParams = params.parse()?;
            Ok(Box::new(PlateStrain::default()))
        },
    }
}

use epivm_core::inventory;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::generators::hex_plate::HexPlate;

    fn plate(nx: i64, ny: i64, noise: f64) -> (MeshIndex, Vec<V3>, HexPlate) {
        let mut generator = HexPlate::new(nx, ny, 1.0);
        generator.noise = noise;
        let population = generator.generate(7).unwrap();
        let index = MeshIndex::build(&population.mesh);
        let x = index.gather_positions(&population.mesh);
        (index, x, generator)
    }

    #[test]
    fn edge_nodes_and_lengths_of_a_regular_plate() {
        for (nx, ny) in [(4, 4), (5, 3), (6, 7)] {
            let (index, x, generator) = plate(nx, ny, 0.0);
            let mut strain = PlateStrain::default();
            strain.prepare(&index, &x).unwrap();
            let s = generator.reference_edge();
            let (lx, ly) = generator.extents();
            // Mid-plane area N ζ s² = L_x L_y of supplement IV (rounding only).
            let ((lx0, ly0), a0) = strain.initial();
            assert!((a0 - lx * ly).abs() < 1e-10 * a0, "{a0} vs {}", lx * ly);
            // Two nodes per row on an x-edge, 2nx + 1 on a y-edge (as edge_stress).
            let counts = strain.sides().each_ref().map(|n| n.len());
            let (nx, ny) = (nx as usize, ny as usize);
            assert_eq!(counts, [2 * ny, 2 * ny, 2 * nx + 1, 2 * nx + 1]);
            // x-edge nodes: the rows alternate between x = ±L_x/2 and √3/2 s further out, and
            // both sides have ⌈ny/2⌉ rows of one kind; y-edge nodes: tips (nx + 1 or nx) at
            // L_y/2 + s/2 … so only check the lengths against the explicit node means.
            let mean = |side: usize, k: usize| {
                let nodes = &strain.sides()[side];
                nodes
                    .iter()
                    .map(|n| centre(&index, &x, n).unwrap()[k])
                    .sum::<f64>()
                    / nodes.len() as f64
            };
            assert!((lx0 - (mean(1, 0) - mean(0, 0))).abs() < 1e-12);
            assert!((ly0 - (mean(3, 1) - mean(2, 1))).abs() < 1e-12);
            assert!(
                lx0 > lx - 1e-9 && lx0 < lx + 3f64.sqrt() * s,
                "{lx0} vs {lx}"
            );
            assert!(ly0 > ly - s && ly0 < ly + s, "{ly0} vs {ly}");
        }
    }

    #[test]
    fn an_affine_stretch_gives_its_strains_and_area() {
        let (ax, ay) = (1.07, 0.96);
        let (index, x, _) = plate(6, 5, 0.02);
        let mut strain = PlateStrain::default();
        strain.prepare(&index, &x).unwrap();
        let ((lx0, ly0), _) = strain.initial();
        let y: Vec<V3> = x
            .iter()
            .map(|p| V3::new(ax * p.x + 0.3, ay * p.y - 0.2, 1.5 * p.z))
            .collect();
        let (lx, ly) = strain.lengths(&index, &y).unwrap();
        assert!((lx / lx0 - ax).abs() < 1e-12 && (ly / ly0 - ay).abs() < 1e-12);
        // On the unperturbed plate the mid-plane polygons are planar: the area scales by ax·ay
        // whatever happens to the heights.
        let (index, x, _) = plate(6, 5, 0.0);
        let y: Vec<V3> = x
            .iter()
            .map(|p| V3::new(ax * p.x, ay * p.y, 1.5 * p.z))
            .collect();
        let a = midplane_area(&index, &y) / midplane_area(&index, &x);
        assert!((a - ax * ay).abs() < 1e-12, "{a}");
    }
}
