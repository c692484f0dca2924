//! The four edges of a rectangular hexagonal plate (`hex_plate`), found from the mesh alone.
//!
//! The free boundary is the set of lateral faces with one cell. Its in-plane outward direction
//! (face centre minus cell vertex mean, z dropped) is ±x for the faces of the x-edges (the
//! vertical sides of the pointy hexagons) and at ±60° from x for the zigzag faces, so a face
//! belongs to an x-edge when |n̂_x| ≥ cos 30° (the angle half-way between). The zigzag faces of
//! the y-edges are the remaining faces pointing to ±y whose centre lies within 0.75 s of the
//! lowest (highest) such centre; the zigzag faces of the x-edges lie 1.5 s further in.
//!
//! Nodes are lateral edges (apical vertex and its basal twin), located by their centres:
//! * edge nodes of an x-edge: both lateral edges of every x-edge face (2 per cell row); of a
//!   y-edge: every lateral edge of its zigzag faces (2nx + 1), corners included;
//! * outermost nodes: on an x-edge those of the faces whose two lateral edges belong to one cell
//!   only (the protruding column); on a y-edge the one-cell tips between two of its faces;
//! * pairs: x-edge nodes pair by rank along y (faces sorted by y, then within a face), y-edge
//!   nodes by column (sorted by x, aligned with the offset of least mismatch; for even ny the two
//!   end columns have no partner). Partners must face each other to within s/2.
//!
//! Classification is topological or uses margins of ≥ 0.43 s, so it holds for noise well below
//! the generator's limit. The plate extents follow the paper: L_x = √3 nx s is the x-extent of a
//! y-edge's nodes (mean of both), s = L_x / (√3 nx) with nx = faces per y-edge / 2, and
//! L_y = 3/2 ny s with ny = faces per x-edge.

use std::collections::BTreeSet;

use epivm_core::geometry::cell_vertex_mean;
use epivm_core::prelude::*;

type V3 = Vector3<f64>;

/// A lateral edge: an apical vertex and its basal twin.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub struct LateralEdge {
    pub apical: u32,
    pub basal: u32,
}

impl LateralEdge {
    /// The centre ½(a + b).
    pub fn centre(&self, x: &[V3]) -> V3 {
        (x[self.apical as usize] + x[self.basal as usize]) * 0.5
    }

    /// Gradient entries of w·centre.
    pub fn gradient(&self, w: V3) -> [(u32, V3); 2] {
        [(self.apical, w * 0.5), (self.basal, w * 0.5)]
    }
}

/// The sides of the plate, in the order of [`PlateEdges::nodes`].
pub const X_MIN: usize = 0;
pub const X_MAX: usize = 1;
pub const Y_MIN: usize = 2;
pub const Y_MAX: usize = 3;

/// Outward normals of the four sides.
pub fn side_normal(side: usize) -> V3 {
    [-V3::x(), V3::x(), -V3::y(), V3::y()][side]
}

/// The edges of a plate at its initial geometry.
#[derive(Clone, Debug)]
pub struct PlateEdges {
    /// Edge nodes of each side, ordered along it (x-edges by y, y-edges by x).
    pub nodes: [Vec<LateralEdge>; 4],
    /// Outermost nodes of each side, ordered along it.
    pub outermost: [Vec<LateralEdge>; 4],
    /// Opposing (x-min, x-max) and (y-min, y-max) partners.
    pub x_pairs: Vec<(LateralEdge, LateralEdge)>,
    pub y_pairs: Vec<(LateralEdge, LateralEdge)>,
    pub length_x: f64,
    pub length_y: f64,
    /// The edge length s implied by L_x.
    pub edge_length: f64,
}

struct BoundaryFace {
    edges: [LateralEdge; 2],
    centre: V3,
    outward: V3,
}

/// Every lateral edge of the mesh (each apical vertex with a basal twin), by apical id.
pub fn lateral_edges(index: &MeshIndex) -> Vec<LateralEdge> {
    (0..index.vertex_count() as u32)
        .filter(|&v| index.vertex_side[v as usize] == Side::Apical)
        .filter(|&v| index.vertex_twin[v as usize] != NO_TWIN)
        .map(|v| LateralEdge {
            apical: v,
            basal: index.vertex_twin[v as usize],
        })
        .collect()
}

