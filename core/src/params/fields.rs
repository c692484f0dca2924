//! What a parameter type's `Deserialize` really accepts, read from the impl itself.
//!
//! serde's derived `Deserialize` for a struct hands its field names to
//! `Deserializer::deserialize_struct`, and each field's value asks the deserializer for one
//! data-model type (`deserialize_i64`, `deserialize_f64`, ...). The probes below stand in for a
//! scene and record both, so tests can compare the accepted set with the documented schema
//! without trusting either.

use std::fmt;

use serde::de::{
    self, DeserializeOwned, DeserializeSeed, Deserializer, IntoDeserializer, MapAccess, SeqAccess,
    Visitor,
};

/// One field a parameter type accepts.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize)]
pub struct AcceptedField {
    /// The name a scene writes.
    pub name: &'static str,
    /// The serde data-model type its value is read as: `i64`, `u64`, `f64`, `bool`, `string`,
    /// `option<f64>`, `[f64; 3]`, `[f64]`, `struct`, `map`, `enum`, `any`, ...
    pub reads: String,
}

/// The fields `T` accepts, in declaration order, with the type each reads.
///
/// Empty when `T` is not a plain struct (a map, `flatten`, `transparent`), where serde does not
/// list its fields.
pub fn accepted_fields<T: DeserializeOwned>() -> Vec<AcceptedField> {
    let names = match T::deserialize(StructProbe { field: None }) {
        Err(Probe::Fields(names)) => names,
        _ => return Vec::new(),
    };
    names
        .iter()
        .map(|&name| {
            let reads = match T::deserialize(StructProbe { field: Some(name) }) {
                Err(Probe::Reads(reads)) => reads,
                Err(other) => format!("unknown ({other})"),
                Ok(_) => "unknown".to_owned(),
            };
            AcceptedField { name, reads }
        })
        .collect()
}

/// The probes' error: it carries what was learnt out of the `Deserialize` impl.
#[derive(Debug)]
enum Probe {
    Fields(&'static [&'static str]),
    Reads(String),
    Other(String),
}

impl fmt::Display for Probe {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Probe::Fields(names) => write!(f, "fields {names:?}"),
            Probe::Reads(what) => write!(f, "reads {what}"),
            Probe::Other(message) => f.write_str(message),
        }
    }
}

impl std::error::Error for Probe {}

impl de::Error for Probe {
    fn custom<T: fmt::Display>(message: T) -> Self {
        Probe::Other(message.to_string())
    }
}

/// A struct for `Deserialize` to read: with `field: None` it answers `deserialize_struct` with
/// the field list; with `Some(name)` it holds that one field, whose value is [`TypeProbe`].
struct StructProbe {
    field: Option<&'static str>,
}

impl<'de> Deserializer<'de> for StructProbe {
    type Error = Probe;

    fn deserialize_any<V: Visitor<'de>>(self, _: V) -> Result<V::Value, Probe> {
        Err(Probe::Other("not a struct".into()))
    }

    fn deserialize_struct<V: Visitor<'de>>(
        self,
        _: &'static str,
        fields: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value, Probe> {
        match self.field {
            None => Err(Probe::Fields(fields)),
            Some(name) => visitor.visit_map(OneFieldMap { name: Some(name) }),
        }
    }

    serde::forward_to_deserialize_any! {
        bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 f32 f64 char str string bytes byte_buf
        option unit unit_struct newtype_struct seq tuple tuple_struct map enum identifier
        ignored_any
    }
}

struct OneFieldMap {
    name: Option<&'static str>,
}

impl<'de> MapAccess<'de> for OneFieldMap {
    type Error = Probe;

    fn next_key_seed<K: DeserializeSeed<'de>>(
        &mut self,
        seed: K,
    ) -> Result<Option<K::Value>, Probe> {
        match self.name.take() {
            Some(name) => seed.deserialize(name.into_deserializer()).map(Some),
            None => Ok(None),
        }
    }

    fn next_value_seed<S: DeserializeSeed<'de>>(&mut self, seed: S) -> Result<S::Value, Probe> {
        seed.deserialize(TypeProbe)
    }
}

/// Fails with the name of the first data-model type asked of it.
struct TypeProbe;

fn reads<T>(what: &str) -> Result<T, Probe> {
    Err(Probe::Reads(what.to_owned()))
}

/// Wraps the inner type's name read through `result` (an option's or a sequence's element).
fn wrapped<T>(result: Result<T, Probe>, wrap: impl FnOnce(&str) -> String) -> Result<T, Probe> {
    match result {
        Err(Probe::Reads(inner)) => Err(Probe::Reads(wrap(&inner))),
        Err(other) => Err(other),
        Ok(_) => Err(Probe::Reads(wrap("?"))),
    }
}

