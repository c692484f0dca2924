//! The constraint rows and Gram factor at the last configuration the system needed them.
//!
//! A solver asks for the rows at one state several times: the restoration that ends at a trial
//! point evaluates them there, the projected force at that point needs them and their Gram
//! factor, and the next step projects its search direction at the same state. Rows and factor
//! are a function of the positions (and of the constraints' set-up, after which the cache is
//! cleared), so reusing them while the positions are bitwise unchanged changes no result.

use std::ops::Range;
use std::sync::Arc;

use nalgebra::Vector3;

use crate::constraint::ConstraintRows;
use crate::projection::{GramFactor, GramMatrix};

/// Rows at `positions`, with their Gram matrix (factorised or assembled) once one was needed.
#[derive(Default)]
pub(crate) struct RowsCache {
    valid: bool,
    positions: Vec<Vector3<f64>>,
    /// The rows at `positions` (shared with the warm state when that was taken here, so
    /// keeping it copies nothing).
    pub(crate) rows: Arc<ConstraintRows>,
    /// A row buffer handed back by an earlier warm state, reused by the next entry.
    spare: Option<ConstraintRows>,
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
    pub(crate) rows: Arc<ConstraintRows>,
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
        if Arc::get_mut(&mut self.rows).is_none() {
            // The warm state holds the last rows: fill another buffer.
            self.rows = Arc::new(self.spare.take().unwrap_or_default());
        }
        let rows = Arc::get_mut(&mut self.rows).expect("not shared");
        rows.clear();
        self.ranges.clear();
        (rows, &mut self.ranges)
    }

    /// Makes the cached rows, with their Gram matrix `gram`, the warm state; the rows of the
    /// warm state it replaces become the spare buffer if nothing else holds them.
    pub(crate) fn keep_warm(&mut self, gram: WarmGram) {
        let rows = Arc::clone(&self.rows);
        if let Some(old) = self.warm.replace(Warm { rows, gram }) {
            if let Ok(buffer) = Arc::try_unwrap(old.rows) {
                self.spare = Some(buffer);
            }
        }
    }

    /// Marks the entry begun last as complete.
    pub(crate) fn validate(&mut self) {
        self.valid = true;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::projection::GramSolver;

    /// Fills a new cache entry at a state labelled `t`: one row with residual `t`.
    fn enter(cache: &mut RowsCache, t: f64) {
        let x = [Vector3::new(t, 0.0, 0.0)];
        let (rows, ranges) = cache.begin(&x);
        rows.push(t, [(0, Vector3::new(1.0 + t, 0.0, 0.0))]);
        ranges.push(0..1);
        cache.validate();
    }

    fn warm_residual(cache: &RowsCache) -> f64 {
        cache.warm.as_ref().expect("warm").rows.residuals[0]
    }

    /// The warm state shares the cached rows instead of copying them: a later entry must not
    /// write into them, and the buffer of a warm state that was replaced is filled again.
    #[test]
    fn the_warm_rows_survive_later_entries_and_their_buffer_is_reused() {
        let mut cache = RowsCache::default();
        let gram = |cache: &RowsCache| {
            WarmGram::Matrix(GramSolver::default().assemble(&cache.rows).unwrap())
        };
        enter(&mut cache, 1.0);
        cache.keep_warm(gram(&cache));
        enter(&mut cache, 2.0);
        assert_eq!(warm_residual(&cache), 1.0);
        assert_eq!(cache.rows.residuals[0], 2.0);
        cache.keep_warm(gram(&cache));
        assert_eq!(warm_residual(&cache), 2.0);
        // The state-1 buffer came back as the spare; the next entry fills it.
        enter(&mut cache, 3.0);
        assert_eq!(warm_residual(&cache), 2.0);
        assert_eq!(cache.rows.residuals[0], 3.0);
        assert!(cache.spare.is_none());
        assert_eq!(cache.rows.residuals.len(), 1);
        assert_ne!(
            Arc::as_ptr(&cache.rows),
            Arc::as_ptr(&cache.warm.as_ref().unwrap().rows)
        );
    }
}
