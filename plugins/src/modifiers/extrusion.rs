//! `extrusion`: between solver steps, a cell whose apical (or basal) face has shrunk below a
//! threshold area, or whose target volume a modifier has driven below a threshold (apoptosis),
//! leaves the layer: it is removed and its neighbours close the gap
//! ([`epivm_core::mesh::extrude_cell`], a T2-like collapse of its apical and basal faces).
//!
//! A pass takes the candidates smallest measure first (ties by stable cell id), and defers a
//! candidate next to a cell extruded earlier in the pass (its neighbourhood changed: measured
//! again after the next step). Each extrusion is an event `extrusion`; a candidate the
//! operation refuses (on the free boundary, or beside a triangle that would be left with two
//! sides) is an event `extrusion_refused` the first step it is refused, not again while it
//! stays refused. The run then restores every remaining cell's volume to its target, so the
//! layer's total volume drops by the extruded cell's target. The summary gives the extruded
//! cells' stable ids (`extruded_cells`), their target volumes (`extruded_volume`, summed) and
//! the refusals by reason.
//!
//! A candidate on the free boundary is refused by default (`free_boundary: "refuse"`); with
//! `free_boundary: "remove"` it leaves the layer and the boundary retracts around the gap
//! ([`epivm_core::mesh::extrude_boundary_cell`]: no vertex moves), an event
//! `extrusion_boundary`, counted in `extruded_cells` and `extruded_volume` like the others.
//!
//! State across steps: the set of candidates refused in the last pass (for reporting a refusal
//! once) and the summary's lists, saved in checkpoints by stable cell id (volume as bits);
//! nothing random.

use std::collections::BTreeSet;

use epivm_core::checkpoint::{load_value, save_value};
use epivm_core::geometry::area;
use epivm_core::mesh::{
    extrude_boundary_cell, extrude_cell, BoundaryExtrusionRefusal, ExtrusionRefusal,
};
use epivm_core::prelude::*;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::vertex_model::properties::TARGET_VOLUME;

/// The parameters of `extrusion`; a threshold of 0 is off, at least one must be on.
#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct ExtrusionParams {
    /// A cell whose apical face area falls below this leaves the layer (apical constriction;
    /// the regular hexagon at Γa = Γb = 1 has 0.60).
    apical_area: f64,
    /// A cell whose basal face area falls below this leaves the layer.
    basal_area: f64,
    /// A cell whose target volume falls below this leaves the layer (apoptosis).
    target_volume: f64,
    /// A candidate on the free boundary: "refuse" or "remove" (it leaves, the boundary retracts).
    #[serde(deserialize_with = "epivm_core::params::named")]
    free_boundary: BoundaryExtrusion,
}

/// What `extrusion` does with a candidate on the free boundary.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
// Variants without doc comments: schemars then lists the names as a plain string enum.
pub enum BoundaryExtrusion {
    // Refused (an event `extrusion_refused`).
    #[default]
    Refuse,
    // Removed; the boundary retracts around the gap.
    Remove,
}

impl Default for ExtrusionParams {
    fn default() -> Self {
        Self {
            apical_area: 0.05,
            basal_area: 0.0,
            target_volume: 0.0,
            free_boundary: BoundaryExtrusion::Refuse,
        }
    }
}

/// Removes cells whose apical/basal area or target volume fell below a threshold.
#[derive(Debug, Clone)]
pub struct CellExtrusion {
    params: ExtrusionParams,
    refused_last: BTreeSet<u32>,
    extruded: Vec<u32>,
    extruded_volume: f64,
    refusals: std::collections::BTreeMap<&'static str, usize>,
}

/// Every refusal reason [`reason`] names (a checkpoint names them).
const REASONS: [&str; 7] = [
    "not_monolayer",
    "no_cell",
    "boundary_cell",
    "triangle_neighbour",
    "malformed",
    "several_boundary_arcs",
    "no_neighbour",
];

fn reason(refusal: &ExtrusionRefusal) -> &'static str {
    match refusal {
        ExtrusionRefusal::NotMonolayer => "not_monolayer",
        ExtrusionRefusal::NoCell => "no_cell",
        ExtrusionRefusal::BoundaryCell => "boundary_cell",
        ExtrusionRefusal::TooFewSides { .. } => "triangle_neighbour",
        ExtrusionRefusal::Malformed(_) => "malformed",
    }
}

