//! Perception of motion: the laser's hits are clustered scan by scan, each cluster is matched
//! to the track it continues, registered onto that track's last hits (a translation found by
//! iterated nearest neighbours), and given a velocity by a constant-velocity least-squares fit
//! over its last few scans.
//!
//! Registration rather than the centroid of a remembered hull: the hull of a moving obstacle
//! grows and shifts as new sides come into view, while two scans of the same surface line up
//! wherever they overlap. Along a straight wall the motion cannot be seen, and need not be: the
//! flow only feels a wall's normal velocity.

use super::perception::cluster;
use crate::geometry;
use glam::DVec2;
use std::collections::VecDeque;

/// Scans a velocity is fitted over.
pub const TRACK_SCANS: usize = 6;
/// A cluster whose centroid lies farther than this from every track's last hits starts a new
/// track (m).
pub const TRACK_GATE_M: f64 = 0.25;
/// Pairs of hits farther apart than this are left out of a registration (m).
pub const MATCH_DISTANCE_M: f64 = 0.06;
/// Slower estimates than this count as standing still (m/s): registration noise.
pub const STILL_BELOW_MPS: f64 = 0.003;
/// Iterations of the registration.
const REGISTRATION_STEPS: usize = 12;

#[derive(Clone, Debug)]
struct Track {
    /// The hits of its latest scan.
    hits: Vec<DVec2>,
    /// Where the track has moved to, from its first scan (registration offsets summed).
    position: DVec2,
    samples: VecDeque<(f64, DVec2)>,
}

impl Track {
    fn centroid(&self) -> DVec2 {
        mean(&self.hits)
    }

