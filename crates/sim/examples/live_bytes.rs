//! Tells a leak from allocator fragmentation: runs trials one after another under
//! a global allocator that counts the bytes still allocated, and prints that count
//! after each trial's world is dropped. A leak shows as a count that grows with the
//! trials; RSS that grows while the count stays flat is the allocator's.
//!
//! ```sh
//! cargo run --release -p snakeswarm-sim --example live_bytes -- TRIALS SECONDS [3d|flat] [keep]
//! ```
//!
//! With `keep`, each trial's outcome is kept, as `experiment heads` keeps them for
//! its table, so the count shows what they weigh.

use std::alloc::{GlobalAlloc, Layout, System};
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicIsize, Ordering};

use snakeswarm_sim::engine::EngineKind;
use snakeswarm_sim::scenario::Scenario;
use snakeswarm_sim::world::World;

/// The system allocator, counting the bytes it has handed out and not had back.
struct Counting;

static LIVE: AtomicIsize = AtomicIsize::new(0);

// SAFETY: every call is passed on unchanged to the system allocator; the counter
// only observes the sizes.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        LIVE.fetch_add(layout.size() as isize, Ordering::Relaxed);
        unsafe { System.alloc(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        LIVE.fetch_sub(layout.size() as isize, Ordering::Relaxed);
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        LIVE.fetch_add(
            new_size as isize - layout.size() as isize,
            Ordering::Relaxed,
        );
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let usage = "usage: live_bytes TRIALS SECONDS [3d|flat] [keep]";
    let (Some(trials), Some(seconds)) = (
        args.first().and_then(|s| s.parse::<u64>().ok()),
        args.get(1).and_then(|s| s.parse::<f64>().ok()),
    ) else {
        eprintln!("{usage}");
        return ExitCode::FAILURE;
    };
    let mut scenario = Scenario::corridor();
    scenario.engine = match args.get(2).map(String::as_str) {
        None | Some("3d") => EngineKind::ThreeD,
        Some("flat") => EngineKind::Flat,
        Some(other) => {
            eprintln!("unknown engine {other:?}; {usage}");
            return ExitCode::FAILURE;
        }
    };
    let keep = match args.get(3).map(String::as_str) {
        None => false,
        Some("keep") => true,
        Some(other) => {
            eprintln!("unknown option {other:?}; {usage}");
            return ExitCode::FAILURE;
        }
    };
    let scenario = Arc::new(scenario);
    let mut kept = Vec::new();
    let start = LIVE.load(Ordering::Relaxed);
    for seed in 1..=trials {
        let mut world = World::new(scenario.clone(), seed);
        world.run_until(seconds, |_| {});
        let outcome = world.outcome();
        drop(world);
        if keep {
            kept.push(outcome);
        }
        let live = LIVE.load(Ordering::Relaxed) - start;
        println!("trial {seed}: {live} bytes still allocated since the first began");
    }
    ExitCode::SUCCESS
}
