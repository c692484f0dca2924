//! Instrumented timers of the mechanical system's operations: where a solver iteration spends
//! its time (the kernel, projections, restorations, line-search energies). `epivm bench relax`
//! prints them per iteration; they cost two clock reads per timed call and change no result.

use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

/// Calls of one operation and the wall time they took.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Timer {
    /// Number of timed calls.
    pub calls: usize,
    /// Their total wall time in seconds.
    pub seconds: f64,
}

impl Timer {
    /// Runs `f`, adding one call and its wall time.
    pub fn time<T>(&mut self, f: impl FnOnce() -> T) -> T {
        let start = Instant::now();
        let value = f();
        self.seconds += start.elapsed().as_secs_f64();
        self.calls += 1;
        value
    }

    /// Adds one call that started at `start`.
    pub fn add(&mut self, start: Instant) {
        self.seconds += start.elapsed().as_secs_f64();
        self.calls += 1;
    }

    /// The calls and time since `earlier` (a copy of this timer taken before).
    pub fn since(&self, earlier: &Timer) -> Timer {
        Timer {
            calls: self.calls - earlier.calls,
            seconds: self.seconds - earlier.seconds,
        }
    }
}

/// A [`Timer`] that a shared reference can update (operations taking `&self`).
#[derive(Debug, Default)]
pub struct AtomicTimer {
    calls: AtomicU64,
    nanoseconds: AtomicU64,
}

impl AtomicTimer {
    /// Adds one call that started at `start`.
    pub fn add(&self, start: Instant) {
        let nanoseconds = start.elapsed().as_nanos() as u64;
        self.nanoseconds.fetch_add(nanoseconds, Ordering::Relaxed);
        self.calls.fetch_add(1, Ordering::Relaxed);
    }

    /// The calls and time so far.
    pub fn get(&self) -> Timer {
        Timer {
            calls: self.calls.load(Ordering::Relaxed) as usize,
            seconds: self.nanoseconds.load(Ordering::Relaxed) as f64 * 1e-9,
        }
    }
}

/// The timers of one [`crate::system::System`]. The top-level operations (`evaluate`, `energy`,
/// `project`, `restore`) are disjoint; `rows`, `factorize` and `solve` are their parts.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Profile {
    /// Energy and gradient of all forces (the force kernel).
    pub evaluate: Timer,
    /// Energy alone (line-search and trust-region trial points).
    pub energy: Timer,
    /// Projections onto the constraint tangent space (`project`, `projected_force`,
    /// `projector`), their constraint rows and Gram factorisations included.
    pub project: Timer,
    /// Restorations onto the constraint manifold, rows and factorisations included.
    pub restore: Timer,
    /// Constraint-row evaluations (residuals and gradients), wherever they ran; rows reused
    /// from the cache at unchanged positions are not counted.
    pub rows: Timer,
    /// Gram assemblies with their numeric Cholesky factorisation, wherever they ran.
    pub factorize: Timer,
    /// Residual-only constraint evaluations (the chord steps of restorations).
    pub residuals: Timer,
    /// Gram assemblies for iterative solves (no factorisation), wherever they ran.
    pub assemble: Timer,
    /// Gram solves by Jacobi-preconditioned conjugate gradients, wherever they ran.
    pub cg_solves: Timer,
    /// Conjugate-gradient iterations of those solves, in all.
    pub cg_iterations: usize,
}

impl Profile {
    /// The calls and times since `earlier`.
    pub fn since(&self, earlier: &Profile) -> Profile {
        Profile {
            evaluate: self.evaluate.since(&earlier.evaluate),
            energy: self.energy.since(&earlier.energy),
            project: self.project.since(&earlier.project),
            restore: self.restore.since(&earlier.restore),
            rows: self.rows.since(&earlier.rows),
            factorize: self.factorize.since(&earlier.factorize),
            residuals: self.residuals.since(&earlier.residuals),
            assemble: self.assemble.since(&earlier.assemble),
            cg_solves: self.cg_solves.since(&earlier.cg_solves),
            cg_iterations: self.cg_iterations - earlier.cg_iterations,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_timer_counts_calls_and_differences_subtract() {
        let mut timer = Timer::default();
        let earlier = timer;
        assert_eq!(timer.time(|| 7), 7);
        timer.time(|| std::thread::sleep(std::time::Duration::from_millis(2)));
        let delta = timer.since(&earlier);
        assert_eq!(delta.calls, 2);
        assert!(delta.seconds >= 0.002, "{delta:?}");
    }
}
