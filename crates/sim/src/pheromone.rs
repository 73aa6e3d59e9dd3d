//! The stigmergic medium of §3.1: a grid of robot-sized cells over the floor on
//! which robots deposit pheromone, which diffuses to neighbouring cells and
//! evaporates. The environment stores it; robots only sample their surroundings.

use crate::arena::Arena;
use crate::scenario::PheromoneSpec;

/// Offsets of the 8 neighbours, counter-clockwise from east, so that neighbour k
/// lies at bearing k * 45 degrees.
pub const NEIGHBOURS: [(i32, i32); 8] = [
    (1, 0),
    (1, 1),
    (0, 1),
    (-1, 1),
    (-1, 0),
    (-1, -1),
    (0, -1),
    (1, -1),
];

/// What a robot's chemical sensor reads: its own cell and the 8 around it.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Sample {
    /// The concentration in the robot's own cell.
    pub centre: f32,
    /// The 8 neighbours in [`NEIGHBOURS`] order; a wall or off-floor cell reads `None`.
    pub neighbours: [Option<f32>; 8],
}

impl Sample {
    /// The lowest concentration sampled, the paper's `lowestPH`.
    pub fn lowest(&self) -> f32 {
        self.neighbours
            .iter()
            .flatten()
            .fold(self.centre, |m, &v| m.min(v))
    }
}

/// The cell a robot marks and senses from ([`PheromoneGrid::home_at`]); none when
/// it is off the floor.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Home(Option<usize>);

/// The pheromone field.
#[derive(Clone, Debug)]
pub struct PheromoneGrid {
    nx: usize,
    ny: usize,
    cell: f64,
    deposit: f32,
    keep: f32,
    diffusion: f32,
    values: Vec<f32>,
    scratch: Vec<f32>,
    /// Cells no robot's centre can reach (in or against a wall, or off the floor):
    /// they hold nothing.
    wall: Vec<bool>,
    /// Per cell, bit k set when pheromone may flow to neighbour k: the neighbour is
    /// on the floor, not a wall cell, and no wall stands between the two centres.
    open: Vec<u8>,
    /// Per cell, the part of its own content it keeps when it diffuses:
    /// `1 - diffusion / 8 * (open neighbours)`.
    keep_own: Vec<f32>,
    /// Per cell, the share it takes from each neighbour: `diffusion / 8`, or 0 in a
    /// wall cell, which takes nothing.
    take: Vec<f32>,
    /// Per cell, bit k set when neighbour k is on the grid and not a wall cell: the
    /// neighbours a robot senses, and those it may be moved to off a wall cell.
    floor_around: Vec<u8>,
    /// Index offset of neighbour k, in [`NEIGHBOURS`] order.
    step_to: [isize; 8],
    /// Floor cells on the grid's border, whose neighbours off the grid keep them
    /// out of the row-wise sum.
    border: Vec<usize>,
    /// Floor cells with a closed neighbour that is not a wall cell (a wall passes
    /// between their centres). The row-wise sum relies on closed neighbours holding
    /// nothing, so these are summed neighbour by neighbour.
    blocked: Vec<usize>,
    /// The range of columns outside which every cell is 0 in both buffers; it only
    /// grows. `None` while the field is empty.
    active: Option<(usize, usize)>,
}

