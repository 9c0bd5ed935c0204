//! What one frame shows, in world coordinates: borrowed from the simulation, read by the passes.

use crate::geometry::Shape;
use crate::panel::topology::Topology;
use crate::panel::{Body, Flow};
use crate::sensor::Scan;
use crate::session::elements::FreeElement;
use crate::session::ghost::Ghost;
use crate::session::superposition::FieldParts;
use crate::sim::Simulation;
use glam::DVec2;

/// Everything a frame draws, borrowed from the simulation (nothing big is copied per frame).
#[derive(Clone, Debug)]
pub struct Frame<'a> {
    /// The flow to evaluate per pixel.
    pub flow: &'a Flow,
    /// Arena bounds (m).
    pub arena: (DVec2, DVec2),
    /// True obstacles.
    pub obstacles: Vec<Shape>,
    /// Inflated contours the flow was solved for.
    pub contours: &'a [Body],
    /// Remembered laser hits (m).
    pub sensed_points: &'a [DVec2],
    /// Convex hulls of the remembered hits, before inflation.
    pub sensed_hulls: &'a [Vec<DVec2>],
    /// Latest laser scan.
    pub scan: Option<&'a Scan>,
    /// Robot poses `(position, heading)`; the first is the leader.
    pub robots: Vec<(DVec2, f64)>,
    /// Robot radius (m).
    pub robot_radius: f64,
    /// Formation pairs.
    pub formation: Vec<(usize, usize)>,
    /// Trails, one per robot.
    pub trails: &'a [Vec<DVec2>],
    /// Target.
    pub target: DVec2,
    /// Predicted leader path (a streamline from the leader).
    pub predicted: &'a [DVec2],
    /// The parts of the flow the field picture sums (the sum unless a viewer picks parts).
    pub parts: FieldParts,
    /// Stagnation points and dividing streamlines, where a viewer computed them.
    pub topology: Option<&'a Topology>,
    /// The APF ghost leader of the planner comparison, when it is on.
    pub ghost: Option<&'a Ghost>,
    /// Free flow elements placed by hand (drawn as marks; `flow` includes them).
    pub elements: &'a [FreeElement],
    /// The keyboard's selection, as an outline (m) to ring, while the arena has focus.
    pub focus_ring: Option<Vec<DVec2>>,
    /// The particles stand still.
    pub particles_paused: bool,
}

impl<'a> Frame<'a> {
    /// The frame for the simulation's current state. `predicted` is the leader's streamline
    /// (see [`Simulation::predicted_path`]).
    pub fn from_simulation(sim: &'a Simulation, predicted: &'a [DVec2]) -> Frame<'a> {
        let sc = sim.scenario();
        Frame {
            flow: sim.flow(),
            arena: (sc.arena.min.0, sc.arena.max.0),
            obstacles: sc.obstacles.iter().map(|o| o.shape()).collect(),
            contours: sim.bodies(),
            sensed_points: sim.perceived_points(),
            sensed_hulls: sim.sensed_hulls(),
            scan: sim.last_scan(),
            robots: sim.robots().iter().map(|r| (r.position, r.theta)).collect(),
            robot_radius: sc.robot_radius,
            formation: sc
                .formation
                .distances
                .iter()
                .map(|&(i, j, _)| (i, j))
                .collect(),
            trails: sim.trails(),
            target: sc.target.0,
            predicted,
            parts: FieldParts::SUM,
            topology: None,
            ghost: None,
            elements: &[],
            focus_ring: None,
            particles_paused: false,
        }
    }

    /// A frame showing only `flow` in `arena` (benchmarks and tests).
    pub fn of_flow(flow: &'a Flow, arena: (DVec2, DVec2)) -> Frame<'a> {
        Frame {
            flow,
            arena,
            obstacles: Vec::new(),
            contours: &[],
            sensed_points: &[],
            sensed_hulls: &[],
            scan: None,
            robots: Vec::new(),
            robot_radius: 0.0,
            formation: Vec::new(),
            trails: &[],
            target: DVec2::ZERO,
            predicted: &[],
            parts: FieldParts::SUM,
            topology: None,
            ghost: None,
            elements: &[],
            focus_ring: None,
            particles_paused: false,
        }
    }
}
