//! The cell population: the mesh plus named per-cell properties (tensions, target volume, flags).
//!
//! Core knows no physics: a property is a named `f64` per cell; models decide what the names mean
//! (the 3D vertex model uses `gamma_apical`, `gamma_basal`, `gamma_lateral`, `target_volume`).

use std::collections::BTreeMap;

use slotmap::SecondaryMap;

use crate::lineage::Lineage;
use crate::mesh::{CellHandle, Mesh, MeshIndex};

/// Named per-cell scalar columns keyed by cell handle (they survive topology changes).
#[derive(Clone, Debug, Default)]
pub struct CellProperties {
    columns: BTreeMap<String, SecondaryMap<CellHandle, f64>>,
}

impl CellProperties {
    pub fn set(&mut self, name: &str, cell: CellHandle, value: f64) {
        self.columns
            .entry(name.to_owned())
            .or_default()
            .insert(cell, value);
    }
    pub fn get(&self, name: &str, cell: CellHandle) -> Option<f64> {
        self.columns.get(name)?.get(cell).copied()
    }
    pub fn names(&self) -> impl Iterator<Item = &str> {
        self.columns.keys().map(String::as_str)
    }
    pub fn contains(&self, name: &str) -> bool {
        self.columns.contains_key(name)
    }
}

/// What a population offers to forces, modifiers and writers.
pub trait CellPopulation {
    fn mesh(&self) -> &Mesh;
    fn mesh_mut(&mut self) -> &mut Mesh;
    fn properties(&self) -> &CellProperties;
    fn properties_mut(&mut self) -> &mut CellProperties;

    fn cell_count(&self) -> usize {
        self.mesh().cell_count()
    }

    /// A property as a dense column in index order; cells without a value get `default`.
    fn property_column(&self, name: &str, index: &MeshIndex, default: f64) -> Vec<f64> {
        index
            .cell_handles
            .iter()
            .map(|&c| self.properties().get(name, c).unwrap_or(default))
            .collect()
    }

    /// Sets the same value of a property on every cell.
    fn set_property_everywhere(&mut self, name: &str, value: f64) {
        let cells: Vec<CellHandle> = self.mesh().cells().map(|(c, _)| c).collect();
        for c in cells {
            self.properties_mut().set(name, c, value);
        }
    }
}

/// A monolayer of polyhedral cells.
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
}

impl CellPopulation for Population {
    fn mesh(&self) -> &Mesh {
        &self.mesh
    }
    fn mesh_mut(&mut self) -> &mut Mesh {
        &mut self.mesh
    }
    fn properties(&self) -> &CellProperties {
        &self.properties
    }
    fn properties_mut(&mut self) -> &mut CellProperties {
        &mut self.properties
    }
}