impl PheromoneGrid {
    /// An empty field over the arena's floor, for robots whose centres keep at
    /// least `clearance` from walls (their radius plus the distance at which they
    /// turn away).
    ///
    /// A cell in which no point keeps that clearance counts as wall: no robot's
    /// centre stands there, so it would never be marked, and robots following the
    /// gradient would press forever against the wall toward it. Points are tried
    /// on a 3 x 3 lattice inside the cell, not at its centre alone, so that a gap
    /// in a wall stays open whatever its position relative to the grid (with the
    /// centre alone, a 20 cm gap was closed or open depending on where the cell
    /// boundaries fell).
    pub fn new(spec: &PheromoneSpec, arena: &Arena, clearance: f64) -> Self {
        let nx = (arena.length / spec.cell).ceil() as usize;
        let ny = (arena.width / spec.cell).ceil() as usize;
        let centre =
            |i: usize, j: usize| ((i as f64 + 0.5) * spec.cell, (j as f64 + 0.5) * spec.cell);
        let obstacles = arena.obstacles();
        let mut wall = vec![false; nx * ny];
        let reachable = |x: f64, y: f64| arena.walls.iter().all(|w| w.distance(x, y) > clearance);
        let lattice = [-1.0 / 3.0, 0.0, 1.0 / 3.0].map(|f| f * spec.cell);
        let unreachable = |x: f64, y: f64| {
            !lattice
                .iter()
                .any(|dx| lattice.iter().any(|dy| reachable(x + dx, y + dy)))
        };
        for j in 0..ny {
            for i in 0..nx {
                let (x, y) = centre(i, j);
                // The last row and column overhang the floor when the arena is not a
                // whole number of cells; those whose centre is off the floor are walls,
                // or pheromone would creep around the ends of walls through them.
                let off_floor = x > arena.length || y > arena.width;
                wall[j * nx + i] = off_floor || unreachable(x, y);
            }
        }
        // Per cell, its neighbours on the grid that are not walls (bit k for
        // neighbour k); pheromone flows to those no wall stands in the way of.
        let floor_around: Vec<u8> = (0..nx * ny)
            .map(|c| {
                let (i, j) = ((c % nx) as i64, (c / nx) as i64);
                NEIGHBOURS
                    .iter()
                    .enumerate()
                    .filter(|(_, (di, dj))| {
                        let (ni, nj) = (i + *di as i64, j + *dj as i64);
                        let in_grid = ni >= 0 && nj >= 0 && ni < nx as i64 && nj < ny as i64;
                        in_grid && !wall[nj as usize * nx + ni as usize]
                    })
                    .fold(0u8, |m, (k, _)| m | 1 << k)
            })
            .collect();
        let open: Vec<u8> = (0..nx * ny)
            .map(|c| {
                if wall[c] {
                    return 0;
                }
                let (i, j) = (c % nx, c / nx);
                (0..8)
                    .filter(|&k| floor_around[c] & (1 << k) != 0)
                    .filter(|&k| {
                        let (di, dj) = NEIGHBOURS[k];
                        let n = (
                            (i as i64 + di as i64) as usize,
                            (j as i64 + dj as i64) as usize,
                        );
                        !obstacles
                            .iter()
                            .any(|w| w.crosses(centre(i, j), centre(n.0, n.1)))
                    })
                    .fold(0u8, |m, k| m | 1 << k)
            })
            .collect();
        let border = (0..nx * ny)
            .filter(|&c| {
                let (i, j) = (c % nx, c / nx);
                !wall[c] && (i == 0 || j == 0 || i + 1 == nx || j + 1 == ny)
            })
            .collect();
        let step_to = NEIGHBOURS.map(|(di, dj)| dj as isize * nx as isize + di as isize);
        let share = spec.diffusion as f32 / 8.0;
        let keep_own = open
            .iter()
            .map(|m| 1.0 - share * m.count_ones() as f32)
            .collect();
        let take = wall.iter().map(|&w| if w { 0.0 } else { share }).collect();
        let blocked = (0..nx * ny)
            .filter(|&c| !wall[c] && floor_around[c] & !open[c] != 0)
            .collect();
        Self {
            nx,
            ny,
            cell: spec.cell,
            deposit: spec.deposit as f32,
            keep: spec.evaporation_keep as f32,
            diffusion: spec.diffusion as f32,
            values: vec![0.0; nx * ny],
            scratch: vec![0.0; nx * ny],
            wall,
            open,
            keep_own,
            take,
            floor_around,
            step_to,
            border,
            blocked,
            active: None,
        }
    }

    /// Cells along x and y.
    pub fn dims(&self) -> (usize, usize) {
        (self.nx, self.ny)
    }

