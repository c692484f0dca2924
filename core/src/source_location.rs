//! Where a scene field is written: the line and column of a field path such as
//! `forces[0].params.gamma` in a scene's RON text.
//!
//! Plugin parameters are held as `ron::Value`, which keeps no positions, and they are parsed
//! only when the simulation is built; an error then names the field's path. This module finds
//! that path in the source by a second, positioned parse with ron's own parser: each struct,
//! map and list is read into its entries as `ron::value::RawValue`s borrowed from the text, so
//! every entry's offset in the file is known exactly, and the path is followed entry by entry.

use std::fmt;

use ron::value::RawValue;
use serde::de::{self, Deserialize, Deserializer, MapAccess, SeqAccess, Visitor};

/// A place in a source file: `file:line:column`, both counted from 1, columns in characters
/// (as ron counts them in its own syntax errors).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SourceLocation {
    /// The file, as the user named it.
    pub file: String,
    /// The line, from 1.
    pub line: usize,
    /// The column in characters, from 1.
    pub column: usize,
}

impl fmt::Display for SourceLocation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}:{}", self.file, self.line, self.column)
    }
}

/// The line and column where the value of `field` is written in the RON `text`, or, when that
/// field is not written (a defaulted field, an unknown path segment), where the deepest entry
/// of its path that is written starts. `None` when the text does not parse or not even the
/// first segment of the path is in it (e.g. `field` is a file name or a command-line flag).
pub fn locate(text: &str, field: &str) -> Option<(usize, usize)> {
    let offset = offset_of(text, field)?;
    let before = &text[..offset];
    let line = 1 + before.matches('\n').count();
    let column = 1 + before.chars().rev().take_while(|&c| c != '\n').count();
    Some((line, column))
}

/// One step of a field path: a struct or map entry, or a list element.
#[derive(Debug, PartialEq)]
enum Segment<'p> {
    Key(&'p str),
    Index(usize),
}

/// `forces[0].params.gamma` as [Key(forces), Index(0), Key(params), Key(gamma)].
fn segments(field: &str) -> Option<Vec<Segment<'_>>> {
    let mut out = Vec::new();
    for part in field.split('.') {
        let (name, mut rest) = part.split_at(part.find('[').unwrap_or(part.len()));
        if !name.is_empty() {
            out.push(Segment::Key(name));
        }
        while let Some(inner) = rest.strip_prefix('[') {
            let close = inner.find(']')?;
            out.push(Segment::Index(inner[..close].parse().ok()?));
            rest = &inner[close + 1..];
        }
        if !rest.is_empty() {
            return None;
        }
    }
    Some(out)
}

/// The byte offset in `text` of the deepest written entry of `field`'s path.
fn offset_of(text: &str, field: &str) -> Option<usize> {
    let path = segments(field)?;
    let mut current: &str = text;
    let mut found = None;
    for segment in &path {
        let child = match (children(current)?, segment) {
            (Children::Entries(entries), Segment::Key(key)) => entries
                .into_iter()
                .find(|(name, _)| name == key)
                .map(|(_, value)| value),
            (Children::Items(items), Segment::Index(i)) => items.into_iter().nth(*i),
            _ => None,
        };
        let Some(child) = child else { break };
        current = child.get_ron();
        found = Some(current);
    }
    // Every `RawValue` borrows from `text`, so its start lies inside it.
    let start = found?.as_ptr() as usize - text.as_ptr() as usize;
    (start <= text.len()).then_some(start)
}

/// The entries of one RON value (the value's own text, borrowed from the scene's).
fn children(value: &str) -> Option<Children<'_>> {
    ron::Options::default()
        .with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME)
        .from_str::<Children>(value)
        .ok()
}

/// A RON value split one level: named entries (a struct or map), elements (a list or tuple),
/// or nothing to descend into (a number, string, unit, ...).
enum Children<'a> {
    Entries(Vec<(String, &'a RawValue)>),
    Items(Vec<&'a RawValue>),
    Leaf,
}

impl<'de> Deserialize<'de> for Children<'de> {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        deserializer.deserialize_any(ChildrenVisitor)
    }
}

struct ChildrenVisitor;

impl<'de> Visitor<'de> for ChildrenVisitor {
    type Value = Children<'de>;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("any RON value")
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Self::Value, A::Error> {
        let mut entries = Vec::new();
        while let Some(Key(key)) = map.next_key()? {
            entries.push((key, map.next_value::<&'de RawValue>()?));
        }
        Ok(Children::Entries(entries))
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Self::Value, A::Error> {
        let mut items = Vec::new();
        while let Some(item) = seq.next_element::<&'de RawValue>()? {
            items.push(item);
        }
        Ok(Children::Items(items))
    }

    // `Some(x)` (and a newtype `N(x)`) is transparent: its path continues inside `x`.
    fn visit_some<D: Deserializer<'de>>(self, inner: D) -> Result<Self::Value, D::Error> {
        Children::deserialize(inner)
    }

    fn visit_newtype_struct<D: Deserializer<'de>>(self, inner: D) -> Result<Self::Value, D::Error> {
        Children::deserialize(inner)
    }

