use snakeswarm_sim::Scenario;
use snakeswarm_sim::climb::climb;
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let len: usize = a[1].parse().unwrap();
    let h: f64 = a[2].parse().unwrap();
    let secs: f64 = a[3].parse().unwrap();
    let mut s = Scenario::corridor();
    for kv in &a[4..] {
        let (k, v) = kv.split_once('=').unwrap();
        match k {
            "tail" => s.snakebot.ids_from_tail = v == "1",
            "wheel" => s.snakebot.wheel_speed = v.parse().unwrap(),
            "lim" => s.snakebot.pitch_limit = v.parse().unwrap(),
            "k" => s.snakebot.motor_stiffness = v.parse().unwrap(),
            "c" => s.snakebot.motor_damping = v.parse().unwrap(),
            "it" => s.snakebot.extra_solver_iterations = v.parse().unwrap(),
            "sub" => s.physics.substeps = v.parse().unwrap(),
            "track" => s.robot.wheel_track = v.parse().unwrap(),
            "com" => s.robot.centre_of_mass[2] = v.parse().unwrap(),
            "fr" => s.physics.robot_friction = v.parse().unwrap(),
            _ => panic!("{k}"),
        }
    }
    let mut line = String::new();
    for seed in 1..=3 {
        let o = climb(&s, len, h, seed, secs);
        line += &format!(
            " {}{:.0}/{:.3}",
            if o.crossed { "X" } else { "-" },
            o.crossed_at_s.unwrap_or(0.0),
            o.speed
        );
    }
    println!("len {len} h {h}:{line}");
}
