//! Acceptance test for a trial state: finite, constraints restored, no newly inverted face.

use epivm_core::geometry::quality::first_inverted_face;
use epivm_core::prelude::*;

use super::measure::Measured;

/// Restores the constraints on `trial` and checks it; `Err` says why it must be rejected.
pub fn restore_and_check(
    system: &mut System,
    trial: &mut [Vector3<f64>],
    previous_had_inversion: bool,
    step: usize,
) -> Result<(), Diagnosis> {
    if trial.iter().any(|p| !p.iter().all(|x| x.is_finite())) {
        return Err(Diagnosis::NonFinite {
            what: "vertex position",
            step,
        });
    }
    system.restore(trial, step)?;
    if trial.iter().any(|p| !p.iter().all(|x| x.is_finite())) {
        return Err(Diagnosis::NonFinite {
            what: "vertex position after constraint restoration",
            step,
        });
    }
    if !previous_had_inversion {
        if let Some((cell, face)) = first_inverted_face(&system.index, trial) {
            return Err(Diagnosis::InvertedFace { cell, face, step });
        }
    }
    Ok(())
}

/// Restores and checks `trial` (see [`restore_and_check`]) and measures it there: one gradient
/// evaluation and projection, which reuses the constraint rows the restoration ended with.
/// The inversion check of the restoration is not repeated.
pub fn restored_measurement(
    system: &mut System,
    trial: &mut [Vector3<f64>],
    previous_had_inversion: bool,
    step: usize,
) -> Result<Measured, Diagnosis> {
    restore_and_check(system, trial, previous_had_inversion, step)?;
    let eval = system.evaluate(trial);
    // A check that passed found no inverted face; after an inverted state it was skipped.
    let inverted = (!previous_had_inversion).then_some(false);
    Measured::from_evaluation(system, trial, eval, inverted, step)
}

/// Restores and checks `trial` (see [`restore_and_check`]) and returns its energy, which must
/// be finite: the trial-point test of line searches and trust regions.
pub fn restored_energy(
    system: &mut System,
    trial: &mut [Vector3<f64>],
    previous_had_inversion: bool,
    step: usize,
) -> Result<f64, Diagnosis> {
    restore_and_check(system, trial, previous_had_inversion, step)?;
    let energy = system.energy(trial);
    if energy.is_finite() {
        Ok(energy)
    } else {
        Err(Diagnosis::NonFinite {
            what: "energy",
            step,
        })
    }
}

/// Rejects a trial whose energy `next` exceeds `energy` by more than
/// `tolerance`·max(|`energy`|, 1) (round-off allowance of a descent method).
pub fn reject_energy_rise(
    energy: f64,
    next: f64,
    tolerance: f64,
    step: usize,
) -> Result<(), Diagnosis> {
    if next > energy + tolerance * energy.abs().max(1.0) {
        return Err(Diagnosis::EnergyRose {
            rise: next - energy,
            step,
        });
    }
    Ok(())
}

/// Why a trial step was rejected, and the factor its step size shrinks by before the next try.
pub struct Rejection {
    /// What was wrong with the trial (reported if the step collapses).
    pub problem: Diagnosis,
    /// Factor in (0, 1) applied to the step size.
    pub shrink: f64,
}

impl From<Diagnosis> for Rejection {
    /// A rejection that halves the step.
    fn from(problem: Diagnosis) -> Self {
        Self {
            problem,
            shrink: 0.5,
        }
    }
}