fn boundary_reason(refusal: &BoundaryExtrusionRefusal) -> &'static str {
    match refusal {
        BoundaryExtrusionRefusal::NotMonolayer => "not_monolayer",
        BoundaryExtrusionRefusal::NoCell => "no_cell",
        BoundaryExtrusionRefusal::NotOnBoundary => "malformed",
        BoundaryExtrusionRefusal::SeveralArcs { .. } => "several_boundary_arcs",
        BoundaryExtrusionRefusal::NoNeighbour => "no_neighbour",
        BoundaryExtrusionRefusal::Malformed(_) => "malformed",
    }
}

impl CellExtrusion {
    /// A pass's candidates: the smallest measure over threshold (below 1) and the cell.
    fn candidates(&self, context: &PopulationContext) -> Vec<(f64, CellHandle)> {
        let (index, x) = (context.index(), context.positions());
        let properties = context.properties();
        let mut points = Vec::new();
        let mut found = Vec::new();
        for c in 0..index.cell_count() {
            let mut sheet = |kind: FaceKind| {
                index
                    .cell_face_of_kind(c, kind)
                    .map_or(f64::INFINITY, |(f, _)| {
                        index.face_points(f, x, &mut points);
                        area(&points)
                    })
            };
            let handle = index.cell_handles[c];
            let volume = properties.get(TARGET_VOLUME, handle).unwrap_or(1.0);
            let p = &self.params;
            let ratio = [
                (p.apical_area, sheet(FaceKind::Apical)),
                (p.basal_area, sheet(FaceKind::Basal)),
                (p.target_volume, volume),
            ]
            .into_iter()
            .filter(|&(threshold, _)| threshold > 0.0)
            .map(|(threshold, value)| value / threshold)
            .fold(f64::INFINITY, f64::min);
            if ratio < 1.0 {
                found.push((ratio, handle));
            }
        }
        found
    }
}

impl Modifier for CellExtrusion {
    /// Only on monolayers: it removes a cell's apical, basal and lateral faces.
    fn requires(&self) -> &'static [MeshShape] {
        MeshShape::MONOLAYER
    }

    /// `free_boundary: "remove"` takes boundary cells, and their boundary vertices, away.
    fn rearranges_free_boundary(&self) -> Option<&'static str> {
        (self.params.free_boundary == BoundaryExtrusion::Remove).then_some("free_boundary")
    }

    fn update_population(&mut self, context: &mut PopulationContext) -> Result<Changes, Diagnosis> {
        let mut changes = Changes::none();
        let candidates = self.candidates(context);
        if candidates.is_empty() {
            self.refused_last.clear();
            return Ok(changes);
        }
        let population = context.population_mut();
        let id = |h: CellHandle| population.lineage.record(h).map_or(u32::MAX, |r| r.id);
        let mut order: Vec<(f64, u32, CellHandle)> = (candidates.iter())
            .map(|&(ratio, h)| (ratio, id(h), h))
            .collect();
        order.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let mut changed_near: BTreeSet<CellHandle> = BTreeSet::new();
        let mut refused_now = BTreeSet::new();
        for (_, id, cell) in order {
            if changed_near.contains(&cell) {
                continue; // measured again after the next step
            }
            let volume = population
                .properties
                .get(TARGET_VOLUME, cell)
                .unwrap_or(1.0);
            let mesh = &mut population.mesh;
            let result = match extrude_cell(mesh, cell) {
                Err(ExtrusionRefusal::BoundaryCell)
                    if self.params.free_boundary == BoundaryExtrusion::Remove =>
                {
                    extrude_boundary_cell(mesh, cell)
                        .map(|e| ("extrusion_boundary", e.neighbours))
                        .map_err(|r| boundary_reason(&r))
                }
                result => result
                    .map(|e| ("extrusion", e.neighbours))
                    .map_err(|r| reason(&r)),
            };
            match result {
                Ok((event, neighbours)) => {
                    changed_near.extend(neighbours.iter().copied());
                    for &n in &neighbours {
                        let around = &population.mesh.cell(n).expect("live neighbour").faces;
                        for o in around {
                            changed_near.extend(population.mesh.face_cells(o.face));
                        }
                    }
                    self.extruded.push(id);
                    self.extruded_volume += volume;
                    changes.topology = true;
                    changes.positions = true;
                    changes.record(event);
                }
                Err(reason) => {
                    refused_now.insert(id);
                    if !self.refused_last.contains(&id) {
                        *self.refusals.entry(reason).or_default() += 1;
                        changes.record("extrusion_refused");
                    }
                }
            }
        }
        self.refused_last = refused_now;
        Ok(changes)
    }

    fn save_state(&self) -> serde_json::Value {
        save_value(&SavedExtrusion {
            refused_last: self.refused_last.iter().copied().collect(),
            extruded: self.extruded.clone(),
            extruded_volume: self.extruded_volume,
            refusals: (self.refusals.iter())
                .map(|(r, n)| (r.to_string(), *n))
                .collect(),
        })
    }

    fn restore_state(&mut self, saved: serde_json::Value) -> Result<(), String> {
        let saved: SavedExtrusion = load_value(saved)?;
        self.refused_last = saved.refused_last.into_iter().collect();
        self.extruded = saved.extruded;
        self.extruded_volume = saved.extruded_volume;
        self.refusals.clear();
        for (name, count) in saved.refusals {
            let known = REASONS.iter().find(|r| **r == name);
            let name = known.ok_or(format!("unknown refusal reason `{name}`"))?;
            self.refusals.insert(name, count);
        }
        Ok(())
    }

    fn at_end(&mut self, _context: &StepContext, summary: &mut Summary) {
        let observables = &mut summary.observables;
        observables.insert("extruded_cells".into(), self.extruded.clone().into());
        observables.insert("extruded_volume".into(), self.extruded_volume.into());
        for (reason, count) in &self.refusals {
            observables.insert(format!("extrusion_refused_{reason}"), (*count).into());
        }
    }
}