    /// Side of a cell, metres.
    pub fn cell(&self) -> f64 {
        self.cell
    }

    /// Concentrations, row-major with x fastest.
    pub fn values(&self) -> &[f32] {
        &self.values
    }

    /// Which cells are walls, in the order of [`Self::values`].
    pub fn walls(&self) -> &[bool] {
        &self.wall
    }

    /// The open cell a robot at (x, y) marks and senses from: the one under it, or,
    /// when it stands over a wall cell (pressed against a wall), the open neighbour
    /// nearest to it. A robot that marks the floor and then senses without moving
    /// in between looks its home up once.
    pub fn home_at(&self, x: f64, y: f64) -> Home {
        Home(self.home(x, y))
    }

    fn home(&self, x: f64, y: f64) -> Option<usize> {
        let (i, j) = self.cell_at(x, y)?;
        let c = j * self.nx + i;
        if !self.wall[c] {
            return Some(c);
        }
        let dist = |k: usize| {
            let (di, dj) = NEIGHBOURS[k];
            let ci = (i as i64 + di as i64) as f64 + 0.5;
            let cj = (j as i64 + dj as i64) as f64 + 0.5;
            (ci * self.cell - x).powi(2) + (cj * self.cell - y).powi(2)
        };
        self.floor_neighbours(c)
            .map(|(k, n)| (dist(k), n))
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .map(|(_, n)| n)
    }

