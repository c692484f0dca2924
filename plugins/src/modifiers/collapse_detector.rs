//! `collapse_detector`: detects collapsing membranes (paper, Fig. 5(c): at large Γ and size the
//! inner, apical membrane of a shell collapses at the defects) and edges shrinking towards a
//! topological transition the model does not perform.
//!
//! A cell is flagged when its apical or basal face area falls below `area_fraction` of its initial
//! value (`membrane_collapse`), or one of its edges below `edge_fraction` of the initial mean apical/basal
//! edge length (`short_edge`); each kind is recorded once per cell. Events go to `summary.json`'s `events` by kind, one each (its first step, the flagged cells);
//! the smallest apical and basal A/A0 over cells and steps go to `min_apical_area_fraction`,
//! `min_basal_area_fraction`; the flag `collapsed` goes to VTK cell data; `action: "stop"` ends the run with a diagnosis.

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
    cells: Vec<usize>,
}

/// Event bits of `CollapseDetector::flagged`.
const MEMBRANE: u8 = 1;
const SHORT_EDGE: u8 = 2;

/// Watches apical/basal areas and edge lengths.
pub struct CollapseDetector {
    params: CollapseParams,
    initial_areas: Vec<[f64; 2]>,
    min_edge: f64,
    /// Per cell, a bit per event kind already recorded for it (each kind is recorded once per
    /// cell, independently of the others).
    flagged: Vec<u8>,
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
            initial_areas: Vec::new(),
            min_edge: 0.0,
            flagged: Vec::new(),
            events: Vec::new(),
            min_fractions: [f64::INFINITY; 2],
        }
    }

    fn start(&mut self, index: &MeshIndex, x: &[Vector3<f64>]) {
        let mut points = Vec::new();
        self.initial_areas = (0..index.cell_count())
            .map(|c| sheet_areas(index, x, c, &mut points))
            .collect();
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
        self.min_edge = self.params.edge_fraction * total / count.max(1) as f64;
        self.flagged = vec![0; index.cell_count()];
    }

    fn record(&mut self, name: &'static str, bit: u8, step: usize, cells: Vec<usize>) {
        let new: Vec<usize> = cells
            .into_iter()
            .filter(|&c| self.flagged[c] & bit == 0)
            .collect();
        if new.is_empty() {
            return;
        }
        for &c in &new {
            self.flagged[c] |= bit;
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

impl Modifier for CollapseDetector {
    /// Only on monolayer meshes: it watches apical and basal faces and lateral edges.
    fn requires(&self) -> &'static [MeshShape] {
        MeshShape::MONOLAYER
    }

    fn after_step(&mut self, context: &StepContext) -> Result<(), Diagnosis> {
        let (index, x) = (context.index, context.positions);
        if self.initial_areas.len() != index.cell_count() {
            self.start(index, x);
        }
        let mut points = Vec::new();
        let mut smallest = self.min_fractions;
        let collapsed: Vec<usize> = (0..index.cell_count())
            .filter(|&c| {
                let (now, then) = (sheet_areas(index, x, c, &mut points), self.initial_areas[c]);
                for k in 0..2 {
                    if then[k].is_finite() && then[k] > 0.0 {
                        smallest[k] = smallest[k].min(now[k] / then[k]);
                    }
                }
                (0..2).any(|k| now[k] < self.params.area_fraction * then[k])
            })
            .collect();
        self.min_fractions = smallest;
        let short: Vec<usize> = (0..index.cell_count())
            .filter(|&c| shortest_edge(index, x, c) < self.min_edge)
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
        let events = self.events.iter();
        save_value(&SavedCollapse {
            initial_areas: (self.initial_areas.iter())
                .map(|a| a.map(f64::to_bits))
                .collect(),
            min_edge: self.min_edge,
            flagged: self.flagged.clone(),
            events: events
                .map(|e| (e.name.to_owned(), e.step, e.cells.clone()))
                .collect(),
            min_fractions: self.min_fractions.map(f64::to_bits),
        })
    }

    fn restore_state(&mut self, saved: serde_json::Value) -> Result<(), String> {
        let s: SavedCollapse = load_value(saved)?;
        self.initial_areas = s
            .initial_areas
            .iter()
            .map(|a| a.map(f64::from_bits))
            .collect();
        self.min_edge = s.min_edge;
        self.flagged = s.flagged;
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
        let flags = (0..context.index.cell_count())
            .map(|c| {
                if self.flagged.get(c).is_some_and(|&f| f != 0) {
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

/// What the detector keeps between steps (checkpoints): its reference areas and edge scale,
/// the cells flagged, the events and the smallest area fractions so far.
#[derive(serde::Serialize, serde::Deserialize)]
struct SavedCollapse {
    initial_areas: Vec<[u64; 2]>,
    #[serde(with = "epivm_core::checkpoint::exact")]
    min_edge: f64,
    flagged: Vec<u8>,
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
            (detector.min_edge - 0.05 * s_min).abs() < 1e-12,
            "{}",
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
}
