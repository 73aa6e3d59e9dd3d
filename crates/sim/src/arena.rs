//! The arena's solid geometry and the marks on its floor, derived once from the
//! scenario: wall boxes, checkpoints and the "cleared all obstacles" line.

use crate::scenario::{Scenario, WallKind};

/// What a box of the arena is, for drawing and for the rules.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BoxKind {
    /// The walls that enclose the floor.
    Side,
    /// A low obstacle wall.
    Low,
    /// A high obstacle wall.
    High,
}

/// An axis-aligned solid box standing on the floor, metres.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WallBox {
    /// West face.
    pub x_min: f64,
    /// East face.
    pub x_max: f64,
    /// South face.
    pub y_min: f64,
    /// North face.
    pub y_max: f64,
    /// Top, above the floor at z = 0.
    pub height: f64,
    /// What the box is.
    pub kind: BoxKind,
}

impl WallBox {
    /// Whether the point (x, y) lies within the box's footprint.
    pub fn contains(&self, x: f64, y: f64) -> bool {
        x >= self.x_min && x <= self.x_max && y >= self.y_min && y <= self.y_max
    }

    /// Distance from the point (x, y) to the box's footprint (0 inside it).
    pub fn distance(&self, x: f64, y: f64) -> f64 {
        let dx = (self.x_min - x).max(x - self.x_max).max(0.0);
        let dy = (self.y_min - y).max(y - self.y_max).max(0.0);
        dx.hypot(dy)
    }

    /// How deep a sphere of `radius` centred at `c` (x, y, z) reaches into the box,
    /// metres (0 when it only touches or is clear of it). The sanity sweep and the
    /// climbing table use it to catch shells that the physics let into a wall.
    pub fn shell_depth(&self, c: [f64; 3], radius: f64) -> f64 {
        let lo = [self.x_min, self.y_min, 0.0];
        let hi = [self.x_max, self.y_max, self.height];
        if (0..3).all(|k| c[k] >= lo[k] && c[k] <= hi[k]) {
            // The centre is in the box: the shell reaches through to the nearest face.
            let to_face = (0..3)
                .map(|k| (c[k] - lo[k]).min(hi[k] - c[k]))
                .fold(f64::INFINITY, f64::min);
            return radius + to_face;
        }
        let gap: f64 = (0..3)
            .map(|k| (lo[k] - c[k]).max(c[k] - hi[k]).max(0.0).powi(2))
            .sum::<f64>()
            .sqrt();
        (radius - gap).max(0.0)
    }

    /// Whether the segment from `a` to `b` in the floor plane touches the footprint
    /// (slab test), used to stop pheromone diffusing through walls.
    pub fn crosses(&self, a: (f64, f64), b: (f64, f64)) -> bool {
        let (mut t0, mut t1) = (0.0_f64, 1.0_f64);
        for (p, d, lo, hi) in [
            (a.0, b.0 - a.0, self.x_min, self.x_max),
            (a.1, b.1 - a.1, self.y_min, self.y_max),
        ] {
            if d.abs() < 1e-12 {
                if p < lo || p > hi {
                    return false;
                }
            } else {
                let (mut u, mut v) = ((lo - p) / d, (hi - p) / d);
                if u > v {
                    std::mem::swap(&mut u, &mut v);
                }
                t0 = t0.max(u);
                t1 = t1.min(v);
                if t0 > t1 {
                    return false;
                }
            }
        }
        true
    }
}

/// The part of a high wall that closes over one of its gaps (`gap_height` in
/// the scenario): solid from `bottom` up to the wall's top, over the gap's
/// footprint. Kept apart from the walls, which stand on the floor, because
/// everything that works in the floor plane (pheromone, IR rays at shell height,
/// checkpoints) passes under it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lintel {
    /// The gap's footprint, with the wall's top as its height.
    pub footprint: WallBox,
    /// Height of its underside above the floor, metres.
    pub bottom: f64,
}

/// The arena of one scenario.
#[derive(Clone, Debug)]
pub struct Arena {
    /// Floor extent along x, metres.
    pub length: f64,
    /// Floor extent along y, metres.
    pub width: f64,
    /// Every solid box: side walls first, then obstacles west to east.
    pub walls: Vec<WallBox>,
    /// What closes over the gaps of high walls that have a `gap_height`, west to east.
    pub lintels: Vec<Lintel>,
    /// Checkpoint positions (x, y), row by row from the south-west, on a square
    /// grid of `checkpoint_spacing` offset by half a spacing from the origin.
    pub checkpoints: Vec<(f64, f64)>,
    /// Distance between neighbouring checkpoints.
    pub checkpoint_spacing: f64,
    /// A robot whose centre is east of this has cleared all obstacles: the east face
    /// of the last high wall, or of the last wall when there is no high one.
    pub cleared_x: Option<f64>,
    /// x of the west face of each low wall, west to east.
    pub low_walls_x: Vec<f64>,
}