    /// Cell `c`'s neighbours on the floor (on the grid, not walls) as (direction
    /// index, cell index), in [`NEIGHBOURS`] order.
    fn floor_neighbours(&self, c: usize) -> impl Iterator<Item = (usize, usize)> + '_ {
        let mask = self.floor_around[c];
        (0..8)
            .filter(move |k| mask & (1 << k) != 0)
            .map(move |k| (k, c.wrapping_add_signed(self.step_to[k])))
    }

    /// The cell under the point, if it is on the floor.
    pub fn cell_at(&self, x: f64, y: f64) -> Option<(usize, usize)> {
        // Truncation floors what is not negative (and NaN is neither).
        let (i, j) = (x / self.cell, y / self.cell);
        (i >= 0.0 && j >= 0.0 && (i as usize) < self.nx && (j as usize) < self.ny)
            .then_some((i as usize, j as usize))
    }

    /// Adds `amount` to the cell a robot at (x, y) marks (see [`Self::sample`]).
    pub fn add(&mut self, x: f64, y: f64, amount: f32) {
        self.add_home(self.home_at(x, y), amount);
    }

    /// Adds one robot's deposit of a control step to its home cell; a robot off
    /// the floor marks nothing.
    pub fn deposit_home(&mut self, home: Home) {
        self.add_home(home, self.deposit);
    }

    fn add_home(&mut self, Home(home): Home, amount: f32) {
        if let Some(c) = home {
            self.values[c] += amount;
            let i = c % self.nx;
            self.active = Some(
                self.active
                    .map_or((i, i), |(lo, hi)| (lo.min(i), hi.max(i))),
            );
        }
    }

    /// What a robot at (x, y) senses: the open cell under it (or nearest to it, when
    /// it is pressed against a wall) and that cell's open neighbours.
    pub fn sample(&self, x: f64, y: f64) -> Sample {
        self.sample_home(self.home_at(x, y))
    }

    /// What a robot whose home cell is `home` senses.
    pub fn sample_home(&self, Home(home): Home) -> Sample {
        let Some(c) = home else {
            return Sample::default();
        };
        let mut s = Sample {
            centre: self.values[c],
            neighbours: [None; 8],
        };
        for (k, n) in self.floor_neighbours(c) {
            s.neighbours[k] = Some(self.values[n]);
        }
        s
    }

    /// One control step of the medium: diffusion, then evaporation.
    pub fn step(&mut self) {
        self.diffuse_and_scale(self.keep);
    }

    /// Every cell sends `diffusion / 8` of its content to each open neighbour and
    /// keeps the shares of the closed ones, so the total is conserved.
    pub fn diffuse(&mut self) {
        self.diffuse_and_scale(1.0);
    }

    /// Every cell keeps `evaporation_keep` of its content.
    pub fn evaporate(&mut self) {
        let keep = self.keep;
        self.values.iter_mut().for_each(|v| *v *= keep);
    }

    /// Diffusion followed by a uniform scaling, in one pass. Written as a gather
    /// (each cell sums what flows in) because flow is allowed both ways or neither
    /// between two floor cells, so no cell is written twice.
    ///
    /// Only the columns pheromone has reached are visited (it spreads one cell a
    /// step, walls stop it, and robots start at one end of a long corridor).
    fn diffuse_and_scale(&mut self, scale: f32) {
        let Some((active_lo, active_hi)) = self.active else {
            return;
        };
        let (nx, ny) = (self.nx, self.ny);
        let (lo, hi) = (active_lo.saturating_sub(1), (active_hi + 1).min(nx - 1));
        // Cells off the grid's border rows and columns sum their neighbours
        // row-wise; floor cells on the border, with neighbours off the grid, one by
        // one. Wall cells hold nothing in either buffer, so they are left alone.
        let (a, b) = (lo.max(1), hi.min(nx - 2));
        if a <= b {
            for row in (1..ny - 1).map(|j| j * nx) {
                let window = |r: usize| &self.values[r + a - 1..=r + b + 1];
                diffuse_row(
                    [window(row - nx), window(row), window(row + nx)],
                    &self.keep_own[row + a..=row + b],
                    &self.take[row + a..=row + b],
                    scale,
                    &mut self.scratch[row + a..=row + b],
                );
            }
        }
        for &c in self.border.iter().chain(&self.blocked) {
            if (lo..=hi).contains(&(c % nx)) {
                let level = self.level_at(c, scale);
                self.scratch[c] = level;
            }
        }
        // Pheromone spreads at most one column a step: only the two just outside
        // the old range can have been reached.
        let reached = |i: usize| (0..ny).any(|j| self.scratch[j * nx + i] != 0.0);
        let reached_lo = if reached(lo) { lo } else { active_lo };
        let reached_hi = if reached(hi) { hi } else { active_hi };
        self.active = Some((reached_lo, reached_hi));
        std::mem::swap(&mut self.values, &mut self.scratch);
    }

    /// Cell `c`'s next level, from its own and its open neighbours' contents.
    fn level_at(&self, c: usize, scale: f32) -> f32 {
        let share = self.diffusion / 8.0;
        let mask = self.open[c];
        let mut inflow = 0.0;
        for (k, (di, dj)) in NEIGHBOURS.iter().enumerate() {
            if mask & (1 << k) != 0 {
                // Open neighbours are always on the grid.
                inflow += self.values
                    [(c as isize + *dj as isize * self.nx as isize + *di as isize) as usize];
            }
        }
        let kept = self.values[c] * (1.0 - share * mask.count_ones() as f32);
        (kept + share * inflow) * scale
    }
    /// The sum over all cells.
    pub fn total(&self) -> f64 {
        self.values.iter().map(|&v| v as f64).sum()
    }
}

/// The next levels of a run of inner cells, given the rows below, at and above them,
/// each one cell wider on either side. Every neighbour is summed: a closed one is a
/// wall cell, which holds nothing, so it adds 0 as if skipped, and the same sum then
/// serves every cell. Uses AVX2 where the CPU has it; the sums are done in the same
/// order either way, so the field is the same to the bit.
fn diffuse_row(rows: [&[f32]; 3], keep_own: &[f32], take: &[f32], scale: f32, out: &mut [f32]) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has AVX2.
        return unsafe { diffuse_row_avx2(rows, keep_own, take, scale, out) };
    }
    diffuse_row_portable(rows, keep_own, take, scale, out)
}

