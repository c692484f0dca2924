//! Every registered plugin's documented parameters are the ones its scene parser accepts.
//!
//! The documentation (`epivm plugins`) comes from each parameter type's JSON schema; the
//! accepted set is read from the same type's `Deserialize` impl by
//! `epivm_core::params::accepted_fields`. These tests compare the two for every plugin linked
//! into `epivm`, and build every plugin from what the documentation alone says.

use epivm_core::params::{ParamSpec, Params};
use epivm_core::registry::{all_plugins, PluginInfo};

// The library links every plugin crate of the `epivm` binary.
use epivm as _;

/// Parameters written as a scene would: `(name: value, ...)`.
fn params(plugin: &PluginInfo, fields: &[(&str, String)]) -> Params {
    let text = fields
        .iter()
        .map(|(name, value)| format!("{name}: {value}"))
        .collect::<Vec<_>>()
        .join(", ");
    let value: ron::Value = ron::from_str(&format!("({text})"))
        .unwrap_or_else(|e| panic!("{}: `({text})` is not RON: {e}", plugin.name));
    Params::new(value, format!("{}.params", plugin.name))
}

/// Each required parameter at its first documented example (a plugin must give one).
fn required(plugin: &PluginInfo) -> Vec<(&str, String)> {
    plugin
        .params
        .iter()
        .filter(|p| p.required)
        .map(|p| {
            let example = p.examples.first().unwrap_or_else(|| {
                panic!(
                    "{} {}: required `{}` has no example (#[schemars(example = ...)])",
                    plugin.kind.as_str(),
                    plugin.name,
                    p.name
                )
            });
            (p.name.as_str(), example.clone())
        })
        .collect()
}

#[test]
fn the_whole_shipped_set_is_checked() {
    assert!(all_plugins().len() >= 25, "{} plugins", all_plugins().len());
}

#[test]
fn every_plugin_builds_from_its_documented_defaults_and_examples() {
    for plugin in all_plugins() {
        let base = required(&plugin);
        plugin
            .try_build(&params(&plugin, &base))
            .unwrap_or_else(|e| panic!("{} from {base:?}: {e}", plugin.name));
        // Each documented default, written out, is accepted too.
        for p in plugin.params.iter().filter(|p| p.default.is_some()) {
            let mut fields = base.clone();
            fields.push((p.name.as_str(), p.default.clone().unwrap()));
            plugin
                .try_build(&params(&plugin, &fields))
                .unwrap_or_else(|e| panic!("{} with {fields:?}: {e}", plugin.name));
        }
        // And each required parameter is required.
        for (missing, _) in &base {
            let fields: Vec<_> = base.iter().filter(|f| f.0 != *missing).cloned().collect();
            let error = plugin
                .try_build(&params(&plugin, &fields))
                .err()
                .unwrap_or_else(|| panic!("{} accepted without `{missing}`", plugin.name));
            assert!(
                error.to_string().contains(missing),
                "{}: {error}",
                plugin.name
            );
        }
    }
}

#[test]
fn every_plugin_rejects_an_undocumented_field_naming_it() {
    for plugin in all_plugins() {
        assert_eq!(
            plugin.schema.get("additionalProperties"),
            Some(&serde_json::Value::Bool(false)),
            "{}: the schema must say unknown fields are refused",
            plugin.name
        );
        let mut fields = required(&plugin);
        fields.push(("undocumented_field", "1".into()));
        let error = plugin
            .try_build(&params(&plugin, &fields))
            .err()
            .unwrap_or_else(|| panic!("{} accepted an undocumented field", plugin.name));
        assert!(
            error.to_string().contains("undocumented_field"),
            "{}: {error}",
            plugin.name
        );
    }
}

/// Whether the documented `kind` is the type serde reads (`reads`).
fn same_type(kind: &str, reads: &str) -> bool {
    if let Some(inner) = reads
        .strip_prefix("option<")
        .and_then(|r| r.strip_suffix('>'))
    {
        return kind
            .strip_suffix(" | null")
            .is_some_and(|k| same_type(k, inner));
    }
    match reads {
        // usize deserialises through u64; schemars names it `uint` (shown `usize`).
        "u64" => kind == "u64" || kind == "usize",
        "i64" => kind == "i64" || kind == "isize",
        // A plain string or a closed set of names (`"vtu" | "legacy"`).
        "string" => kind == "string" || kind.starts_with('"'),
        other => kind == other,
    }
}

#[test]
fn documented_parameters_are_exactly_the_accepted_ones_with_their_types() {
    for plugin in all_plugins() {
        let accepted: Vec<&str> = plugin.accepted_fields.iter().map(|f| f.name).collect();
        let documented: Vec<&str> = plugin.params.iter().map(|p| p.name.as_str()).collect();
        assert_eq!(documented, accepted, "{}", plugin.name);
        for (field, spec) in plugin.accepted_fields.iter().zip(&plugin.params) {
            assert!(
                same_type(&spec.kind, &field.reads),
                "{} {}: documented as {}, read as {}",
                plugin.name,
                spec.name,
                spec.kind,
                field.reads
            );
            assert!(
                !spec.description.is_empty(),
                "{} {}",
                plugin.name,
                spec.name
            );
        }
    }
}

#[test]
fn every_documented_name_of_a_string_option_is_accepted_and_no_other() {
    let options = |p: &ParamSpec| -> Vec<String> {
        p.kind
            .split(" | ")
            .filter(|v| v.starts_with('"'))
            .map(str::to_owned)
            .collect()
    };
    let mut checked = 0;
    for plugin in all_plugins() {
        for p in plugin.params.iter().filter(|p| p.kind.starts_with('"')) {
            for value in options(p).into_iter().chain(["\"no_such_option\"".into()]) {
                let mut fields = required(&plugin);
                fields.push((p.name.as_str(), value.clone()));
                let result = plugin.try_build(&params(&plugin, &fields));
                let documented = value != "\"no_such_option\"";
                assert_eq!(
                    result.is_ok(),
                    documented,
                    "{} {} = {value}",
                    plugin.name,
                    p.name
                );
                checked += 1;
            }
        }
    }
    // vtk.format (2 names) and collapse_detector.action (2 names), each plus one wrong name.
    assert!(checked >= 6, "{checked}");
}

/// Regression: `h`, `k`, `nx`, `ny` were documented as `u32` while the fields are `i64`.
#[test]
fn integer_generator_sizes_show_their_field_type() {
    let plugins = all_plugins();
    for (plugin, name) in [
        ("hex_plate", "nx"),
        ("hex_plate", "ny"),
        ("caspar_klug", "h"),
        ("caspar_klug", "k"),
        ("triangulated_shell", "h"),
    ] {
        let info = plugins.iter().find(|p| p.name == plugin).unwrap();
        let spec = info.params.iter().find(|p| p.name == name).unwrap();
        assert_eq!(spec.kind, "i64", "{plugin}.{name}");
    }
}
