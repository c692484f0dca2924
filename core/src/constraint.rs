//! Holonomic constraints g(x) = 0 (cell volumes, boundary conditions) given as sparse rows.

use nalgebra::Vector3;

use crate::compatibility::MeshShape;
use crate::error::ConfigError;
use crate::force::Configuration;
use crate::mesh::MeshIndex;
use crate::population::Population;
use crate::register::Named;
use crate::sparse_hessian::SparseHessian;

/// Residuals and sparse gradients of a set of scalar constraints, one row each.
#[derive(Clone, Debug, Default)]
pub struct ConstraintRows {
    /// Residual g of each row (0 on the constraint manifold).
    pub residuals: Vec<f64>,
    offsets: Vec<usize>,
    entries: Vec<(u32, Vector3<f64>)>,
}

impl ConstraintRows {
    /// No rows.
    pub fn new() -> Self {
        Self {
            offsets: vec![0],
            ..Default::default()
        }
    }

    /// Removes every row, keeping the allocations.
    pub fn clear(&mut self) {
        self.residuals.clear();
        self.entries.clear();
        self.offsets.clear();
        self.offsets.push(0);
    }

    /// Appends a row: residual g and its gradient as (vertex, ∂g/∂r_vertex) pairs.
    /// A vertex may appear several times; entries are summed.
    pub fn push(&mut self, residual: f64, gradient: impl IntoIterator<Item = (u32, Vector3<f64>)>) {
        if self.offsets.is_empty() {
            self.offsets.push(0);
        }
        self.residuals.push(residual);
        self.entries.extend(gradient);
        self.offsets.push(self.entries.len());
    }

    /// Appends `lengths.len()` rows, row k with `lengths[k]` entries, filled in parallel by
    /// `f(k, scratch, out)`, which writes row k's entries into `out` and returns its residual
    /// (see [`crate::parallel::fill_in_place`]: bitwise the same for any thread count).
    pub fn push_rows_parallel(
        &mut self,
        lengths: impl IntoIterator<Item = usize>,
        f: impl Fn(usize, &mut Vec<Vector3<f64>>, &mut [(u32, Vector3<f64>)]) -> f64 + Sync + Send,
    ) {
        if self.offsets.is_empty() {
            self.offsets.push(0);
        }
        let (first_row, first_offset) = (self.residuals.len(), self.offsets.len() - 1);
        for length in lengths {
            let end = self.offsets[self.offsets.len() - 1] + length;
            self.offsets.push(end);
        }
        let rows = self.offsets.len() - 1 - first_offset;
        let start = self.entries.len();
        let total = self.offsets[self.offsets.len() - 1] - start;
        self.residuals.resize(first_row + rows, 0.0);
        // The new entries are initialised inside the parallel tasks, not by a serial zero-fill
        // (which cost ≈ 6% of a (23,0) kernel call on one thread).
        self.entries.reserve(total);
        let spare = &mut self.entries.spare_capacity_mut()[..total];
        crate::parallel::fill_in_place(
            &self.offsets[first_offset..],
            &mut self.residuals[first_row..],
            spare,
            |k, scratch, out| {
                out.iter_mut().for_each(|e| {
                    e.write((0, Vector3::zeros()));
                });
                // SAFETY: every element of `out` was initialised just above, and
                // `MaybeUninit<T>` has the layout of `T`.
                let out =
                    unsafe { std::slice::from_raw_parts_mut(out.as_mut_ptr().cast(), out.len()) };
                f(k, scratch, out)
            },
        );
        // SAFETY: the row offsets partition the `total` new entries, and `fill_in_place`
        // initialised every row's slice; it returned, so no task panicked half-way.
        unsafe { self.entries.set_len(start + total) };
    }

    /// Appends all rows of `other`.
    pub fn extend(&mut self, other: &ConstraintRows) {
        for r in 0..other.len() {
            self.push(other.residuals[r], other.row(r).iter().copied());
        }
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.residuals.len()
    }
    /// Whether there are no rows.
    pub fn is_empty(&self) -> bool {
        self.residuals.is_empty()
    }

    /// One past the last entry index of row `r`.
    pub fn row_end(&self, r: usize) -> usize {
        self.offsets[r + 1]
    }

    /// Every row's gradient entries, row after row (row `r`'s from `row_end(r − 1)`).
    pub fn entries(&self) -> &[(u32, Vector3<f64>)] {
        &self.entries
    }

    /// The gradient entries of row `r`.
    pub fn row(&self, r: usize) -> &[(u32, Vector3<f64>)] {
        &self.entries[self.offsets[r]..self.offsets[r + 1]]
    }

    /// J·v for a per-vertex vector field v.
    pub fn apply(&self, v: &[Vector3<f64>]) -> Vec<f64> {
        (0..self.len())
            .map(|r| {
                self.row(r)
                    .iter()
                    .map(|(i, g)| g.dot(&v[*i as usize]))
                    .sum()
            })
            .collect()
    }

