//! `collapse_detector`: detects collapsing membranes (paper, Fig. 5(c): at large Γ and size the
//! inner, apical membrane of a shell collapses at the defects) and edges shrinking towards a
//! topological transition the model does not perform.
//!
//! A cell is flagged when its apical or basal face area falls below `area_fraction` of its initial
//! value (`membrane_collapse`), or one of its edges below `edge_fraction` of the initial mean apical/basal
//! edge length (`short_edge`); each kind is recorded once per cell. Events go to `summary.json`'s `events` by kind, one each (its first step, the flagged cells);
//! the smallest apical and basal A/A0 over cells and steps go to `min_apical_area_fraction`,
//! `min_basal_area_fraction`; the flag `collapsed` goes to VTK cell data; `action: "stop"` ends the run with a diagnosis.
//!
//! Cells are followed by their stable id (`cell_id`, [`epivm_core::lineage`]), never by dense
//! index, so the data stays with its cell through topology changes (T1, division, extrusion
//! renumber the index): a cell's reference areas are those it had when the detector first saw
//! it (the first step for the original cells, its first step for a cell created later), the
//! flagged cells in `summary.json` are stable ids, and a removed cell's data is dropped. The
//! edge scale is measured once, at the first step.

use std::collections::BTreeMap;

use epivm_core::checkpoint::{load_value, save_value};
use epivm_core::geometry::area;
use epivm_core::prelude::*;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// Written as a string in scenes (`"continue"`), read by `epivm_core::params::named`: RON's untyped
/// values lose bare enum names.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize, JsonSchema)]
// The names in scenes, in the schema and in `Serialize` (the shown default).
#[serde(rename_all = "lowercase")]
pub enum CollapseAction {
    Continue,
    Stop,
}

/// The parameters of `collapse_detector`.
#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct CollapseParams {
    /// Collapse when an apical/basal face falls below this fraction of its initial area.
    area_fraction: f64,
    /// Short edge when an edge falls below this fraction of the initial mean apical/basal edge.
    edge_fraction: f64,
    /// What a detected event does to the run.
    #[serde(deserialize_with = "epivm_core::params::named")]
    action: CollapseAction,
}

