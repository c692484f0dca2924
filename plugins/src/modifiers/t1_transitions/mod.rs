//! `t1_transitions`: between solver steps, every apical edge whose length (apical, basal, both or
//! their mean) is below `threshold` is swapped with its basal twin by a T1 transition
//! (`epivm_core::mesh::t1`), the new edge placed at `new_length` (by default Chaste's
//! rearrangement ratio 1.5 × the threshold).
//!
//! A pass takes the short edges shortest first, ties by vertex handle (never hash order, so runs
//! are bitwise independent of the thread count), and skips an edge whose cells an earlier T1 of
//! the pass changed: it is measured again after the next step. Each T1 is an event `t1`; a short
//! edge the transition refuses (on the free boundary, at a rosette, on a triangle, or one that
//! would fold a face) is an event `t1_refused` the first step it is refused, not again while it
//! stays refused. The summary's observables count both and the refusals by reason.
//!
//! The new edge must be longer than the threshold, or it would be swapped back at once.
//!
//! At the free boundary of a plate (`free_boundary: "rearrange"`; the default `"refuse"` keeps
//! the interior exchange only) a short edge the interior T1 refuses there gets what Chaste's
//! `MutableVertexMesh` does: a free-boundary T1 (`epivm_core::mesh::free_boundary_t1`) for an
//! edge with one end on the boundary or a boundary edge between two shared ends (events
//! `t1_boundary`), and a merge (`epivm_core::mesh::merge_boundary_edge`) of a boundary edge
//! with an end in one cell only (events `boundary_merge`). A refused one is `t1_refused` with
//! the last operation's reason.

use std::collections::{BTreeMap, BTreeSet};

use epivm_core::checkpoint::{handle_bits, handle_from_bits, load_value, save_value};
use epivm_core::mesh::{
    free_boundary_t1, merge_boundary_edge, t1_transition, MergeRefusal, T1Lengths, T1Refusal,
};
use epivm_core::prelude::*;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::t1_selection::{short_edges, LengthMeasure};

/// The parameters of `t1_transitions`.
#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct T1Params {
    /// An edge is swapped when its measured length falls below this (Chaste's default: 0.01).
    threshold: f64,
    /// Length of the new edge on both sheets; 0 means `rearrangement_ratio` × `threshold`.
    new_length: f64,
    /// New edge length over the threshold when `new_length` is 0 (Chaste's default: 1.5).
    rearrangement_ratio: f64,
    /// Which length is compared with the threshold: "apical", "basal", "both" (each below) or
    /// "mean".
    #[serde(deserialize_with = "epivm_core::params::named")]
    length: LengthMeasure,
    /// Short edges at the free boundary: "refuse" (interior T1s only) or "rearrange"
    /// (free-boundary T1s and merges of boundary edges, as Chaste's mutable vertex mesh).
    #[serde(deserialize_with = "epivm_core::params::named")]
    free_boundary: FreeBoundary,
}

/// What `t1_transitions` does with a short edge at the free boundary.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
// Variants without doc comments: schemars then lists the names as a plain string enum.
pub enum FreeBoundary {
    // Refused (an event `t1_refused`).
    #[default]
    Refuse,
    // A free-boundary T1, or a merge of a boundary edge with an end in one cell.
    Rearrange,
}

impl Default for T1Params {
    fn default() -> Self {
        Self {
            threshold: 0.01,
            new_length: 0.0,
            rearrangement_ratio: 1.5,
            length: LengthMeasure::Both,
            free_boundary: FreeBoundary::Refuse,
        }
    }
}

/// Swaps short edges by T1 transitions between steps.
#[derive(Debug, Clone)]
pub struct T1Transitions {
    threshold: f64,
    new_length: f64,
    measure: LengthMeasure,
    free_boundary: FreeBoundary,
    /// Short edges refused in the last pass (reported once, not every step).
    refused_last: BTreeSet<(VertexHandle, VertexHandle)>,
    performed: usize,
    boundary_performed: usize,
    merges: usize,
    refusals: BTreeMap<&'static str, usize>,
}

impl T1Transitions {
    /// Swaps edges whose `measure` is below `threshold`, the new edge `new_length` long.
    pub fn new(threshold: f64, new_length: f64, measure: LengthMeasure) -> Self {
        Self {
            threshold,
            new_length,
            measure,
            free_boundary: FreeBoundary::Refuse,
            refused_last: BTreeSet::new(),
            performed: 0,
            boundary_performed: 0,
            merges: 0,
            refusals: BTreeMap::new(),
        }
    }

