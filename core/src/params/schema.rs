//! A plugin's parameter table, derived from the JSON schema of its parameter type.
//!
//! The schema comes from `#[derive(schemars::JsonSchema)]` on the same struct serde parses, so
//! names, types, defaults (`#[serde(default)]`), renames, `deny_unknown_fields` and doc comments
//! (descriptions) cannot drift from what a scene may write.

use schemars::{JsonSchema, Schema};
use serde_json::Value;

/// One documented parameter, as `epivm plugins` shows it.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ParamSpec {
    /// The name a scene writes.
    pub name: String,
    /// The field's type: `f64`, `i64`, `usize`, `bool`, `string`, `"a" | "b"`, `[f64; 3]`, ...
    pub kind: String,
    /// The default as written in a scene, or `None` when there is none.
    pub default: Option<String>,
    /// Whether a scene must give it.
    pub required: bool,
    /// From the field's doc comment.
    pub description: String,
    /// Example values (`#[schemars(example = ...)]`), as written in a scene.
    pub examples: Vec<String>,
}

/// The JSON schema of `T`, with nested types inlined (one self-contained object).
pub fn schema_of<T: JsonSchema>() -> Schema {
    schemars::generate::SchemaSettings::draft2020_12()
        .with(|s| s.inline_subschemas = true)
        .for_deserialize()
        .into_generator()
        .into_root_schema_for::<T>()
}

/// The parameters described by an object schema; those named in `order` come first, in that
/// order (serde's declaration order), the rest after them by name.
pub fn param_specs(schema: &Schema, order: &[&str]) -> Vec<ParamSpec> {
    let empty = serde_json::Map::new();
    let properties = schema
        .get("properties")
        .and_then(Value::as_object)
        .unwrap_or(&empty);
    let required: Vec<&str> = schema
        .get("required")
        .and_then(Value::as_array)
        .map(|r| r.iter().filter_map(Value::as_str).collect())
        .unwrap_or_default();
    let position = |name: &str| order.iter().position(|o| *o == name).unwrap_or(usize::MAX);
    let mut specs: Vec<ParamSpec> = properties
        .iter()
        .map(|(name, property)| ParamSpec {
            name: name.clone(),
            kind: kind_of(property),
            default: property.get("default").map(Value::to_string),
            required: required.contains(&name.as_str()),
            description: description_of(property),
            examples: property
                .get("examples")
                .and_then(Value::as_array)
                .map(|e| e.iter().map(Value::to_string).collect())
                .unwrap_or_default(),
        })
        .collect();
    specs.sort_by(|a, b| (position(&a.name), &a.name).cmp(&(position(&b.name), &b.name)));
    specs
}

/// The description of a schema (title and text of its doc comment) on one line.
pub fn description_of(schema: &Value) -> String {
    let text = |key| schema.get(key).and_then(Value::as_str).unwrap_or("");
    let joined = match (text("title"), text("description")) {
        ("", d) => d.to_owned(),
        (t, "") => t.to_owned(),
        (t, d) => format!("{t}: {d}"),
    };
    joined.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// The Rust-like name of a property's type: `i64` for `integer`/`int64`, `f64` for
/// `number`/`double`, `"vtu" | "legacy"` for a string enum, `[f64; 3]` for a fixed array.
pub fn kind_of(property: &Value) -> String {
    if let Some(values) = property.get("enum").and_then(Value::as_array) {
        return values
            .iter()
            .map(Value::to_string)
            .collect::<Vec<_>>()
            .join(" | ");
    }
    if let Some(Value::Array(types)) = property.get("type") {
        // `Option<T>`: ["number", "null"].
        let inner: Vec<String> = types
            .iter()
            .filter(|t| t.as_str() != Some("null"))
            .map(|t| {
                let mut single = property.clone();
                single["type"] = t.clone();
                kind_of(&single)
            })
            .collect();
        return format!("{} | null", inner.join(" | "));
    }
    let format = property.get("format").and_then(Value::as_str);
    match property.get("type").and_then(Value::as_str) {
        Some("integer") => match format {
            Some("int") => "isize".into(),
            Some("uint") => "usize".into(),
            Some(f) if f.starts_with("uint") => format!("u{}", &f[4..]),
            Some(f) if f.starts_with("int") => format!("i{}", &f[3..]),
            _ => "integer".into(),
        },
        Some("number") => match format {
            Some("float") => "f32".into(),
            Some("double") | None => "f64".into(),
            Some(f) => f.into(),
        },
        Some("boolean") => "bool".into(),
        Some("string") => "string".into(),
        Some("array") => array_kind(property),
        Some("object") => "struct".into(),
        Some(other) => other.into(),
        None => "any".into(),
    }
}

fn array_kind(property: &Value) -> String {
    let count = |key| property.get(key).and_then(Value::as_u64);
    let element = property
        .get("items")
        .filter(|i| i.is_object())
        .or_else(|| property.get("prefixItems").and_then(|p| p.get(0)))
        .map(kind_of)
        .unwrap_or_else(|| "any".into());
    match (count("minItems"), count("maxItems")) {
        (Some(a), Some(b)) if a == b => format!("[{element}; {a}]"),
        _ => format!("[{element}]"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An example parameter set.
    #[allow(dead_code)]
    #[derive(serde::Deserialize, schemars::JsonSchema)]
    #[serde(deny_unknown_fields)]
    struct Example {
        /// Cells along x.
        #[schemars(example = 4)]
        nx: i64,
        /// A ratio
        /// over two lines.
        #[serde(default = "half")]
        ratio: f64,
        #[serde(default)]
        count: usize,
        #[serde(default)]
        point: [f64; 3],
        #[serde(default, rename = "maybe")]
        optional: Option<u32>,
    }

    fn half() -> f64 {
        0.5
    }

    #[test]
    fn the_table_shows_the_fields_types_defaults_and_docs() {
        let schema = schema_of::<Example>();
        assert_eq!(
            schema.get("additionalProperties"),
            Some(&Value::Bool(false))
        );
        let specs = param_specs(&schema, &["nx", "ratio"]);
        let row = |name: &str| specs.iter().find(|s| s.name == name).unwrap().clone();
        assert_eq!(
            specs.iter().map(|s| s.name.as_str()).collect::<Vec<_>>(),
            ["nx", "ratio", "count", "maybe", "point"]
        );
        let nx = row("nx");
        assert_eq!((nx.kind.as_str(), nx.required), ("i64", true));
        assert_eq!((nx.default, nx.examples), (None, vec!["4".to_string()]));
        assert_eq!(nx.description, "Cells along x.");
        let ratio = row("ratio");
        assert_eq!(ratio.kind, "f64");
        assert_eq!(ratio.default.as_deref(), Some("0.5"));
        assert_eq!(ratio.description, "A ratio over two lines.");
        assert_eq!(row("count").kind, "usize");
        assert_eq!(row("point").kind, "[f64; 3]");
        assert_eq!(row("maybe").kind, "u32 | null");
        assert!(!row("maybe").required);
    }

    #[test]
    fn string_enums_list_their_names() {
        let property = serde_json::json!({"type": "string", "enum": ["vtu", "legacy"]});
        assert_eq!(kind_of(&property), "\"vtu\" | \"legacy\"");
    }
}
