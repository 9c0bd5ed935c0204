//! Free flow elements a student places by hand (the first lesson's point vortex and point
//! source, eqs. 4-8): a view of superposition only. They are added to the drawn flow (field,
//! isolines, particles, probe, stagnation points), not to the flow the robots ride, and the
//! panels are not re-solved for them; a scene that uses them has no obstacles.

use super::Session;
use crate::error::{Error, Result};
use crate::panel::{Element, Flow};
use glam::DVec2;
use serde::Serialize;
use serde_json::Value;

/// Most free elements a scene holds.
pub const MAX_FREE_ELEMENTS: usize = 8;
/// Largest strength of a free element (m^2/s), the same bound as an obstacle's circulation.
pub const MAX_FREE_STRENGTH: f64 = 10.0;
/// How close (m) a press must come to an element's centre to pick it.
pub const ELEMENT_PICK_M: f64 = 0.08;

/// What kind of free element.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum ElementKind {
    /// A point vortex; strength: circulation, counter-clockwise positive (the paper's
    /// eqs. 5-6 count clockwise positive).
    Vortex,
    /// A point source; strength: volume flux out (negative: a sink).
    Source,
}

impl ElementKind {
    /// `vortex` or `source`.
    pub fn name(self) -> &'static str {
        match self {
            ElementKind::Vortex => "vortex",
            ElementKind::Source => "source",
        }
    }

    /// The kind called `name` (`vortex` or `source`).
    pub fn from_name(name: &str) -> Result<ElementKind> {
        match name {
            "vortex" => Ok(ElementKind::Vortex),
            "source" => Ok(ElementKind::Source),
            other => Err(Error::InvalidArgument(format!(
                "no element kind '{other}' (vortex, source)"
            ))),
        }
    }
}

/// One free element.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct FreeElement {
    /// Vortex or source.
    pub kind: ElementKind,
    /// Where (m).
    pub position: [f64; 2],
    /// Circulation or flux (m^2/s).
    pub strength: f64,
}

impl FreeElement {
    /// Read an element from JSON `{"kind", "position", "strength"}` (checked).
    pub fn from_json(v: &Value) -> Result<FreeElement> {
        let map = v
            .as_object()
            .ok_or_else(|| Error::InvalidArgument("element: expected an object".into()))?;
        if let Some(k) = map
            .keys()
            .find(|k| !["kind", "position", "strength"].contains(&k.as_str()))
        {
            return Err(Error::InvalidArgument(format!(
                "element: unknown key '{k}'"
            )));
        }
        let bad = |what: &str| Error::InvalidArgument(format!("element: expected {what}"));
        let kind = ElementKind::from_name(
            v.get("kind")
                .and_then(Value::as_str)
                .ok_or_else(|| bad("a kind"))?,
        )?;
        let position = match v
            .get("position")
            .and_then(Value::as_array)
            .map(Vec::as_slice)
        {
            Some([x, y]) => [
                x.as_f64().ok_or_else(|| bad("[x, y]"))?,
                y.as_f64().ok_or_else(|| bad("[x, y]"))?,
            ],
            _ => return Err(bad("a position [x, y]")),
        };
        let strength = v
            .get("strength")
            .and_then(Value::as_f64)
            .ok_or_else(|| bad("a strength"))?;
        let e = FreeElement {
            kind,
            position,
            strength,
        };
        e.check()?;
        Ok(e)
    }

    /// The element's position as a vector.
    pub fn at(&self) -> DVec2 {
        DVec2::from_array(self.position)
    }

    /// The flow element it adds.
    pub fn element(&self) -> Element {
        match self.kind {
            ElementKind::Vortex => Element::PointVortex {
                pos: self.at(),
                gamma: self.strength,
            },
            ElementKind::Source => Element::PointSource {
                pos: self.at(),
                q: self.strength,
            },
        }
    }

    fn check(&self) -> Result<()> {
        if !self.strength.is_finite() || self.strength.abs() > MAX_FREE_STRENGTH {
            return Err(Error::InvalidArgument(format!(
                "a {}'s strength is a number from -{MAX_FREE_STRENGTH} to {MAX_FREE_STRENGTH} m²/s (got {})",
                self.kind.name(),
                self.strength
            )));
        }
        if !self.at().is_finite() {
            return Err(Error::InvalidArgument(format!(
                "a {}'s position must be finite",
                self.kind.name()
            )));
        }
        Ok(())
    }
}

