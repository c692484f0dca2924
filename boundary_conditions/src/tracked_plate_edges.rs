//! The plate's edges found once and then followed through topology changes by vertex handle.
//!
//! [`PlateEdges::analyse`] classifies the free boundary geometrically (outward directions, face
//! centres), which holds on the generated plate. After a topology change (a T1 next to the
//! boundary, an extrusion) the run sets its boundary conditions up again, on the reference
//! geometry but the new topology: a boundary cell that gained or lost a vertex has a different
//! vertex mean, and the classification may then put a face on another side ("opposite edges
//! differ in length"). The edges of a plate are a property of the plate, not of its interior
//! topology, so a boundary condition classifies them once and afterwards only maps the same
//! lateral edges (by their vertex handles) to the new dense ids. Lengths (L_x, L_y, s) stay those
//! of the first analysis, i.e. of the initial plate the paper's loads refer to. Boundary
//! vertices created later (a division of a boundary cell) are not edge nodes; a change that
//! removes an edge node or takes it off the free boundary is an error naming it.

use epivm_core::prelude::*;

use crate::plate_edges::{LateralEdge, PlateEdges};

type V3 = Vector3<f64>;

/// A lateral edge by handles: an apical vertex and its basal twin.
type HandleEdge = (VertexHandle, VertexHandle);

/// [`PlateEdges`] of the first set-up, kept by vertex handle (one per boundary condition).
#[derive(Clone, Debug, Default)]
pub struct TrackedPlateEdges {
    first: Option<HandlePlate>,
}

#[derive(Clone, Debug)]
struct HandlePlate {
    nodes: [Vec<HandleEdge>; 4],
    outermost: [Vec<HandleEdge>; 4],
    x_pairs: Vec<(HandleEdge, HandleEdge)>,
    y_pairs: Vec<(HandleEdge, HandleEdge)>,
    length_x: f64,
    length_y: f64,
    edge_length: f64,
}

impl TrackedPlateEdges {
    /// The plate edges on `index`: analysed at `x` the first time, afterwards the same lateral
    /// edges mapped to the current index. Fails when the mesh is not a plate, or when a
    /// topology change removed a lateral edge of the boundary or took it off the free boundary.
    pub fn analyse(&mut self, index: &MeshIndex, x: &[V3]) -> Result<PlateEdges, String> {
        if let Some(first) = &self.first {
            return first.on(index);
        }
        let plate = PlateEdges::analyse(index, x)?;
        self.first = Some(HandlePlate::of(&plate, index));
        Ok(plate)
    }
}

impl HandlePlate {
    fn of(plate: &PlateEdges, index: &MeshIndex) -> Self {
        let h = |e: &LateralEdge| {
            (
                index.vertex_handles[e.apical as usize],
                index.vertex_handles[e.basal as usize],
            )
        };
        let pairs =
            |p: &[(LateralEdge, LateralEdge)]| p.iter().map(|(a, b)| (h(a), h(b))).collect();
        Self {
            nodes: plate.nodes.each_ref().map(|s| s.iter().map(h).collect()),
            outermost: plate
                .outermost
                .each_ref()
                .map(|s| s.iter().map(h).collect()),
            x_pairs: pairs(&plate.x_pairs),
            y_pairs: pairs(&plate.y_pairs),
            length_x: plate.length_x,
            length_y: plate.length_y,
            edge_length: plate.edge_length,
        }
    }

    fn on(&self, index: &MeshIndex) -> Result<PlateEdges, String> {
        let boundary = free_boundary_vertices(index);
        let id = |&(a, b): &HandleEdge| -> Result<LateralEdge, String> {
            match (index.vertex_id(a), index.vertex_id(b)) {
                (Some(apical), Some(basal))
                    if index.vertex_twin[apical] as usize == basal && boundary[apical] =>
                {
                    Ok(LateralEdge {
                        apical: apical as u32,
                        basal: basal as u32,
                    })
                }
                (Some(_), Some(_)) => Err(format!(
                    "a topology change took the lateral edge at vertex {a:?} off the plate's free \
                     boundary"
                )),
                _ => Err(format!(
                    "a topology change removed the lateral edge at vertex {a:?} of the plate's \
                     free boundary"
                )),
            }
        };
        let side = |s: &[HandleEdge]| s.iter().map(id).collect::<Result<Vec<_>, _>>();
        let pairs = |p: &[(HandleEdge, HandleEdge)]| {
            p.iter()
                .map(|(a, b)| Ok((id(a)?, id(b)?)))
                .collect::<Result<Vec<_>, String>>()
        };
        let [n0, n1, n2, n3] = &self.nodes;
        let [o0, o1, o2, o3] = &self.outermost;
        Ok(PlateEdges {
            nodes: [side(n0)?, side(n1)?, side(n2)?, side(n3)?],
            outermost: [side(o0)?, side(o1)?, side(o2)?, side(o3)?],
            x_pairs: pairs(&self.x_pairs)?,
            y_pairs: pairs(&self.y_pairs)?,
            length_x: self.length_x,
            length_y: self.length_y,
            edge_length: self.edge_length,
        })
    }
}

