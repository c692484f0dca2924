//! `plate_buckling`: deflection and cell heights of a compressed, simply supported `hex_plate`
//! (paper, Fig. 4 and supplement VI, Fig. S4).
//!
//! Nodes are lateral edges (an apical vertex and its basal twin), located by their centres. The
//! mid-plane deflection of a node is w = z − z₀ with z₀ the initial mean vertex height (h/2, the
//! height `simply_supported` holds the supported nodes at); a cell's `midplane_deflection` is the
//! mean w of its nodes, its `cell_height` the mean length of its lateral edges.
//!
//! The supports lie on the x–y bounding box of the initial vertices (the protruding columns of
//! the x-edges and the tips of the y-edges), so the half-wave mode of supplement VI that vanishes
//! there is φ = cos(πx/L_x′) cos(πy/L_y′) with L′ the bounding-box extents, x, y from its centre,
//! taken at the *initial* node positions (the theory's deflection is a field over the undeformed
//! plate). The amplitude is the least-squares coefficient of that mode over the cells,
//! `deflection_amplitude` A = Σ w_c φ_c / Σ φ_c² (φ_c the mean φ of the cell's nodes, so a pure
//! mode gives A exactly): the leading Fourier coefficient the theory's one-mode ansatz stands
//! for, and an average over every cell rather than one noisy node. A > 0 is a deflection towards
//! +z (the apical side). `centre_deflection` is w_c/φ_c of the cell nearest the centre; with the
//! profile's flattening at large A (main text) it falls below A.
//!
//! `support_residual` is the largest |w| over the outermost nodes (one-cell lateral edges of an
//! x-edge face whose two nodes have one cell, and one-cell tips between two y-facing faces):
//! zero when `simply_supported` holds all four sides.

use epivm_core::geometry::cell_vertex_mean;
use epivm_core::prelude::*;
use serde::Deserialize;

type V3 = Vector3<f64>;

/// A lateral edge by its vertex handles (robust to the index being rebuilt).
type Node = (VertexHandle, VertexHandle);

/// The initial geometry the observables are measured against.
#[derive(Debug, Default)]
pub struct PlateBuckling {
    /// Initial mid-plane height z₀.
    height: f64,
    /// Initial (x, y) of every node's centre, relative to the bounding-box centre.
    initial: Vec<(Node, (f64, f64))>,
    /// Bounding-box extents (L_x′, L_y′).
    extents: (f64, f64),
    /// The outermost (supported) nodes.
    supports: Vec<Node>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct NoParams {}

/// Per-cell values and the plate's summary.
#[derive(Debug, Clone, PartialEq)]
pub struct Measurement {
    pub deflection: Vec<f64>,
    pub height: Vec<f64>,
    pub amplitude: f64,
    pub centre_deflection: f64,
    pub support_residual: f64,
}

fn apical_nodes(index: &MeshIndex, c: usize) -> Vec<(usize, usize)> {
    let Some((f, _)) = index.cell_face_of_kind(c, FaceKind::Apical) else {
        return Vec::new();
    };
    index
        .face_vertices(f)
        .iter()
        .map(|&v| (v as usize, index.vertex_twin[v as usize]))
        .filter(|&(_, t)| t != NO_TWIN)
        .map(|(v, t)| (v, t as usize))
        .collect()
}

/// The outermost nodes (dense apical, basal ids), as `plate_edges` defines them.
fn outermost(index: &MeshIndex, x: &[V3]) -> Vec<(usize, usize)> {
    let mut cells_of = vec![0usize; index.vertex_count()];
    for c in 0..index.cell_count() {
        for &v in index.cell_vertices(c) {
            cells_of[v as usize] += 1;
        }
    }
    let mut y_faces = vec![0usize; index.vertex_count()];
    let mut nodes = Vec::new();
    for f in 0..index.face_count() {
        if index.face_kind[f] != FaceKind::Lateral || index.face_cell_count(f) != 1 {
            continue;
        }
        let vertices = index.face_vertices(f);
        let centre = vertices.iter().map(|&v| x[v as usize]).sum::<V3>() / vertices.len() as f64;
        let Some(&cell) = index.face_cells[f].iter().find(|&&c| c != NO_CELL) else {
            continue;
        };
        let mut outward = centre - cell_vertex_mean(index, x, cell as usize);
        outward.z = 0.0;
        let apical: Vec<usize> = vertices
            .iter()
            .map(|&v| v as usize)
            .filter(|&v| index.vertex_side[v] == Side::Apical && index.vertex_twin[v] != NO_TWIN)
            .collect();
        if outward.normalize().x.abs() >= 30f64.to_radians().cos() {
            if apical.iter().all(|&v| cells_of[v] == 1) {
                nodes.extend(apical.iter().copied());
            }
        } else {
            apical.iter().for_each(|&v| y_faces[v] += 1);
        }
    }
    nodes.extend((0..index.vertex_count()).filter(|&v| y_faces[v] == 2 && cells_of[v] == 1));
    nodes.sort_unstable();
    nodes.dedup();
    nodes
        .into_iter()
        .map(|v| (v, index.vertex_twin[v] as usize))
        .collect()
}

impl PlateBuckling {
    /// Records z₀, the initial node positions, the mode's extents and the supports at `x`.
    pub fn prepare(&mut self, index: &MeshIndex, x: &[V3]) -> Result<(), String> {
        if index.cell_count() == 0 || x.is_empty() {
            return Err("the mesh has no cells".into());
        }
        let (mut lo, mut hi) = (V3::repeat(f64::INFINITY), V3::repeat(f64::NEG_INFINITY));
        for p in x {
            lo = lo.inf(p);
            hi = hi.sup(p);
        }
        let middle = (lo + hi) * 0.5;
        self.height = x.iter().map(|p| p.z).sum::<f64>() / x.len() as f64;
        self.extents = (hi.x - lo.x, hi.y - lo.y);
        let handle = |v: usize| index.vertex_handles[v];
        self.initial = (0..index.vertex_count())
            .filter(|&v| index.vertex_side[v] == Side::Apical && index.vertex_twin[v] != NO_TWIN)
            .map(|v| {
                let t = index.vertex_twin[v] as usize;
                let c = (x[v] + x[t]) * 0.5 - middle;
                ((handle(v), handle(t)), (c.x, c.y))
            })
            .collect();
        self.supports = outermost(index, x)
            .into_iter()
            .map(|(a, b)| (handle(a), handle(b)))
            .collect();
        if self.supports.is_empty() {
            return Err("the plate has no outermost edge nodes (not a plate)".into());
        }
        Ok(())
    }

