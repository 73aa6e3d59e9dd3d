use snakeswarm_sim::scenario::ControllerKind;
use snakeswarm_sim::{Scenario, World};
use std::sync::Arc;
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let seed: u64 = a[1].parse().unwrap();
    let secs: f64 = a[2].parse().unwrap();
    let every: f64 = a[3].parse().unwrap();
    let mut w = World::with_controller(
        Arc::new(Scenario::corridor()),
        seed,
        ControllerKind::Assemble,
    );
    let mut next: f64 = a.get(4).map(|v| v.parse().unwrap()).unwrap_or(0.0);
    while w.time() < secs {
        w.step();
        if w.time() >= next {
            next += every;
            let mut line = format!("t={:6.1}", w.time());
            for (i, r) in w.robots().iter().enumerate() {
                let act = r.activity;
                if (act == "available" || act == "idle") && std::env::var("ALL").is_err() {
                    continue;
                }
                line += &format!(
                    " | {i}:{}{} ({:.2},{:.2},{:.2})",
                    &act[..4],
                    r.module
                        .map(|(c, id)| format!("[{c}.{id}]"))
                        .unwrap_or_default(),
                    r.pose.position[0],
                    r.pose.position[1],
                    r.pose.position[2]
                );
            }
            if std::env::var("COUNT").is_ok() {
                let mut m = std::collections::BTreeMap::new();
                for r in w.robots() {
                    *m.entry(r.activity).or_insert(0) += 1;
                }
                let maxx = w
                    .robots()
                    .iter()
                    .map(|r| r.pose.position[0])
                    .fold(0.0, f64::max);
                println!(
                    "t={:6.1} {:?} maxx {maxx:.2} cleared {}",
                    w.time(),
                    m,
                    w.metrics().robots_cleared()
                );
            } else {
                println!("{line}");
            }
        }
    }
}
