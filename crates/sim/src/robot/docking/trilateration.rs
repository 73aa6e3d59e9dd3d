//! Where the waiting robot is, from the signal strength of its guides.

use std::collections::VecDeque;

use super::geometry::*;

/// Range-only localisation of a fixed point from (position, range) samples taken
/// while moving: a linear least-squares solve of the differenced range equations,
/// refined by Gauss-Newton on the ranges themselves. Only the latest `capacity`
/// samples are kept, so a target that was nudged is found again.
#[derive(Clone, Debug)]
pub struct Trilateration {
    samples: VecDeque<([f64; 2], f64)>,
    capacity: usize,
    min_spread: f64,
}

impl Trilateration {
    /// Keeps up to `capacity` samples; trusts an estimate only when the sample
    /// positions spread at least `min_spread` metres (standard deviation) in their
    /// narrowest direction, since collinear samples cannot tell the target from its
    /// mirror image.
    pub fn new(capacity: usize, min_spread: f64) -> Self {
        Self {
            samples: VecDeque::with_capacity(capacity),
            capacity: capacity.max(3),
            min_spread,
        }
    }

    /// Adds the range measured at odometry position `at`.
    pub fn add(&mut self, at: [f64; 2], range: f64) {
        if self.samples.len() == self.capacity {
            self.samples.pop_front();
        }
        self.samples.push_back((at, range));
    }

    /// Samples held.
    pub fn len(&self) -> usize {
        self.samples.len()
    }

    /// Whether no sample is held.
    pub fn is_empty(&self) -> bool {
        self.samples.is_empty()
    }

    /// The narrowest spread of the sample positions, metres (the square root of the
    /// smaller eigenvalue of their covariance).
    pub fn spread(&self) -> f64 {
        let (_, cov) = self.moments();
        let (a, b, c) = (cov[0], cov[1], cov[2]);
        let smaller = (a + c) / 2.0 - (((a - c) / 2.0).powi(2) + b * b).sqrt();
        smaller.max(0.0).sqrt()
    }

    /// The target's position, or `None` while the samples are too few or too nearly
    /// collinear, or do not agree with any single point.
    pub fn estimate(&self) -> Option<[f64; 2]> {
        if self.samples.len() < 3 || self.spread() < self.min_spread {
            return None;
        }
        let mut c = self.linear_solve()?;
        for _ in 0..5 {
            c = self.gauss_newton_step(c)?;
        }
        let n = self.samples.len() as f64;
        let rms = (self
            .samples
            .iter()
            .map(|(p, r)| (distance(*p, c) - r).powi(2))
            .sum::<f64>()
            / n)
            .sqrt();
        (rms < 0.03).then_some(c)
    }

    /// Mean position and covariance (xx, xy, yy) of the samples.
    fn moments(&self) -> ([f64; 2], [f64; 3]) {
        let n = self.samples.len().max(1) as f64;
        let mean = self
            .samples
            .iter()
            .fold([0.0; 2], |m, (p, _)| add(m, scale(*p, 1.0 / n)));
        let mut cov = [0.0; 3];
        for (p, _) in &self.samples {
            let d = sub(*p, mean);
            cov[0] += d[0] * d[0] / n;
            cov[1] += d[0] * d[1] / n;
            cov[2] += d[1] * d[1] / n;
        }
        (mean, cov)
    }

    /// `|p_i - c|^2 = r_i^2`, minus its mean over the samples, is linear in `c`:
    /// `2 (p_i - mean p) . c = (|p_i|^2 - mean |p|^2) - (r_i^2 - mean r^2)`.
    fn linear_solve(&self) -> Option<[f64; 2]> {
        let n = self.samples.len() as f64;
        let (mean, _) = self.moments();
        let mean_p2 = self.samples.iter().map(|(p, _)| dot(*p, *p)).sum::<f64>() / n;
        let mean_r2 = self.samples.iter().map(|(_, r)| r * r).sum::<f64>() / n;
        let (mut m, mut rhs) = ([0.0; 3], [0.0; 2]);
        for (p, r) in &self.samples {
            let d = scale(sub(*p, mean), 2.0);
            let b = (dot(*p, *p) - mean_p2) - (r * r - mean_r2);
            m[0] += d[0] * d[0];
            m[1] += d[0] * d[1];
            m[2] += d[1] * d[1];
            rhs[0] += d[0] * b;
            rhs[1] += d[1] * b;
        }
        solve2(m, rhs)
    }

    fn gauss_newton_step(&self, c: [f64; 2]) -> Option<[f64; 2]> {
        let (mut m, mut rhs) = ([0.0; 3], [0.0; 2]);
        for (p, r) in &self.samples {
            let d = sub(c, *p);
            let dist = norm(d).max(1e-6);
            let j = scale(d, 1.0 / dist);
            let residual = dist - r;
            m[0] += j[0] * j[0];
            m[1] += j[0] * j[1];
            m[2] += j[1] * j[1];
            rhs[0] -= j[0] * residual;
            rhs[1] -= j[1] * residual;
        }
        solve2(m, rhs).map(|step| add(c, step))
    }
}

/// Solves the symmetric 2x2 system `[[m0, m1], [m1, m2]] x = rhs`.
pub(super) fn solve2(m: [f64; 3], rhs: [f64; 2]) -> Option<[f64; 2]> {
    let det = m[0] * m[2] - m[1] * m[1];
    if det.abs() < 1e-12 {
        return None;
    }
    Some([
        (m[2] * rhs[0] - m[1] * rhs[1]) / det,
        (m[0] * rhs[1] - m[1] * rhs[0]) / det,
    ])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trilateration_finds_a_point_from_noiseless_ranges_on_an_arc() {
        let target = [0.83, -0.41];
        let mut t = Trilateration::new(40, 0.01);
        for k in 0..8 {
            let a = k as f64 * 0.2;
            let at = [0.15 * a.sin(), 0.15 * (1.0 - a.cos())];
            t.add(at, distance(at, target));
        }
        let e = t.estimate().expect("an arc gives geometry");
        assert!(distance(e, target) < 0.01, "{e:?}");
    }

    #[test]
    fn trilateration_refuses_collinear_samples() {
        let target = [0.5, 0.3];
        let mut t = Trilateration::new(40, 0.01);
        for k in 0..10 {
            let at = [k as f64 * 0.03, k as f64 * 0.01];
            t.add(at, distance(at, target));
        }
        assert!(t.spread() < 1e-9);
        assert_eq!(t.estimate(), None);
    }
}