/// The step-rejection loop of the explicit solvers: calls `attempt(dt, rejected)` with the
/// current step size and the number of rejections so far until it is accepted, shrinking `dt`
/// by each rejection's factor. Returns the accepted trial and the number of rejections; once
/// `dt` falls below `dt_min` the step collapses with the last rejection's diagnosis.
pub fn shrink_until_accepted<T>(
    dt: &mut f64,
    dt_min: f64,
    step: usize,
    mut attempt: impl FnMut(f64, usize) -> Result<T, Rejection>,
) -> Result<(T, usize), Diagnosis> {
    let mut rejected = 0;
    loop {
        match attempt(*dt, rejected) {
            Ok(accepted) => return Ok((accepted, rejected)),
            Err(rejection) => {
                rejected += 1;
                *dt *= rejection.shrink;
                if *dt < dt_min {
                    return Err(Diagnosis::StepCollapse {
                        dt_min,
                        step,
                        last: Box::new(rejection.problem),
                    });
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rejection(shrink: f64) -> Rejection {
        Rejection {
            problem: Diagnosis::EnergyRose { rise: 1.0, step: 7 },
            shrink,
        }
    }

    #[test]
    fn rejected_trials_shrink_the_step_until_one_is_accepted() {
        let mut dt = 1.0;
        let mut tried = Vec::new();
        let (value, rejected) = shrink_until_accepted(&mut dt, 1e-3, 7, |dt, rejected| {
            tried.push((dt, rejected));
            if rejected < 2 {
                Err(rejection(if rejected == 0 { 0.5 } else { 0.1 }))
            } else {
                Ok("accepted")
            }
        })
        .unwrap();
        assert_eq!((value, rejected), ("accepted", 2));
        assert_eq!(tried, [(1.0, 0), (0.5, 1), (0.05, 2)]);
        assert_eq!(dt, 0.05);
    }

    #[test]
    fn a_step_below_dt_min_collapses_with_the_last_problem() {
        let mut dt = 1.0;
        let err = shrink_until_accepted(&mut dt, 0.2, 7, |_, _| -> Result<(), _> {
            Err(rejection(0.5))
        })
        .unwrap_err();
        assert_eq!(dt, 0.125);
        match err {
            Diagnosis::StepCollapse { dt_min, step, last } => {
                assert_eq!((dt_min, step), (0.2, 7));
                assert!(matches!(*last, Diagnosis::EnergyRose { step: 7, .. }));
            }
            other => panic!("not a step collapse: {other:?}"),
        }
    }

    #[test]
    fn an_energy_rise_beyond_the_relative_allowance_is_rejected() {
        assert!(reject_energy_rise(100.0, 100.0 + 0.9e-8, 1e-10, 1).is_ok());
        assert!(reject_energy_rise(100.0, 100.0 + 1.1e-8, 1e-10, 1).is_err());
        // Below |E| = 1 the allowance is absolute.
        assert!(reject_energy_rise(0.0, 0.9e-10, 1e-10, 1).is_ok());
        assert!(reject_energy_rise(0.0, 1.1e-10, 1e-10, 1).is_err());
    }

    /// Every inverted (cell, face), by the definition (outward area pointing back towards the
    /// cell's vertex mean), scanned serially in cell order.
    fn inverted_faces(index: &MeshIndex, x: &[Vector3<f64>]) -> Vec<(usize, usize)> {
        use epivm_core::geometry::{cell_vertex_mean, centroid, vector_area};
        let mut found = Vec::new();
        let mut points = Vec::new();
        for c in 0..index.cell_count() {
            let centre = cell_vertex_mean(index, x, c);
            for (f, reversed) in index.cell_faces(c) {
                index.face_points(f, x, &mut points);
                let s = vector_area(&points);
                let outward = if reversed { -s } else { s };
                if (centroid(&points) - centre).dot(&outward) <= 0.0 {
                    found.push((c, f));
                }
            }
        }
        found
    }

    /// The parallel scan finds the first inverted face in cell order for any thread count: on a
    /// 400-cell plate (above the parallel threshold), with folds in an early and a late chunk.
    #[test]
    fn the_first_inverted_face_is_the_same_for_any_thread_count() {
        use crate::generators::hex_plate::HexPlate;
        use epivm_core::geometry::quality::first_inverted_face;
        let population = HexPlate::new(20, 20, 1.0).generate(0).unwrap();
        let index = MeshIndex::build(&population.mesh);
        let mut x = index.gather_positions(&population.mesh);
        assert_eq!(first_inverted_face(&index, &x), None);
        for cell in [330, 90] {
            // Fold the cell's first face: translate it through the cell by 3 (centroid − mean);
            // its area vector is kept and its centroid ends up behind the new vertex mean.
            let (f, _) = index.cell_faces(cell).next().unwrap();
            let centre = epivm_core::geometry::cell_vertex_mean(&index, &x, cell);
            let mut points = Vec::new();
            index.face_points(f, &x, &mut points);
            let shift = (epivm_core::geometry::centroid(&points) - centre) * 3.0;
            for &v in index.face_vertices(f) {
                x[v as usize] -= shift;
            }
            let expected = inverted_faces(&index, &x)[0];
            for threads in [1, 2, 3] {
                let pool = rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .build()
                    .unwrap();
                let found = pool.install(|| first_inverted_face(&index, &x));
                assert_eq!(
                    found,
                    Some(expected),
                    "{threads} threads, fold in cell {cell}"
                );
            }
        }
    }
}