    /// v += scale · Jᵀ·λ.
    pub fn add_transpose(&self, lambda: &[f64], scale: f64, v: &mut [Vector3<f64>]) {
        for (r, &l) in lambda.iter().enumerate() {
            for (i, g) in self.row(r) {
                v[*i as usize] += g * (scale * l);
            }
        }
    }
}

/// An exact constraint, enforced by projection (no penalty).
pub trait Constraint: Named + Send + Sync {
    /// Reads targets from the population and the initial geometry.
    fn setup(
        &mut self,
        _population: &Population,
        _index: &MeshIndex,
        _positions: &[Vector3<f64>],
    ) -> Result<(), ConfigError> {
        Ok(())
    }

    /// Appends this constraint's rows (residual and gradient) at the given configuration.
    fn evaluate(&self, config: &Configuration, rows: &mut ConstraintRows);

    /// Appends this constraint's residuals alone (the chord steps of a restoration need no
    /// gradients): the same values, row for row, as [`Self::evaluate`]'s, up to round-off.
    /// Default: `evaluate`'s residuals; override when they are much cheaper alone.
    fn residuals(&self, config: &Configuration, residuals: &mut Vec<f64>) {
        let mut rows = ConstraintRows::new();
        self.evaluate(config, &mut rows);
        residuals.extend_from_slice(&rows.residuals);
    }

    /// Moves the initial positions (after `setup`, before the first restoration) close to the
    /// constraint manifold when Newton steps from the generated geometry would not get there
    /// well, e.g. a flat plate that must lie on a sphere. Default: leaves them alone.
    fn initial_positions(&self, _index: &MeshIndex, _positions: &mut [Vector3<f64>]) {}

    /// Adds Σ_r weights[r]·∇²g_r at `config` to `hessian`, over this constraint's rows in the
    /// order [`Self::evaluate`] appends them (`weights.len()` of them), and returns true; the
    /// default returns false (no Hessian: solvers that need one refuse the scene, naming this
    /// constraint). ∇²g_r is that of the function whose gradient `evaluate` reports as the row.
    fn add_hessian(
        &self,
        _config: &Configuration,
        _weights: &[f64],
        _hessian: &mut SparseHessian,
    ) -> bool {
        false
    }

    /// Largest |residual| accepted after a correction.
    fn tolerance(&self) -> f64 {
        1e-12
    }

    /// `summary.json` entries at the final state (e.g. the volume constraint's
    /// `max_volume_error`). Default: none.
    fn observables(&self, _config: &Configuration) -> Vec<(String, serde_json::Value)> {
        Vec::new()
    }

    /// The meshes this works on ([`MeshShape::ANY`] unless overridden); a scene pairing it
    /// with a generator of another shape is refused before anything runs.
    fn requires(&self) -> &'static [MeshShape] {
        MeshShape::ANY
    }

    /// Whether this holds vertices of a plate's free boundary by handle from its first set-up
    /// (the plate edges a load or support acts on), so that a modifier removing them or taking
    /// them off the boundary would break it mid-run. Default: false. A scene pairing it with
    /// such a modifier ([`crate::modifier::Modifier::rearranges_free_boundary`]) is refused
    /// before anything runs.
    fn follows_free_boundary(&self) -> bool {
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn entry(row: usize, k: usize) -> (u32, Vector3<f64>) {
        let v = ((row * 7 + k * 13) % 300) as u32;
        (
            v,
            Vector3::new(1.0 / (row + 1) as f64, k as f64, -(row as f64).sin()),
        )
    }

    // 700 rows (above the parallel threshold) of 3 to 6 entries, after one row pushed serially.
    #[test]
    fn rows_filled_in_parallel_equal_serial_pushes_for_any_thread_count() {
        let length = |r: usize| 3 + r % 4;
        let mut serial = ConstraintRows::new();
        serial.push(0.25, [entry(9, 9)]);
        for r in 0..700 {
            serial.push(r as f64 * 0.5, (0..length(r)).map(|k| entry(r, k)));
        }
        for threads in [1, 2, 3] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let mut rows = ConstraintRows::new();
            rows.push(0.25, [entry(9, 9)]);
            pool.install(|| {
                rows.push_rows_parallel((0..700).map(length), |r, _, out| {
                    assert_eq!(out.len(), length(r));
                    assert!(out.iter().all(|e| e.0 == 0 && e.1 == Vector3::zeros()));
                    for (k, e) in out.iter_mut().enumerate() {
                        *e = entry(r, k);
                    }
                    r as f64 * 0.5
                })
            });
            assert_eq!(rows.residuals, serial.residuals, "{threads} threads");
            assert_eq!(rows.len(), 701);
            for r in 0..rows.len() {
                assert_eq!(rows.row(r), serial.row(r), "row {r}, {threads} threads");
            }
        }
    }
}