    /// The same, with short edges at the free boundary handled as `free_boundary` says.
    pub fn with_free_boundary(mut self, free_boundary: FreeBoundary) -> Self {
        self.free_boundary = free_boundary;
        self
    }

    /// Interior T1s performed so far.
    pub fn performed(&self) -> usize {
        self.performed
    }

    /// Free-boundary T1s and boundary merges performed so far.
    pub fn boundary_performed(&self) -> (usize, usize) {
        (self.boundary_performed, self.merges)
    }

    /// One short edge: the interior T1, else (where allowed) the free-boundary operations.
    /// Returns the event and the cells it changed, or the refusal's reason.
    fn rearrange(
        &self,
        mesh: &mut Mesh,
        p: VertexHandle,
        q: VertexHandle,
        lengths: T1Lengths,
    ) -> Result<(&'static str, Vec<CellHandle>), &'static str> {
        let refusal = match t1_transition(mesh, p, q, lengths) {
            Ok(outcome) => {
                return Ok((
                    "t1",
                    outcome.lost.into_iter().chain(outcome.gained).collect(),
                ))
            }
            Err(refusal) => refusal,
        };
        let at_boundary = matches!(
            refusal,
            T1Refusal::BoundaryEdge | T1Refusal::BoundaryVertex { .. }
        );
        if !at_boundary || self.free_boundary == FreeBoundary::Refuse {
            return Err(reason(&refusal));
        }
        match free_boundary_t1(mesh, p, q, lengths) {
            Ok(outcome) => Ok(("t1_boundary", outcome.cells)),
            Err(T1Refusal::BoundaryVertex { cells: 1 }) => match merge_boundary_edge(mesh, p, q) {
                Ok(merge) => Ok(("boundary_merge", mesh.vertex_cells(merge.kept))),
                Err(refusal) => Err(merge_reason(&refusal)),
            },
            Err(refusal) => Err(reason(&refusal)),
        }
    }
}

/// Every name [`reason`] gives (a checkpoint's counts are read back through it).
const REASONS: [&str; 16] = [
    "not_monolayer",
    "not_an_apical_edge",
    "boundary_edge",
    "boundary_vertex",
    "rosette",
    "triangle",
    "same_cell",
    "already_neighbours",
    "would_invert",
    "bad_length",
    "malformed",
    "interior_edge",
    "would_split",
    "not_on_boundary",
    "both_ends_shared",
    "edge_exists",
];

/// What the modifier keeps between steps (checkpoints): the edges refused last time (reported
/// once while they persist) and the counts for the summary.
#[derive(serde::Serialize, serde::Deserialize)]
struct SavedT1 {
    refused_last: Vec<(u64, u64)>,
    performed: usize,
    #[serde(default)]
    boundary_performed: usize,
    #[serde(default)]
    merges: usize,
    refusals: Vec<(String, usize)>,
}

/// A short name of a refusal, for the summary.
fn reason(refusal: &T1Refusal) -> &'static str {
    match refusal {
        T1Refusal::NotMonolayer => "not_monolayer",
        T1Refusal::NotAnApicalEdge => "not_an_apical_edge",
        T1Refusal::BoundaryEdge => "boundary_edge",
        T1Refusal::BoundaryVertex { .. } => "boundary_vertex",
        T1Refusal::NotTrivalent { .. } => "rosette",
        T1Refusal::TooFewSides { .. } => "triangle",
        T1Refusal::SameCell => "same_cell",
        T1Refusal::AlreadyNeighbours => "already_neighbours",
        T1Refusal::WouldInvert { .. } => "would_invert",
        T1Refusal::BadLength(_) => "bad_length",
        T1Refusal::Malformed(_) => "malformed",
        T1Refusal::InteriorEdge => "interior_edge",
        T1Refusal::WouldSplit => "would_split",
    }
}

/// A short name of a merge's refusal, for the summary.
fn merge_reason(refusal: &MergeRefusal) -> &'static str {
    match refusal {
        MergeRefusal::NotMonolayer => "not_monolayer",
        MergeRefusal::NotAnApicalEdge => "not_an_apical_edge",
        MergeRefusal::NotOnBoundary => "not_on_boundary",
        MergeRefusal::BothEndsShared => "both_ends_shared",
        MergeRefusal::TooFewSides { .. } => "triangle",
        MergeRefusal::EdgeExists => "edge_exists",
        MergeRefusal::WouldInvert { .. } => "would_invert",
        MergeRefusal::Malformed(_) => "malformed",
    }
}