    /// The half-wave mode at an initial node position.
    fn mode(&self, (x, y): (f64, f64)) -> f64 {
        let pi = std::f64::consts::PI;
        (pi * x / self.extents.0).cos() * (pi * y / self.extents.1).cos()
    }

    /// Deflections, heights and the amplitude at the geometry `x`.
    pub fn measure(&self, index: &MeshIndex, x: &[V3]) -> Measurement {
        let mut mode_of = vec![f64::NAN; index.vertex_count()];
        for &((a, _), xy) in &self.initial {
            if let Some(v) = index.vertex_id(a) {
                mode_of[v] = self.mode(xy);
            }
        }
        let w = |(a, b): (usize, usize)| 0.5 * (x[a].z + x[b].z) - self.height;
        let (mut deflection, mut height, mut phi) = (Vec::new(), Vec::new(), Vec::new());
        for c in 0..index.cell_count() {
            let nodes = apical_nodes(index, c);
            let n = nodes.len() as f64;
            deflection.push(nodes.iter().map(|&e| w(e)).sum::<f64>() / n);
            height.push(
                nodes
                    .iter()
                    .map(|&(a, b)| (x[a] - x[b]).norm())
                    .sum::<f64>()
                    / n,
            );
            phi.push(nodes.iter().map(|&(a, _)| mode_of[a]).sum::<f64>() / n);
        }
        let dot = |u: &[f64], v: &[f64]| u.iter().zip(v).map(|(a, b)| a * b).sum::<f64>();
        let amplitude = dot(&deflection, &phi) / dot(&phi, &phi);
        let centre = (0..phi.len()).max_by(|&a, &b| phi[a].total_cmp(&phi[b]));
        let centre_deflection = centre.map_or(f64::NAN, |c| deflection[c] / phi[c]);
        let support_residual = self
            .supports
            .iter()
            .map(|&(a, b)| match (index.vertex_id(a), index.vertex_id(b)) {
                (Some(a), Some(b)) => w((a, b)).abs(),
                _ => f64::NAN,
            })
            .fold(0.0, f64::max);
        Measurement {
            deflection,
            height,
            amplitude,
            centre_deflection,
            support_residual,
        }
    }
}

impl Modifier for PlateBuckling {
    fn name(&self) -> &str {
        "plate_buckling"
    }

