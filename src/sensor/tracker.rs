//! Perception of motion: the laser's hits are clustered scan by scan, each cluster is matched
//! to the track it continues and registered onto that track's last hits
//! ([`registration`](super::registration)), and the track is given a rigid motion, a velocity
//! and a spin, by constant-rate least-squares fits over its last few scans.
//!
//! Registration rather than the centroid of a remembered hull: the hull of a moving obstacle
//! grows and shifts as new sides come into view, while two scans of the same surface line up
//! wherever they overlap. Along a straight wall the motion cannot be seen, and need not be: the
//! flow only feels a wall's normal velocity.
//!
//! Each track keeps two chains of registrations from its first scan:
//! - the translation alone ([`register`], point-to-line), summed into a position whose
//!   least-squares slope is the velocity of a track that does not spin;
//! - the rigid motion ([`register_rigid`]: a rotation about the old hits' centroid and a
//!   translation, each new hit against a parabola fitted round its nearest old hit), composed
//!   into a placement (an angle and an offset). The slope of the angle is the track's angular
//!   velocity, zero below [`STILL_BELOW_RADPS`].
//!
//! A rotation shows only where the surface is not round: a disc's spin moves none of its
//! hits. Each scan's hits are fitted with a circle, and where over the track's recent scans
//! they stray from it by no more than [`ROUND_WITHIN_NOISE`](super::registration::ROUND_WITHIN_NOISE)
//! times their own scatter (the laser's noise), or the track is younger than
//! [`ROUND_MIN_SCANS`](super::registration::ROUND_MIN_SCANS), the rigid chain takes the
//! translation alone. The rigid registration also gives up where the normal matrix leaves the
//! rotation too little information of its own once the translation is solved for
//! ([`ROTATION_OBSERVABLE_MIN`](super::registration::ROTATION_OBSERVABLE_MIN)), or on fewer
//! than [`MIN_RIGID_PAIRS`](super::registration::MIN_RIGID_PAIRS) pairs. That share alone
//! cannot tell a disc under noise: the noisy normals give a disc's rotation column 0.07-0.38
//! of its own, a square's 0.4-0.6.
//!
//! A track whose spin is zero moves as the translation chain says, exactly as the tracker did
//! before it saw rotation: a spin below the noise is not worth its extra unknown. A spinning
//! track moves rigidly: the velocity is that of the material point under this scan's centroid,
//! the slope of that point's positions back through the placements, and the wall velocity at
//! `p` is `v + omega x (p - c)` with `c` the centroid ([`TrackedMotion::wall_velocity`]).
//!
//! The slope is the point's mean velocity over the window, which for a body spinning about
//! another point has turned since by `omega` times half the window (0.25 rad at 0.2 rad/s
//! with six scans 0.5 s apart): an error of up to a quarter of that point's rotational speed
//! about the body's own centre, a few mm/s for the centroid of a visible side.

use super::perception::cluster;
pub use super::registration::{
    MATCH_DISTANCE_M, RigidStep, Surface, is_round, register, register_rigid,
};
use crate::geometry;
use glam::DVec2;
use std::collections::VecDeque;

/// Scans a velocity is fitted over.
pub const TRACK_SCANS: usize = 6;
/// A cluster whose centroid lies farther than this from every track's last hits starts a new
/// track (m).
pub const TRACK_GATE_M: f64 = 0.25;
/// Slower estimates than this count as standing still (m/s): registration noise.
pub const STILL_BELOW_MPS: f64 = 0.003;
/// Slower spins than this count as none (rad/s): registration noise.
///
/// With the URG-04LX's 1 cm range noise, a 0.3 m square translating 1.3 m from the laser got
/// spins of sd 0.012 rad/s and at most 0.027 rad/s over 30 seeds (the angle's least-squares
/// slope over [`TRACK_SCANS`] scans 0.5 s apart; `tests/sim/tracking.rs` measures it the same
/// way), and in `bench nav --dynamic --noise 0.01` (50 scenes) a tenth of the non-spinning
/// polygons' contour samples got 0.04 rad/s or more; at 0.06 rad/s (five sd) not a tenth get
/// any. A spin this slow moves the rim of the largest tracked obstacle (0.22 m) at 13 mm/s.
/// Noiseless, still and translating polygons stay below 0.007 rad/s (the `moving-gate` and
/// `swarm-7` presets).
pub const STILL_BELOW_RADPS: f64 = 0.06;