impl Modifier for T1Transitions {
    /// `free_boundary: "rearrange"` moves boundary vertices off the boundary and merges them.
    fn rearranges_free_boundary(&self) -> Option<&'static str> {
        (self.free_boundary == FreeBoundary::Rearrange).then_some("free_boundary")
    }

    fn update_population(&mut self, context: &mut PopulationContext) -> Result<Changes, Diagnosis> {
        let short = short_edges(
            context.index(),
            context.positions(),
            self.threshold,
            self.measure,
        );
        let mut changes = Changes::none();
        if short.is_empty() {
            self.refused_last.clear();
            return Ok(changes);
        }
        let lengths = T1Lengths::both(self.new_length);
        let mesh = &mut context.population_mut().mesh;
        let mut touched: Vec<CellHandle> = Vec::new();
        let mut refused_now = BTreeSet::new();
        for edge in short {
            let ends = [edge.p, edge.q];
            if ends
                .iter()
                .any(|&v| mesh.vertex_cells(v).iter().any(|c| touched.contains(c)))
            {
                continue; // measured again after the next step
            }
            match self.rearrange(mesh, edge.p, edge.q, lengths) {
                Ok((event, cells)) => {
                    touched.extend(cells);
                    match event {
                        "t1" => self.performed += 1,
                        "t1_boundary" => self.boundary_performed += 1,
                        _ => self.merges += 1,
                    }
                    changes.topology = true;
                    changes.positions = true;
                    changes.record(event);
                }
                Err(reason) => {
                    refused_now.insert((edge.p, edge.q));
                    if !self.refused_last.contains(&(edge.p, edge.q)) {
                        *self.refusals.entry(reason).or_default() += 1;
                        changes.record("t1_refused");
                    }
                }
            }
        }
        self.refused_last = refused_now;
        Ok(changes)
    }

    fn save_state(&self) -> serde_json::Value {
        let key = handle_bits::<VertexHandle>;
        save_value(&SavedT1 {
            refused_last: self
                .refused_last
                .iter()
                .map(|(p, q)| (key(p), key(q)))
                .collect(),
            performed: self.performed,
            boundary_performed: self.boundary_performed,
            merges: self.merges,
            refusals: (self.refusals.iter())
                .map(|(r, n)| (r.to_string(), *n))
                .collect(),
        })
    }

    fn restore_state(&mut self, saved: serde_json::Value) -> Result<(), String> {
        let saved: SavedT1 = load_value(saved)?;
        let handle = handle_from_bits::<VertexHandle>;
        let edges = saved.refused_last.into_iter();
        self.refused_last = edges.map(|(p, q)| (handle(p), handle(q))).collect();
        self.performed = saved.performed;
        self.boundary_performed = saved.boundary_performed;
        self.merges = saved.merges;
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
        observables.insert("t1_performed".into(), self.performed.into());
        if self.free_boundary == FreeBoundary::Rearrange {
            let boundary = self.boundary_performed.into();
            observables.insert("t1_boundary_performed".into(), boundary);
            observables.insert("boundary_merges".into(), self.merges.into());
        }
        for (reason, count) in &self.refusals {
            observables.insert(format!("t1_refused_{reason}"), (*count).into());
        }
    }
}

impl FromParams for T1Transitions {
    type Params = T1Params;
    fn from_params(p: T1Params, params: &Params) -> Result<Self, ConfigError> {
        params.require_positive("threshold", p.threshold)?;
        params.require_non_negative("new_length", p.new_length)?;
        params.require_positive("rearrangement_ratio", p.rearrangement_ratio)?;
        let (new_length, field) = if p.new_length > 0.0 {
            (p.new_length, "new_length")
        } else {
            (p.rearrangement_ratio * p.threshold, "rearrangement_ratio")
        };
        if new_length <= p.threshold {
            return Err(params.error(
                field,
                format!(
                    "the new edge ({new_length}) must be longer than the threshold ({}), or it is swapped straight back",
                    p.threshold
                ),
            ));
        }
        Ok(T1Transitions::new(p.threshold, new_length, p.length)
            .with_free_boundary(p.free_boundary))
    }
}

epivm_core::register!(Modifier, T1Transitions, "t1_transitions", "T1 transitions (neighbour exchange, both sheets at once) of edges shorter than a threshold, between steps, optionally at the free boundary too; events t1, t1_boundary, boundary_merge and t1_refused");

#[cfg(test)]
mod tests;
