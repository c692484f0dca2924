//! The cell population: the mesh plus named per-cell properties (tensions, target volume, flags).
//!
//! Core knows no physics: a property is a named `f64` per cell; models decide what the names mean
//! (the 3D vertex model uses `gamma_apical`, `gamma_basal`, `gamma_lateral`, `target_volume`).

use std::collections::BTreeMap;

use slotmap::SecondaryMap;

use crate::checkpoint::slots::{restore_secondary, save_secondary};
use crate::lineage::Lineage;
use crate::mesh::{CellHandle, Mesh, MeshIndex};

/// Named per-cell scalar columns keyed by cell handle (they survive topology changes).
#[derive(Clone, Debug, Default)]
pub struct CellProperties {
    columns: BTreeMap<String, SecondaryMap<CellHandle, f64>>,
}

impl CellProperties {
    /// Sets property `name` of `cell` (creating the column if new).
    pub fn set(&mut self, name: &str, cell: CellHandle, value: f64) {
        self.columns
            .entry(name.to_owned())
            .or_default()
            .insert(cell, value);
    }
    /// Property `name` of `cell`, if set.
    pub fn get(&self, name: &str, cell: CellHandle) -> Option<f64> {
        self.columns.get(name)?.get(cell).copied()
    }
    /// The property names, sorted.
    pub fn names(&self) -> impl Iterator<Item = &str> {
        self.columns.keys().map(String::as_str)
    }
    /// Whether any cell has property `name`.
    pub fn contains(&self, name: &str) -> bool {
        self.columns.contains_key(name)
    }

    /// The saved form (checkpoints): name → (cell key, value bits), in slot order.
    pub fn save(&self) -> BTreeMap<String, Vec<(u64, u64)>> {
        let column = |c: &SecondaryMap<CellHandle, f64>| save_secondary(c, |x| x.to_bits());
        (self.columns.iter())
            .map(|(name, c)| (name.clone(), column(c)))
            .collect()
    }

    /// The properties `saved` describes.
    pub fn restore(saved: BTreeMap<String, Vec<(u64, u64)>>) -> Self {
        let columns = saved.into_iter();
        Self {
            columns: columns
                .map(|(name, c)| (name, restore_secondary(c, f64::from_bits)))
                .collect(),
        }
    }
}

/// The cells of a run: their mesh and named per-cell properties.
#[derive(Clone, Debug, Default)]
pub struct Population {
    /// The cells, faces and vertices.
    pub mesh: Mesh,
    /// Named per-cell properties.
    pub properties: CellProperties,
    /// Stable cell ids, parents and generations (writers' `cell_id`, `parent_id`, `generation`).
    pub lineage: Lineage,
}

impl Population {
    /// A population of the cells of `mesh`, ids 0, 1, … in mesh order, no properties yet.
    pub fn new(mesh: Mesh) -> Self {
        Self {
            lineage: Lineage::original(&mesh),
            mesh,
            properties: CellProperties::default(),
        }
    }

    /// Number of cells.
    pub fn cell_count(&self) -> usize {
        self.mesh.cell_count()
    }

    /// A property as a dense column in index order; cells without a value get `default`.
    pub fn property_column(&self, name: &str, index: &MeshIndex, default: f64) -> Vec<f64> {
        index
            .cell_handles
            .iter()
            .map(|&c| self.properties.get(name, c).unwrap_or(default))
            .collect()
    }
}
