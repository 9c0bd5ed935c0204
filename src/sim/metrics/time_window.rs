//! A time-stamped history that keeps only its last `window_s` seconds.

use std::collections::VecDeque;

/// Samples `(time_s, value)` of the last `window_s` seconds, oldest first.
#[derive(Clone, Debug)]
pub struct TimeWindow<T> {
    window_s: f64,
    samples: VecDeque<(f64, T)>,
}

impl<T> TimeWindow<T> {
    /// An empty history over `window_s` seconds.
    pub fn new(window_s: f64) -> Self {
        TimeWindow {
            window_s,
            samples: VecDeque::new(),
        }
    }

    /// Add a sample at `now_s` and drop those older than the window before it.
    pub fn push(&mut self, now_s: f64, value: T) {
        self.samples.push_back((now_s, value));
        while self
            .samples
            .front()
            .is_some_and(|(t, _)| now_s - t > self.window_s + 1e-9)
        {
            self.samples.pop_front();
        }
    }

    /// The oldest sample kept.
    pub fn oldest(&self) -> Option<&(f64, T)> {
        self.samples.front()
    }

    /// The samples kept, oldest first.
    pub fn iter(&self) -> impl Iterator<Item = &(f64, T)> {
        self.samples.iter()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keeps_exactly_the_window() {
        let mut w = TimeWindow::new(2.0);
        for k in 0..=10 {
            w.push(k as f64 * 0.5, k);
        }
        // Now 5.0 s: samples from 3.0 s on (the edge itself is kept).
        let kept: Vec<i32> = w.iter().map(|s| s.1).collect();
        assert_eq!(kept, vec![6, 7, 8, 9, 10]);
        assert_eq!(w.oldest(), Some(&(3.0, 6)));
    }
}
