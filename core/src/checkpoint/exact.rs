//! Numbers in checkpoints, bit for bit: an `f64` is saved as its IEEE-754 bits (a `u64`), so
//! NaN, infinities, −0.0 and every last digit survive any text format. Use with
//! `#[serde(with = "epivm_core::checkpoint::exact")]` on an `f64` field, or the submodules for
//! vectors and lists of them.

use nalgebra::Vector3;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// Saves an `f64` as its bits.
pub fn serialize<S: Serializer>(x: &f64, s: S) -> Result<S::Ok, S::Error> {
    x.to_bits().serialize(s)
}

/// Reads an `f64` saved by [`serialize`].
pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    u64::deserialize(d).map(f64::from_bits)
}

/// The bits of a vector's components.
pub fn vector_bits(v: &Vector3<f64>) -> [u64; 3] {
    [v.x.to_bits(), v.y.to_bits(), v.z.to_bits()]
}

/// The vector whose component bits are `b`.
pub fn vector_from_bits(b: [u64; 3]) -> Vector3<f64> {
    Vector3::new(
        f64::from_bits(b[0]),
        f64::from_bits(b[1]),
        f64::from_bits(b[2]),
    )
}

/// `#[serde(with = "exact::vector")]` for a `Vector3<f64>`.
pub mod vector {
    use super::*;

    /// Saves the component bits.
    pub fn serialize<S: Serializer>(v: &Vector3<f64>, s: S) -> Result<S::Ok, S::Error> {
        vector_bits(v).serialize(s)
    }

    /// Reads a vector saved by [`serialize`].
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vector3<f64>, D::Error> {
        <[u64; 3]>::deserialize(d).map(vector_from_bits)
    }
}

/// `#[serde(with = "exact::vectors")]` for a `Vec<Vector3<f64>>` (positions, velocities).
pub mod vectors {
    use super::*;

    /// Saves each vector's component bits.
    pub fn serialize<S: Serializer>(v: &[Vector3<f64>], s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(v.iter().map(vector_bits))
    }

    /// Reads vectors saved by [`serialize`].
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<Vector3<f64>>, D::Error> {
        let bits = Vec::<[u64; 3]>::deserialize(d)?;
        Ok(bits.into_iter().map(vector_from_bits).collect())
    }
}

/// `#[serde(with = "exact::option")]` for an `Option<f64>`.
pub mod option {
    use super::*;

    /// Saves the bits, or nothing.
    pub fn serialize<S: Serializer>(x: &Option<f64>, s: S) -> Result<S::Ok, S::Error> {
        x.map(f64::to_bits).serialize(s)
    }

    /// Reads what [`serialize`] saved.
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Option<f64>, D::Error> {
        Ok(Option::<u64>::deserialize(d)?.map(f64::from_bits))
    }
}

/// `#[serde(with = "exact::named")]` for named numbers `Vec<(String, f64)>` (energy terms).
pub mod named {
    use super::*;

    /// Saves each name with its number's bits.
    pub fn serialize<S: Serializer>(v: &[(String, f64)], s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(v.iter().map(|(n, x)| (n, x.to_bits())))
    }

    /// Reads what [`serialize`] saved.
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<(String, f64)>, D::Error> {
        let bits = Vec::<(String, u64)>::deserialize(d)?;
        Ok(bits
            .into_iter()
            .map(|(n, b)| (n, f64::from_bits(b)))
            .collect())
    }
}
