//! Membrane collapse of Fig. 5(c): the `collapse_detector` events and smallest area fractions of
//! a point's summary.

/// One detector event: its name, the step it was first seen, and how many cells it flagged.
#[derive(Clone, Debug, PartialEq)]
pub struct Event {
    pub name: String,
    pub step: u64,
    pub cells: usize,
}

/// The detector's events of a summary (empty when there are none or no detector ran): from
/// `events` by kind (`{"membrane_collapse": {"count", "steps", "cells"}}`), or from the list
/// (`[{"name", "step", "cells"}]`) that summaries written before the run lifecycle have.
pub fn events(summary: Option<&serde_json::Value>) -> Vec<Event> {
    let Some(events) = summary.and_then(|s| s.get("events")) else {
        return Vec::new();
    };
    let cells = |e: &serde_json::Value| e["cells"].as_array().map_or(0, Vec::len);
    if let Some(list) = events.as_array() {
        return list
            .iter()
            .map(|e| Event {
                name: e["name"].as_str().unwrap_or("?").to_owned(),
                step: e["step"].as_u64().unwrap_or(0),
                cells: cells(e),
            })
            .collect();
    }
    let kinds = events.as_object().into_iter().flatten();
    kinds
        .filter(|(name, _)| DETECTOR_EVENTS.contains(&name.as_str()))
        .map(|(name, e)| Event {
            name: name.clone(),
            step: e["steps"][0].as_u64().unwrap_or(0),
            cells: cells(e),
        })
        .collect()
}

/// The kinds of events `collapse_detector` records.
const DETECTOR_EVENTS: [&str; 2] = ["membrane_collapse", "short_edge"];

/// `name@step:cells` joined by `;` (a CSV cell without commas).
pub fn describe(events: &[Event]) -> String {
    let parts: Vec<String> = events
        .iter()
        .map(|e| format!("{}@{}:{}", e.name, e.step, e.cells))
        .collect();
    parts.join(";")
}

/// The smallest apical and basal A/A0 over cells and steps (`collapse_detector`'s summary), so a
/// shell that does not collapse says how close it came.
pub fn smallest_area_fractions(summary: Option<&serde_json::Value>) -> (f64, f64) {
    let get = |key: &str| {
        summary
            .and_then(|s| s.get(key))
            .and_then(|v| v.as_f64())
            .unwrap_or(f64::NAN)
    };
    (
        get("min_apical_area_fraction"),
        get("min_basal_area_fraction"),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn events_are_read_from_the_summary() {
        let summary = serde_json::json!({
            "events": [{ "name": "membrane_collapse", "step": 12, "cells": [3, 4] }]
        });
        let e = events(Some(&summary));
        assert_eq!(describe(&e), "membrane_collapse@12:2");
        let summary = serde_json::json!({ "events": {
            "membrane_collapse": { "count": 1, "steps": [12], "cells": [3, 4] },
            "t1": { "count": 2, "steps": [5, 9] },
        } });
        assert_eq!(describe(&events(Some(&summary))), "membrane_collapse@12:2");
        assert!(events(None).is_empty());
        let summary =
            serde_json::json!({ "min_apical_area_fraction": 0.25, "min_basal_area_fraction": 0.9 });
        assert_eq!(smallest_area_fractions(Some(&summary)), (0.25, 0.9));
        assert!(smallest_area_fractions(None).0.is_nan());
    }
}