/// The free elements of a session and the flow drawn with them.
#[derive(Clone, Debug, Default)]
pub struct FreeElements {
    list: Vec<FreeElement>,
    /// The simulation's flow plus the elements, for the planner solve count it was made from.
    drawn: Option<(usize, Flow)>,
}

impl FreeElements {
    /// The elements, in the order they were added.
    pub fn list(&self) -> &[FreeElement] {
        &self.list
    }
}

impl Session {
    /// The free elements placed by hand.
    pub fn free_elements(&self) -> &[FreeElement] {
        self.elements.list()
    }

    /// Replace every free element (a lesson step's scene); refused as a whole if any is bad.
    pub fn set_free_elements(&mut self, list: Vec<FreeElement>) -> Result<()> {
        if list.len() > MAX_FREE_ELEMENTS {
            return Err(Error::InvalidArgument(format!(
                "at most {MAX_FREE_ELEMENTS} free elements"
            )));
        }
        for e in &list {
            e.check()?;
        }
        self.elements.list = list;
        self.elements_changed();
        Ok(())
    }

    /// Add a free element of `kind` and `strength` at `at` (clamped into the arena); it becomes
    /// the keyboard selection. Returns its index.
    pub fn add_free_element(
        &mut self,
        kind: ElementKind,
        at: DVec2,
        strength: f64,
    ) -> Result<usize> {
        if self.elements.list.len() >= MAX_FREE_ELEMENTS {
            return Err(Error::InvalidArgument(format!(
                "at most {MAX_FREE_ELEMENTS} free elements"
            )));
        }
        let a = &self.sim.scenario().arena;
        let e = FreeElement {
            kind,
            position: at.clamp(a.min.0, a.max.0).to_array(),
            strength,
        };
        e.check()?;
        self.elements.list.push(e);
        let k = self.elements.list.len() - 1;
        self.set_focus(Some(super::Focus::Element(k)));
        self.elements_changed();
        Ok(k)
    }

    /// Set free element `k`'s strength (m^2/s).
    pub fn set_free_strength(&mut self, k: usize, strength: f64) -> Result<()> {
        let mut e = *self
            .elements
            .list
            .get(k)
            .ok_or_else(|| Error::InvalidArgument(format!("no element {k}")))?;
        e.strength = strength;
        e.check()?;
        self.elements.list[k] = e;
        self.elements_changed();
        Ok(())
    }

    /// Move free element `k` to `at`, kept inside the arena.
    pub fn move_free_element(&mut self, k: usize, at: DVec2) -> Result<()> {
        let a = &self.sim.scenario().arena;
        let at = at.clamp(a.min.0, a.max.0);
        let e = self
            .elements
            .list
            .get_mut(k)
            .ok_or_else(|| Error::InvalidArgument(format!("no element {k}")))?;
        if !at.is_finite() {
            return Err(Error::InvalidArgument(
                "an element's position must be finite".into(),
            ));
        }
        e.position = at.to_array();
        self.elements_changed();
        Ok(())
    }

    /// Remove free element `k`.
    pub fn remove_free_element(&mut self, k: usize) -> Result<()> {
        if k >= self.elements.list.len() {
            return Err(Error::InvalidArgument(format!("no element {k}")));
        }
        self.elements.list.remove(k);
        self.set_focus(None);
        self.elements_changed();
        Ok(())
    }