/// What `extrusion` keeps between steps (checkpoints), by stable cell id.
#[derive(Serialize, Deserialize)]
struct SavedExtrusion {
    refused_last: Vec<u32>,
    extruded: Vec<u32>,
    #[serde(with = "epivm_core::checkpoint::exact")]
    extruded_volume: f64,
    refusals: Vec<(String, usize)>,
}

impl FromParams for CellExtrusion {
    type Params = ExtrusionParams;
    fn from_params(p: ExtrusionParams, params: &Params) -> Result<Self, ConfigError> {
        for (name, value) in [
            ("apical_area", p.apical_area),
            ("basal_area", p.basal_area),
            ("target_volume", p.target_volume),
        ] {
            params.require_non_negative(name, value)?;
        }
        if p.apical_area == 0.0 && p.basal_area == 0.0 && p.target_volume == 0.0 {
            return Err(params.error(
                "apical_area",
                "no threshold set: give apical_area, basal_area or target_volume (> 0)",
            ));
        }
        Ok(CellExtrusion {
            params: p,
            refused_last: BTreeSet::new(),
            extruded: Vec::new(),
            extruded_volume: 0.0,
            refusals: Default::default(),
        })
    }
}

epivm_core::register!(Modifier, CellExtrusion, "extrusion", "a cell whose apical/basal area or target volume falls below a threshold leaves the layer (T2-like collapse, neighbours close the gap; on the free boundary optionally removed) between steps; events extrusion, extrusion_boundary and extrusion_refused");

#[cfg(test)]
mod tests {
    use super::*;
    use crate::generators::hex_plate::HexPlate;

    /// `x` with cell `c`'s apical face shrunk about its vertex mean by `factor`.
    fn squeeze(index: &MeshIndex, x: &mut [Vector3<f64>], c: usize, factor: f64) {
        let (f, _) = index.cell_face_of_kind(c, FaceKind::Apical).unwrap();
        let ids = index.face_vertices(f);
        let centre = ids.iter().map(|&v| x[v as usize]).sum::<Vector3<f64>>() / ids.len() as f64;
        for &v in ids {
            x[v as usize] = centre + (x[v as usize] - centre) * factor;
        }
    }