    /// Least-squares slope of the position over the samples (m/s).
    fn velocity(&self) -> DVec2 {
        let n = self.samples.len();
        if n < 2 {
            return DVec2::ZERO;
        }
        let t_mean = self.samples.iter().map(|s| s.0).sum::<f64>() / n as f64;
        let p_mean = self.samples.iter().map(|s| s.1).sum::<DVec2>() / n as f64;
        let (mut num, mut den) = (DVec2::ZERO, 0.0);
        for &(t, p) in &self.samples {
            num += (t - t_mean) * (p - p_mean);
            den += (t - t_mean) * (t - t_mean);
        }
        let v = if den > 0.0 { num / den } else { DVec2::ZERO };
        if v.length() < STILL_BELOW_MPS {
            DVec2::ZERO
        } else {
            v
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

/// The translation that carries `old` onto `new` where they overlap: point-to-line
/// registration (each new hit against the line through its nearest old hit, along the old
/// surface's normal there), iterated; pairs farther than [`MATCH_DISTANCE_M`] left out. Both
/// lists are in scan order, so neighbours give the old surface's direction. A direction the
/// surfaces do not fix (along a straight wall) gets no motion.
pub fn register(old: &[DVec2], new: &[DVec2]) -> DVec2 {
    let mut shift = DVec2::ZERO;
    if old.len() < 2 || new.is_empty() {
        return shift;
    }
    let normals: Vec<DVec2> = (0..old.len())
        .map(|i| {
            let a = old[i.saturating_sub(1)];
            let b = old[(i + 1).min(old.len() - 1)];
            geometry::perp(b - a).normalize_or_zero()
        })
        .collect();
    for _ in 0..REGISTRATION_STEPS {
        // Normal equations of sum ((q - p - shift - step) . n)^2 over the pairs.
        let (mut axx, mut axy, mut ayy, mut b) = (0.0, 0.0, 0.0, DVec2::ZERO);
        for &q in new {
            let Some((d2, k)) = old
                .iter()
                .enumerate()
                .map(|(k, &p)| ((p + shift).distance_squared(q), k))
                .min_by(|a, b| a.0.total_cmp(&b.0))
            else {
                continue;
            };
            if d2 > MATCH_DISTANCE_M * MATCH_DISTANCE_M {
                continue;
            }
            let n = normals[k];
            let r = (q - old[k] - shift).dot(n);
            axx += n.x * n.x;
            axy += n.x * n.y;
            ayy += n.y * n.y;
            b += n * r;
        }
        // A small ridge keeps an unobservable direction at rest instead of undefined.
        let ridge = 1e-6 * (axx + ayy) + 1e-12;
        let (axx, ayy) = (axx + ridge, ayy + ridge);
        let det = axx * ayy - axy * axy;
        if det <= 0.0 {
            break;
        }
        let step = DVec2::new(ayy * b.x - axy * b.y, axx * b.y - axy * b.x) / det;
        shift += step;
        if step.length() < 1e-7 {
            break;
        }
    }
    shift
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
            let track = match nearest.and_then(|(k, _)| old[k].take()) {
                Some(mut t) => {
                    t.position += register(&t.hits, &points);
                    t.hits = points;
                    t
                }
                None => Track {
                    position: c,
                    hits: points,
                    samples: VecDeque::new(),
                },
            };
            let mut track = track;
            track.samples.push_back((time_s, track.position));
            while track.samples.len() > TRACK_SCANS {
                track.samples.pop_front();
            }
            self.tracks.push(track);
        }
    }

    /// This scan's hits on obstacles seen moving: those of every track with a velocity
    /// estimate (at least [`STILL_BELOW_MPS`]).
    pub fn moving_hits(&self) -> Vec<DVec2> {
        self.tracks
            .iter()
            .filter(|t| t.velocity() != DVec2::ZERO)
            .flat_map(|t| t.hits.iter().copied())
            .collect()
    }

    /// The velocity estimate (m/s) of the obstacle a contour (`hull`, before inflation)
    /// stands for: that of the track seen this scan whose hits lie nearest the hull's
    /// centroid, within [`TRACK_GATE_M`] of the hull; still when none is.
    pub fn velocity_of(&self, hull: &[DVec2]) -> DVec2 {
        let c = match hull.len() {
            0 => return DVec2::ZERO,
            1 | 2 => mean(hull),
            _ => geometry::centroid(hull),
        };
        let reach = hull.iter().map(|p| p.distance(c)).fold(0.0, f64::max) + TRACK_GATE_M;
        self.tracks
            .iter()
            .map(|t| (t.centroid().distance(c), t))
            .filter(|(d, _)| *d <= reach)
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .map_or(DVec2::ZERO, |(_, t)| t.velocity())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Hits on the half of a circle facing `eye`.
    fn visible_arc(center: DVec2, radius: f64, eye: DVec2, n: usize) -> Vec<DVec2> {
        let facing = (eye - center).to_angle();
        (0..n)
            .map(|k| {
                let a = facing - 1.3 + 2.6 * k as f64 / (n - 1) as f64;
                center + radius * DVec2::from_angle(a)
            })
            .collect()
    }

    #[test]
    fn registration_recovers_a_translation_of_an_arc() {
        let a = visible_arc(DVec2::new(1.0, 1.0), 0.2, DVec2::new(1.0, 0.0), 60);
        let shift = DVec2::new(0.012, -0.007);
        let b: Vec<DVec2> = a.iter().map(|p| *p + shift).collect();
        assert!((register(&a, &b) - shift).length() < 1e-3);
    }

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
        let est = t.velocity_of(&hull);
        assert!((est - v).length() < 0.004, "{est}");
        assert_eq!(
            t.velocity_of(&visible_arc(still, 0.15, DVec2::ZERO, 20)),
            DVec2::ZERO
        );
    }

    #[test]
    fn a_jump_beyond_the_gate_starts_a_new_track() {
        let mut t = ContourTracker::new();
        let arc = |x: f64| visible_arc(DVec2::new(x, 1.0), 0.1, DVec2::new(x, 0.0), 30);
        t.observe(0.0, &arc(0.5), 0.1);
        t.observe(1.0, &arc(0.5 + TRACK_GATE_M * 2.0), 0.1);
        assert_eq!(t.velocity_of(&arc(0.5 + TRACK_GATE_M * 2.0)), DVec2::ZERO);
    }
}