/// [`diffuse_row_portable`] eight cells at a time. Each neighbour is loaded where it
/// lies (left to itself, the compiler shuffled one load into three, which cost more).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn diffuse_row_avx2(
    [down, mid, up]: [&[f32]; 3],
    keep_own: &[f32],
    take: &[f32],
    scale: f32,
    out: &mut [f32],
) {
    use std::arch::x86_64::{
        _mm256_add_ps, _mm256_loadu_ps, _mm256_mul_ps, _mm256_set1_ps, _mm256_setzero_ps,
        _mm256_storeu_ps,
    };
    let n = out.len();
    let (down, mid, up) = (&down[..n + 2], &mid[..n + 2], &up[..n + 2]);
    let (keep_own, take) = (&keep_own[..n], &take[..n]);
    let lanes = n / 8 * 8;
    // SAFETY: every load and store reads or writes 8 floats starting at most at
    // index `lanes - 8 + 2` of slices that are `n + 2` long, or at `lanes - 8` of
    // those `n` long.
    unsafe {
        let at = |row: &[f32], i: usize| _mm256_loadu_ps(row.as_ptr().add(i));
        let scale = _mm256_set1_ps(scale);
        for t in (0..lanes).step_by(8) {
            // In NEIGHBOURS order, added as the portable loop adds them.
            let mut inflow = _mm256_setzero_ps();
            for x in [
                at(mid, t + 2),
                at(up, t + 2),
                at(up, t + 1),
                at(up, t),
                at(mid, t),
                at(down, t),
                at(down, t + 1),
                at(down, t + 2),
            ] {
                inflow = _mm256_add_ps(inflow, x);
            }
            let kept = _mm256_mul_ps(at(mid, t + 1), at(keep_own, t));
            let level = _mm256_mul_ps(
                _mm256_add_ps(kept, _mm256_mul_ps(at(take, t), inflow)),
                scale,
            );
            _mm256_storeu_ps(out.as_mut_ptr().add(t), level);
        }
    }
    diffuse_row_portable(
        [&down[lanes..], &mid[lanes..], &up[lanes..]],
        &keep_own[lanes..],
        &take[lanes..],
        scale,
        &mut out[lanes..],
    )
}

