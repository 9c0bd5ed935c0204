//! The rules a scenario's values must meet beyond their types: ranges, indices, robots and target
//! clear of the obstacles, and the size bounds that keep every allocation a scenario sets (panels,
//! laser rays, steps, trails, delayed flows) bounded before anything is allocated. The table of
//! them is in the module's documentation (`src/sim/scenario.md`).

use super::Scenario;
use crate::error::{Error, Result};
use crate::geometry::Shape;
use crate::panel::CirculationPolicy;
use crate::panel::body::{MAX_PANELS, count_text, estimated_panels};

/// Smallest `flow.panel_length` (m).
pub const MIN_PANEL_LENGTH_M: f64 = 0.001;
/// Most laser rays per scan, `sensor.fov_deg / sensor.resolution_deg`.
pub const MAX_RAYS: f64 = 20_000.0;
/// Largest `sensor.fov_deg` and `sensor.cone_deg` (deg).
pub const MAX_ANGLE_DEG: f64 = 360.0;
/// Largest `sensor.scan_every` (steps).
pub const MAX_SCAN_EVERY: u32 = 1_000_000;
/// Most steps of a run, `sim.max_time / sim.dt`.
pub const MAX_STEPS: f64 = 5e6;
/// Most robot-steps of a run, robots x steps (every step keeps a trail point per robot).
pub const MAX_ROBOT_STEPS: f64 = 1e7;
/// Most robots.
pub const MAX_ROBOTS: usize = 100;
/// Longest `sim.follower_delay` (s).
pub const MAX_FOLLOWER_DELAY_S: f64 = 60.0;
/// Most flows kept for delayed followers, `sim.follower_delay / (sim.dt * sensor.scan_every)`.
pub const MAX_DELAYED_FLOWS: f64 = 1000.0;

fn positive(path: &str, v: f64) -> Result<()> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(Error::scenario(
            path,
            format!("must be a positive number (got {v:?})"),
        ))
    }
}

fn non_negative(path: &str, v: f64) -> Result<()> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(Error::scenario(path, format!("must be >= 0 (got {v:?})")))
    }
}

fn at_most(path: &str, v: f64, max: f64, unit: &str) -> Result<()> {
    if v <= max {
        Ok(())
    } else {
        Err(Error::scenario(
            path,
            format!("must be at most {max}{unit} (got {v:?})"),
        ))
    }
}

/// Largest per-obstacle circulation magnitude (`obstacles[].circulation`, m^2/s).
pub const MAX_OBSTACLE_CIRCULATION: f64 = 10.0;

/// Check obstacle `k`'s own circulation `g` (see [`MAX_OBSTACLE_CIRCULATION`]).
pub fn check_obstacle_circulation(k: usize, g: f64) -> Result<()> {
    if !g.is_finite() || g.abs() > MAX_OBSTACLE_CIRCULATION {
        return Err(Error::scenario(
            format!("obstacles[{k}].circulation"),
            format!(
                "must be a number from -{MAX_OBSTACLE_CIRCULATION} to {MAX_OBSTACLE_CIRCULATION} m^2/s (got {g:?})"
            ),
        ));
    }
    Ok(())
}

/// Check values the types cannot: ranges, indices, size bounds, robots and target clear of
/// obstacles. Every error names the JSON path of the value at fault.
pub(crate) fn validate(sc: &Scenario) -> Result<()> {
    let size = sc.arena.size();
    if !(size.x > 0.0 && size.y > 0.0) {
        return Err(Error::scenario(
            "arena",
            "max must be greater than min in x and y",
        ));
    }
    if sc.robots.is_empty() {
        return Err(Error::scenario(
            "robots",
            "at least one robot (the leader) is required",
        ));
    }
    if sc.robots.len() > MAX_ROBOTS {
        return Err(Error::scenario(
            "robots",
            format!("at most {MAX_ROBOTS} robots (got {})", sc.robots.len()),
        ));
    }
    positive("robot_radius", sc.robot_radius)?;
    validate_control(sc)?;
    validate_flow(sc)?;
    validate_sensor(sc)?;
    validate_sim(sc)?;
    validate_formation(sc)?;
    validate_world(sc)
}

fn validate_control(sc: &Scenario) -> Result<()> {
    let c = &sc.control;
    positive("control.k_leader", c.k_leader)?;
    positive("control.k_follower", c.k_follower)?;
    positive("control.max_speed", c.max_speed)?;
    positive("control.max_turn_rate", c.max_turn_rate)?;
    positive("control.speed_gain", c.speed_gain)?;
    positive("control.leader_speed_fraction", c.leader_speed_fraction)
}