    fn setup(&mut self, population: &mut Population) -> Result<(), ConfigError> {
        let index = MeshIndex::build(&population.mesh);
        self.prepare(&index, &index.gather_positions(&population.mesh))
            .map_err(|e| ConfigError::new("modifiers.plate_buckling", e))
    }

    fn cell_data(&self, context: &StepContext) -> CellData {
        let m = self.measure(context.index, context.positions);
        vec![
            (
                "midplane_deflection".into(),
                CellValues::Scalar(m.deflection),
            ),
            ("cell_height".into(), CellValues::Scalar(m.height)),
        ]
    }

    fn at_end(&mut self, context: &StepContext, summary: &mut Summary) {
        let m = self.measure(context.index, context.positions);
        let n = m.height.len().max(1) as f64;
        let values = [
            ("deflection_amplitude", m.amplitude),
            ("centre_deflection", m.centre_deflection),
            ("support_residual", m.support_residual),
            ("mean_height", m.height.iter().sum::<f64>() / n),
            (
                "min_height",
                m.height.iter().copied().fold(f64::INFINITY, f64::min),
            ),
            (
                "max_height",
                m.height.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            ),
        ];
        for (key, value) in values {
            summary.observables.insert(key.into(), value.into());
        }
    }
}

inventory::submit! {
    Plugin::<dyn Modifier> {
        name: "plate_buckling",
        description: "mid-plane deflection amplitude (half-wave mode), cell heights and support residual of a simply supported rectangular plate (summary and cell data)",
        params: &[],
        build: |params| {
            let _: NoParams = params.parse()?;
            Ok(Box::new(PlateBuckling::default()))
        },
    }
}

use epivm_core::inventory;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::generators::hex_plate::{HexPlate, ZETA};

    fn plate(nx: i64, ny: i64) -> (MeshIndex, Vec<V3>, PlateBuckling, f64) {
        let generator = HexPlate::new(nx, ny, 0.7);
        let population = generator.generate(1).unwrap();
        let index = MeshIndex::build(&population.mesh);
        let x = index.gather_positions(&population.mesh);
        let mut modifier = PlateBuckling::default();
        modifier.prepare(&index, &x).unwrap();
        let s = generator.reference_edge();
        (index, x, modifier, 1.0 / (ZETA * s * s))
    }

    #[test]
    fn a_pure_half_wave_gives_its_amplitude_and_keeps_the_supports() {
        let (index, x, modifier, h) = plate(7, 6);
        let flat = modifier.measure(&index, &x);
        assert!(flat.amplitude.abs() < 1e-14 && flat.support_residual < 1e-14);
        assert!(flat.height.iter().all(|&c| (c - h).abs() < 1e-12));
        // x-edges: 2 nodes per protruding row, ny rows over both sides; y-edges: nx tips each.
        assert_eq!(modifier.supports.len(), 2 * 6 + 2 * 7);
        let middle = V3::new(0.0, 0.0, 0.0);
        for amplitude in [0.4, -0.25] {
            let y: Vec<V3> = x
                .iter()
                .map(|p| {
                    let d = p - middle;
                    p + V3::z() * amplitude * modifier.mode((d.x, d.y))
                })
                .collect();
            let m = modifier.measure(&index, &y);
            // Exact by construction of φ_c (rounding only); the mode vanishes at the supports.
            assert!((m.amplitude - amplitude).abs() < 1e-12, "{}", m.amplitude);
            assert!(m.support_residual < 1e-12, "{}", m.support_residual);
            assert!(m.centre_deflection.signum() == amplitude.signum());
            // A vertical shift keeps every lateral edge's length.
            assert!(m.height.iter().all(|&c| (c - h).abs() < 1e-12));
        }
    }

    #[test]
    fn a_lift_and_a_stretch_show_in_deflection_residual_and_heights() {
        let (index, x, modifier, h) = plate(5, 5);
        let y: Vec<V3> = x
            .iter()
            .map(|p| V3::new(p.x, p.y, 1.5 * p.z + 0.1))
            .collect();
        let m = modifier.measure(&index, &y);
        // Mid-plane h/2 → 0.75 h + 0.1 everywhere, heights 1.5 h.
        let lift = 0.25 * h + 0.1;
        assert!(m.deflection.iter().all(|&w| (w - lift).abs() < 1e-12));
        assert!((m.support_residual - lift).abs() < 1e-12);
        assert!(m.height.iter().all(|&c| (c - 1.5 * h).abs() < 1e-12));
    }
}
