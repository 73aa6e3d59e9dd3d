//! The Santa Fe artificial ant (Koza 1992, §7.2).
//!
//! An ant starts at the top-left corner of a 32×32 toroidal grid facing
//! east; the trail holds 89 food pellets with gaps. The program is run again
//! and again until the ant has used 400 time steps; `move`, `left` and
//! `right` each take one step, `ifFoodAhead` looks at the cell in front and
//! runs one of its two branches, `prog2`/`prog3` run their children in order.
//! Fitness is the number of pellets eaten; 89 is success. A program that
//! performs no action in a whole pass can never act, so evaluation ends there.

use crate::evaluator::{Evaluation, Fitness};
use crate::primitives::{Function, PrimitiveSet};
use crate::tree::{Genome, Node, Tree};

use super::BenchmarkProblem;

/// Grid side length.
pub const SIZE: usize = 32;
/// Time steps allowed in the standard problem.
pub const STEPS: usize = 400;
/// Pellets on the trail.
pub const PELLETS: usize = 89;

/// The trail, row by row from the top; `#` is food, `S` the start.
pub const TRAIL: [&str; SIZE] = [
    "S###............................",
    "...#............................",
    "...#.....................###....",
    "...#....................#....#..",
    "...#....................#....#..",
    "...####.#####........##.........",
    "............#................#..",
    "............#.......#...........",
    "............#.......#........#..",
    "............#.......#...........",
    "....................#...........",
    "............#................#..",
    "............#...................",
    "............#.......#.....###...",
    "............#.......#..#........",
    ".................#..............",
    "................................",
    "............#...........#.......",
    "............#...#..........#....",
    "............#...#...............",
    "............#...#...............",
    "............#...#.........#.....",
    "............#..........#........",
    "............#...................",
    "...##..#####....#...............",
    ".#..............#...............",
    ".#..............#...............",
    ".#......#######.................",
    ".#.....#........................",
    ".......#........................",
    "..####..........................",
    "................................",
];

/// The trail as a food grid, `[row][column]`.
pub fn trail_grid() -> [[bool; SIZE]; SIZE] {
    let mut g = [[false; SIZE]; SIZE];
    for (r, line) in TRAIL.iter().enumerate() {
        for (c, ch) in line.bytes().enumerate() {
            g[r][c] = ch == b'#';
        }
    }
    g
}

const IF_FOOD: u16 = 0;
const PROG2: u16 = 1;
const PROG3: u16 = 2;
const LEFT: u16 = 3;
const RIGHT: u16 = 4;
const MOVE: u16 = 5;

/// The Santa Fe trail problem.
pub struct SantaFeAnt {
    set: PrimitiveSet,
    grid: [[bool; SIZE]; SIZE],
    steps: usize,
}

impl Default for SantaFeAnt {
    fn default() -> Self {
        Self::new()
    }
}

struct Ant<'a> {
    nodes: &'a [Node],
    ends: Vec<usize>,
    food: [[bool; SIZE]; SIZE],
    row: usize,
    col: usize,
    /// 0 east, 1 south, 2 west, 3 north.
    heading: u8,
    steps: usize,
    max_steps: usize,
    eaten: usize,
}

impl Ant<'_> {
    fn ahead(&self) -> (usize, usize) {
        match self.heading {
            0 => (self.row, (self.col + 1) % SIZE),
            1 => ((self.row + 1) % SIZE, self.col),
            2 => (self.row, (self.col + SIZE - 1) % SIZE),
            _ => ((self.row + SIZE - 1) % SIZE, self.col),
        }
    }

    fn done(&self) -> bool {
        self.steps >= self.max_steps || self.eaten == PELLETS
    }

    /// Runs the subtree at `i`.
    fn exec(&mut self, i: usize) {
        if self.done() {
            return;
        }
        let Node::Func { id, .. } = self.nodes[i] else {
            return;
        };
        match id {
            IF_FOOD => {
                let (r, c) = self.ahead();
                let then = i + 1;
                if self.food[r][c] {
                    self.exec(then);
                } else {
                    self.exec(self.ends[then]);
                }
            }
            PROG2 | PROG3 => {
                let mut child = i + 1;
                let n = if id == PROG2 { 2 } else { 3 };
                for _ in 0..n {
                    self.exec(child);
                    child = self.ends[child];
                }
            }
            LEFT => {
                self.heading = (self.heading + 3) % 4;
                self.steps += 1;
            }
            RIGHT => {
                self.heading = (self.heading + 1) % 4;
                self.steps += 1;
            }
            MOVE => {
                let (r, c) = self.ahead();
                self.row = r;
                self.col = c;
                self.steps += 1;
                if self.food[r][c] {
                    self.food[r][c] = false;
                    self.eaten += 1;
                }
            }
            _ => {}
        }
    }
}

impl SantaFeAnt {
    /// The problem on the Santa Fe trail.
    pub fn new() -> Self {
        let set = PrimitiveSet::new(
            vec![
                Function::new("ifFoodAhead", 2),
                Function::new("prog2", 2),
                Function::new("prog3", 3),
                Function::new("left", 0),
                Function::new("right", 0),
                Function::new("move", 0),
            ],
            vec![],
            vec![],
            false,
        )
        .expect("a valid set");
        Self {
            set,
            grid: trail_grid(),
            steps: STEPS,
        }
    }

    /// The same trail with a different step budget (for studying programs).
    pub fn with_steps(steps: usize) -> Self {
        Self {
            steps,
            ..Self::new()
        }
    }

    /// Pellets eaten by the program `tree` within the step budget.
    pub fn pellets_eaten(&self, tree: &Tree) -> usize {
        let nodes = tree.nodes();
        let ends = tree.subtree_ends();
        let mut ant = Ant {
            nodes,
            ends,
            food: self.grid,
            row: 0,
            col: 0,
            heading: 0,
            steps: 0,
            max_steps: self.steps,
            eaten: 0,
        };
        while !ant.done() {
            let before = ant.steps;
            ant.exec(0);
            if ant.steps == before {
                break;
            }
        }
        ant.eaten
    }
}

impl Fitness for SantaFeAnt {
    fn evaluate(&self, genome: &Genome, _seed: u64) -> Evaluation {
        Evaluation::new(self.pellets_eaten(&genome.trees[0]) as f64)
    }
}

impl BenchmarkProblem for SantaFeAnt {
    fn primitives(&self) -> &PrimitiveSet {
        &self.set
    }
    fn is_success(&self, e: &Evaluation) -> bool {
        e.fitness >= PELLETS as f64
    }
}
