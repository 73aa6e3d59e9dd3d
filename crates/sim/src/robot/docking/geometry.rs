//! Plane geometry on `[x, y]` pairs, metres.

pub(super) fn add(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] + b[0], a[1] + b[1]]
}

pub(super) fn sub(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] - b[0], a[1] - b[1]]
}

pub(super) fn scale(a: [f64; 2], k: f64) -> [f64; 2] {
    [a[0] * k, a[1] * k]
}

pub(super) fn dot(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}

pub(super) fn norm(a: [f64; 2]) -> f64 {
    dot(a, a).sqrt()
}

pub(super) fn distance(a: [f64; 2], b: [f64; 2]) -> f64 {
    norm(sub(a, b))
}

pub(super) fn point_segment_distance(p: [f64; 2], (a, b): ([f64; 2], [f64; 2])) -> f64 {
    let ab = sub(b, a);
    let len2 = dot(ab, ab);
    let t = if len2 > 0.0 {
        (dot(sub(p, a), ab) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    distance(p, add(a, scale(ab, t)))
}

pub(super) fn cross(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}

/// The least distance between two segments (0 when they cross).
pub(super) fn segment_distance(s: ([f64; 2], [f64; 2]), t: ([f64; 2], [f64; 2])) -> f64 {
    let side = |a: [f64; 2], b: [f64; 2], p: [f64; 2]| cross(sub(b, a), sub(p, a));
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
        let chain = ([0.0, 0.0], [0.3, 0.0]);
        assert_eq!(segment_distance(([0.1, -0.2], [0.1, 0.2]), chain), 0.0);
        assert!((segment_distance(([-0.2, 0.15], [0.5, 0.15]), chain) - 0.15).abs() < 1e-12);
    }
}
