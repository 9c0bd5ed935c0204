//! How many particles a device can afford: a controller fed one frame time per frame that
//! grows the particle count while frames keep up and shrinks it when they do not.
//!
//! Frame times come in windows of [`WINDOW_FRAMES`]; at the end of each window the 90th
//! percentile decides: below [`GROW_BELOW_MS`] the budget grows by [`GROW_FACTOR`], above
//! [`SHRINK_ABOVE_MS`] it shrinks by [`SHRINK_FACTOR`], in between it holds. After a shrink
//! it does not grow for [`COOLDOWN_WINDOWS`] windows, so that a device just at its limit does
//! not swing between too many and too few. The page measures the time between animation
//! frames, which cannot drop below the display's refresh interval: on a 60 Hz display a frame
//! that keeps up takes 16.7 ms, hence a growth threshold just above that (17.5 ms) rather than
//! the 12 ms a raw render time would allow.

/// Frames per measurement window.
pub const WINDOW_FRAMES: usize = 30;
/// The budget grows while the window's 90th-percentile frame time is below this (ms).
pub const GROW_BELOW_MS: f64 = 17.5;
/// The budget shrinks when the window's 90th-percentile frame time is above this (ms).
pub const SHRINK_ABOVE_MS: f64 = 22.0;
/// Growth per window that kept up.
pub const GROW_FACTOR: f64 = 1.25;
/// Shrink per window that did not.
pub const SHRINK_FACTOR: f64 = 0.7;
/// Windows without growth after a shrink.
pub const COOLDOWN_WINDOWS: u32 = 3;
/// Fewest particles the budget goes down to.
pub const MIN_BUDGET: u32 = 256;
/// Frame times above this (ms) are not frames but pauses (a hidden tab, a debugger): ignored.
pub const IGNORE_ABOVE_MS: f64 = 1000.0;

/// The particle budget and its measurement window.
#[derive(Clone, Debug, PartialEq)]
pub struct ParticleBudget {
    budget: u32,
    cap: u32,
    window_ms: Vec<f64>,
    cooldown: u32,
}

impl ParticleBudget {
    /// A budget starting at `start` particles, never above `cap` (the particle buffers'
    /// capacity) nor below [`MIN_BUDGET`] (or `cap`, if smaller).
    pub fn new(start: u32, cap: u32) -> ParticleBudget {
        let cap = cap.max(1);
        ParticleBudget {
            budget: start.clamp(MIN_BUDGET.min(cap), cap),
            cap,
            window_ms: Vec::with_capacity(WINDOW_FRAMES),
            cooldown: 0,
        }
    }

    /// Particles to draw now.
    pub fn budget(&self) -> u32 {
        self.budget
    }

    /// The most the budget can reach.
    pub fn cap(&self) -> u32 {
        self.cap
    }

    /// Feed the time one frame took (ms); at the end of a window the budget may change.
    /// Returns the budget after this frame.
    pub fn record_frame(&mut self, frame_ms: f64) -> u32 {
        if !frame_ms.is_finite() || !(0.0..=IGNORE_ABOVE_MS).contains(&frame_ms) {
            return self.budget;
        }
        self.window_ms.push(frame_ms);
        if self.window_ms.len() >= WINDOW_FRAMES {
            let p90 = percentile_90(&mut self.window_ms);
            self.window_ms.clear();
            self.decide(p90);
        }
        self.budget
    }

    fn decide(&mut self, p90_ms: f64) {
        let floor = MIN_BUDGET.min(self.cap);
        if p90_ms > SHRINK_ABOVE_MS {
            self.budget = ((self.budget as f64 * SHRINK_FACTOR) as u32).clamp(floor, self.cap);
            self.cooldown = COOLDOWN_WINDOWS;
        } else if self.cooldown > 0 {
            self.cooldown -= 1;
        } else if p90_ms < GROW_BELOW_MS {
            let grown = (self.budget as f64 * GROW_FACTOR).ceil() as u32;
            self.budget = grown.clamp(floor, self.cap);
        }
    }
}

/// The 90th percentile (nearest rank) of `values`, which it sorts.
fn percentile_90(values: &mut [f64]) -> f64 {
    values.sort_by(f64::total_cmp);
    let rank = (0.9 * values.len() as f64).ceil() as usize;
    values[rank.clamp(1, values.len()) - 1]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn feed(b: &mut ParticleBudget, ms: f64, windows: usize) {
        for _ in 0..windows * WINDOW_FRAMES {
            b.record_frame(ms);
        }
    }

    #[test]
    fn fast_frames_grow_to_the_cap() {
        let mut b = ParticleBudget::new(1000, 262_144);
        feed(&mut b, 1.0, 1);
        assert_eq!(b.budget(), 1250);
        feed(&mut b, 8.0, 40);
        assert_eq!(b.budget(), 262_144);
    }

    #[test]
    fn slow_frames_shrink_to_the_floor_and_growth_waits() {
        let mut b = ParticleBudget::new(65_536, 262_144);
        feed(&mut b, 40.0, 1);
        assert_eq!(b.budget(), 45_875);
        feed(&mut b, 40.0, 30);
        assert_eq!(b.budget(), MIN_BUDGET);
        // Fast again: nothing for the cooldown, then growth.
        feed(&mut b, 5.0, COOLDOWN_WINDOWS as usize);
        assert_eq!(b.budget(), MIN_BUDGET);
        feed(&mut b, 5.0, 1);
        assert_eq!(b.budget(), 320);
    }

    #[test]
    fn frames_in_the_band_hold() {
        let mut b = ParticleBudget::new(5000, 65_536);
        feed(&mut b, 19.0, 10);
        assert_eq!(b.budget(), 5000);
    }

    #[test]
    fn the_decision_uses_the_90th_percentile() {
        // Two slow frames in thirty are below the 90th percentile: still growth.
        let mut b = ParticleBudget::new(1000, 65_536);
        for k in 0..WINDOW_FRAMES {
            b.record_frame(if k < 2 { 50.0 } else { 10.0 });
        }
        assert_eq!(b.budget(), 1250);
        // Four slow frames in thirty are not.
        for k in 0..WINDOW_FRAMES {
            b.record_frame(if k < 4 { 50.0 } else { 10.0 });
        }
        assert_eq!(b.budget(), 875);
    }

    #[test]
    fn pauses_and_nonsense_are_ignored() {
        let mut b = ParticleBudget::new(1000, 65_536);
        for _ in 0..WINDOW_FRAMES * 3 {
            b.record_frame(5000.0);
            b.record_frame(f64::NAN);
            b.record_frame(-1.0);
        }
        assert_eq!(b.budget(), 1000);
        // The start is clamped into [floor, cap].
        assert_eq!(ParticleBudget::new(10, 65_536).budget(), MIN_BUDGET);
        assert_eq!(ParticleBudget::new(1 << 30, 4096).budget(), 4096);
        assert_eq!(ParticleBudget::new(0, 100).budget(), 100);
    }
}
