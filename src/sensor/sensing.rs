//! The robots' sensing: the leader's laser, the perception that remembers its hits (and the
//! proximity ring's), and the tracker that estimates how the seen obstacles move. When a scan
//! is due it turns the [`Surroundings`] into an [`Observation`]; with a known map the
//! observation is the truth itself ([`Observation::known_map`]).

use super::guard::GUARD_RANGE_M;
use super::laser::{self, Hit, LaserSpec, Scan};
use super::observation::{ContourSource, Observation, Surroundings};
use super::perception::Perception;
use super::proximity;
use super::spec::SensorSpec;
use super::tracker::{ContourTracker, TrackedMotion};
use crate::rng::Rng;
use glam::DVec2;

/// Smallest gap that splits the laser's hits into separate tracked obstacles (m).
pub const TRACK_CLUSTER_GAP_M: f64 = 0.05;

/// Sensing state of a run: what the laser, the proximity ring and the tracker have seen.
#[derive(Clone, Debug)]
pub struct Sensing {
    laser: LaserSpec,
    known_map: bool,
    scan_every: u64,
    inflation_m: f64,
    /// Reach of the proximity ring from a robot's centre (m): its radius plus the guard's.
    ring_reach_m: f64,
    perception: Perception,
    tracker: ContourTracker,
    /// Latest motion estimate of each sensed contour, in perception's order.
    motions: Vec<TrackedMotion>,
    /// Some obstacle moves: track the sensed contours, forget what is seen through.
    tracking: bool,
    /// The laser's noise stream.
    rng: Rng,
    last_scan: Option<Scan>,
    world_changed: bool,
}

impl Sensing {
    /// Sensing as `spec` says, the laser's noise drawn from `seed`; perception grows contours
    /// by `inflation_m` with arcs of at most `arc_step_m`, and the proximity ring of a robot of
    /// `robot_radius_m` reaches [`GUARD_RANGE_M`] beyond its body.
    pub fn new(
        spec: &SensorSpec,
        seed: u64,
        inflation_m: f64,
        arc_step_m: f64,
        robot_radius_m: f64,
    ) -> Self {
        Sensing {
            laser: LaserSpec::from(spec),
            known_map: spec.known_map,
            scan_every: u64::from(spec.scan_every),
            inflation_m,
            ring_reach_m: robot_radius_m + GUARD_RANGE_M,
            perception: Perception::new(spec.memory, inflation_m, arc_step_m),
            tracker: ContourTracker::new(),
            motions: Vec::new(),
            // Switched on by the first scan in a world where something moves.
            tracking: false,
            rng: Rng::new(seed),
            last_scan: None,
            // The first call senses.
            world_changed: true,
        }
    }

    /// The true world was edited: the next [`Sensing::observe`] scans, whatever the step.
    pub fn world_edited(&mut self) {
        self.world_changed = true;
    }

    /// Whether [`Sensing::observe`] scans at step `step_index`.
    pub fn scan_due(&self, step_index: u64) -> bool {
        step_index.is_multiple_of(self.scan_every) || self.world_changed
    }

    /// Sense at step `step_index` (time `time_s`): `None` when no scan is due (scans come
    /// every `scan_every` steps, and at once after an edit), else what the sensors see now.
    pub fn observe(
        &mut self,
        around: &Surroundings,
        step_index: u64,
        time_s: f64,
    ) -> Option<Observation> {
        if !self.scan_due(step_index) {
            return None;
        }
        let world_changed = std::mem::take(&mut self.world_changed);
        // An obstacle may be set moving (or stopped) mid-run: sense accordingly.
        if around.moving != self.tracking {
            self.tracking = around.moving;
            self.perception.set_forgetting_seen_through(around.moving);
            self.tracker.clear();
            self.motions.clear();
        }
        if self.known_map {
            return Some(Observation::known_map(
                around.obstacles,
                self.inflation_m,
                world_changed,
            ));
        }
        let leader = around.robots[0];
        let scan = laser::scan(
            &self.laser,
            leader,
            around.leader_theta,
            around.target,
            around.obstacles,
            around.arena,
            &mut self.rng,
        );
        if world_changed && step_index > 0 {
            self.perception.clear();
            self.tracker.clear();
        }
        let touch = proximity::ring_points(around.obstacles, around.robots, self.ring_reach_m);
        self.perception
            .forget_free_near(around.robots, self.ring_reach_m, &touch);
        let contours = if self.tracking {
            // What the robots sense now: the laser's hits and the proximity ring's points.
            let hits: Vec<DVec2> = scan
                .rays
                .iter()
                .filter(|r| matches!(r.hit, Hit::Obstacle(_)))
                .map(|r| r.end(scan.origin))
                .chain(touch.iter().copied())
                .collect();
            self.tracker
                .observe(time_s, &hits, self.inflation_m.max(TRACK_CLUSTER_GAP_M));
            let moving_hits = self.tracker.moving_hits();
            let contours = self
                .perception
                .update_with_motion(&scan, &touch, time_s, &moving_hits);
            self.motions = self
                .perception
                .sensed_hulls()
                .iter()
                .map(|h| self.tracker.motion_of(h))
                .collect();
            contours
        } else {
            self.perception.update_with_touch(&scan, &touch)
        };
        self.last_scan = Some(scan);
        Some(Observation {
            contours,
            source: ContourSource::SensedContours,
            inflation_m: 0.0,
            world_changed,
        })
    }

    /// Whether the contours are the known map's true obstacles.
    pub fn known_map(&self) -> bool {
        self.known_map
    }

    /// Whether the sensing tracks moving obstacles (some obstacle moved at the last scan).
    pub fn tracking(&self) -> bool {
        self.tracking
    }

    /// The tracker's latest motion of each sensed contour (a velocity and a spin about a
    /// centre), in perception's order (empty unless [`Sensing::tracking`] a sensed world).
    pub fn contour_motions(&self) -> &[TrackedMotion] {
        &self.motions
    }

    /// Latest laser scan.
    pub fn last_scan(&self) -> Option<&Scan> {
        self.last_scan.as_ref()
    }

    /// The perception state (remembered points and hulls).
    pub fn perception(&self) -> &Perception {
        &self.perception
    }
}