impl Default for CollapseParams {
    fn default() -> Self {
        Self {
            area_fraction: 0.05,
            edge_fraction: 0.05,
            action: CollapseAction::Continue,
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
struct Event {
    name: &'static str,
    step: usize,
    /// Stable ids of the flagged cells.
    cells: Vec<usize>,
}

/// Event bits of `CollapseDetector::flagged`.
const MEMBRANE: u8 = 1;
const SHORT_EDGE: u8 = 2;

/// Watches apical/basal areas and edge lengths.
pub struct CollapseDetector {
    params: CollapseParams,
    /// Reference apical and basal areas by stable cell id.
    initial_areas: BTreeMap<u32, [f64; 2]>,
    /// The edge scale, set at the first step (`None` before).
    min_edge: Option<f64>,
    /// The topology version the last step was seen on (new cells are looked for after a change).
    topology_version: Option<u64>,
    /// Per stable cell id, a bit per event kind already recorded for it (each kind is recorded
    /// once per cell, independently of the others).
    flagged: BTreeMap<u32, u8>,
    events: Vec<Event>,
    /// Smallest A/A0 over cells and steps so far, apical and basal (how close a shell came).
    min_fractions: [f64; 2],
}

fn sheet_areas(
    index: &MeshIndex,
    x: &[Vector3<f64>],
    c: usize,
    points: &mut Vec<Vector3<f64>>,
) -> [f64; 2] {
    [FaceKind::Apical, FaceKind::Basal].map(|kind| match index.cell_face_of_kind(c, kind) {
        Some((f, _)) => {
            index.face_points(f, x, points);
            area(points)
        }
        None => f64::INFINITY,
    })
}

fn shortest_edge(index: &MeshIndex, x: &[Vector3<f64>], c: usize) -> f64 {
    index
        .cell_faces(c)
        .flat_map(|(f, _)| {
            let v = index.face_vertices(f);
            (0..v.len()).map(move |i| (v[i], v[(i + 1) % v.len()]))
        })
        .map(|(a, b)| (x[a as usize] - x[b as usize]).norm())
        .fold(f64::INFINITY, f64::min)
}

impl CollapseDetector {
    /// A detector with nothing seen yet (set up at the first step).
    fn new(params: CollapseParams) -> Self {
        Self {
            params,
            initial_areas: BTreeMap::new(),
            min_edge: None,
            topology_version: None,
            flagged: BTreeMap::new(),
            events: Vec::new(),
            min_fractions: [f64::INFINITY; 2],
        }
    }

    /// The edge scale from the in-sheet edges at the first step.
    fn edge_scale(&self, index: &MeshIndex, x: &[Vector3<f64>]) -> f64 {
        // The in-sheet (apical and basal) edges set the scale; lateral edges are the cell
        // height, several times longer for tall cells.
        let (mut total, mut count) = (0.0, 0usize);
        for f in (0..index.face_count()).filter(|&f| index.face_kind[f] != FaceKind::Lateral) {
            let v = index.face_vertices(f);
            for i in 0..v.len() {
                total += (x[v[i] as usize] - x[v[(i + 1) % v.len()] as usize]).norm();
                count += 1;
            }
        }
        self.params.edge_fraction * total / count.max(1) as f64
    }

    /// After a topology change (or at the first step): reference areas for cells not seen
    /// before, data of removed cells dropped.
    fn follow_topology(&mut self, context: &StepContext, ids: &[u32]) {
        let (index, x) = (context.index, context.positions);
        if self.topology_version == Some(index.topology_version) {
            return;
        }
        self.topology_version = Some(index.topology_version);
        let mut points = Vec::new();
        let live: std::collections::BTreeSet<u32> = ids.iter().copied().collect();
        self.initial_areas.retain(|id, _| live.contains(id));
        self.flagged.retain(|id, _| live.contains(id));
        for (c, &id) in ids.iter().enumerate() {
            (self.initial_areas)
                .entry(id)
                .or_insert_with(|| sheet_areas(index, x, c, &mut points));
        }
    }

    fn record(&mut self, name: &'static str, bit: u8, step: usize, cells: Vec<u32>) {
        let mut new = Vec::new();
        for c in cells {
            let flags = self.flagged.entry(c).or_default();
            if *flags & bit == 0 {
                *flags |= bit;
                new.push(c as usize);
            }
        }
        if new.is_empty() {
            return;
        }
        match self.events.iter_mut().find(|e| e.name == name) {
            Some(e) => e.cells.extend(new),
            None => self.events.push(Event {
                name,
                step,
                cells: new,
            }),
        }
    }
}

/// The stable id of every cell of the index (the dense index where a cell has no record).
fn stable_ids(context: &StepContext) -> Vec<u32> {
    let lineage = &context.population.lineage;
    (context.index.cell_handles.iter().enumerate())
        .map(|(c, &h)| lineage.record(h).map_or(c as u32, |r| r.id))
        .collect()
}

impl Modifier for CollapseDetector {
    /// Only on monolayer meshes: it watches apical and basal faces and lateral edges.
    fn requires(&self) -> &'static [MeshShape] {
        MeshShape::MONOLAYER
    }

    fn after_step(&mut self, context: &StepContext) -> Result<(), Diagnosis> {
        let (index, x) = (context.index, context.positions);
        let ids = stable_ids(context);
        let min_edge = match self.min_edge {
            Some(scale) => scale,
            None => *self.min_edge.insert(self.edge_scale(index, x)),
        };
        self.follow_topology(context, &ids);
        let mut points = Vec::new();
        let mut smallest = self.min_fractions;
        let collapsed: Vec<u32> = (0..index.cell_count())
            .filter(|&c| {
                let now = sheet_areas(index, x, c, &mut points);
                let then = self.initial_areas[&ids[c]];
                for k in 0..2 {
                    if then[k].is_finite() && then[k] > 0.0 {
                        smallest[k] = smallest[k].min(now[k] / then[k]);
                    }
                }
                (0..2).any(|k| now[k] < self.params.area_fraction * then[k])
            })
            .map(|c| ids[c])
            .collect();
        self.min_fractions = smallest;
        let short: Vec<u32> = (0..index.cell_count())
            .filter(|&c| shortest_edge(index, x, c) < min_edge)
            .map(|c| ids[c])
            .collect();
        let before = self.events.len();
        self.record("membrane_collapse", MEMBRANE, context.step, collapsed);
        self.record("short_edge", SHORT_EDGE, context.step, short);
        if self.params.action == CollapseAction::Stop && self.events.len() > before {
            let e = self.events.last().expect("just pushed");
            return Err(Diagnosis::Stopped {
                by: "collapse_detector".into(),
                reason: format!(
                    "{} in {} cell(s), first cell {}",
                    e.name,
                    e.cells.len(),
                    e.cells[0]
                ),
                step: context.step,
            });
        }
        Ok(())
    }

    fn save_state(&self) -> serde_json::Value {
        save_value(&SavedCollapse {
            initial_areas: (self.initial_areas.iter())
                .map(|(&id, a)| (id, a.map(f64::to_bits)))
                .collect(),
            min_edge: self.min_edge,
            flagged: self.flagged.iter().map(|(&id, &f)| (id, f)).collect(),
            events: (self.events.iter())
                .map(|e| (e.name.to_owned(), e.step, e.cells.clone()))
                .collect(),
            min_fractions: self.min_fractions.map(f64::to_bits),
        })
    }

    /// The topology version is not saved (a resumed mesh has a new one): the first step after
    /// a resume follows the topology again. Where the uninterrupted run follows it too (the
    /// topology changed since its last step) both do the same; otherwise every live cell
    /// already has its data and nothing changes.
    fn restore_state(&mut self, saved: serde_json::Value) -> Result<(), String> {
        let s: SavedCollapse = load_value(saved)?;
        self.initial_areas = (s.initial_areas.into_iter())
            .map(|(id, a)| (id, a.map(f64::from_bits)))
            .collect();
        self.min_edge = s.min_edge;
        self.topology_version = None;
        self.flagged = s.flagged.into_iter().collect();
        self.min_fractions = s.min_fractions.map(f64::from_bits);
        self.events.clear();
        for (name, step, cells) in s.events {
            let name = ["membrane_collapse", "short_edge"]
                .into_iter()
                .find(|n| *n == name)
                .ok_or(format!("unknown event `{name}`"))?;
            self.events.push(Event { name, step, cells });
        }
        Ok(())
    }

    fn cell_data(&self, context: &StepContext) -> CellData {
        let flags = stable_ids(context)
            .iter()
            .map(|id| {
                if self.flagged.get(id).is_some_and(|&f| f != 0) {
                    1.0
                } else {
                    0.0
                }
            })
            .collect();
        vec![("collapsed".into(), CellValues::Scalar(flags))]
    }

    fn at_end(&mut self, _context: &StepContext, summary: &mut Summary) {
        for e in &self.events {
            let record = epivm_core::summary::EventRecord {
                count: 1,
                steps: vec![e.step],
                cells: e.cells.clone(),
            };
            summary.events.insert(e.name.to_owned(), record);
        }
        let [apical, basal] = self.min_fractions;
        for (key, value) in [
            ("min_apical_area_fraction", apical),
            ("min_basal_area_fraction", basal),
        ] {
            if value.is_finite() {
                summary.observables.insert(key.into(), value.into());
            }
        }
    }
}

/// What the detector keeps between steps (checkpoints): reference areas by stable cell id, the
/// edge scale, the event bits by stable id, the events and the smallest area fractions so far;
/// numbers as bits. Maps are lists of pairs (JSON keys are strings).
#[derive(serde::Serialize, serde::Deserialize)]
struct SavedCollapse {
    initial_areas: Vec<(u32, [u64; 2])>,
    #[serde(with = "epivm_core::checkpoint::exact::option")]
    min_edge: Option<f64>,
    flagged: Vec<(u32, u8)>,
    events: Vec<(String, usize, Vec<usize>)>,
    min_fractions: [u64; 2],
}

impl FromParams for CollapseDetector {
    type Params = CollapseParams;
    fn from_params(p: CollapseParams, at: &Params) -> Result<Self, ConfigError> {
        for (name, v) in [
            ("area_fraction", p.area_fraction),
            ("edge_fraction", p.edge_fraction),
        ] {
            if !(v.is_finite() && (0.0..1.0).contains(&v)) {
                return Err(at.error(name, format!("must lie in [0, 1), got {v}")));
            }
        }
        Ok(CollapseDetector::new(p))
    }
}

epivm_core::register!(Modifier, CollapseDetector, "collapse_detector", "flags membrane collapse (apical/basal area) and vanishing edges as summary events and a `collapsed` cell flag; can stop the run");

#[cfg(test)]
mod tests;
