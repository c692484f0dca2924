//! Boundary conditions: each is either an exact constraint or a load (force).

use crate::constraint::Constraint;
use crate::force::Force;

/// What a boundary-condition plugin contributes to the system.
pub enum BoundaryCondition {
    /// Kinematic conditions, enforced exactly together with the other constraints.
    Constraint(Box<dyn Constraint>),
    /// Loads such as edge stresses.
    Force(Box<dyn Force>),
}

impl BoundaryCondition {
    /// The meshes the condition works on (its constraint's or force's requirement).
    pub fn requires(&self) -> &'static [crate::compatibility::MeshShape] {
        match self {
            BoundaryCondition::Constraint(c) => c.requires(),
            BoundaryCondition::Force(f) => f.requires(),
        }
    }

    /// Whether the condition follows the free boundary by vertex (its constraint's or force's
    /// `follows_free_boundary`).
    pub fn follows_free_boundary(&self) -> bool {
        match self {
            BoundaryCondition::Constraint(c) => c.follows_free_boundary(),
            BoundaryCondition::Force(f) => f.follows_free_boundary(),
        }
    }
}
