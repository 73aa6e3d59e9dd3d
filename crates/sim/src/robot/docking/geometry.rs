//! Segment distances on the plane, metres: what glam's `DVec2` does not offer.

use glam::DVec2;

fn point_segment_distance(p: DVec2, (a, b): (DVec2, DVec2)) -> f64 {
    let ab = b - a;
    let len2 = ab.dot(ab);
    let t = if len2 > 0.0 {
        ((p - a).dot(ab) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    p.distance(a + ab * t)
}

/// The least distance between two segments (0 when they cross).
pub(super) fn segment_distance(s: (DVec2, DVec2), t: (DVec2, DVec2)) -> f64 {
    let side = |a: DVec2, b: DVec2, p: DVec2| (b - a).perp_dot(p - a);
    let crosses = side(s.0, s.1, t.0) * side(s.0, s.1, t.1) < 0.0
        && side(t.0, t.1, s.0) * side(t.0, t.1, s.1) < 0.0;
    if crosses {
        return 0.0;
    }
    [
        point_segment_distance(s.0, t),
        point_segment_distance(s.1, t),
        point_segment_distance(t.0, s),
        point_segment_distance(t.1, s),
    ]
    .into_iter()
    .fold(f64::INFINITY, f64::min)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_segment_past_the_chain_is_blocked_and_one_beside_it_is_not() {
        let chain = (DVec2::ZERO, DVec2::new(0.3, 0.0));
        let across = (DVec2::new(0.1, -0.2), DVec2::new(0.1, 0.2));
        let beside = (DVec2::new(-0.2, 0.15), DVec2::new(0.5, 0.15));
        assert_eq!(segment_distance(across, chain), 0.0);
        assert!((segment_distance(beside, chain) - 0.15).abs() < 1e-12);
    }
}
