//! Fuzzing `epivm check`: scenes drawn from a grammar over every registered plugin (their own
//! parameter names, values from a pool of edge cases: zero, negative, huge, i64 extremes,
//! 1e308, wrong types, unknown fields) and the shipped `scenes/` with random byte-level
//! mutations go through what `check` does — parse, build every component, check the mesh —
//! in-process. Any panic fails the test (proptest shrinks it to a small reproducer); so does a
//! case slower than `SLOW` (a hang in the making). Errors are the expected outcome.
//!
//! CI runs `EPIVM_FUZZ_CASES` cases (default 3000, about a minute). A long run:
//! `EPIVM_FUZZ_CASES=1000000 cargo test --release --test fuzz_check -- --nocapture`
//! (prints the count and the time).

use std::time::{Duration, Instant};

use epivm_core::registry::{all_plugins, PluginKind};
use epivm_core::scene::Scene;
use epivm_core::simulation::Simulation;
use proptest::prelude::*;
use proptest::test_runner::{Config, TestRunner};

// Link the plugins (their registrations are dropped unless named).
use epivm_boundary_conditions as _;
use epivm_plugins as _;
use epivm_writers as _;

/// A case taking longer than this is reported as a hang.
const SLOW: Duration = Duration::from_secs(10);

/// Values a parameter may get: edge cases of every type a scene can hold.
const VALUES: &[&str] = &[
    "0",
    "1",
    "2",
    "3",
    "-1",
    "5",
    "2000",
    "2001",
    "100000",
    "4294967295",
    "4294967296",
    "9223372036854775807",
    "-9223372036854775808",
    "0.0",
    "-0.0",
    "1.0",
    "0.5",
    "-1.0",
    "1e-300",
    "1e308",
    "-1e308",
    "0.25",
    "3.0",
    "1.3",
    "true",
    "false",
    "\"stop\"",
    "\"continue\"",
    "\"legacy\"",
    "\"all\"",
    "\"x\"",
    "\"\"",
    "()",
    "[]",
    "[1.0, 2.0, 3.0]",
    "[0, 1]",
    "Some(1e-9)",
    "None",
    "{}",
    "(a: 1)",
    "\"0.7\"",
];

/// Small sizes keep a case fast; the size limits themselves are tested in hangs_and_aborts.rs.
const SIZES: &[&str] = &["1", "2", "3", "4", "0", "-2", "100000000", "4294967295"];

fn names(kind: PluginKind) -> Vec<(String, Vec<String>)> {
    all_plugins()
        .into_iter()
        .filter(|p| p.kind == kind)
        .map(|p| {
            let params = p.params.iter().map(|s| s.name.to_string()).collect();
            (p.name.to_string(), params)
        })
        .collect()
}

fn value_for(field: &str) -> BoxedStrategy<String> {
    let sizes = ["nx", "ny", "h", "k"].contains(&field);
    let pool: &'static [&'static str] = if sizes { SIZES } else { VALUES };
    prop_oneof![
        4 => proptest::sample::select(pool).prop_map(str::to_owned),
        1 => proptest::sample::select(VALUES).prop_map(str::to_owned),
    ]
    .boxed()
}

/// `(name: "...", params: (...))` for one plugin of `kind`, its own fields mostly, now and then
/// an unknown one.
fn component(kind: PluginKind) -> BoxedStrategy<String> {
    let plugins = names(kind);
    proptest::sample::select(plugins)
        .prop_flat_map(|(name, fields)| {
            let chosen = proptest::sample::subsequence(fields.clone(), 0..=fields.len());
            (Just(name), chosen, proptest::bool::weighted(0.1))
        })
        .prop_flat_map(|(name, fields, unknown)| {
            let mut fields = fields;
            if unknown {
                fields.push("not_a_field".to_owned());
            }
            let values: Vec<BoxedStrategy<String>> = fields.iter().map(|f| value_for(f)).collect();
            (Just(name), Just(fields), values)
        })
        .prop_map(|(name, fields, values)| {
            let params: Vec<String> = fields
                .iter()
                .zip(values)
                .map(|(f, v)| format!("{f}: {v}"))
                .collect();
            format!("(name: \"{name}\", params: ({}))", params.join(", "))
        })
        .boxed()
}

