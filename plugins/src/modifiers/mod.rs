//! Simulation modifiers of the 3D vertex model.

/// `cell_division`: cells divide at a size or an age criterion.
pub mod cell_division;
/// Detection of collapsing membranes and vanishing edges (paper, Fig. 5(c)).
pub mod collapse_detector;
/// Apico-basal tension patterning around topological defects (paper, Fig. 5(d)).
pub mod defect_patterning;
/// `extrusion`: cells whose apical/basal area or target volume fell below a threshold leave the layer.
pub mod extrusion;
/// A piecewise linear schedule of a surface tension on a patch of cells, set between steps.
pub mod gamma_schedule;
/// `growth`: target volumes growing with time.
pub mod growth;
/// Deflection amplitude, cell heights and supports of a buckled plate (Fig. 4).
pub mod plate_buckling;
/// Measured strains, mid-plane area and energy density of a rectangular plate (Figs. 2, 3).
pub mod plate_strain;
/// Self-contact: interpenetrating faces stop the run or are reported.
pub mod self_contact;
/// Shape observables of closed shells: asphericity, mean radius, FvK number.
pub mod shell_observables;
/// Which short edges a `t1_transitions` pass swaps, in a deterministic order.
pub mod t1_selection;
/// `t1_transitions`: T1 transitions of short edges between steps.
pub mod t1_transitions;
/// Growth-study observables: side distributions, cell count, lumen volume, asphericity.
pub mod tissue_observables;
