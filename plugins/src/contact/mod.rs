//! Self-contact: fan triangles of different faces that interpenetrate.
//!
//! Each face is triangulated around its centroid, as the model does. Every triangle gets its
//! axis-aligned box in an R-tree (rstar's bulk-loaded R*-tree), so candidate pairs come from box
//! overlaps in O(N log N) instead of all N² pairs; candidates that share a mesh vertex are
//! skipped (neighbouring faces meet along edges and corners by construction), and the rest get
//! an exact separating-axis test. The result is the same whatever the thread count: the search
//! is sequential and the pairs are reported sorted.

/// The R-tree over the triangles' boxes and the candidate pairs.
pub mod broad_phase;
/// Separating-axis test of two triangles.
pub mod triangles;

pub use broad_phase::{fan_triangles, intersecting_pairs, FanTriangle};
pub use triangles::triangles_intersect;
