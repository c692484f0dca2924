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
mod tests {
    use super::*;
    use crate::generators::hex_plate::HexPlate;

    /// The detector's parameters as a scene file gives them.
    fn parse(params: &str) -> Result<CollapseParams, ConfigError> {
        let text = format!(
            r#"Scene(name: "t", generator: (name: "g"), solver: (name: "s"),
               modifiers: [(name: "collapse_detector", params: {params})])"#
        );
        let scene = epivm_core::scene::Scene::from_ron(&text, "t").unwrap();
        scene.modifiers[0].params("modifiers[0]").parse()
    }

    #[test]
    fn regression_the_scene_can_choose_the_action_by_name() {
        assert_eq!(
            parse(r#"(action: "stop")"#).unwrap().action,
            CollapseAction::Stop
        );
        assert_eq!(parse("()").unwrap().action, CollapseAction::Continue);
        let unknown = parse(r#"(action: "halt")"#).unwrap_err();
        assert_eq!(unknown.field, "modifiers[0].params.action");
        assert!(
            unknown.message.contains("expected continue | stop"),
            "{unknown}"
        );
        // A bare identifier loses its name in RON's untyped values: the error says what to write.
        let bare = parse("(action: stop)").unwrap_err();
        assert!(bare.message.contains(r#"action: "stop""#), "{bare}");
    }

    fn context<'a>(
        population: &'a Population,
        index: &'a MeshIndex,
        x: &'a [Vector3<f64>],
        step: usize,
    ) -> StepContext<'a> {
        StepContext {
            step,
            time: 0.0,
            population,
            index,
            positions: x,
        }
    }

    /// `x` with cell `c`'s apical face shrunk towards its vertex mean by `factor` (area × factor²).
    fn squeeze_apical_face(
        index: &MeshIndex,
        x: &[Vector3<f64>],
        c: usize,
        factor: f64,
    ) -> Vec<Vector3<f64>> {
        let (f, _) = index.cell_face_of_kind(c, FaceKind::Apical).unwrap();
        let ids = index.face_vertices(f);
        let centre: Vector3<f64> =
            ids.iter().map(|&v| x[v as usize]).sum::<Vector3<f64>>() / ids.len() as f64;
        let mut y = x.to_vec();
        for &v in ids {
            y[v as usize] = centre + (x[v as usize] - centre) * factor;
        }
        y
    }

    #[test]
    fn regression_a_cell_with_a_short_edge_still_records_its_membrane_collapse() {
        // Before: one flag per cell, so the first event hid the others, and the edge scale
        // included the (long) lateral edges.
        let population = HexPlate::new(3, 3, 1.0).generate(0).unwrap();
        let index = MeshIndex::build(&population.mesh);
        let x = index.gather_positions(&population.mesh);
        let mut detector = CollapseDetector::new(CollapseParams::default());
        detector
            .after_step(&context(&population, &index, &x, 1))
            .unwrap();
        // The regular plate's in-sheet edges all have length s_min = (2/(9G))^(1/3), G = 2.
        let s_min = (2.0f64 / 18.0).cbrt();
        assert!(
            (detector.min_edge.unwrap() - 0.05 * s_min).abs() < 1e-12,
            "{:?}",
            detector.min_edge
        );
        let y = squeeze_apical_face(&index, &x, 4, 0.02);
        detector
            .after_step(&context(&population, &index, &y, 2))
            .unwrap();
        for name in ["membrane_collapse", "short_edge"] {
            let event = detector.events.iter().find(|e| e.name == name);
            assert!(
                event.is_some_and(|e| e.cells.contains(&4)),
                "{name}: {:?}",
                detector.events
            );
        }
    }

    #[test]
    fn squeezing_one_apical_face_raises_a_collapse_event_and_can_stop() {
        let population = HexPlate::new(3, 3, 1.0).generate(0).unwrap();
        let index = MeshIndex::build(&population.mesh);
        let x = index.gather_positions(&population.mesh);
        let mut detector = CollapseDetector::new(CollapseParams {
            action: CollapseAction::Stop,
            ..Default::default()
        });
        assert!(detector
            .after_step(&context(&population, &index, &x, 1))
            .is_ok());
        // Shrink cell 4's apical face towards its centroid: area × 0.01.
        let y = squeeze_apical_face(&index, &x, 4, 0.1);
        let stopped = detector.after_step(&context(&population, &index, &y, 2));
        assert!(
            matches!(stopped, Err(Diagnosis::Stopped { .. })),
            "{stopped:?}"
        );
        let membrane = detector
            .events
            .iter()
            .find(|e| e.name == "membrane_collapse")
            .unwrap();
        assert!(membrane.cells.contains(&4) && membrane.step == 2);
        // The smallest apical fraction is cell 4's: its face scaled by 0.1 about the centroid,
        // area × 0.01 (exact for the planar regular hexagon).
        assert!(
            (detector.min_fractions[0] - 0.01).abs() < 1e-12,
            "{:?}",
            detector.min_fractions
        );
        assert!((detector.min_fractions[1] - 1.0).abs() < 1e-12);
        let CellValues::Scalar(flags) =
            &detector.cell_data(&context(&population, &index, &y, 2))[0].1
        else {
            panic!()
        };
        assert_eq!(flags[4], 1.0);
    }

    /// Regression: the detector kept dense-index data and restarted when the cell count changed,
    /// so after a topology change it compared cells with other cells' areas and reported dense
    /// indices. Now a cell keeps its reference areas and is reported by its stable id.
    #[test]
    fn regression_cells_keep_their_data_and_ids_through_a_topology_change() {
        let mut population = HexPlate {
            noise: 0.1,
            ..HexPlate::new(3, 3, 1.0)
        }
        .generate(4)
        .unwrap();
        let index = MeshIndex::build(&population.mesh);
        let x = index.gather_positions(&population.mesh);
        let mut detector = CollapseDetector::new(CollapseParams::default());
        detector
            .after_step(&context(&population, &index, &x, 1))
            .unwrap();
        // Removing cell 0 renumbers the dense index: stable id 4 is now dense cell 3.
        population.mesh.remove_cell(index.cell_handles[0]);
        let index = MeshIndex::build(&population.mesh);
        let x = index.gather_positions(&population.mesh);
        let id = population.lineage.record(index.cell_handles[3]).unwrap().id;
        assert_eq!(id, 4);
        detector
            .after_step(&context(&population, &index, &x, 2))
            .unwrap();
        assert_eq!(
            detector.min_fractions,
            [1.0, 1.0],
            "each cell against its own areas"
        );
        let y = squeeze_apical_face(&index, &x, 3, 0.1);
        detector
            .after_step(&context(&population, &index, &y, 3))
            .unwrap();
        let membrane = &detector.events[0];
        assert_eq!(
            (membrane.name, membrane.cells.clone()),
            ("membrane_collapse", vec![4])
        );
        let CellValues::Scalar(flags) =
            &detector.cell_data(&context(&population, &index, &y, 3))[0].1
        else {
            panic!()
        };
        assert_eq!(flags[3], 1.0);
        assert_eq!(flags.iter().sum::<f64>(), 1.0);
    }
}
