//! # epivm
//!
//! Cell-based simulation of epithelia with the three-dimensional vertex model: the command line
//! as a library ([`cli::main`]), with the plugins of `epivm-plugins`,
//! `epivm-boundary-conditions` and `epivm-writers` linked in. A downstream binary adds its own
//! plugins by naming their crate (`use my_plugins as _;`) and calling [`cli::main`].

// Link every plugin crate: their `inventory` registrations are dropped unless named.
use epivm_boundary_conditions as _;
use epivm_plugins as _;
use epivm_writers as _;

/// The `epivm` command line.
pub mod cli;

mod commands;
mod plot;
mod reproduce;
mod sweep;