fn validate_flow(sc: &Scenario) -> Result<()> {
    let f = &sc.flow;
    positive("flow.panel_length", f.panel_length)?;
    if f.panel_length < MIN_PANEL_LENGTH_M {
        return Err(Error::scenario(
            "flow.panel_length",
            format!(
                "must be at least {MIN_PANEL_LENGTH_M} m (got {:?})",
                f.panel_length
            ),
        ));
    }
    non_negative("flow.freestream_speed", f.freestream_speed)?;
    non_negative("flow.sink_strength", f.sink_strength)?;
    if f.freestream_speed == 0.0 && f.sink_strength == 0.0 {
        return Err(Error::scenario(
            "flow",
            "freestream_speed and sink_strength are both 0: there is no flow to follow",
        ));
    }
    if let Some(d) = f.freestream_dir
        && d.0.length() < 1e-12
    {
        return Err(Error::scenario(
            "flow.freestream_dir",
            "must be a non-zero vector or null",
        ));
    }
    if let Some(i) = f.inflation {
        non_negative("flow.inflation", i)?;
    }
    if let CirculationPolicy::Fixed(g) = f.circulation
        && !g.is_finite()
    {
        return Err(Error::scenario("flow.circulation", "must be finite"));
    }
    Ok(())
}

fn validate_sensor(sc: &Scenario) -> Result<()> {
    let s = &sc.sensor;
    positive("sensor.range", s.range)?;
    positive("sensor.fov_deg", s.fov_deg)?;
    at_most("sensor.fov_deg", s.fov_deg, MAX_ANGLE_DEG, " deg")?;
    positive("sensor.resolution_deg", s.resolution_deg)?;
    positive("sensor.cone_deg", s.cone_deg)?;
    at_most("sensor.cone_deg", s.cone_deg, MAX_ANGLE_DEG, " deg")?;
    non_negative("sensor.noise_std", s.noise_std)?;
    if s.scan_every == 0 || s.scan_every > MAX_SCAN_EVERY {
        return Err(Error::scenario(
            "sensor.scan_every",
            format!("must be 1 to {MAX_SCAN_EVERY} (got {})", s.scan_every),
        ));
    }
    let rays = s.fov_deg / s.resolution_deg;
    if rays > MAX_RAYS {
        return Err(Error::scenario(
            "sensor.resolution_deg",
            format!(
                "too fine: fov_deg / resolution_deg = {} rays, over the limit of {MAX_RAYS}",
                count_text(rays)
            ),
        ));
    }
    Ok(())
}

fn validate_sim(sc: &Scenario) -> Result<()> {
    let s = &sc.sim;
    positive("sim.dt", s.dt)?;
    positive("sim.max_time", s.max_time)?;
    positive("sim.goal_radius", s.goal_radius)?;
    non_negative("sim.follower_delay", s.follower_delay)?;
    at_most(
        "sim.follower_delay",
        s.follower_delay,
        MAX_FOLLOWER_DELAY_S,
        " s",
    )?;
    let steps = s.max_time / s.dt;
    if steps > MAX_STEPS {
        return Err(Error::scenario(
            "sim.max_time",
            format!(
                "max_time / dt = {} steps, over the limit of {MAX_STEPS}; raise sim.dt or lower sim.max_time",
                count_text(steps)
            ),
        ));
    }
    let robot_steps = steps * sc.robots.len() as f64;
    if robot_steps > MAX_ROBOT_STEPS {
        return Err(Error::scenario(
            "sim.max_time",
            format!(
                "{} robots x {} steps = {} robot-steps, over the limit of {MAX_ROBOT_STEPS}; \
                 raise sim.dt or lower sim.max_time",
                sc.robots.len(),
                count_text(steps),
                count_text(robot_steps)
            ),
        ));
    }
    let flows = s.follower_delay / (s.dt * sc.sensor.scan_every as f64);
    if flows > MAX_DELAYED_FLOWS {
        return Err(Error::scenario(
            "sim.follower_delay",
            format!(
                "follower_delay / (dt * sensor.scan_every) = {} flows to keep, over the limit of {MAX_DELAYED_FLOWS}",
                count_text(flows)
            ),
        ));
    }
    Ok(())
}

fn validate_formation(sc: &Scenario) -> Result<()> {
    let m = sc.robots.len();
    for (name, list) in [
        ("distances", &sc.formation.distances),
        ("gains", &sc.formation.gains),
    ] {
        for (k, &(i, j, v)) in list.iter().enumerate() {
            let path = format!("formation.{name}[{k}]");
            if i >= m || j >= m || i == j {
                return Err(Error::scenario(
                    path,
                    format!("robot indices must be distinct and below {m} (got {i}, {j})"),
                ));
            }
            positive(&path, v)?;
        }
    }
    Ok(())
}