    /// The free element under `p`, if any (the nearest within [`ELEMENT_PICK_M`]).
    pub fn pick_element(&self, p: DVec2) -> Option<usize> {
        self.elements
            .list
            .iter()
            .enumerate()
            .map(|(k, e)| (k, e.at().distance(p)))
            .filter(|(_, d)| *d < ELEMENT_PICK_M)
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(k, _)| k)
    }

    fn elements_changed(&mut self) {
        self.elements.drawn = None;
        self.elements_version = self.elements_version.wrapping_add(1);
        self.topology_stale();
        // Built now, so that read-outs between frames see the new flow.
        self.drawn_flow();
    }

    /// The flow the picture shows: the simulation's, plus the free elements when there are
    /// any. Rebuilt only when the simulation re-planned or the elements changed.
    pub fn drawn_flow(&mut self) -> &Flow {
        if self.elements.list.is_empty() {
            return self.sim.flow();
        }
        let solves = self.sim.planner().solves;
        if self
            .elements
            .drawn
            .as_ref()
            .is_none_or(|(s, _)| *s != solves)
        {
            let mut flow = self.sim.flow().clone();
            flow.elements
                .extend(self.elements.list.iter().map(FreeElement::element));
            self.elements.drawn = Some((solves, flow));
        }
        match &self.elements.drawn {
            Some((_, flow)) => flow,
            None => self.sim.flow(),
        }
    }

    /// The drawn flow as last built (see [`Session::drawn_flow`]), without rebuilding it.
    pub fn drawn_flow_cached(&self) -> &Flow {
        match &self.elements.drawn {
            Some((_, flow)) if !self.elements.list.is_empty() => flow,
            _ => self.sim.flow(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::scenario::Scenario;

    fn empty() -> Session {
        let sc = Scenario::from_json(
            r#"{"target": [1.2, 2.8], "robots": [[1.2, 0.3, 1.57]], "obstacles": [],
                "flow": {"freestream_dir": [0, 1]}}"#,
        )
        .unwrap();
        Session::new(sc, None).unwrap()
    }

    #[test]
    fn a_vortex_adds_to_the_drawn_flow_only() {
        let mut s = empty();
        let p = DVec2::new(1.5, 1.5);
        let before = s.drawn_flow().velocity(p);
        let k = s
            .add_free_element(ElementKind::Vortex, DVec2::new(1.2, 1.5), 0.5)
            .unwrap();
        assert_eq!(k, 0);
        assert_eq!(s.focus(), Some(super::super::Focus::Element(0)));
        let after = s.drawn_flow().velocity(p);
        // A counter-clockwise vortex 0.3 m to the left moves the fluid up here: +Γ/(2πr).
        let expected = 0.5 / (std::f64::consts::TAU * 0.3);
        assert!(
            ((after - before).y - expected).abs() < 1e-12,
            "{after} {before}"
        );
        assert!((after - before).x.abs() < 1e-12);
        // The robots' flow does not have it.
        assert!((s.sim.flow().velocity(p) - before).length() < 1e-12);
        s.set_free_strength(0, -0.5).unwrap();
        assert!(((s.drawn_flow().velocity(p) - before).y + expected).abs() < 1e-12);
        assert!(s.set_free_strength(0, 11.0).is_err());
        assert!(s.set_free_strength(0, f64::NAN).is_err());
        assert_eq!(s.free_elements()[0].strength, -0.5);
        s.move_free_element(0, DVec2::new(-5.0, 1.5)).unwrap();
        assert_eq!(
            s.free_elements()[0].position,
            [0.0, 1.5],
            "kept in the arena"
        );
        assert_eq!(s.pick_element(DVec2::new(0.03, 1.5)), Some(0));
        assert_eq!(s.pick_element(DVec2::new(0.3, 1.5)), None);
        s.remove_free_element(0).unwrap();
        assert!((s.drawn_flow().velocity(p) - before).length() < 1e-12);
    }

    #[test]
    fn at_most_eight_and_each_checked() {
        let mut s = empty();
        for k in 0..MAX_FREE_ELEMENTS {
            s.add_free_element(ElementKind::Source, DVec2::new(0.2 * k as f64, 1.0), 0.1)
                .unwrap();
        }
        assert!(
            s.add_free_element(ElementKind::Source, DVec2::ONE, 0.1)
                .is_err()
        );
        let bad = vec![FreeElement {
            kind: ElementKind::Vortex,
            position: [1.0, 1.0],
            strength: 20.0,
        }];
        assert!(s.set_free_elements(bad).is_err());
        assert_eq!(s.free_elements().len(), MAX_FREE_ELEMENTS, "kept");
    }
}
