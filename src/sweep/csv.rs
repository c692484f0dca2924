//! `sweep.csv`: one row per point, its parameters, the fixed summary columns, then every scalar
//! observable any point reported (sorted by name), then the point's error.

use std::collections::BTreeSet;
use std::io::Write;
use std::path::Path;

use epivm_core::error::EpivmError;

use super::PointResult;

const SUMMARY_COLUMNS: [&str; 9] = [
    "converged",
    "energy",
    "max_force",
    "max_volume_error",
    "steps",
    "gradient_evaluations",
    "wall_seconds",
    "cells",
    "diagnosis",
];

fn cell(value: Option<&serde_json::Value>) -> String {
    match value {
        None | Some(serde_json::Value::Null) => String::new(),
        Some(serde_json::Value::String(s)) => quoted(s),
        Some(v) => v.to_string(),
    }
}

/// One row per point: parameters, fixed summary columns, then every scalar observable.
pub fn write_csv(path: &Path, results: &[PointResult]) -> Result<(), EpivmError> {
    let params: Vec<String> = results
        .first()
        .map(|r| r.point.params.iter().map(|p| p.0.clone()).collect())
        .unwrap_or_default();
    let observables: BTreeSet<String> = results
        .iter()
        .filter_map(|r| r.summary.as_ref()?.as_object())
        .flat_map(|o| {
            o.iter()
                .filter(|(k, v)| (v.is_number() || v.is_boolean()) && !is_standard_key(k))
                .map(|(k, _)| k.clone())
        })
        .collect();
    let mut text = String::new();
    let header: Vec<String> = params
        .iter()
        .cloned()
        .chain(SUMMARY_COLUMNS.iter().map(|s| s.to_string()))
        .chain(observables.iter().cloned())
        .chain(["error".into()])
        .collect();
    text.push_str(&header.join(","));
    text.push('\n');
    for r in results {
        let mut row: Vec<String> = r.point.params.iter().map(|p| p.1.clone()).collect();
        let s = r.summary.as_ref();
        row.extend(
            SUMMARY_COLUMNS
                .iter()
                .map(|k| cell(s.and_then(|s| s.get(*k)))),
        );
        row.extend(observables.iter().map(|k| cell(s.and_then(|s| s.get(k)))));
        row.push(r.error.as_ref().map(|e| quoted(e)).unwrap_or_default());
        text.push_str(&row.join(","));
        text.push('\n');
    }
    epivm_writers::atomic::write_atomically(path, |w| w.write_all(text.as_bytes()))
        .map_err(|e| EpivmError::io(path, e))
}

/// A text cell: quoted, with no quote or line break inside to break the row.
fn quoted(text: &str) -> String {
    format!("\"{}\"", text.replace('"', "'").replace(['\n', '\r'], " "))
}

fn is_standard_key(key: &str) -> bool {
    SUMMARY_COLUMNS.contains(&key)
        || ["vertices", "time", "iterations", "threads", "seed"].contains(&key)
}