/// How a tracked obstacle moves: a translation and a spin about `center`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TrackedMotion {
    /// Velocity of the point at `center` (m/s).
    pub velocity_mps: DVec2,
    /// Angular velocity, counter-clockwise positive (rad/s).
    pub angular_velocity_radps: f64,
    /// Centre of rotation: the centroid of the track's latest hits (m).
    pub center: DVec2,
}

impl TrackedMotion {
    /// At rest.
    pub const STILL: TrackedMotion = TrackedMotion {
        velocity_mps: DVec2::ZERO,
        angular_velocity_radps: 0.0,
        center: DVec2::ZERO,
    };

    /// Velocity of the wall point `p` (m/s): `v + omega x (p - center)`.
    pub fn wall_velocity(&self, p: DVec2) -> DVec2 {
        self.velocity_mps + self.angular_velocity_radps * geometry::perp(p - self.center)
    }

    /// Neither moves nor spins (estimates below the still thresholds are zero).
    pub fn is_still(&self) -> bool {
        self.velocity_mps == DVec2::ZERO && self.angular_velocity_radps == 0.0
    }
}

/// A rigid placement: `x -> R(angle) x + offset`, from a track's first scan to a later one.
#[derive(Clone, Copy, Debug, Default)]
struct Placement {
    angle_rad: f64,
    offset: DVec2,
}

impl Placement {
    fn apply(&self, x: DVec2) -> DVec2 {
        DVec2::from_angle(self.angle_rad).rotate(x) + self.offset
    }

    fn invert(&self, p: DVec2) -> DVec2 {
        DVec2::from_angle(-self.angle_rad).rotate(p - self.offset)
    }
}

#[derive(Clone, Copy, Debug)]
struct Sample {
    time_s: f64,
    /// The translation chain's position.
    position: DVec2,
    /// The rigid chain's placement.
    placement: Placement,
    /// This scan's hits' stray from their best circle and scatter about their patches (m^2).
    stray2_m2: f64,
    scatter2_m2: f64,
}

#[derive(Clone, Debug)]
struct Track {
    /// The hits of its latest scan.
    hits: Vec<DVec2>,
    /// Where the track has moved to, from its first scan (translations summed).
    position: DVec2,
    /// Where the rigid registrations have carried the first scan's frame.
    placement: Placement,
    /// The latest hits fitted for the rigid registration.
    surface: Surface,
    samples: VecDeque<Sample>,
}

/// Least-squares slope of `points` against time; zero below two distinct times.
fn slope(points: impl Iterator<Item = (f64, DVec2)> + Clone) -> DVec2 {
    let n = points.clone().count();
    if n < 2 {
        return DVec2::ZERO;
    }
    let t_mean = points.clone().map(|s| s.0).sum::<f64>() / n as f64;
    let p_mean = points.clone().map(|s| s.1).sum::<DVec2>() / n as f64;
    let (mut num, mut den) = (DVec2::ZERO, 0.0);
    for (t, p) in points {
        num += (t - t_mean) * (p - p_mean);
        den += (t - t_mean) * (t - t_mean);
    }
    if den > 0.0 { num / den } else { DVec2::ZERO }
}

impl Track {
    fn centroid(&self) -> DVec2 {
        mean(&self.hits)
    }

