use snakeswarm_sim::arena::Arena;
use snakeswarm_sim::physics::Physics;
use snakeswarm_sim::scenario::Scenario;
fn main() {
    let mut s = Scenario::corridor();
    s.arena.length = 6.0;
    s.arena.width = 3.0;
    s.arena.walls.clear();
    s.start.robots = 1;
    let arena = Arena::new(&s);
    let h: f64 = std::env::args().nth(1).unwrap().parse().unwrap();
    let mut p = Physics::new(&s, &arena, &[(1.5, 1.5, h)]);
    for t in 0..200 {
        if t == 10 {
            p.set_wheel_speeds(0, 0.1, 0.1);
        }
        p.step();
        if t % 10 == 0 {
            let q = p.pose(0);
            println!(
                "{t} {:.4} {:.4} {:.4} h {:.4} tilt {:.4} v {:.4}",
                q.position[0],
                q.position[1],
                q.position[2],
                q.heading,
                q.tilt,
                p.speed(0)
            );
        }
    }
}