    fn pass(
        modifier: &mut CellExtrusion,
        population: &mut Population,
        index: &MeshIndex,
        x: &[Vector3<f64>],
    ) -> Changes {
        let mut context = PopulationContext::new(1, 0.0, population, index, x, false);
        modifier.update_population(&mut context).unwrap()
    }

    fn build(params: &str) -> Result<Box<dyn Modifier>, ConfigError> {
        let params = Params::new(ron::from_str(params).unwrap(), "modifiers[0].params");
        epivm_core::registry::build::<dyn Modifier>("extrusion", &params, "modifiers[0].name")
    }

    /// An interior cell whose apical face is below the threshold is extruded (event
    /// `extrusion`), a boundary one refused (event `extrusion_refused`, reported once while it
    /// stays refused); a target volume driven below its threshold extrudes too (apoptosis);
    /// nothing below any threshold changes nothing; no threshold at all is an error.
    #[test]
    fn cells_below_a_threshold_leave_the_layer_and_refusals_are_reported_once() {
        let mut population = HexPlate::new(4, 4, 1.0).generate(0).unwrap();
        let index = MeshIndex::build(&population.mesh);
        let mut x = index.gather_positions(&population.mesh);
        let mut extrusion = CellExtrusion::from_params(
            ExtrusionParams::default(),
            &Params::empty("modifiers[0].params"),
        )
        .unwrap();
        assert_eq!(
            pass(&mut extrusion, &mut population, &index, &x),
            Changes::none()
        );
        // Cell 5 is interior (row 1, column 1), cell 0 a corner; area × 0.01 ≈ 0.006 < 0.05.
        squeeze(&index, &mut x, 5, 0.1);
        squeeze(&index, &mut x, 0, 0.1);
        let changes = pass(&mut extrusion, &mut population, &index, &x);
        let mut events = changes.events.clone();
        events.sort();
        assert_eq!(events, ["extrusion", "extrusion_refused"]);
        assert!(changes.topology && changes.positions);
        assert_eq!(population.mesh.cell_count(), 15);
        assert!(population.mesh.cell(index.cell_handles[5]).is_none());
        assert_eq!(extrusion.extruded, [5]);

        let index = MeshIndex::build(&population.mesh);
        let x = index.gather_positions(&population.mesh);
        let changes = pass(&mut extrusion, &mut population, &index, &x);
        assert!(
            changes.events.is_empty() && !changes.topology,
            "{changes:?}"
        );

        // Apoptosis: a target volume below the threshold (cell id 10, interior).
        let mut apoptosis = build("(apical_area: 0.0, target_volume: 0.5)").unwrap();
        let dying = (index.cell_handles.iter().copied())
            .find(|&h| population.lineage.record(h).unwrap().id == 10)
            .unwrap();
        population.properties.set(TARGET_VOLUME, dying, 0.2);
        let mut context = PopulationContext::new(2, 0.0, &mut population, &index, &x, false);
        let changes = apoptosis.update_population(&mut context).unwrap();
        assert_eq!(changes.events, ["extrusion"]);
        assert!(population.mesh.cell(dying).is_none());

        let error = build("(apical_area: 0.0)").err().unwrap();
        assert!(error.to_string().contains("apical_area"), "{error}");
    }

    /// With `free_boundary: "remove"` the constricted corner cell leaves the layer (event
    /// `extrusion_boundary`, counted among the extruded cells); the default refuses it.
    #[test]
    fn a_boundary_cell_below_the_threshold_is_removed_when_asked() {
        let population = HexPlate::new(4, 4, 1.0).generate(0).unwrap();
        let index = MeshIndex::build(&population.mesh);
        let mut x = index.gather_positions(&population.mesh);
        squeeze(&index, &mut x, 0, 0.1);
        for (params, event, cells) in [
            ("(free_boundary: \"remove\")", "extrusion_boundary", 15),
            ("()", "extrusion_refused", 16),
        ] {
            let mut population = population.clone();
            let mut modifier = build(params).unwrap();
            let mut context = PopulationContext::new(1, 0.0, &mut population, &index, &x, false);
            let changes = modifier.update_population(&mut context).unwrap();
            assert_eq!(changes.events, [event], "{params}");
            assert_eq!(population.mesh.cell_count(), cells);
        }
    }
}
