use snakeswarm_sim::Scenario;
use snakeswarm_sim::arena::Arena;
use snakeswarm_sim::climb::climbing_scenario;
use snakeswarm_sim::physics::Physics;
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let len: usize = a[1].parse().unwrap();
    let gait: bool = a[2] == "1";
    let mut s = climbing_scenario(&Scenario::corridor(), len, 0.0);
    if a.len() > 3 {
        s.snakebot.motor_stiffness = a[3].parse().unwrap();
    }
    if a.len() > 4 {
        s.snakebot.motor_damping = a[4].parse().unwrap();
    }
    let arena = Arena::new(&s);
    let starts: Vec<_> = (0..len)
        .map(|k| (2.0 - k as f64 * 0.07, 0.5, 0.0))
        .collect();
    let mut p = Physics::new(&s, &arena, &starts);
    for k in 1..len {
        p.dock(k, k - 1);
    }
    for step in 0..400 {
        let t = step as f64 * 0.032;
        for k in 0..len {
            let id = k as f64;
            let tgt = if gait {
                (-0.1 * (id - 16.0) * std::f64::consts::PI * (id + 3.0 * t - 1.0).sin())
                    .clamp(-1.57, 1.57)
            } else {
                0.0
            };
            p.set_pitch(k, tgt);
        }
        p.step();
        if step % 50 == 0 {
            let xs: Vec<String> = (0..len)
                .map(|k| {
                    let q = p.pose(k);
                    format!(
                        "{:.2}/{:.2}/{:.2}/{:.2}",
                        q.position[0], q.position[1], q.position[2], q.heading
                    )
                })
                .collect();
            println!("t={t:.1} {}", xs.join(" "));
        }
    }
}