    /// Least-squares slope of the translation chain's position (m/s), zero below
    /// [`STILL_BELOW_MPS`].
    fn velocity(&self) -> DVec2 {
        let v = slope(self.samples.iter().map(|s| (s.time_s, s.position)));
        if v.length() < STILL_BELOW_MPS {
            DVec2::ZERO
        } else {
            v
        }
    }

    /// Least-squares slope of the rigid chain's angle (rad/s), zero below
    /// [`STILL_BELOW_RADPS`].
    fn angular_velocity(&self) -> f64 {
        let w = slope(
            self.samples
                .iter()
                .map(|s| (s.time_s, DVec2::new(s.placement.angle_rad, 0.0))),
        )
        .x;
        if w.abs() < STILL_BELOW_RADPS { 0.0 } else { w }
    }

    /// The track's motion (see the module docs).
    fn motion(&self) -> TrackedMotion {
        let center = self.centroid();
        let omega = self.angular_velocity();
        if omega == 0.0 {
            return TrackedMotion {
                velocity_mps: self.velocity(),
                angular_velocity_radps: 0.0,
                center,
            };
        }
        // The material point now under the centroid, in the first scan's frame, and where
        // each sample's placement had it.
        let x0 = self.placement.invert(center);
        let v = slope(
            self.samples
                .iter()
                .map(|s| (s.time_s, s.placement.apply(x0))),
        );
        TrackedMotion {
            velocity_mps: if v.length() < STILL_BELOW_MPS {
                DVec2::ZERO
            } else {
                v
            },
            angular_velocity_radps: omega,
            center,
        }
    }
}

fn mean(points: &[DVec2]) -> DVec2 {
    if points.is_empty() {
        DVec2::ZERO
    } else {
        points.iter().sum::<DVec2>() / points.len() as f64
    }
}

/// Tracks of the obstacles the laser sees.
#[derive(Clone, Debug, Default)]
pub struct ContourTracker {
    tracks: Vec<Track>,
}

impl ContourTracker {
    /// No tracks yet.
    pub fn new() -> Self {
        Self::default()
    }

    /// Forget every track.
    pub fn clear(&mut self) {
        self.tracks.clear();
    }

    /// Take in one scan's obstacle hits at `time_s`, clustered with `gap_m`. Each cluster
    /// continues the nearest track within [`TRACK_GATE_M`] (each track at most once); the
    /// others start new tracks, and tracks not seen in this scan end.
    pub fn observe(&mut self, time_s: f64, hits: &[DVec2], gap_m: f64) {
        let clusters: Vec<Vec<DVec2>> = cluster(hits, gap_m)
            .into_iter()
            .map(|idx| idx.into_iter().map(|i| hits[i]).collect())
            .collect();
        let mut old: Vec<Option<Track>> = std::mem::take(&mut self.tracks)
            .into_iter()
            .map(Some)
            .collect();
        for points in clusters {
            let c = mean(&points);
            let nearest = old
                .iter()
                .enumerate()
                .filter_map(|(k, t)| Some((k, t.as_ref()?.centroid().distance(c))))
                .filter(|&(_, d)| d <= TRACK_GATE_M)
                .min_by(|a, b| a.1.total_cmp(&b.1));
            let surface = Surface::fit(&points);
            let track = match nearest.and_then(|(k, _)| old[k].take()) {
                Some(mut t) => {
                    let shift = register(&t.hits, &points);
                    t.position += shift;
                    // Round within the noise over the window and this scan: no rotation to see.
                    let (stray2, scatter2) = t
                        .samples
                        .iter()
                        .fold((surface.stray2_m2, surface.scatter2_m2), |(a, b), s| {
                            (a + s.stray2_m2, b + s.scatter2_m2)
                        });
                    let round = is_round(stray2, scatter2, t.samples.len() + 1);
                    // The rigid step, or the translation alone where no rotation shows.
                    let rigid = if round {
                        None
                    } else {
                        register_rigid(&t.surface, &points)
                    };
                    let step = rigid.unwrap_or(RigidStep {
                        center: DVec2::ZERO,
                        rotation_rad: 0.0,
                        translation: shift,
                    });
                    t.placement = Placement {
                        angle_rad: t.placement.angle_rad + step.rotation_rad,
                        offset: step.apply(t.placement.offset),
                    };
                    t.hits = points;
                    t
                }
                None => Track {
                    position: c,
                    placement: Placement::default(),
                    hits: points,
                    surface: Surface::default(),
                    samples: VecDeque::new(),
                },
            };
            let mut track = track;
            track.samples.push_back(Sample {
                time_s,
                position: track.position,
                placement: track.placement,
                stray2_m2: surface.stray2_m2,
                scatter2_m2: surface.scatter2_m2,
            });
            track.surface = surface;
            while track.samples.len() > TRACK_SCANS {
                track.samples.pop_front();
            }
            self.tracks.push(track);
        }
    }

