//! An epivm plugin crate built outside epivm's repository: a force and a writer, each
//! registered with one `epivm_core::register!` line. `src/main.rs` turns them into an `epivm`
//! binary of their own.

/// The force `apical_line_tension`.
pub mod apical_line_tension;
/// The writer `apical_perimeter_csv`.
pub mod perimeter_csv;
