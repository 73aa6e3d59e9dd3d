//! What a trial shows and leaves behind for later: snapshot images, replays and
//! the timeline.
//! Recorders only read the world.

pub mod plot;
pub mod replay;
pub mod snapshot;
mod text;
pub mod timeline;

use crate::World;
use crate::arena::{Arena, BoxKind};
use snapshot::{HeatMap, RenderError, RobotMark, SnapshotScene, WallBox, WallKind};

/// A snapshot's title line.
fn title(name: &str, seed: u64, time: f64) -> String {
    format!("{name}  seed {seed}  t = {time:.1} s")
}

/// The heat map of a field on the pheromone grid.
fn heat_map(nx: usize, ny: usize, cell: f32, values: Vec<f32>, wall: Vec<bool>) -> HeatMap {
    HeatMap {
        nx,
        ny,
        cell,
        origin_x: 0.0,
        origin_y: 0.0,
        values,
        wall,
        // The paper's explored-area level (about 600) sits in the upper half of the scale.
        full_scale: 1000.0,
    }
}

/// The arena's walls and lintels as snapshots draw them.
fn walls(arena: &Arena) -> Vec<WallBox> {
    let walls = arena.walls.iter().map(|w| (w, 0.0));
    let lintels = arena.lintels.iter().map(|l| (&l.footprint, l.bottom));
    walls
        .chain(lintels)
        .map(|(w, bottom)| WallBox {
            x_min: w.x_min as f32,
            x_max: w.x_max as f32,
            y_min: w.y_min as f32,
            y_max: w.y_max as f32,
            height: w.height as f32,
            bottom: bottom as f32,
            kind: match w.kind {
                BoxKind::Side => WallKind::Side,
                BoxKind::Low => WallKind::Low,
                BoxKind::High => WallKind::High,
            },
        })
        .collect()
}

/// The snapshot of `world` as it is now: the whole arena, pheromones and robots.
pub fn scene(world: &World) -> SnapshotScene {
    let arena = world.arena();
    let walls = walls(arena);
    let radius = (world.scenario().robot.diameter / 2.0) as f32;
    let threshold = world.scenario().hormone.threshold as f32;
    let robots = world
        .robots()
        .iter()
        .enumerate()
        .map(|(i, r)| RobotMark {
            x: r.pose.position[0] as f32,
            y: r.pose.position[1] as f32,
            z: r.pose.position[2] as f32,
            heading: r.pose.heading as f32,
            radius,
            state: r.state.number(),
            impatience: world
                .hormone_of(i)
                .map(|h| (h.impatience as f32, threshold)),
            head: r.module.is_some_and(|(_, id)| id == 0),
            linked_to: r.docked_to,
        })
        .collect();
    let grid = world.pheromone();
    let (nx, ny) = grid.dims();
    let pheromone = heat_map(
        nx,
        ny,
        grid.cell() as f32,
        grid.values().to_vec(),
        grid.walls().to_vec(),
    );
    let visited = &world.metrics().visited_at;
    let checkpoints = arena
        .checkpoints
        .iter()
        .zip(visited)
        .map(|(c, v)| (c.0 as f32, c.1 as f32, v.is_some()))
        .collect();
    SnapshotScene {
        title: title(&world.scenario().name, world.seed(), world.time()),
        arena_length: arena.length as f32,
        arena_width: arena.width as f32,
        view_x: (0.0, arena.length as f32),
        walls,
        robots,
        pheromone: Some(pheromone),
        checkpoints,
        cleared_x: arena.cleared_x.map(|x| x as f32),
    }
}

/// The snapshot of `world` as a PNG `width_px` wide.
pub fn snapshot_png(world: &World, width_px: u32) -> Result<Vec<u8>, RenderError> {
    snapshot::render_png(&scene(world), width_px)
}
