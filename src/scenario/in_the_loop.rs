//! Checks of the parts of a scenario that put the estimates in the loop and make the world less kind: the
//! controller's own model, certainty-equivalence adaptation, wind and aerodynamics (issue 14).

use super::Scenario;
use crate::field_error::FieldError;

/// Checks `controller.model`, `controller.use_estimates`, `controller.adaptation`, `wind` and `aero`; errors are
/// (field path, reason).
pub(super) fn validate(s: &Scenario) -> Result<(), FieldError> {
    let c = &s.controller;
    c.model.validate().map_err(|e| controller_field(&e))?;
    if let Some(name) = &c.use_estimates
        && !s.estimators.iter().any(|e| &e.name == name)
    {
        let known: Vec<&str> = s.estimators.iter().map(|e| e.name.as_str()).collect();
        return Err(FieldError::new(
            "controller.use_estimates",
            format!("no estimator named {name:?} (estimators: {})", known.join(", ")),
        ));
    }
    c.adaptation.validate().map_err(|e| {
        let quadest_sim::adaptive::AdaptationError::Invalid { field, .. } = &e;
        (format!("controller.adaptation.{field}"), e.to_string())
    })?;
    s.wind.validate().map_err(|e| {
        let quadest_sim::wind::WindError::Invalid { field, .. } = &e;
        (format!("wind.{field}"), e.to_string())
    })?;
    s.aero.validate().map_err(|e| {
        let quadest_sim::aero::AeroError::Invalid { field, .. } = &e;
        (format!("aero.{field}"), e.to_string())
    })?;
    let airspeed_acts =
        s.aero.rotor_drag || s.aero.inflow_damping || s.aero.translational_lift || s.aero.has_body_drag();
    if !s.wind.is_still() && !airspeed_acts {
        return Err(FieldError::new(
            "wind",
            "moving air acts on the vehicle only through its aerodynamic terms: switch on aero.rotor_drag, \
             aero.inflow_damping or aero.translational_lift, or give aero.body_drag_coefficient_n_per_m2_s2",
        ));
    }
    Ok(())
}

fn controller_field(e: &quadest_sim::controller::ControllerError) -> FieldError {
    let quadest_sim::controller::ControllerError::Invalid { field, .. } = e;
    FieldError::new(format!("controller.{field}"), e.to_string())
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, reason = "unit test: a panic is the failure report")]

    use crate::scenario::{Scenario, ScenarioError};

    fn field_of(yaml: &str) -> String {
        match Scenario::from_yaml(yaml, "t.yaml") {
            Err(ScenarioError::Invalid { field, .. } | ScenarioError::InvalidAt { field, .. }) => field,
            other => panic!("expected an invalid scenario, got {other:?}"),
        }
    }

    #[test]
    fn errors_name_the_field() {
        let base = "name: t\nduration_s: 1\nestimators: [{name: paper, law: {kind: adaptive}}]\n";
        assert_eq!(field_of(&format!("{base}controller: {{use_estimates: rls}}\n")), "controller.use_estimates");
        assert_eq!(
            field_of(&format!("{base}controller: {{model: {{mass_factor: -1}}}}\n")),
            "controller.model.mass_factor"
        );
        assert_eq!(
            field_of(&format!("{base}controller: {{model: {{mass_kg: 0.2, mass_factor: 0.8}}}}\n")),
            "controller.model.mass_factor"
        );
        assert_eq!(
            field_of(&format!("{base}controller: {{use_estimates: paper, adaptation: {{max_gain_ratio: 1}}}}\n")),
            "controller.adaptation.max_gain_ratio"
        );
        assert_eq!(field_of(&format!("{base}wind: {{turbulence: {{intensity: light}}}}\n")), "wind");
        assert_eq!(
            field_of(&format!("{base}aero: {{rotor_drag: true}}\nwind: {{turbulence: {{altitude_m: 1}}}}\n")),
            "wind.turbulence.altitude_m"
        );
        assert_eq!(field_of(&format!("{base}aero: {{inflow_ratio_rad_per_m: -1}}\n")), "aero.inflow_ratio_rad_per_m");
        let ok = format!(
            "{base}controller: {{use_estimates: paper}}\naero: {{rotor_drag: true}}\nwind: {{turbulence: {{}}}}\n"
        );
        Scenario::from_yaml(&ok, "t.yaml").unwrap();
    }
}
