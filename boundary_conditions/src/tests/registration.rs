//! Every new boundary condition is registered with its parameters, and bad parameters are
//! refused with an error naming the field.

use epivm_core::prelude::*;
use epivm_core::registry::{self, all_plugins, PluginKind};

fn build(name: &str, params: &str) -> Result<Box<BoundaryCondition>, ConfigError> {
    let value: ron::Value = ron::from_str(params).unwrap();
    registry::build::<BoundaryCondition>(
        name,
        &Params::new(value, "boundary_conditions[0].params"),
        "name",
    )
}

#[test]
fn the_new_conditions_are_registered_with_documented_parameters() {
    let expected = [
        ("edge_stress", vec!["sigma_xx", "sigma_yy"]),
        ("simply_supported", vec!["sides", "tolerance"]),
        ("straight_edges", vec!["sides", "tolerance"]),
        ("midplane_cylinder", vec!["curvature", "tolerance"]),
        ("midplane_sphere", vec!["curvature", "tolerance"]),
    ];
    let plugins = all_plugins();
    for (name, params) in expected {
        let info = plugins
            .iter()
            .find(|p| p.kind == PluginKind::BoundaryCondition && p.name == name)
            .unwrap_or_else(|| panic!("{name} is not registered"));
        assert!(!info.description.is_empty());
        assert_eq!(
            info.params
                .iter()
                .map(|p| p.name.as_str())
                .collect::<Vec<_>>(),
            params
        );
    }
    assert!(matches!(
        *build("edge_stress", "(sigma_xx: 0.05)").unwrap(),
        BoundaryCondition::Force(_)
    ));
    for (name, params) in [
        ("simply_supported", "(sides: \"all\")"),
        ("straight_edges", "(sides: \"x\", tolerance: 1e-11)"),
        ("midplane_cylinder", "(curvature: -0.05)"),
        ("midplane_sphere", "(curvature: 0.0)"),
    ] {
        assert!(
            matches!(
                *build(name, params).unwrap(),
                BoundaryCondition::Constraint(_)
            ),
            "{name}"
        );
    }
}

#[test]
fn bad_parameters_are_refused_with_the_field_named() {
    for (name, params, field) in [
        ("simply_supported", "(sides: \"z\")", "sides"),
        ("straight_edges", "(tolerance: 0.0)", "tolerance"),
        ("midplane_sphere", "(radius: 2.0)", "radius"),
        ("midplane_cylinder", "(tolerance: 1e-12)", "curvature"),
        ("edge_stress", "(sigma: 0.1)", "sigma"),
    ] {
        let error = build(name, params)
            .err()
            .unwrap_or_else(|| panic!("{name} {params} accepted"));
        assert!(
            error.to_string().contains(field),
            "{name} {params}: {error}"
        );
    }
}
