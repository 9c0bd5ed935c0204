//! The tracker's motion estimates from synthetic laser scans: the spin of a square and of an
//! ellipse, a disc whose spin cannot be seen, and a square that translates without spinning,
//! each without noise and with the URG-04LX's 1 cm range noise (fixed seeds).

use glam::DVec2;
use panelnav::geometry::{Arena, P2, Shape};
use panelnav::rng::Rng;
use panelnav::sensor::laser::{self, Hit, LaserSpec};
use panelnav::sensor::tracker::{
    ContourTracker, STILL_BELOW_RADPS, TRACK_SCANS, TrackedMotion, register,
};
use panelnav::sensor::{SensorSpec, TRACK_CLUSTER_GAP_M};
use panelnav::sim::presets;

/// The simulation's scan period: a scan every 10 steps of 0.05 s (s).
const SCAN_PERIOD_S: f64 = 0.5;
/// Scans each test feeds the tracker: the fit window filled, then some.
const SCANS: usize = 12;

/// The gap that splits hits into clusters, as the simulation sets it: paper-fig4's inflation
/// (robot radius and safety margin), at least [`TRACK_CLUSTER_GAP_M`].
fn cluster_gap_m() -> f64 {
    presets::preset("paper-fig4")
        .expect("preset")
        .inflation()
        .max(TRACK_CLUSTER_GAP_M)
}

/// A rigid mover: `outline` (about the origin) turned by `omega * t` and carried to
/// `start + velocity * t`.
struct Mover {
    outline: Vec<DVec2>,
    start: DVec2,
    velocity: DVec2,
    omega: f64,
}

impl Mover {
    fn shape_at(&self, t: f64) -> Shape {
        let rot = DVec2::from_angle(self.omega * t);
        let c = self.start + self.velocity * t;
        Shape::Polygon(self.outline.iter().map(|&p| c + rot.rotate(p)).collect())
    }

    fn truth(&self, t: f64) -> (DVec2, f64) {
        (self.start + self.velocity * t, self.omega)
    }
}

