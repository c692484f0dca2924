//! Which meshes a component works on. The generated mesh has one [`MeshShape`] (read off the
//! mesh itself, so no generator can misdeclare it); each force, constraint, boundary condition
//! and modifier lists the shapes it accepts (`requires`, default: all). `Simulation::build`
//! refuses an incompatible pair before anything runs, with one error naming both. It refuses in
//! the same way a modifier that rearranges a plate's free boundary beside a boundary condition
//! that follows that boundary by vertex.

use crate::boundary::BoundaryCondition;
use crate::error::ConfigError;
use crate::mesh::{FaceKind, MeshIndex, NO_CELL, NO_TWIN};
use crate::modifier::Modifier;
use crate::scene::Scene;

/// What kind of mesh a generator built.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MeshShape {
    /// A monolayer (each cell one apical face, one basal face and lateral faces; every vertex
    /// twinned across the sheets) with a free edge: lateral faces of one cell.
    Plate,
    /// A closed monolayer: every lateral face shared by two cells (a Caspar–Klug shell).
    Shell,
    /// Not a monolayer: cells bounded by plain faces (a triangulated elastic shell).
    Surface,
}

impl MeshShape {
    /// Every shape: the default requirement.
    pub const ANY: &'static [MeshShape] = &[MeshShape::Plate, MeshShape::Shell, MeshShape::Surface];
    /// Monolayers, with or without a free edge.
    pub const MONOLAYER: &'static [MeshShape] = &[MeshShape::Plate, MeshShape::Shell];
    /// Monolayers with a free edge only.
    pub const PLATE: &'static [MeshShape] = &[MeshShape::Plate];
    /// Closed monolayers only.
    pub const SHELL: &'static [MeshShape] = &[MeshShape::Shell];
    /// Plain-face surfaces only.
    pub const SURFACE: &'static [MeshShape] = &[MeshShape::Surface];

    /// The shape of the mesh behind `index`.
    pub fn of(index: &MeshIndex) -> Self {
        let one_of = |c: usize, kind: FaceKind| {
            index
                .cell_faces(c)
                .filter(|&(f, _)| index.face_kind[f] == kind)
                .count()
                == 1
        };
        let monolayer = index.cell_count() > 0
            && index.vertex_twin.iter().all(|&t| t != NO_TWIN)
            && (0..index.cell_count())
                .all(|c| one_of(c, FaceKind::Apical) && one_of(c, FaceKind::Basal));
        if !monolayer {
            return MeshShape::Surface;
        }
        let free_edge = (0..index.face_count())
            .any(|f| index.face_kind[f] == FaceKind::Lateral && index.face_cells[f][1] == NO_CELL);
        if free_edge {
            MeshShape::Plate
        } else {
            MeshShape::Shell
        }
    }

    /// A phrase for error messages.
    pub fn describe(self) -> &'static str {
        match self {
            MeshShape::Plate => "a monolayer plate (apical, basal and lateral faces, a free edge)",
            MeshShape::Shell => {
                "a closed monolayer shell (apical, basal and lateral faces, no free edge)"
            }
            MeshShape::Surface => {
                "a surface of plain faces (not a monolayer, e.g. a triangulated shell)"
            }
        }
    }
}

/// Checks that `component` (listed at `field`, e.g. `modifiers[0].name`) accepts the mesh of
/// `generator`; the error names the pair and what each side needs or builds.
pub fn check_pair(
    generator: &str,
    shape: MeshShape,
    component: &str,
    field: &str,
    accepts: &[MeshShape],
) -> Result<(), ConfigError> {
    if accepts.contains(&shape) {
        return Ok(());
    }
    let needs: Vec<&str> = accepts.iter().map(|s| s.describe()).collect();
    Err(ConfigError::new(
        field,
        format!(
            "`{component}` cannot run on the mesh of generator `{generator}` (incompatible pair \
             {generator} + {component}): it needs {}, and `{generator}` builds {}",
            needs.join(" or "),
            shape.describe()
        ),
    ))
}

/// Refuses a modifier that rearranges the plate's free boundary (its
/// [`Modifier::rearranges_free_boundary`] parameter) beside a boundary condition that follows
/// that boundary by vertex ([`BoundaryCondition::follows_free_boundary`]); the error is at the
/// modifier's parameter and names both.
pub(crate) fn check_free_boundary(
    scene: &Scene,
    modifiers: &[Box<dyn Modifier>],
    conditions: &[Box<BoundaryCondition>],
) -> Result<(), ConfigError> {
    let Some((c, _)) = conditions
        .iter()
        .enumerate()
        .find(|(_, c)| c.follows_free_boundary())
    else {
        return Ok(());
    };
    for (m, modifier) in modifiers.iter().enumerate() {
        if let Some(parameter) = modifier.rearranges_free_boundary() {
            let modifier = &scene.modifiers[m].name;
            let condition = &scene.boundary_conditions[c].name;
            return Err(ConfigError::new(
                format!("modifiers[{m}].params.{parameter}"),
                format!(
                    "`{modifier}` rearranges the plate's free boundary here, but `{condition}` \
                     (boundary_conditions[{c}]) acts on the plate edges it found at the start, \
                     by vertex, and would lose them mid-run; leave `{parameter}` at its default \
                     (refuse) with that boundary condition"
                ),
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_refusal_names_both_sides_of_the_pair_on_one_line() {
        let shape = MeshShape::Surface;
        let err = check_pair("g", shape, "m", "modifiers[0].name", MeshShape::SHELL).unwrap_err();
        assert_eq!(err.field, "modifiers[0].name");
        assert!(err.message.contains("incompatible pair g + m"), "{err}");
        assert!(err.message.contains("closed monolayer shell"), "{err}");
        assert!(!err.to_string().contains('\n'));
        assert!(check_pair("g", shape, "m", "f", MeshShape::ANY).is_ok());
    }
}
