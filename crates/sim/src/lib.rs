//! # snakeswarm-sim
//!
//! The simulator of Kuyucu, Tanev and Shimohara's collective robotic organism
//! ("Hormone-Inspired Behaviour Switching for the Control of Collective Robotic
//! Organisms", Robotics 2013): physically simulated robots that swarm by
//! pheromones over a corridor with obstacles.
//!
//! The data flows one way: an immutable [`Scenario`] (what the experiment is)
//! builds a mutable [`World`] (one trial), advanced by [`World::step`]; observers
//! such as [`metrics`] and [`record`] only read it. A robot's brain ([`robot`])
//! sees only a [`robot::Perception`] and answers only an [`robot::Actuation`].
//!
//! ```no_run
//! use std::sync::Arc;
//! use snakeswarm_sim::{Scenario, World};
//!
//! let scenario = Arc::new(Scenario::corridor());
//! let mut world = World::new(scenario, 42);
//! world.run_until(60.0, |_| {});
//! println!("{} checkpoints visited", world.outcome().checkpoints_visited);
//! ```

pub mod arena;
pub mod calibration;
pub mod climb;
pub mod engine;
pub mod metrics;
pub mod pheromone;
pub mod radio;
pub mod record;
pub mod robot;
pub mod scenario;
pub mod seed;
pub mod world;

pub use metrics::Outcome;
pub use scenario::{Scenario, ScenarioError};
pub use world::World;
