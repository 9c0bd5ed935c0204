//! The inter-agent potential of eq. (13) and its analytic gradient.
//!
//! `J = sum a_ij [ln r_ij + d_ij / r_ij^2]`. Its pair term is stationary where
//! `1/r - 2 d/r^3 = 0`, i.e. at `r = sqrt(2 d)`, not at `r = d` as the paper's wording suggests;
//! to hold a side of `D` metres we use `d_ij = D_ij^2 / 2`.

use glam::DVec2;

/// One pair term of eq. (13).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pair {
    /// First robot.
    pub i: usize,
    /// Second robot.
    pub j: usize,
    /// Desired side `D_ij` (m).
    pub distance_m: f64,
    /// Gain `a_ij`.
    pub gain: f64,
}

/// The formation potential over all listed pairs.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FormationPotential {
    /// Pairs with a positive gain and a desired distance.
    pub pairs: Vec<Pair>,
}

impl FormationPotential {
    /// Pairs from `(i, j, D_ij)` and `(i, j, a_ij)` lists; a pair needs both to take part.
    pub fn new(distances: &[(usize, usize, f64)], gains: &[(usize, usize, f64)]) -> Self {
        let key = |i: usize, j: usize| (i.min(j), i.max(j));
        let pairs = distances
            .iter()
            .filter_map(|&(i, j, d)| {
                gains
                    .iter()
                    .find(|g| key(g.0, g.1) == key(i, j))
                    .map(|g| Pair {
                        i,
                        j,
                        distance_m: d,
                        gain: g.2,
                    })
            })
            .collect();
        FormationPotential { pairs }
    }

    /// `J(p)` of eq. (13).
    pub fn value(&self, positions: &[DVec2]) -> f64 {
        self.pairs
            .iter()
            .map(|p| {
                let r = positions[p.i].distance(positions[p.j]).max(1e-9);
                let d = 0.5 * p.distance_m * p.distance_m;
                p.gain * (r.ln() + d / (r * r))
            })
            .sum()
    }

    /// Gradient of `J` with respect to robot `k`'s position.
    pub fn gradient(&self, positions: &[DVec2], k: usize) -> DVec2 {
        let mut g = DVec2::ZERO;
        for p in &self.pairs {
            let (me, other) = if p.i == k {
                (p.i, p.j)
            } else if p.j == k {
                (p.j, p.i)
            } else {
                continue;
            };
            let w = positions[me] - positions[other];
            let r2 = w.length_squared().max(1e-18);
            let d = 0.5 * p.distance_m * p.distance_m;
            // d/dp_me [ln r + d / r^2] = (1/r^2 - 2 d / r^4) w
            g += p.gain * (1.0 / r2 - 2.0 * d / (r2 * r2)) * w;
        }
        g
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gradient_matches_finite_differences() {
        let f = FormationPotential::new(
            &[(0, 1, 0.35), (0, 2, 0.35), (1, 2, 0.3)],
            &[(0, 1, 4.0), (0, 2, 4.0), (1, 2, 1.0)],
        );
        let pos = vec![
            DVec2::new(0.1, 0.4),
            DVec2::new(-0.2, 0.0),
            DVec2::new(0.25, -0.05),
        ];
        for k in 0..3 {
            let g = f.gradient(&pos, k);
            let h = 1e-7;
            for axis in [DVec2::X, DVec2::Y] {
                let mut plus = pos.clone();
                plus[k] += axis * h;
                let mut minus = pos.clone();
                minus[k] -= axis * h;
                let fd = (f.value(&plus) - f.value(&minus)) / (2.0 * h);
                assert!(
                    (g.dot(axis) - fd).abs() < 1e-5,
                    "robot {k}: {} vs {fd}",
                    g.dot(axis)
                );
            }
        }
    }

    #[test]
    fn pair_term_is_stationary_at_the_requested_side() {
        let f = FormationPotential::new(&[(0, 1, 0.35)], &[(0, 1, 4.0)]);
        let g = f.gradient(&[DVec2::ZERO, DVec2::new(0.35, 0.0)], 0);
        assert!(g.length() < 1e-12);
    }
}
