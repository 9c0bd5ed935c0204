//! The accuracy lesson's case taken from a scene: its first circular obstacle, grown by the
//! inflation as the planner panels it, in the scene's freestream with the scene's circulation
//! (see [`crate::panel::accuracy`] for what is measured).

use crate::error::{Error, Result};
use crate::geometry::Shape;
use crate::panel::accuracy::CylinderCase;
use crate::panel::{CirculationName, CirculationPolicy, body, circulation};
use crate::sim::scenario::Scenario;
use glam::DVec2;

/// The cylinder of `sc`: its first circular obstacle, inflated; the freestream at the scene's
/// speed along `flow.freestream_dir` (or from the leader's start to the target); the
/// circulation the scene prescribes (`none`: zero; `auto`: what the rule picks for the
/// leader's start pose, without the sink).
pub fn cylinder_case(sc: &Scenario) -> Result<CylinderCase> {
    let (center, radius) = sc
        .obstacles
        .iter()
        .find_map(|o| match o.shape() {
            Shape::Circle { center, radius } => Some((center, radius + sc.inflation())),
            Shape::Polygon(_) => None,
        })
        .ok_or_else(|| {
            Error::InvalidArgument(
                "the accuracy lesson needs a circular obstacle (load the cylinder preset)".into(),
            )
        })?;
    let leader = sc.robots.first().map_or(DVec2::ZERO, |r| r.position);
    let dir = match sc.flow.freestream_dir {
        Some(d) => d.0.normalize_or_zero(),
        None => (sc.target.0 - leader).normalize_or_zero(),
    };
    let freestream = sc.flow.freestream_speed * dir;
    let circulation_m2ps = match sc.flow.circulation {
        CirculationPolicy::Fixed(g) => g,
        CirculationPolicy::Named(CirculationName::None) => 0.0,
        CirculationPolicy::Named(CirculationName::Auto) => {
            let shape = Shape::Circle { center, radius };
            let bodies =
                body::build_bodies(&[("cylinder".into(), shape)], 0.0, sc.flow.panel_length)?;
            bodies.first().map_or(0.0, |b| {
                circulation::auto_circulation(b, leader, freestream, None)
            })
        }
    };
    let case = CylinderCase {
        center: center.to_array(),
        radius_m: radius,
        freestream_mps: freestream.to_array(),
        circulation_m2ps,
    };
    case.check()?;
    Ok(case)
}

/// The number of panels the scene's planner puts on that cylinder (at `flow.panel_length`).
pub fn scene_panels(sc: &Scenario) -> Result<usize> {
    let case = cylinder_case(sc)?;
    Ok(body::circle_segments(case.radius_m, sc.flow.panel_length))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::presets;

    #[test]
    fn the_cylinder_preset_gives_its_inflated_circle_stream_and_circulation() {
        let sc = presets::preset("cylinder").expect("preset");
        let case = cylinder_case(&sc).expect("case");
        assert!((case.radius_m - (0.3 + sc.inflation())).abs() < 1e-12);
        assert_eq!(case.center, [1.2, 1.6]);
        assert!((DVec2::from_array(case.freestream_mps) - DVec2::Y).length() < 1e-12);
        assert_eq!(case.circulation_m2ps, 2.0);
        // The planner's panel count on it: the circumference over the panel length.
        let n = scene_panels(&sc).expect("panels");
        let want = (std::f64::consts::TAU * case.radius_m / sc.flow.panel_length).ceil();
        assert_eq!(n as f64, want);
        // A scene without a circle is refused with a hint.
        let e = cylinder_case(&presets::preset("u-trap").expect("preset")).unwrap_err();
        assert!(e.to_string().contains("cylinder preset"), "{e}");
    }

    #[test]
    fn auto_circulation_is_what_the_rule_picks_at_the_start() {
        let mut sc = presets::preset("cylinder").expect("preset");
        sc.flow.circulation = CirculationPolicy::Named(CirculationName::None);
        assert_eq!(cylinder_case(&sc).expect("case").circulation_m2ps, 0.0);
        sc.flow.circulation = CirculationPolicy::Named(CirculationName::Auto);
        // The leader starts on the cylinder's axis: the rule turns the flow round one side.
        let g = cylinder_case(&sc).expect("case").circulation_m2ps;
        assert!(g.abs() > 0.5, "{g}");
    }
}
