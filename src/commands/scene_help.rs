//! `epivm scene-help`: every field a scene may write, with its type, default and description,
//! generated from the JSON schema of the scene types (`epivm_core::scene`), so that it shows
//! exactly what the scene parser accepts. Components' own `params` are listed by `epivm plugins`.

use std::process::ExitCode;

use clap::Args;
use epivm_core::error::EpivmError;
use epivm_core::params::schema::{description_of, kind_of, schema_of};
use epivm_core::scene::Scene;
use serde_json::Value;

/// Arguments of `epivm scene-help` (none).
#[derive(Args)]
pub struct SceneHelpArgs {}

/// One documented scene field: its path (`solver.stop.max_force`, `writers[].every`), type,
/// default and description.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneField {
    /// Where it is written: `seed`, `solver.stop.max_force`, `writers[].every`.
    pub path: String,
    /// Type, with `(required)` or ` = DEFAULT`.
    pub kind: String,
    /// From the field's doc comment.
    pub description: String,
}

/// The object schema inside `property` (itself, the non-null branch of an `Option`, or the
/// items of an array), and the suffix its fields' paths take (`.` or `[].`).
fn nested(property: &Value) -> Option<(&Value, &'static str)> {
    let is_struct = |v: &Value| v.get("properties").is_some_and(Value::is_object);
    if is_struct(property) {
        return Some((property, "."));
    }
    if let Some(items) = property.get("items").filter(|i| is_struct(i)) {
        return Some((items, "[]."));
    }
    ["anyOf", "oneOf"].iter().find_map(|key| {
        property
            .get(*key)?
            .as_array()?
            .iter()
            .find(|v| is_struct(v))
            .map(|v| (v, "."))
    })
}

fn collect(schema: &Value, prefix: &str, out: &mut Vec<SceneField>) {
    let required: Vec<&str> = schema
        .get("required")
        .and_then(Value::as_array)
        .map(|r| r.iter().filter_map(Value::as_str).collect())
        .unwrap_or_default();
    let Some(properties) = schema.get("properties").and_then(Value::as_object) else {
        return;
    };
    for (name, property) in properties {
        let path = format!("{prefix}{name}");
        let inner = nested(property);
        let optional = property.get("anyOf").is_some()
            || property
                .get("type")
                .and_then(Value::as_array)
                .is_some_and(|t| t.iter().any(|t| t == "null"));
        let mut kind = match inner {
            Some((_, "[].")) => "[(...)]".to_owned(),
            Some(_) if optional => "Some((...)) | None".to_owned(),
            Some(_) => "(...)".to_owned(),
            None => kind_of(property),
        };
        if required.contains(&name.as_str()) {
            kind.push_str(" (required)");
        } else if let (None | Some((_, "[].")), Some(default)) = (inner, property.get("default")) {
            kind.push_str(&format!(" = {default}"));
        } else if optional {
            kind.push_str(" = None");
        }
        out.push(SceneField {
            path: path.clone(),
            kind,
            description: description_of(property),
        });
        if let Some((object, suffix)) = inner {
            collect(object, &format!("{path}{suffix}"), out);
        }
    }
}

/// Every field of a scene, alphabetically at each level, nested fields after their parent.
pub fn scene_fields() -> Vec<SceneField> {
    let schema = schema_of::<Scene>();
    let mut out = Vec::new();
    collect(schema.as_value(), "", &mut out);
    out
}

/// The text `epivm scene-help` prints (also in the README's "Scene fields" section).
pub fn scene_help_text() -> String {
    let mut text = String::new();
    for f in scene_fields() {
        text.push_str(&format!("{}: {}\n    {}\n", f.path, f.kind, f.description));
    }
    text
}

/// Prints every scene field.
pub fn scene_help(_args: SceneHelpArgs) -> Result<ExitCode, EpivmError> {
    print!("{}", scene_help_text());
    Ok(ExitCode::SUCCESS)
}