/// Obstacles, their panel count, and the target and robots among them.
fn validate_world(sc: &Scenario) -> Result<()> {
    if !sc.arena.contains(sc.target.0) {
        return Err(Error::scenario("target", "is outside the arena"));
    }
    let shapes = sc.shapes();
    for (k, (name, shape)) in shapes.iter().enumerate() {
        match shape {
            Shape::Polygon(p) => {
                if p.len() > MAX_PANELS {
                    return Err(Error::scenario(
                        format!("obstacles[{k}].polygon"),
                        format!(
                            "at most {MAX_PANELS} points (each is a panel; got {})",
                            p.len()
                        ),
                    ));
                }
                crate::panel::body::validate_polygon(name, p)
                    .map_err(|e| Error::scenario(format!("obstacles[{k}]"), e.to_string()))?;
            }
            Shape::Circle { radius, .. } => {
                positive(&format!("obstacles[{k}].circle.radius"), *radius)?;
            }
        }
        if let Some(motion) = &sc.obstacles[k].motion {
            motion.validate(&format!("obstacles[{k}]"), &sc.arena)?;
        }
        if let Some(g) = sc.obstacles[k].circulation {
            check_obstacle_circulation(k, g)?;
        }
    }
    let inflation = sc.inflation();
    let panels = estimated_panels(&shapes, inflation, sc.flow.panel_length);
    if panels > MAX_PANELS as f64 {
        return Err(Error::scenario(
            "flow.panel_length",
            format!(
                "{:?} m panels make about {} panels of the inflated obstacles, over the limit of \
                 {MAX_PANELS}; use a larger panel_length",
                sc.flow.panel_length,
                count_text(panels)
            ),
        ));
    }
    for (name, shape) in &shapes {
        if shape.signed_distance(sc.target.0) < inflation {
            return Err(Error::scenario(
                "target",
                format!("lies inside {name} or closer to it than the inflation ({inflation:.3} m)"),
            ));
        }
    }
    for (r, pose) in sc.robots.iter().enumerate() {
        if !sc.arena.contains(pose.position) {
            return Err(Error::scenario(
                format!("robots[{r}]"),
                "is outside the arena",
            ));
        }
        for (name, shape) in &shapes {
            if shape.signed_distance(pose.position) < sc.robot_radius {
                return Err(Error::scenario(
                    format!("robots[{r}]"),
                    format!("robot body overlaps {name}"),
                ));
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::{Value, json};

    /// The minimal scenario with `section.key` (or the top-level `key`) set to `value`.
    fn with(section: Option<&str>, key: &str, value: Value) -> String {
        let mut v = json!({"target": [1.2, 3.0], "robots": [[1.2, 0.3, 1.57]], "obstacles": []});
        match section {
            Some(s) => v[s] = json!({ key: value }),
            None => v[key] = value,
        }
        v.to_string()
    }

    #[test]
    fn size_bounds_name_their_field() {
        let n = MAX_PANELS + 1;
        let circle: Vec<Value> = (0..n)
            .map(|k| {
                let a = std::f64::consts::TAU * k as f64 / n as f64;
                json!([1.2 + 0.2 * a.cos(), 1.7 + 0.2 * a.sin()])
            })
            .collect();
        let robots: Vec<Value> = (0..=MAX_ROBOTS)
            .map(|k| json!([0.1 + 0.02 * k as f64, 0.3, 0.0]))
            .collect();
        for (text, path) in [
            (
                with(None, "obstacles", json!([{ "polygon": circle }])),
                "obstacles[0].polygon",
            ),
            (with(None, "robots", json!(robots)), "robots"),
            (
                with(Some("flow"), "panel_length", json!(1e-300)),
                "flow.panel_length",
            ),
            (
                with(Some("sensor"), "resolution_deg", json!(1e-300)),
                "sensor.resolution_deg",
            ),
            (
                with(Some("sensor"), "scan_every", json!(4_000_000_000u32)),
                "sensor.scan_every",
            ),
            (with(Some("sim"), "dt", json!(1e-300)), "sim.max_time"),
            (
                with(Some("sim"), "follower_delay", json!(1e300)),
                "sim.follower_delay",
            ),
        ] {
            let err = Scenario::from_json(&text).expect_err(path).to_string();
            assert!(err.contains(path), "{path}: {err}");
        }
    }
}