fn list(kind: PluginKind, most: usize) -> BoxedStrategy<String> {
    proptest::collection::vec(component(kind), 0..=most)
        .prop_map(|items| format!("[{}]", items.join(", ")))
        .boxed()
}

/// A whole scene from the grammar.
fn grammar_scene() -> BoxedStrategy<String> {
    (
        component(PluginKind::Generator),
        list(PluginKind::Force, 2),
        list(PluginKind::Constraint, 2),
        list(PluginKind::BoundaryCondition, 3),
        list(PluginKind::Modifier, 2),
        component(PluginKind::Solver),
        proptest::sample::select(VALUES),
        proptest::sample::select(VALUES),
    )
        .prop_map(|(g, f, c, b, m, s, max_force, max_steps)| {
            // The solver's own closing parenthesis makes room for its stopping rule.
            let solver = s.strip_suffix(')').expect("a component").to_owned();
            format!(
                "Scene(name: \"fuzz\", seed: 1, generator: {g}, forces: {f}, constraints: {c}, \
                 boundary_conditions: {b}, modifiers: {m}, \
                 solver: {solver}, stop: (max_force: {max_force}, max_steps: {max_steps})))"
            )
        })
        .boxed()
}

/// Bytes a replacement draws from: RON's punctuation, digits and a few letters.
const TOKENS: &[u8] = b" ,:()[]{}\"-0123456789.eaxyz";

/// A shipped scene with a few random byte edits (delete, duplicate, replace).
fn mutated_corpus_scene() -> BoxedStrategy<String> {
    let corpus: Vec<String> = std::fs::read_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/scenes"))
        .expect("scenes/")
        .filter_map(|e| e.ok())
        .filter(|e| e.path().extension().is_some_and(|x| x == "ron"))
        .map(|e| std::fs::read_to_string(e.path()).expect("a scene"))
        .collect();
    let edits = proptest::collection::vec((any::<usize>(), 0u8..3, any::<u8>()), 1..6);
    (proptest::sample::select(corpus), edits)
        .prop_map(|(text, edits)| {
            let mut bytes = text.into_bytes();
            for (at, op, byte) in edits {
                if bytes.is_empty() {
                    break;
                }
                let at = at % bytes.len();
                match op {
                    0 => {
                        bytes.remove(at);
                    }
                    1 => bytes.insert(at, bytes[at]),
                    _ => bytes[at] = TOKENS[byte as usize % TOKENS.len()],
                }
            }
            String::from_utf8_lossy(&bytes).into_owned()
        })
        .boxed()
}

/// How far a case got: 0 refused by the parser, 1 parsed but refused by the build, 2 built.
fn check(text: &str) -> usize {
    match Scene::from_ron(text, "fuzz.ron") {
        Err(_) => 0,
        Ok(scene) => 1 + usize::from(Simulation::build(scene).is_ok()),
    }
}

#[test]
fn check_never_panics_or_hangs_on_generated_and_mutated_scenes() {
    let cases: u32 = std::env::var("EPIVM_FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(3000);
    let config = Config {
        cases,
        failure_persistence: None,
        // A slow case is re-run while shrinking: keep that bounded.
        max_shrink_iters: 200,
        max_shrink_time: 120_000,
        ..Config::default()
    };
    let mut runner = TestRunner::new(config);
    let start = Instant::now();
    let strategy = prop_oneof![grammar_scene(), mutated_corpus_scene()];
    let reached = std::cell::Cell::new([0usize; 3]);
    let result = runner.run(&strategy, |text| {
        let begun = Instant::now();
        let mut counts = reached.get();
        counts[check(&text)] += 1;
        reached.set(counts);
        let took = begun.elapsed();
        prop_assert!(took < SLOW, "took {took:?} on:\n{text}");
        Ok(())
    });
    let [refused, unbuilt, built] = reached.get();
    eprintln!(
        "fuzz_check: {} cases in {:.1} s: {refused} refused by the parser, {unbuilt} by the \
         build, {built} built",
        refused + unbuilt + built,
        start.elapsed().as_secs_f64()
    );
    if let Err(e) = result {
        panic!("{e}");
    }
    // The grammar must reach the build, and now and then get through it, to test anything.
    assert!(
        unbuilt + built > cases as usize / 10,
        "{unbuilt} + {built} of {cases}"
    );
}