impl Arena {
    /// Builds the arena of a validated scenario.
    pub fn new(scenario: &Scenario) -> Self {
        let a = &scenario.arena;
        let t = a.side_wall_thickness;
        let h = a.side_wall_height;
        let side = |x_min, x_max, y_min, y_max| WallBox {
            x_min,
            x_max,
            y_min,
            y_max,
            height: h,
            kind: BoxKind::Side,
        };
        let mut walls = vec![
            side(-t, a.length + t, -t, 0.0),
            side(-t, a.length + t, a.width, a.width + t),
            side(-t, 0.0, 0.0, a.width),
            side(a.length, a.length + t, 0.0, a.width),
        ];
        let mut lintels = Vec::new();
        for w in &a.walls {
            let kind = match w.kind {
                WallKind::Low => BoxKind::Low,
                WallKind::High => BoxKind::High,
            };
            let slab = |y_min, y_max| WallBox {
                x_min: w.x - w.thickness / 2.0,
                x_max: w.x + w.thickness / 2.0,
                y_min,
                y_max,
                height: w.height,
                kind,
            };
            let [y0, y1] = w.span.unwrap_or([0.0, a.width]);
            let mut y = y0;
            for gap in w.gaps.iter().chain(std::iter::once(&[y1, y1])) {
                if gap[0] > y {
                    walls.push(slab(y, gap[0]));
                }
                y = gap[1];
            }
            if let Some(bottom) = w.gap_height {
                lintels.extend(w.gaps.iter().map(|g| Lintel {
                    footprint: slab(g[0], g[1]),
                    bottom,
                }));
            }
        }
        let obstacle_east = |kind: WallKind| {
            a.walls
                .iter()
                .filter(|w| w.kind == kind)
                .map(|w| w.x + w.thickness / 2.0)
                .reduce(f64::max)
        };
        let cleared_x = obstacle_east(WallKind::High).or_else(|| obstacle_east(WallKind::Low));
        let low_walls_x = a
            .walls
            .iter()
            .filter(|w| w.kind == WallKind::Low)
            .map(|w| w.x - w.thickness / 2.0)
            .collect();

        let s = scenario.checkpoints.spacing;
        let (nx, ny) = (
            (a.length / s).floor() as usize,
            (a.width / s).floor() as usize,
        );
        let obstacles = &walls[4..];
        let checkpoints = (0..ny)
            .flat_map(|j| (0..nx).map(move |i| ((i as f64 + 0.5) * s, (j as f64 + 0.5) * s)))
            .filter(|&(x, y)| !obstacles.iter().any(|w| w.contains(x, y)))
            .collect();
        Self {
            length: a.length,
            width: a.width,
            walls,
            lintels,
            checkpoints,
            checkpoint_spacing: s,
            cleared_x,
            low_walls_x,
        }
    }

    /// The obstacle boxes (everything but the enclosing walls).
    pub fn obstacles(&self) -> &[WallBox] {
        &self.walls[4..]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const WALL: WallBox = WallBox {
        x_min: 1.0,
        x_max: 1.1,
        y_min: 0.0,
        y_max: 1.0,
        height: 0.04,
        kind: BoxKind::Low,
    };

    #[test]
    fn a_shell_touching_or_on_top_of_a_wall_is_not_sunk_into_it() {
        assert!(WALL.shell_depth([0.965, 0.5, 0.035], 0.035) < 1e-12);
        assert!(WALL.shell_depth([1.05, 0.5, 0.075], 0.035) < 1e-12);
        assert_eq!(WALL.shell_depth([0.9, 0.5, 0.035], 0.035), 0.0);
    }

    #[test]
    fn a_shell_pushed_into_a_wall_is_sunk_by_its_overlap() {
        let d = WALL.shell_depth([0.985, 0.5, 0.035], 0.035);
        assert!((d - 0.02).abs() < 1e-9, "{d}");
        // Centre inside, 1 cm from the west face: the shell reaches 4.5 cm in.
        let d = WALL.shell_depth([1.01, 0.5, 0.02], 0.035);
        assert!((d - 0.045).abs() < 1e-9, "{d}");
    }

    #[test]
    fn corridor_has_the_papers_checkpoint_grid_and_gapped_high_walls() {
        let arena = Arena::new(&Scenario::corridor());
        // The third high wall (x 7.10 to 7.20) covers one column of checkpoints
        // but the one in its gap.
        assert_eq!(arena.checkpoints.len(), 96 * 4 - 3);
        let high: Vec<_> = arena
            .obstacles()
            .iter()
            .filter(|w| w.kind == BoxKind::High)
            .collect();
        assert_eq!(high.len(), 3, "each high wall is one box beside its gap");
        // The gaps alternate: south, north, south.
        assert!(high[0].y_min > 0.1 && high[1].y_max < 0.9 && high[2].y_min > 0.1);
        assert!(arena.cleared_x.unwrap() > high[2].x_min);
    }

    #[test]
    fn segment_crossing_is_exact_at_the_faces() {
        let w = WallBox {
            x_min: 1.0,
            x_max: 1.1,
            y_min: 0.0,
            y_max: 1.0,
            height: 0.1,
            kind: BoxKind::Low,
        };
        assert!(w.crosses((0.9, 0.5), (1.2, 0.5)));
        assert!(!w.crosses((0.9, 0.5), (0.99, 0.5)));
        assert!(!w.crosses((0.9, 1.2), (1.2, 1.1)));
        assert!(w.crosses((1.05, -1.0), (1.05, 2.0)));
    }
}