/// The point the plate is centred on: the middle of the vertices' x–y bounding box (the
/// generator's origin) at their mean height (the mid-plane z = h/2).
pub fn plate_centre(x: &[V3]) -> V3 {
    let (mut lo, mut hi) = (V3::repeat(f64::INFINITY), V3::repeat(f64::NEG_INFINITY));
    for p in x {
        lo = lo.inf(p);
        hi = hi.sup(p);
    }
    let z = x.iter().map(|p| p.z).sum::<f64>() / x.len().max(1) as f64;
    V3::new(0.5 * (lo.x + hi.x), 0.5 * (lo.y + hi.y), z)
}

fn boundary_faces(index: &MeshIndex, x: &[V3]) -> Result<Vec<BoundaryFace>, String> {
    let mut faces = Vec::new();
    for f in 0..index.face_count() {
        if index.face_kind[f] != FaceKind::Lateral || index.face_cell_count(f) != 1 {
            continue;
        }
        let vertices = index.face_vertices(f);
        let apical: Vec<u32> = vertices
            .iter()
            .copied()
            .filter(|&v| index.vertex_side[v as usize] == Side::Apical)
            .collect();
        if apical.len() != 2
            || apical
                .iter()
                .any(|&v| index.vertex_twin[v as usize] == NO_TWIN)
        {
            return Err(format!(
                "boundary face {f} is not a quad between two lateral edges"
            ));
        }
        let edge = |v: u32| LateralEdge {
            apical: v,
            basal: index.vertex_twin[v as usize],
        };
        let centre = vertices.iter().map(|&v| x[v as usize]).sum::<V3>() / vertices.len() as f64;
        let mut outward = centre - cell_vertex_mean(index, x, index.face_cells[f][0] as usize);
        outward.z = 0.0;
        faces.push(BoundaryFace {
            edges: [edge(apical[0]), edge(apical[1])],
            centre,
            outward: outward.normalize(),
        });
    }
    if faces.is_empty() {
        return Err("the mesh has no free boundary (not a plate)".into());
    }
    Ok(faces)
}

/// Pairs two node lists sorted along axis `k`, shifting one by −1, 0 or +1 (least mismatch).
fn align(
    a: &[LateralEdge],
    b: &[LateralEdge],
    x: &[V3],
    k: usize,
) -> Vec<(LateralEdge, LateralEdge)> {
    let pairs = |d: isize| -> Vec<(LateralEdge, LateralEdge)> {
        (0..a.len())
            .filter_map(|i| Some((a[i], *b.get(usize::try_from(i as isize + d).ok()?)?)))
            .collect()
    };
    let mismatch = |p: &[(LateralEdge, LateralEdge)]| {
        p.iter()
            .map(|(u, v)| (u.centre(x)[k] - v.centre(x)[k]).powi(2))
            .sum::<f64>()
            / p.len().max(1) as f64
    };
    [0, -1, 1]
        .into_iter()
        .map(pairs)
        .filter(|p| !p.is_empty())
        .min_by(|p, q| mismatch(p).total_cmp(&mismatch(q)))
        .unwrap_or_default()
}