    /// This scan's hits on obstacles seen moving: those of every track with a velocity
    /// estimate (at least [`STILL_BELOW_MPS`]) or a spin (at least [`STILL_BELOW_RADPS`]).
    pub fn moving_hits(&self) -> Vec<DVec2> {
        self.tracks
            .iter()
            .filter(|t| t.velocity() != DVec2::ZERO || t.angular_velocity() != 0.0)
            .flat_map(|t| t.hits.iter().copied())
            .collect()
    }

    /// The motion estimate of the obstacle a contour (`hull`, before inflation) stands for:
    /// that of the track seen this scan whose hits lie nearest the hull's centroid, within
    /// [`TRACK_GATE_M`] of the hull; still when none is.
    pub fn motion_of(&self, hull: &[DVec2]) -> TrackedMotion {
        let c = match hull.len() {
            0 => return TrackedMotion::STILL,
            1 | 2 => mean(hull),
            _ => geometry::centroid(hull),
        };
        let reach = hull.iter().map(|p| p.distance(c)).fold(0.0, f64::max) + TRACK_GATE_M;
        self.tracks
            .iter()
            .map(|t| (t.centroid().distance(c), t))
            .filter(|(d, _)| *d <= reach)
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .map_or(TrackedMotion::STILL, |(_, t)| t.motion())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sensor::test_hits::visible_arc;

    #[test]
    fn a_moving_obstacle_seen_from_a_moving_eye_gets_its_velocity() {
        let mut t = ContourTracker::new();
        let v = DVec2::new(0.0175, 0.0);
        let still = DVec2::new(2.0, 2.0);
        for k in 0..10 {
            let time = k as f64 * 0.5;
            // The eye moves too, so the visible arc slides round the obstacle.
            let eye = DVec2::new(1.0 + 0.03 * time, 0.5 + 0.035 * time);
            let center = DVec2::new(0.6, 1.6) + v * time;
            let mut hits = visible_arc(center, 0.2, eye, 80);
            hits.extend(visible_arc(still, 0.15, eye, 40));
            t.observe(time, &hits, 0.1);
        }
        let hull = visible_arc(DVec2::new(0.6, 1.6) + v * 4.5, 0.2, DVec2::ZERO, 20);
        let est = t.motion_of(&hull).velocity_mps;
        assert!((est - v).length() < 0.004, "{est}");
        assert_eq!(
            t.motion_of(&visible_arc(still, 0.15, DVec2::ZERO, 20))
                .velocity_mps,
            DVec2::ZERO
        );
    }

    #[test]
    fn a_jump_beyond_the_gate_starts_a_new_track() {
        let mut t = ContourTracker::new();
        let arc = |x: f64| visible_arc(DVec2::new(x, 1.0), 0.1, DVec2::new(x, 0.0), 30);
        t.observe(0.0, &arc(0.5), 0.1);
        t.observe(1.0, &arc(0.5 + TRACK_GATE_M * 2.0), 0.1);
        assert!(t.motion_of(&arc(0.5 + TRACK_GATE_M * 2.0)).is_still());
    }
}
