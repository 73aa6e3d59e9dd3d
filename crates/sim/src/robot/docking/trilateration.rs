//! Where the waiting robot is, from the signal strength of its guides.

use std::collections::VecDeque;

use glam::DVec2;

/// Range-only localisation of a fixed point from (position, range) samples taken
/// while moving: a linear least-squares solve of the differenced range equations,
/// refined by Gauss-Newton on the ranges themselves. Only the latest `capacity`
/// samples are kept, so a target that was nudged is found again.
#[derive(Clone, Debug)]
pub struct Trilateration {
    samples: VecDeque<(DVec2, f64)>,
    capacity: usize,
    min_spread: f64,
    /// The last estimate, kept until a sample comes: the docker asks every step,
    /// and samples come only with the waiting robot's messages.
    cached: Option<Option<DVec2>>,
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
            cached: None,
        }
    }

    /// Adds the range measured at odometry position `at`.
    pub fn add(&mut self, at: DVec2, range: f64) {
        if self.samples.len() == self.capacity {
            self.samples.pop_front();
        }
        self.samples.push_back((at, range));
        self.cached = None;
    }

    /// Forgets every sample, to localise afresh.
    pub fn clear(&mut self) {
        self.samples.clear();
        self.cached = None;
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
    pub fn estimate(&mut self) -> Option<DVec2> {
        if let Some(estimate) = self.cached {
            return estimate;
        }
        let estimate = self.solve();
        self.cached = Some(estimate);
        estimate
    }

    fn solve(&self) -> Option<DVec2> {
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
            .map(|(p, r)| (p.distance(c) - r).powi(2))
            .sum::<f64>()
            / n)
            .sqrt();
        (rms < 0.03).then_some(c)
    }

    /// Mean position and covariance (xx, xy, yy) of the samples.
    fn moments(&self) -> (DVec2, [f64; 3]) {
        let n = self.samples.len().max(1) as f64;
        let mean = self
            .samples
            .iter()
            .fold(DVec2::ZERO, |m, (p, _)| m + *p * (1.0 / n));
        let mut cov = [0.0; 3];
        for (p, _) in &self.samples {
            let d = *p - mean;
            cov[0] += d.x * d.x / n;
            cov[1] += d.x * d.y / n;
            cov[2] += d.y * d.y / n;
        }
        (mean, cov)
    }

    /// `|p_i - c|^2 = r_i^2`, minus its mean over the samples, is linear in `c`:
    /// `2 (p_i - mean p) . c = (|p_i|^2 - mean |p|^2) - (r_i^2 - mean r^2)`.
    fn linear_solve(&self) -> Option<DVec2> {
        let n = self.samples.len() as f64;
        let (mean, _) = self.moments();
        let mean_p2 = self.samples.iter().map(|(p, _)| p.dot(*p)).sum::<f64>() / n;
        let mean_r2 = self.samples.iter().map(|(_, r)| r * r).sum::<f64>() / n;
        let (mut m, mut rhs) = ([0.0; 3], DVec2::ZERO);
        for (p, r) in &self.samples {
            let d = (*p - mean) * 2.0;
            let b = (p.dot(*p) - mean_p2) - (r * r - mean_r2);
            m[0] += d.x * d.x;
            m[1] += d.x * d.y;
            m[2] += d.y * d.y;
            rhs += d * b;
        }
        solve2(m, rhs)
    }

    fn gauss_newton_step(&self, c: DVec2) -> Option<DVec2> {
        let (mut m, mut rhs) = ([0.0; 3], DVec2::ZERO);
        for (p, r) in &self.samples {
            let d = c - *p;
            let dist = d.length().max(1e-6);
            let j = d * (1.0 / dist);
            let residual = dist - r;
            m[0] += j.x * j.x;
            m[1] += j.x * j.y;
            m[2] += j.y * j.y;
            rhs -= j * residual;
        }
        solve2(m, rhs).map(|step| c + step)
    }
}

/// Solves the symmetric 2x2 system `[[m0, m1], [m1, m2]] x = rhs`.
fn solve2(m: [f64; 3], rhs: DVec2) -> Option<DVec2> {
    let det = m[0] * m[2] - m[1] * m[1];
    if det.abs() < 1e-12 {
        return None;
    }
    Some(DVec2::new(
        (m[2] * rhs.x - m[1] * rhs.y) / det,
        (m[0] * rhs.y - m[1] * rhs.x) / det,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trilateration_finds_a_point_from_noiseless_ranges_on_an_arc() {
        let target = DVec2::new(0.83, -0.41);
        let mut t = Trilateration::new(40, 0.01);
        for k in 0..8 {
            let a = k as f64 * 0.2;
            let at = DVec2::new(0.15 * a.sin(), 0.15 * (1.0 - a.cos()));
            t.add(at, at.distance(target));
        }
        let e = t.estimate().expect("an arc gives geometry");
        assert!(e.distance(target) < 0.01, "{e:?}");
    }

    #[test]
    fn trilateration_refuses_collinear_samples() {
        let target = DVec2::new(0.5, 0.3);
        let mut t = Trilateration::new(40, 0.01);
        for k in 0..10 {
            let at = DVec2::new(k as f64 * 0.03, k as f64 * 0.01);
            t.add(at, at.distance(target));
        }
        assert!(t.spread() < 1e-9);
        assert_eq!(t.estimate(), None);
    }
}
