//! The constraint rows and Gram factor at the last configuration the system needed them.
//!
//! A solver asks for the rows at one state several times: the restoration that ends at a trial
//! point evaluates them there, the projected force at that point needs them and their Gram
//! factor, and the next step projects its search direction at the same state. Rows and factor
//! are a function of the positions (and of the constraints' set-up, after which the cache is
//! cleared), so reusing them while the positions are bitwise unchanged changes no result.

use std::ops::Range;

use nalgebra::Vector3;

use crate::constraint::ConstraintRows;
use crate::projection::{GramFactor, GramMatrix};

/// Rows at `positions`, with their Gram matrix (factorised or assembled) once one was needed.
#[derive(Default)]
pub(crate) struct RowsCache {
    valid: bool,
    positions: Vec<Vector3<f64>>,
    /// The rows at `positions`.
    pub(crate) rows: ConstraintRows,
    /// Each constraint's row range in `rows`.
    pub(crate) ranges: Vec<Range<usize>>,
    /// The Gram factor of `rows`, if computed.
    pub(crate) factor: Option<GramFactor>,
    /// The assembled Gram matrix of `rows`, if computed (for iterative solves).
    pub(crate) gram: Option<GramMatrix>,
    /// The rows and Gram matrix of the last configuration where G was factorised or assembled
    /// (this or an earlier one): the chord steps of a restoration reuse them.
    pub(crate) warm: Option<Warm>,
}

/// The rows and Gram matrix at one earlier configuration.
pub(crate) struct Warm {
    /// The rows there.
    pub(crate) rows: ConstraintRows,
    /// Their Gram matrix, factorised or assembled.
    pub(crate) gram: WarmGram,
}

/// How the Gram matrix of a [`Warm`] state is kept.
pub(crate) enum WarmGram {
    /// Its Cholesky factor (direct solves).
    Factor(GramFactor),
    /// The assembled matrix (conjugate-gradient solves).
    Matrix(GramMatrix),
}

impl WarmGram {
    /// The order of the matrix.
    pub(crate) fn size(&self) -> usize {
        match self {
            WarmGram::Factor(f) => f.size(),
            WarmGram::Matrix(m) => m.size(),
        }
    }
}

impl RowsCache {
    /// Forgets the cached configuration (new constraint targets or topology).
    pub(crate) fn clear(&mut self) {
        self.valid = false;
        self.factor = None;
        self.gram = None;
        self.warm = None;
    }

    /// Whether the cache holds the rows at exactly `x` (bitwise: 0.0 and −0.0 differ, NaN
    /// equals itself).
    pub(crate) fn holds(&self, x: &[Vector3<f64>]) -> bool {
        let same =
            |a: &Vector3<f64>, b: &Vector3<f64>| (0..3).all(|k| a[k].to_bits() == b[k].to_bits());
        self.valid
            && self.positions.len() == x.len()
            && self.positions.iter().zip(x).all(|(a, b)| same(a, b))
    }

    /// Starts a new entry at `x`: returns the (cleared) row buffers to fill, keeping their
    /// allocations. The entry is valid once [`Self::validate`] is called.
    pub(crate) fn begin(
        &mut self,
        x: &[Vector3<f64>],
    ) -> (&mut ConstraintRows, &mut Vec<Range<usize>>) {
        self.valid = false;
        self.factor = None;
        self.gram = None;
        self.positions.clear();
        self.positions.extend_from_slice(x);
        self.rows.clear();
        self.ranges.clear();
        (&mut self.rows, &mut self.ranges)
    }

    /// Marks the entry begun last as complete.
    pub(crate) fn validate(&mut self) {
        self.valid = true;
    }
}