macro_rules! probe_primitives {
    ($($method:ident => $name:literal),* $(,)?) => {
        $(fn $method<V: Visitor<'de>>(self, _: V) -> Result<V::Value, Probe> {
            reads($name)
        })*
    };
}

impl<'de> Deserializer<'de> for TypeProbe {
    type Error = Probe;

    probe_primitives! {
        deserialize_any => "any", deserialize_bool => "bool", deserialize_i8 => "i8",
        deserialize_i16 => "i16", deserialize_i32 => "i32", deserialize_i64 => "i64",
        deserialize_i128 => "i128", deserialize_u8 => "u8", deserialize_u16 => "u16",
        deserialize_u32 => "u32", deserialize_u64 => "u64", deserialize_u128 => "u128",
        deserialize_f32 => "f32", deserialize_f64 => "f64", deserialize_char => "char",
        deserialize_str => "string", deserialize_string => "string", deserialize_bytes => "bytes",
        deserialize_byte_buf => "bytes", deserialize_unit => "unit", deserialize_map => "map",
        deserialize_identifier => "identifier", deserialize_ignored_any => "any",
    }

    fn deserialize_option<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, Probe> {
        wrapped(visitor.visit_some(TypeProbe), |t| format!("option<{t}>"))
    }

    fn deserialize_unit_struct<V: Visitor<'de>>(
        self,
        _: &'static str,
        _: V,
    ) -> Result<V::Value, Probe> {
        reads("unit")
    }

    fn deserialize_newtype_struct<V: Visitor<'de>>(
        self,
        _: &'static str,
        visitor: V,
    ) -> Result<V::Value, Probe> {
        visitor.visit_newtype_struct(TypeProbe)
    }

    fn deserialize_seq<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, Probe> {
        wrapped(visitor.visit_seq(OneElement), |t| format!("[{t}]"))
    }

    fn deserialize_tuple<V: Visitor<'de>>(self, len: usize, visitor: V) -> Result<V::Value, Probe> {
        wrapped(visitor.visit_seq(OneElement), |t| format!("[{t}; {len}]"))
    }

    fn deserialize_tuple_struct<V: Visitor<'de>>(
        self,
        _: &'static str,
        len: usize,
        visitor: V,
    ) -> Result<V::Value, Probe> {
        self.deserialize_tuple(len, visitor)
    }

    fn deserialize_struct<V: Visitor<'de>>(
        self,
        _: &'static str,
        _: &'static [&'static str],
        _: V,
    ) -> Result<V::Value, Probe> {
        reads("struct")
    }

    fn deserialize_enum<V: Visitor<'de>>(
        self,
        _: &'static str,
        _: &'static [&'static str],
        _: V,
    ) -> Result<V::Value, Probe> {
        reads("enum")
    }
}

/// A sequence whose first element is [`TypeProbe`].
struct OneElement;

impl<'de> SeqAccess<'de> for OneElement {
    type Error = Probe;

    fn next_element_seed<S: DeserializeSeed<'de>>(
        &mut self,
        seed: S,
    ) -> Result<Option<S::Value>, Probe> {
        seed.deserialize(TypeProbe).map(Some)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[allow(dead_code)]
    #[derive(serde::Deserialize)]
    #[serde(deny_unknown_fields, default)]
    struct Example {
        count: i64,
        small: u32,
        size: usize,
        ratio: f64,
        flag: bool,
        label: String,
        #[serde(rename = "renamed")]
        original: Option<f64>,
        point: [f64; 3],
        list: Vec<u8>,
    }

    impl Default for Example {
        fn default() -> Self {
            Self {
                count: 1,
                small: 2,
                size: 3,
                ratio: 0.5,
                flag: true,
                label: "x".into(),
                original: None,
                point: [0.0; 3],
                list: Vec::new(),
            }
        }
    }

    #[test]
    fn every_field_is_listed_in_order_with_the_type_it_reads() {
        let found: Vec<(&str, String)> = accepted_fields::<Example>()
            .into_iter()
            .map(|f| (f.name, f.reads))
            .collect();
        let expected = [
            ("count", "i64"),
            ("small", "u32"),
            ("size", "u64"),
            ("ratio", "f64"),
            ("flag", "bool"),
            ("label", "string"),
            ("renamed", "option<f64>"),
            ("point", "[f64; 3]"),
            ("list", "[u8]"),
        ];
        let expected: Vec<(&str, String)> =
            expected.iter().map(|(n, t)| (*n, t.to_string())).collect();
        assert_eq!(found, expected);
    }

    #[test]
    fn a_map_has_no_listed_fields() {
        assert!(accepted_fields::<std::collections::BTreeMap<String, f64>>().is_empty());
    }
}