impl PlateEdges {
    /// Finds the plate edges at the geometry `x`; the error says why the mesh is not a plate.
    pub fn analyse(index: &MeshIndex, x: &[V3]) -> Result<Self, String> {
        let faces = boundary_faces(index, x)?;
        let mut cells_of = vec![0usize; index.vertex_count()];
        for c in 0..index.cell_count() {
            for &v in index.cell_vertices(c) {
                cells_of[v as usize] += 1;
            }
        }
        let rough_s = faces
            .iter()
            .map(|f| (f.edges[0].centre(x) - f.edges[1].centre(x)).norm())
            .sum::<f64>()
            / faces.len() as f64;
        let is_x = |f: &BoundaryFace| f.outward.x.abs() >= 30f64.to_radians().cos();
        let mut sides: [Vec<&BoundaryFace>; 4] = Default::default();
        for f in faces.iter().filter(|f| is_x(f)) {
            sides[if f.outward.x < 0.0 { X_MIN } else { X_MAX }].push(f);
        }
        for (side, sign) in [(Y_MIN, -1.0), (Y_MAX, 1.0)] {
            let candidates: Vec<&BoundaryFace> = faces
                .iter()
                .filter(|f| !is_x(f) && f.outward.y * sign > 0.0)
                .collect();
            let extreme = candidates
                .iter()
                .map(|f| f.centre.y * sign)
                .fold(f64::MIN, f64::max);
            sides[side] = candidates
                .into_iter()
                .filter(|f| f.centre.y * sign > extreme - 0.75 * rough_s)
                .collect();
        }
        for (i, side) in sides.iter_mut().enumerate() {
            let k = if i < Y_MIN { 1 } else { 0 };
            side.sort_by(|a, b| a.centre[k].total_cmp(&b.centre[k]));
        }
        let mut nodes: [Vec<LateralEdge>; 4] = Default::default();
        let mut outermost: [Vec<LateralEdge>; 4] = Default::default();
        for side in [X_MIN, X_MAX] {
            for f in &sides[side] {
                let mut pair = f.edges;
                pair.sort_by(|a, b| a.centre(x).y.total_cmp(&b.centre(x).y));
                nodes[side].extend(pair);
                if pair.iter().all(|e| cells_of[e.apical as usize] == 1) {
                    outermost[side].extend(pair);
                }
            }
        }
        for side in [Y_MIN, Y_MAX] {
            let all: BTreeSet<LateralEdge> = sides[side].iter().flat_map(|f| f.edges).collect();
            nodes[side] = all.into_iter().collect();
            nodes[side].sort_by(|a, b| a.centre(x).x.total_cmp(&b.centre(x).x));
            outermost[side] = nodes[side]
                .iter()
                .copied()
                .filter(|e| cells_of[e.apical as usize] == 1)
                .filter(|e| sides[side].iter().filter(|f| f.edges.contains(e)).count() == 2)
                .collect();
        }
        if let Some(side) = (0..4).find(|&s| sides[s].is_empty()) {
            let name = ["x-min", "x-max", "y-min", "y-max"][side];
            return Err(format!("found no boundary faces on the {name} edge"));
        }
        if sides[X_MIN].len() != sides[X_MAX].len() || sides[Y_MIN].len() != sides[Y_MAX].len() {
            let counts = sides.each_ref().map(|s| s.len());
            return Err(format!(
                "opposite edges differ in length (faces per edge {counts:?})"
            ));
        }
        let x_pairs: Vec<_> = nodes[X_MIN]
            .iter()
            .copied()
            .zip(nodes[X_MAX].iter().copied())
            .collect();
        let y_pairs = align(&nodes[Y_MIN], &nodes[Y_MAX], x, 0);
        let extent = |side: usize| {
            let first = nodes[side].first().expect("checked non-empty").centre(x).x;
            nodes[side].last().expect("checked non-empty").centre(x).x - first
        };
        let length_x = 0.5 * (extent(Y_MIN) + extent(Y_MAX));
        let nx = sides[Y_MIN].len() as f64 / 2.0;
        let edge_length = length_x / (3f64.sqrt() * nx);
        let length_y = 1.5 * sides[X_MIN].len() as f64 * edge_length;
        for (pairs, k) in [(&x_pairs, 1), (&y_pairs, 0)] {
            if let Some((a, b)) = pairs
                .iter()
                .find(|(a, b)| (a.centre(x)[k] - b.centre(x)[k]).abs() > 0.5 * edge_length)
            {
                return Err(format!(
                    "edge nodes {} and {} do not face each other across the plate",
                    a.apical, b.apical
                ));
            }
        }
        Ok(Self {
            nodes,
            outermost,
            x_pairs,
            y_pairs,
            length_x,
            length_y,
            edge_length,
        })
    }
}

/// The sides named by a `sides` parameter: "x" (the two x-edges), "y" or "all".
pub fn parse_sides(params: &Params, value: &str) -> Result<Vec<usize>, ConfigError> {
    match value {
        "x" => Ok(vec![X_MIN, X_MAX]),
        "y" => Ok(vec![Y_MIN, Y_MAX]),
        "all" => Ok(vec![X_MIN, X_MAX, Y_MIN, Y_MAX]),
        other => Err(params.error("sides", format!("`{other}`: use \"x\", \"y\" or \"all\""))),
    }
}

/// A plate analysis failure as a configuration error of the boundary condition `name`.
pub fn plate_error(name: &str, message: String) -> ConfigError {
    ConfigError::new(format!("boundary_conditions.{name}"), message)
}
