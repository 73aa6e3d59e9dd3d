use snakeswarm_sim::scenario::ControllerKind;
use snakeswarm_sim::{Scenario, World};
use std::sync::Arc;
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let seed: u64 = a[1].parse().unwrap();
    let secs: f64 = a[2].parse().unwrap();
    let every: f64 = a[3].parse().unwrap();
    let mut sc = Scenario::corridor();
    if let Ok(h) = std::env::var("HEADS") {
        sc.hormone.head_modules = h.parse().unwrap();
    }
    let ctl = if std::env::var("ASSEMBLE").is_ok() {
        ControllerKind::Assemble
    } else {
        ControllerKind::Hormone
    };
    let mut w = World::with_controller(Arc::new(sc), seed, ctl);
    let mut next: f64 = a.get(4).map(|v| v.parse().unwrap()).unwrap_or(0.0);
    while w.time() < secs {
        w.step();
        if w.time() >= next {
            next += every;
            let mut m = std::collections::BTreeMap::new();
            for r in w.robots() {
                *m.entry(r.state.number()).or_insert(0) += 1;
            }
            let maxx = w
                .robots()
                .iter()
                .map(|r| r.pose.position[0])
                .fold(0.0, f64::max);
            let o = w.outcome();
            print!(
                "t={:6.1} {:?} maxx {maxx:.2} cleared {} snakes {} max {}",
                w.time(),
                m,
                o.robots_cleared,
                o.snakebots_formed,
                o.max_snakebot_size
            );
            if std::env::var("ALL").is_ok() {
                for (i, r) in w.robots().iter().enumerate() {
                    let h = w.hormone_of(i);
                    print!(
                        " | {i}:s{}{}:{}:h{:.2} ({:.2},{:.2}) imp {:.0} ph {:.0} lg {:.0}",
                        r.state.number(),
                        r.module
                            .map(|(c, id)| format!("[{c}.{id}]"))
                            .unwrap_or_default(),
                        r.activity,
                        r.pose.heading,
                        r.pose.position[0],
                        r.pose.position[1],
                        h.map_or(0.0, |h| h.impatience),
                        h.map_or(0.0, |h| h.perception.lowest_ph),
                        h.map_or(0.0, |h| h.perception.largest_module_size)
                    );
                }
            }
            println!();
        }
    }
}