fn square(half: f64) -> Vec<DVec2> {
    [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
        .iter()
        .map(|&(x, y)| half * DVec2::new(x, y))
        .collect()
}

/// An ellipse of half-axes `a` and `b` as a 96-gon, its `a` axis turned `angle` from x.
fn ellipse(a: f64, b: f64, angle: f64) -> Vec<DVec2> {
    let rot = DVec2::from_angle(angle);
    (0..96)
        .map(|k| {
            let t = std::f64::consts::TAU * k as f64 / 96.0;
            rot.rotate(DVec2::new(a * t.cos(), b * t.sin()))
        })
        .collect()
}

fn arena() -> Arena {
    Arena {
        min: P2(DVec2::new(-1.0, -1.0)),
        max: P2(DVec2::new(5.0, 5.0)),
    }
}

/// The laser's obstacle hits on `shape` from `eye`, looking at it with the default scanner
/// (0.36 degree step) and a 120 degree cone, with range noise `noise_m`.
fn hits(shape: &Shape, eye: DVec2, noise_m: f64, rng: &mut Rng) -> Vec<DVec2> {
    let spec = LaserSpec {
        noise_std_m: noise_m,
        cone: 120f64.to_radians(),
        ..LaserSpec::from(&SensorSpec::default())
    };
    let aim = match shape {
        Shape::Polygon(p) => panelnav::geometry::centroid(p),
        Shape::Circle { center, .. } => *center,
    };
    let scan = laser::scan(
        &spec,
        eye,
        (aim - eye).to_angle(),
        aim,
        std::slice::from_ref(shape),
        &arena(),
        rng,
    );
    scan.rays
        .iter()
        .filter(|r| matches!(r.hit, Hit::Obstacle(_)))
        .map(|r| r.end(scan.origin))
        .collect()
}

/// The eye at scan `k`: 1.3 m below the mover's start, walking slowly right and up, so the
/// hits slide over the surface from scan to scan.
fn eye(start: DVec2, k: usize) -> DVec2 {
    start + DVec2::new(-0.2 + 0.02 * k as f64, -1.3 + 0.01 * k as f64)
}

/// Feed `SCANS` scans of `mover` to a tracker; the tracker's motion of it at the last scan,
/// the time of that scan, and every scan's hits.
fn track(mover: &Mover, noise_m: f64, seed: u64) -> (TrackedMotion, f64, Vec<Vec<DVec2>>) {
    let mut rng = Rng::new(seed);
    let mut tracker = ContourTracker::new();
    let mut scans = Vec::new();
    for k in 0..SCANS {
        let t = k as f64 * SCAN_PERIOD_S;
        let h = hits(&mover.shape_at(t), eye(mover.start, k), noise_m, &mut rng);
        assert!(h.len() > 30, "scan {k} sees {} hits", h.len());
        tracker.observe(t, &h, cluster_gap_m());
        scans.push(h);
    }
    let t = (SCANS - 1) as f64 * SCAN_PERIOD_S;
    let hull = match mover.shape_at(t) {
        Shape::Polygon(p) => p,
        Shape::Circle { .. } => unreachable!("movers are polygons here"),
    };
    (tracker.motion_of(&hull), t, scans)
}

/// The largest error of the estimated wall velocity over the mover's outline at `t` (m/s).
fn wall_velocity_error(mover: &Mover, est: &TrackedMotion, t: f64) -> f64 {
    let (c, omega) = mover.truth(t);
    let Shape::Polygon(outline) = mover.shape_at(t) else {
        unreachable!()
    };
    outline
        .iter()
        .map(|&p| {
            let truth = mover.velocity + omega * DVec2::new(-(p - c).y, (p - c).x);
            (est.wall_velocity(p) - truth).length()
        })
        .fold(0.0, f64::max)
}

#[test]
fn a_spinning_square_gets_its_angular_velocity() {
    let mover = Mover {
        outline: square(0.15),
        start: DVec2::new(1.5, 2.0),
        velocity: DVec2::new(0.04, -0.02),
        omega: 0.2,
    };
    // Tolerances: noiseless, the fit's error is the registration's (a few mrad per scan at
    // most); with 1 cm noise, within a quarter of the spin.
    for (noise, seed, omega_tol, wall_tol) in [(0.0, 1, 0.01, 0.01), (0.01, 7, 0.05, 0.02)] {
        let (est, t, _) = track(&mover, noise, seed);
        assert!(
            (est.angular_velocity_radps - mover.omega).abs() < omega_tol,
            "noise {noise}: omega {} against {}",
            est.angular_velocity_radps,
            mover.omega
        );
        let err = wall_velocity_error(&mover, &est, t);
        assert!(
            err < wall_tol,
            "noise {noise}: wall velocity off by {err} m/s ({est:?})"
        );
    }
}

/// A 3:1 ellipse: noiseless, its spin within 0.01 rad/s; with 1 cm noise its visible part
/// departs from a circle by about half the noise, so its spin is only just observable: over
/// ten seeds every estimate turns the right way and their mean is within 0.04 rad/s.
#[test]
fn a_spinning_ellipse_gets_its_angular_velocity() {
    let mover = Mover {
        outline: ellipse(0.25, 0.08, 0.8),
        start: DVec2::new(1.5, 2.0),
        velocity: DVec2::new(-0.03, 0.0),
        omega: -0.15,
    };
    let (est, _, _) = track(&mover, 0.0, 2);
    assert!(
        (est.angular_velocity_radps - mover.omega).abs() < 0.01,
        "noiseless: omega {} against {}",
        est.angular_velocity_radps,
        mover.omega
    );
    let noisy: Vec<f64> = (20..30)
        .map(|seed| track(&mover, 0.01, seed).0.angular_velocity_radps)
        .collect();
    assert!(noisy.iter().all(|&w| w < 0.0), "{noisy:?}");
    let mean = noisy.iter().sum::<f64>() / noisy.len() as f64;
    assert!((mean - mover.omega).abs() < 0.04, "mean {mean}: {noisy:?}");
}

/// A disc (a 96-gon of radius 0.18 m) spinning at 0.5 rad/s while it translates: the spin
/// cannot be seen, so the tracker gives none, and the translation it gives is exactly that
/// of the translation-only registration's fit over the last [`TRACK_SCANS`] scans.
#[test]
fn a_disc_gets_no_spin_and_the_translation_alone() {
    let mover = Mover {
        outline: ellipse(0.18, 0.18, 0.0),
        start: DVec2::new(1.5, 2.0),
        velocity: DVec2::new(0.05, 0.01),
        omega: 0.5,
    };
    for (noise, seed) in [(0.0, 3), (0.01, 9)] {
        let (est, _, scans) = track(&mover, noise, seed);
        assert_eq!(est.angular_velocity_radps, 0.0, "noise {noise}: {est:?}");
        // The translation-only tracker: registration shifts summed from the first centroid,
        // and the least-squares slope of the last positions.
        let first = scans[0].iter().sum::<DVec2>() / scans[0].len() as f64;
        let mut positions = vec![first];
        for w in scans.windows(2) {
            let last = *positions.last().expect("one");
            positions.push(last + register(&w[0], &w[1]));
        }
        let window: Vec<(f64, DVec2)> = positions
            .iter()
            .enumerate()
            .skip(SCANS - TRACK_SCANS)
            .map(|(k, &p)| (k as f64 * SCAN_PERIOD_S, p))
            .collect();
        let n = window.len() as f64;
        let t_mean = window.iter().map(|s| s.0).sum::<f64>() / n;
        let p_mean = window.iter().map(|s| s.1).sum::<DVec2>() / n;
        let (mut num, mut den) = (DVec2::ZERO, 0.0);
        for &(t, p) in &window {
            num += (t - t_mean) * (p - p_mean);
            den += (t - t_mean) * (t - t_mean);
        }
        assert_eq!(est.velocity_mps, num / den, "noise {noise}");
        assert!(
            (est.velocity_mps - mover.velocity).length() < if noise > 0.0 { 0.03 } else { 0.005 },
            "noise {noise}: {est:?}"
        );
    }
}

#[test]
fn a_translating_square_gets_no_spin() {
    let mover = Mover {
        outline: square(0.15),
        start: DVec2::new(1.5, 2.0),
        velocity: DVec2::new(0.06, 0.03),
        omega: 0.0,
    };
    // The velocity's tolerance with noise is the translation-only fit's: 1 cm noise moves it
    // by up to about 2 cm/s over six scans.
    for (noise, seed, v_tol) in [
        (0.0, 4, 0.005),
        (0.01, 10, 0.03),
        (0.01, 11, 0.03),
        (0.01, 12, 0.03),
    ] {
        let (est, _, _) = track(&mover, noise, seed);
        assert!(
            est.angular_velocity_radps.abs() < STILL_BELOW_RADPS,
            "noise {noise} seed {seed}: {est:?}"
        );
        assert!(
            (est.velocity_mps - mover.velocity).length() < v_tol,
            "noise {noise} seed {seed}: {est:?}"
        );
    }
}