    fn visit_bool<E: de::Error>(self, _: bool) -> Result<Self::Value, E> {
        Ok(Children::Leaf)
    }
    fn visit_i64<E: de::Error>(self, _: i64) -> Result<Self::Value, E> {
        Ok(Children::Leaf)
    }
    fn visit_u64<E: de::Error>(self, _: u64) -> Result<Self::Value, E> {
        Ok(Children::Leaf)
    }
    fn visit_i128<E: de::Error>(self, _: i128) -> Result<Self::Value, E> {
        Ok(Children::Leaf)
    }
    fn visit_u128<E: de::Error>(self, _: u128) -> Result<Self::Value, E> {
        Ok(Children::Leaf)
    }
    fn visit_f64<E: de::Error>(self, _: f64) -> Result<Self::Value, E> {
        Ok(Children::Leaf)
    }
    fn visit_str<E: de::Error>(self, _: &str) -> Result<Self::Value, E> {
        Ok(Children::Leaf)
    }
    fn visit_bytes<E: de::Error>(self, _: &[u8]) -> Result<Self::Value, E> {
        Ok(Children::Leaf)
    }
    fn visit_none<E: de::Error>(self) -> Result<Self::Value, E> {
        Ok(Children::Leaf)
    }
    fn visit_unit<E: de::Error>(self) -> Result<Self::Value, E> {
        Ok(Children::Leaf)
    }
}

/// An entry's name: a struct field's identifier or a map's key (strings; numbers and other
/// keys as their text, so that a path can still name them).
struct Key(String);

impl<'de> Deserialize<'de> for Key {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct KeyVisitor;
        impl Visitor<'_> for KeyVisitor {
            type Value = Key;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a field name or map key")
            }
            fn visit_str<E: de::Error>(self, key: &str) -> Result<Key, E> {
                Ok(Key(key.to_owned()))
            }
            fn visit_i64<E: de::Error>(self, key: i64) -> Result<Key, E> {
                Ok(Key(key.to_string()))
            }
            fn visit_u64<E: de::Error>(self, key: u64) -> Result<Key, E> {
                Ok(Key(key.to_string()))
            }
            fn visit_bool<E: de::Error>(self, key: bool) -> Result<Key, E> {
                Ok(Key(key.to_string()))
            }
            fn visit_char<E: de::Error>(self, key: char) -> Result<Key, E> {
                Ok(Key(key.to_string()))
            }
        }
        deserializer.deserialize_any(KeyVisitor)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The line and column of the first occurrence of `needle` (one line) in `text`.
    fn position_of(text: &str, needle: &str) -> (usize, usize) {
        let (i, line) = (text.lines().enumerate())
            .find(|(_, line)| line.contains(needle))
            .expect("needle in text");
        (
            i + 1,
            line[..line.find(needle).unwrap()].chars().count() + 1,
        )
    }

    const SCENE: &str = r##"// a comment with "quotes" and (parentheses
#![enable(implicit_some)]
Scene(
    name: "t",  /* block comment: forces: [ */
    generator: (name: "hex_plate", params: {"nx": 10, "ny": 2}),
    forces: [
        (name: "surface_tension", params: (gamma_apical: "0.7", label: r#"a)b"#)),
        (name: "line_tension", params: {"cells": [3, 4, "five"], "weights": {"a": 1.5}}),
    ],
    solver: (name: "lbfgs", stop: (max_force: -1e-7)),
    stability: Some((modes: 0)),
    dynamics: QuasiStatic(increment: 0.0),
)"##;

    #[test]
    fn paths_split_into_keys_and_indices() {
        use Segment::*;
        assert_eq!(
            segments("forces[0].params.cells[2]").unwrap(),
            [
                Key("forces"),
                Index(0),
                Key("params"),
                Key("cells"),
                Index(2)
            ]
        );
        assert_eq!(segments("a[1][2]").unwrap(), [Key("a"), Index(1), Index(2)]);
        assert!(segments("a[x]").is_none());
        assert!(segments("a[1]b").is_none());
    }

    #[test]
    fn each_field_is_found_where_its_value_is_written() {
        let cases = [
            ("generator.params.ny", "2})"),
            ("generator.params", "{\"nx\""),
            ("forces[0].params.gamma_apical", "\"0.7\""),
            ("forces[0].params.label", "r#\"a)b"),
            ("forces[1].params.cells[2]", "\"five\""),
            ("forces[1].params.weights.a", "1.5"),
            ("forces[1].name", "\"line_tension\""),
            ("solver.stop.max_force", "-1e-7"),
            ("stability.modes", "0))"),
            ("dynamics.increment", "0.0)"),
        ];
        for (field, needle) in cases {
            assert_eq!(
                locate(SCENE, field),
                Some(position_of(SCENE, needle)),
                "{field}"
            );
        }
    }

    #[test]
    fn an_unwritten_field_points_to_its_deepest_written_entry() {
        // A defaulted field, a missing list element, an unknown path step.
        assert_eq!(
            locate(SCENE, "solver.params.history"),
            Some(position_of(SCENE, "(name: \"lbfgs\""))
        );
        assert_eq!(
            locate(SCENE, "forces[5].params"),
            Some((position_of(SCENE, "    forces: [").0, 13))
        );
        assert_eq!(
            locate(SCENE, "forces[0].params.?"),
            Some(position_of(SCENE, "(gamma_apical"))
        );
    }

    #[test]
    fn names_that_are_not_paths_in_the_scene_give_no_location() {
        for field in ["scenes/plate.ron", "--resume", "plate.ron", ""] {
            assert_eq!(locate(SCENE, field), None, "{field}");
        }
        assert_eq!(locate("Scene(name: ", "name"), None);
    }
}
