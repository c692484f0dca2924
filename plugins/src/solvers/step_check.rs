//! Acceptance test for a trial state: finite, constraints restored, no newly inverted face.

use epivm_core::geometry::quality::first_inverted_face;
use epivm_core::prelude::*;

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
}
