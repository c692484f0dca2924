//! Stable cell identity: an id for every cell that survives topology changes, and where a cell
//! came from (its parent's id and its generation).
//!
//! Ids come from a counter kept in the population: the cells of a generated population get
//! 0, 1, 2, … in mesh order (the dense index order of a fresh mesh, so an unchanged run writes
//! the same `cell_id`s as the dense index), and every cell added later gets the next unused
//! id, never reused after the cell is removed. Writers write them as `cell_id`, `parent_id` and
//! `generation`.

use slotmap::SecondaryMap;

use crate::checkpoint::slots::{restore_secondary, save_secondary};
use crate::mesh::{CellHandle, Mesh};

/// Where a cell stands in the lineage.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct CellRecord {
    /// The cell's stable id.
    pub id: u32,
    /// The id of the cell it was created from (`None` for original cells).
    pub parent: Option<u32>,
    /// 0 for original cells, the parent's generation + 1 for cells created from one.
    pub generation: u32,
}

/// Stable ids of the cells of one population.
#[derive(Clone, Debug, Default)]
pub struct Lineage {
    next_id: u32,
    records: SecondaryMap<CellHandle, CellRecord>,
}

impl Lineage {
    /// Ids 0, 1, … for the cells of `mesh`, in mesh order, all original (generation 0).
    pub fn original(mesh: &Mesh) -> Self {
        let mut lineage = Self::default();
        lineage.register_missing(mesh);
        lineage
    }

    /// Gives `cell` the next id; `parent` is the cell it was created from (division, a split),
    /// if any. Returns the new record. A cell that already has an id keeps it.
    pub fn register(&mut self, cell: CellHandle, parent: Option<CellHandle>) -> CellRecord {
        if let Some(record) = self.records.get(cell) {
            return *record;
        }
        let parent = parent.and_then(|p| self.records.get(p).copied());
        let record = CellRecord {
            id: self.next_id,
            parent: parent.map(|p| p.id),
            generation: parent.map_or(0, |p| p.generation + 1),
        };
        self.next_id += 1;
        self.records.insert(cell, record);
        record
    }

    /// Gives every cell of `mesh` without an id the next one (as an original cell, in mesh
    /// order) and forgets removed cells; the run calls it after every topology change.
    pub fn register_missing(&mut self, mesh: &Mesh) {
        self.records.retain(|cell, _| mesh.cell(cell).is_some());
        for (cell, _) in mesh.cells() {
            if !self.records.contains_key(cell) {
                self.register(cell, None);
            }
        }
    }

    /// The record of `cell`, if it has one.
    pub fn record(&self, cell: CellHandle) -> Option<&CellRecord> {
        self.records.get(cell)
    }

    /// How many ids were handed out (the next cell gets this one).
    pub fn issued(&self) -> u32 {
        self.next_id
    }
}

/// A lineage as saved in a checkpoint: the id counter and each cell's (key, id, parent,
/// generation).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SavedLineage {
    next_id: u32,
    records: Vec<(u64, SavedRecord)>,
}

/// A cell's (id, parent id, generation).
type SavedRecord = (u32, Option<u32>, u32);

impl Lineage {
    /// The saved form (checkpoints).
    pub fn save(&self) -> SavedLineage {
        SavedLineage {
            next_id: self.next_id,
            records: save_secondary(&self.records, |r| (r.id, r.parent, r.generation)),
        }
    }

    /// The lineage `saved` describes.
    pub fn restore(saved: SavedLineage) -> Self {
        let record = |(id, parent, generation)| CellRecord {
            id,
            parent,
            generation,
        };
        Self {
            next_id: saved.next_id,
            records: restore_secondary(saved.records, record),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::{FaceKind, OrientedFace};
    use nalgebra::Vector3;

    fn cell(mesh: &mut Mesh) -> CellHandle {
        let v = mesh.add_vertex(Vector3::zeros(), crate::mesh::Side::Apical);
        let f = mesh.add_face(FaceKind::Apical, vec![v]);
        mesh.add_cell(vec![OrientedFace {
            face: f,
            reversed: false,
        }])
    }

    #[test]
    fn ids_survive_removals_are_never_reused_and_children_know_their_parent() {
        let mut mesh = Mesh::new();
        let cells: Vec<CellHandle> = (0..3).map(|_| cell(&mut mesh)).collect();
        let mut lineage = Lineage::original(&mesh);
        let ids: Vec<u32> = cells
            .iter()
            .map(|&c| lineage.record(c).unwrap().id)
            .collect();
        assert_eq!(ids, [0, 1, 2]);
        mesh.remove_cell(cells[0]);
        let child = cell(&mut mesh); // may reuse the removed cell's slot, never its id
        let record = lineage.register(child, Some(cells[1]));
        assert_eq!(
            record,
            CellRecord {
                id: 3,
                parent: Some(1),
                generation: 1
            }
        );
        lineage.register_missing(&mesh);
        assert!(lineage.record(cells[0]).is_none());
        assert_eq!(lineage.record(cells[2]).unwrap().id, 2);
        assert_eq!(lineage.register(child, None).id, 3, "registered once");
        let stray = cell(&mut mesh);
        lineage.register_missing(&mesh);
        assert_eq!(lineage.record(stray).unwrap().parent, None);
        assert_eq!(lineage.issued(), 5);
    }
}