/// Whether each vertex lies on a lateral face of one cell (the free boundary).
fn free_boundary_vertices(index: &MeshIndex) -> Vec<bool> {
    let mut on = vec![false; index.vertex_count()];
    for f in 0..index.face_count() {
        if index.face_kind[f] == FaceKind::Lateral && index.face_cell_count(f) == 1 {
            for &v in index.face_vertices(f) {
                on[v as usize] = true;
            }
        }
    }
    on
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::edge_stress::EdgeStress;
    use crate::tests::support::plate;
    use epivm_core::mesh::{t1_transition, T1Lengths};

    /// Regression: after a T1 next to the free boundary, `edge_stress` set up again (on the
    /// reference geometry and the new topology, as the run does) failed with "opposite edges
    /// differ in length": the geometric classification saw a boundary cell whose vertex set
    /// had changed (on this plate `PlateEdges::analyse` reports exactly that: faces per edge
    /// [6, 5, 12, 12]). The tracked edges give the same loaded pairs, forces and rest lengths.
    #[test]
    fn regression_edge_stress_sets_up_again_after_a_t1_beside_the_boundary() {
        let (mut population, index, x) = plate(6, 6, 0.02, 1);
        let mut load = EdgeStress::new(1.0, 0.5);
        load.prepare(&index, &x).unwrap();
        let by_handle = |index: &MeshIndex, load: &EdgeStress| {
            let h = |e: &LateralEdge| index.vertex_handles[e.apical as usize];
            (load.loads().iter())
                .map(|l| (h(&l.low), h(&l.high), l.force, l.rest))
                .collect::<Vec<_>>()
        };
        let before = by_handle(&index, &load);
        // Every interior edge of a boundary cell with both ends interior gets a T1.
        let mesh = &mut population.mesh;
        let boundary_cell = |c: CellHandle| {
            (mesh.cell(c).unwrap().faces.iter()).any(|o| mesh.face_cells(o.face).len() == 1)
        };
        let edges: Vec<(VertexHandle, VertexHandle)> = (0..index.face_count())
            .filter(|&f| index.face_kind[f] == FaceKind::Lateral && index.face_cell_count(f) == 2)
            .map(|f| {
                let apical: Vec<u32> = (index.face_vertices(f).iter().copied())
                    .filter(|&v| index.vertex_side[v as usize] == Side::Apical)
                    .collect();
                let h = |k: usize| index.vertex_handles[apical[k] as usize];
                (h(0), h(1))
            })
            .filter(|&(p, q)| {
                let cells = mesh.vertex_cells(p);
                cells.len() == 3
                    && mesh.vertex_cells(q).len() == 3
                    && cells.iter().any(|&c| boundary_cell(c))
            })
            .collect();
        let s = (x[0] - x[1]).norm().min(0.3);
        let swapped = edges
            .into_iter()
            .filter(|&(p, q)| t1_transition(mesh, p, q, T1Lengths::both(s)).is_ok())
            .count();
        assert!(swapped > 0);
        let rebuilt = MeshIndex::build(&population.mesh);
        // The reference geometry: every vertex where it was generated.
        let reference: Vec<V3> = (rebuilt.vertex_handles.iter())
            .map(|&v| x[index.vertex_id(v).unwrap()])
            .collect();
        load.prepare(&rebuilt, &reference).unwrap();
        assert_eq!(by_handle(&rebuilt, &load), before, "{swapped} T1s");
    }
}
