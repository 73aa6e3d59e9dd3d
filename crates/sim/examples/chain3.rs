use snakeswarm_sim::Scenario;
use snakeswarm_sim::arena::Arena;
use snakeswarm_sim::climb::climbing_scenario;
use snakeswarm_sim::physics::Physics;
use snakeswarm_sim::record::snapshot::*;
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let len: usize = a[1].parse().unwrap();
    let h: f64 = a[2].parse().unwrap();
    let lim: f64 = a[3].parse().unwrap();
    let out = &a[4];
    let s = climbing_scenario(&Scenario::corridor(), len, h);
    let arena = Arena::new(&s);
    let starts: Vec<_> = (0..len)
        .map(|k| (2.0 - k as f64 * 0.07, 0.5, 0.0))
        .collect();
    let mut p = Physics::new(&s, &arena, &starts);
    for k in 1..len {
        p.dock(k, k - 1);
    }
    for step in 0..=1000 {
        let t = step as f64 * 0.032;
        for k in 0..len {
            let id = k as f64;
            let tgt = (-0.1 * (id - 16.0) * std::f64::consts::PI * (id + 3.0 * t - 1.0).sin())
                .clamp(-lim, lim);
            p.set_pitch(k, tgt);
            p.set_wheel_speeds(k, 0.1, 0.1);
        }
        p.step();
        if step % 100 == 0 && step >= 300 {
            let mut sc =
                SnapshotScene::new(format!("t={t:.1}"), arena.length as f32, arena.width as f32);
            sc.view_x = (2.4, 3.6);
            sc.walls = arena
                .walls
                .iter()
                .map(|w| WallBox {
                    x_min: w.x_min as f32,
                    x_max: w.x_max as f32,
                    y_min: w.y_min as f32,
                    y_max: w.y_max as f32,
                    height: w.height as f32,
                    kind: WallKind::Low,
                })
                .collect();
            sc.robots = (0..len)
                .map(|k| {
                    let q = p.pose(k);
                    RobotMark {
                        x: q.position[0] as f32,
                        y: q.position[1] as f32,
                        z: q.position[2] as f32,
                        heading: q.heading as f32,
                        radius: 0.035,
                        state: 1,
                        impatience: None,
                        head: k == 0,
                        linked_to: p.front_partner(k),
                    }
                })
                .collect();
            std::fs::write(
                format!("{out}_{step:04}.png"),
                render_png(&sc, 1600).unwrap(),
            )
            .unwrap();
            let xs: Vec<String> = (0..len)
                .map(|k| {
                    let q = p.pose(k);
                    format!("{:.2}/{:.2}", q.position[0], q.position[2])
                })
                .collect();
            println!("t={t:.1} {}", xs.join(" "));
        }
    }
}