#[inline(always)]
fn diffuse_row_portable(
    [down, mid, up]: [&[f32]; 3],
    keep_own: &[f32],
    take: &[f32],
    scale: f32,
    out: &mut [f32],
) {
    let n = out.len();
    // Equal lengths up front let the compiler drop the bounds checks and vectorise.
    let (down, mid, up) = (&down[..n + 2], &mid[..n + 2], &up[..n + 2]);
    let (keep_own, take) = (&keep_own[..n], &take[..n]);
    for t in 0..n {
        // In NEIGHBOURS order.
        let around = [
            mid[t + 2],
            up[t + 2],
            up[t + 1],
            up[t],
            mid[t],
            down[t],
            down[t + 1],
            down[t + 2],
        ];
        let mut inflow = 0.0;
        for x in around {
            inflow += x;
        }
        out[t] = (mid[t + 1] * keep_own[t] + take[t] * inflow) * scale;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::Scenario;

    fn corridor_grid(evaporation_keep: f64, diffusion: f64) -> (PheromoneGrid, Arena) {
        let mut s = Scenario::corridor();
        s.pheromone.evaporation_keep = evaporation_keep;
        s.pheromone.diffusion = diffusion;
        let arena = Arena::new(&s);
        (
            PheromoneGrid::new(&s.pheromone, &arena, s.wall_clearance()),
            arena,
        )
    }

    #[test]
    fn diffusion_alone_conserves_the_total() {
        let (mut g, _) = corridor_grid(1.0, 0.3);
        // Drops near the side walls, the corner and both sides of a low wall test
        // that closed neighbours keep their share.
        for (x, y) in [
            (0.01, 0.01),
            (1.0, 0.5),
            (3.70, 0.5),
            (3.80, 0.99),
            (6.47, 0.05),
            (23.99, 0.99),
        ] {
            g.add(x, y, 1000.0);
        }
        let before = g.total();
        for _ in 0..500 {
            g.diffuse();
        }
        assert!(
            (g.total() - before).abs() < before * 1e-5,
            "{before} -> {}",
            g.total()
        );
        // It did spread: the dropped cell lost most of its content.
        assert!(g.sample(1.0, 0.5).centre < 100.0);
    }

    #[test]
    fn the_row_wise_sum_gives_each_cell_what_its_open_neighbours_send() {
        let s = Scenario::corridor();
        let arena = Arena::new(&s);
        // With no clearance, cells either side of a wall are floor, and are summed
        // one by one.
        for clearance in [s.wall_clearance(), 0.0] {
            let mut g = PheromoneGrid::new(&s.pheromone, &arena, clearance);
            assert_eq!(g.blocked.is_empty(), clearance > 0.0);
            check_row_wise_sum(&mut g, &arena);
        }
    }

    fn check_row_wise_sum(g: &mut PheromoneGrid, arena: &Arena) {
        // Drops all along the corridor, against walls and the floor's edges, so that
        // every column is active and every kind of cell is visited.
        let mut x = 0.01;
        while x < arena.length {
            for y in [0.01, 0.3, 0.5, 0.99] {
                g.add(x, y, (1000.0 * x * y) as f32 + 1.0);
            }
            x += 0.031;
        }
        for _ in 0..3 {
            let expected: Vec<f32> = (0..g.values.len())
                .map(|c| {
                    if g.wall[c] {
                        0.0
                    } else {
                        g.level_at(c, g.keep)
                    }
                })
                .collect();
            g.step();
            for (c, (got, want)) in g.values().iter().zip(&expected).enumerate() {
                assert_eq!(got.to_bits(), want.to_bits(), "cell {c}");
            }
        }
    }

    #[test]
    fn evaporation_alone_decays_by_the_configured_factor() {
        let (mut g, _) = corridor_grid(0.9, 0.0);
        g.add(2.0, 0.5, 100.0);
        g.add(10.0, 0.2, 50.0);
        for n in 1..=20 {
            g.step();
            let expected = 150.0 * 0.9f64.powi(n);
            assert!((g.total() - expected).abs() < expected * 1e-5);
        }
    }

    #[test]
    fn wall_cells_never_hold_pheromone_and_walls_stop_the_flow() {
        let (mut g, arena) = corridor_grid(1.0, 0.5);
        let wall_x = arena.low_walls_x[0];
        for _ in 0..2000 {
            g.add(wall_x - 0.05, 0.5, 10.0);
            g.add(wall_x + 0.01, 0.5, 10.0); // inside the wall: refused
            g.step();
        }
        let (nx, _) = g.dims();
        for (c, v) in g.values().iter().enumerate() {
            if g.walls()[c] {
                assert_eq!(*v, 0.0, "wall cell {} {} holds {v}", c % nx, c / nx);
            }
        }
        assert!(g.walls().iter().any(|&w| w));
        assert!(g.sample(wall_x - 0.05, 0.5).centre > 0.0);
        assert_eq!(
            g.sample(wall_x + 0.2, 0.5).centre,
            0.0,
            "nothing seeps through the wall"
        );
    }

    #[test]
    fn lowest_is_the_minimum_of_the_cell_and_its_open_neighbours() {
        let (mut g, _) = corridor_grid(1.0, 0.0);
        g.add(1.0, 0.5, 5.0);
        g.add(1.07, 0.5, 7.0);
        let s = g.sample(1.0, 0.5);
        assert_eq!(s.centre, 5.0);
        assert_eq!(s.neighbours[0], Some(7.0));
        assert_eq!(s.lowest(), 0.0);
        // In the corners the off-floor neighbours are absent, not zero.
        let corner = g.sample(0.01, 0.01);
        assert_eq!(corner.neighbours.iter().filter(|n| n.is_none()).count(), 5);
        let corner = g.sample(23.96, 0.96);
        assert_eq!(corner.neighbours.iter().filter(|n| n.is_none()).count(), 5);
    }
}
