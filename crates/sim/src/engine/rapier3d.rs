//! Full rigid-body physics (rapier3d) behind the [`Engine`] interface: the arena
//! as fixed boxes, each robot as a spherical shell with two motorised wheels, IR
//! ray casts, and poses out. Nothing else in the crate touches rapier.

use rapier3d::prelude::*;

use super::{Connector, Engine, Pose};
use crate::arena::{Arena, WallBox};
use crate::scenario::{Scenario, WheelModel};

// Collision groups: wheels touch only the fixed world, so a robot's wheels never
// rub its own shell or another robot's wheels; shells touch everything else.
const STATIC: Group = Group::GROUP_1;
const SHELL: Group = Group::GROUP_2;
const WHEEL: Group = Group::GROUP_3;

fn groups(member: Group, filter: Group) -> InteractionGroups {
    InteractionGroups::new(member, filter, InteractionTestMode::And)
}

struct RobotBodies {
    shell: RigidBodyHandle,
    /// The wheels' motorised hinges, left then right; `None` when the wheels are
    /// driven through their contacts.
    motors: Option<[ImpulseJointHandle; 2]>,
    /// The dock this robot's front connector holds: the robot whose rear it holds
    /// and the joint between them.
    front: Option<(usize, ImpulseJointHandle)>,
    /// The robot whose front connector holds this robot's rear.
    rear: Option<usize>,
}

/// The physical state of one trial in full 3D rigid-body physics.
pub struct Rapier3d {
    world: PhysicsWorld,
    robots: Vec<RobotBodies>,
    drive: WheelDrive,
    substeps: usize,
    wheel_radius: f32,
    motor_factor: f32,
    shell_radius: f32,
    ir_dirs: Vec<Vec3>,
    ir_range: f32,
    connectors: [Vec3; 2],
    pitch_damping: f32,
    actuator_motor: (f32, f32),
    actuator_max_torque: f32,
    capture_distance: f32,
    capture_cos: f32,
    chain_extra_iterations: usize,
}

impl Rapier3d {
    /// Builds the arena and places one robot at each start pose `(x, y, heading)`.
    pub fn new(scenario: &Scenario, arena: &Arena, starts: &[(f64, f64, f64)]) -> Self {
        let p = &scenario.physics;
        let r = &scenario.robot;
        let mut world = PhysicsWorld::new();
        world.gravity = Vec3::new(0.0, 0.0, -p.gravity as f32);
        world.integration_parameters.dt = (p.control_step / p.substeps as f64) as f32;
        world.integration_parameters.num_solver_iterations = p.solver_iterations;
        world.integration_parameters.length_unit = p.length_unit as f32;
        // The simplified model adds a "twist" friction per contact that resists a
        // wheel pivoting on its contact point, and so a robot turning on the spot.
        world.integration_parameters.friction_model = FrictionModel::Coulomb;
        world.integration_parameters.num_internal_pgs_iterations = p.pgs_iterations;
        world
            .integration_parameters
            .static_contact_softness
            .natural_frequency = p.static_contact_hz as f32;

        let ground = world.insert_body(RigidBodyBuilder::fixed());
        let fixed = |b: ColliderBuilder| {
            b.friction(p.ground_friction as f32)
                .restitution(p.restitution as f32)
                .collision_groups(groups(STATIC, SHELL | WHEEL))
        };
        let (l, w) = (arena.length as f32, arena.width as f32);
        let floor = ColliderBuilder::cuboid(l / 2.0 + 1.0, w / 2.0 + 1.0, 0.05)
            .translation(Vec3::new(l / 2.0, w / 2.0, -0.05));
        world.insert_collider(fixed(floor), Some(ground));
        let solid = |b: &WallBox, bottom: f64| {
            let half = Vec3::new(
                (b.x_max - b.x_min) as f32 / 2.0,
                (b.y_max - b.y_min) as f32 / 2.0,
                (b.height - bottom) as f32 / 2.0,
            );
            let centre = Vec3::new(
                (b.x_min + b.x_max) as f32 / 2.0,
                (b.y_min + b.y_max) as f32 / 2.0,
                bottom as f32 + half.z,
            );
            fixed(ColliderBuilder::cuboid(half.x, half.y, half.z).translation(centre))
        };
        let lintels = arena.lintels.iter().map(|l| (&l.footprint, l.bottom));
        for (b, bottom) in arena.walls.iter().map(|b| (b, 0.0)).chain(lintels) {
            world.insert_collider(solid(b, bottom), Some(ground));
        }

        let shell_radius = (r.diameter / 2.0) as f32;
        let wheel_radius = r.wheel_radius as f32;
        // The axle sits where the shell clears the floor by 2 mm when both wheels
        // stand on it.
        let axle_z = wheel_radius - shell_radius - 0.002;
        let shell_mass = (r.mass - 2.0 * r.wheel_mass) as f32;
        let com = Vec3::new(
            r.centre_of_mass[0] as f32,
            r.centre_of_mass[1] as f32,
            r.centre_of_mass[2] as f32,
        );
        // A thin shell: I = 2/3 m r^2 about its centre.
        let inertia = 2.0 / 3.0 * shell_mass * shell_radius * shell_radius;
        let ccd = p.soft_ccd_prediction as f32;
        let mut robots = Vec::with_capacity(starts.len());
        for &(x, y, heading) in starts {
            let centre = Vec3::new(x as f32, y as f32, wheel_radius - axle_z);
            let rot = Rotation::from_rotation_z(heading as f32);
            let shell = world.insert_body(
                RigidBodyBuilder::dynamic()
                    .soft_ccd_prediction(ccd)
                    .pose(Pose3::from_parts(centre, rot)),
            );
            let anchors = [1.0_f32, -1.0]
                .map(|side| Vec3::new(0.0, side * r.wheel_track as f32 / 2.0, axle_z));
            let shell_props = MassProperties::new(com, shell_mass, Vec3::splat(inertia));
            let mass = match p.wheels {
                WheelModel::Bodies => shell_props,
                // One body: the wheels' mass, as solid balls on their axle points, too.
                WheelModel::Contact => anchors.iter().fold(shell_props, |total, &at| {
                    let (m, rw) = (r.wheel_mass as f32, wheel_radius);
                    total + MassProperties::new(at, m, Vec3::splat(0.4 * m * rw * rw))
                }),
            };
            let shell_collider = ColliderBuilder::ball(shell_radius)
                .mass_properties(mass)
                .friction(p.robot_friction as f32)
                .restitution(p.restitution as f32)
                .collision_groups(groups(SHELL, STATIC | SHELL));
            world.insert_collider(shell_collider, Some(shell));
            let wheel_collider = || {
                ColliderBuilder::ball(wheel_radius)
                    .friction(p.robot_friction as f32)
                    .restitution(p.restitution as f32)
                    .collision_groups(groups(WHEEL, STATIC))
            };
            let motors = match p.wheels {
                WheelModel::Bodies => Some(anchors.map(|anchor| {
                    let wheel = world.insert_body(
                        RigidBodyBuilder::dynamic()
                            .soft_ccd_prediction(ccd)
                            .pose(Pose3::from_parts(centre + rot * anchor, rot)),
                    );
                    world.insert_collider(wheel_collider().mass(r.wheel_mass as f32), Some(wheel));
                    let joint = RevoluteJointBuilder::new(Vec3::Y)
                        .local_anchor1(anchor)
                        .local_anchor2(Vec3::ZERO)
                        .contacts_enabled(false)
                        .motor_velocity(0.0, p.wheel_motor_factor as f32);
                    world.insert_impulse_joint(shell, wheel, joint)
                })),
                WheelModel::Contact => {
                    for (side, anchor) in anchors.into_iter().enumerate() {
                        // The lower coefficient of a pair wins, so this one holds
                        // against floor and walls alike.
                        let wheel = wheel_collider()
                            .friction(p.contact_wheel_friction as f32)
                            .friction_combine_rule(CoefficientCombineRule::Min)
                            .density(0.0)
                            .translation(anchor)
                            .active_hooks(ActiveHooks::MODIFY_SOLVER_CONTACTS)
                            .user_data(WheelDrive::tag(robots.len(), side));
                        world.insert_collider(wheel, Some(shell));
                    }
                    None
                }
            };
            robots.push(RobotBodies {
                shell,
                motors,
                front: None,
                rear: None,
            });
        }

        let ir_dirs = r
            .ir_angles_deg
            .iter()
            .map(|d| {
                let a = (*d as f32).to_radians();
                Vec3::new(a.cos(), a.sin(), 0.0)
            })
            .collect();
        let v = |c: [f64; 3]| Vec3::new(c[0] as f32, c[1] as f32, c[2] as f32);
        // Wheel bodies have motors of their own: the drive then holds no robot, and
        // its lag costs the step nothing.
        let driven = match p.wheels {
            WheelModel::Bodies => 0,
            WheelModel::Contact => robots.len(),
        };
        let drive = WheelDrive {
            commands: vec![[0.0; 2]; driven],
            speeds: vec![[0.0; 2]; driven],
            follow: if p.contact_wheel_lag > 0.0 {
                -(-p.control_step / p.contact_wheel_lag).exp_m1() as f32
            } else {
                1.0
            },
            turn_scale: p.contact_turn_scale as f32,
            wheel_radius,
        };
        Self {
            world,
            robots,
            drive,
            substeps: p.substeps,
            wheel_radius,
            motor_factor: p.wheel_motor_factor as f32,
            shell_radius,
            ir_dirs,
            ir_range: r.ir_range as f32,
            connectors: [v(r.front_connector), v(r.rear_connector)],
            pitch_damping: p.shell_pitch_damping as f32 * inertia,
            actuator_motor: (
                scenario.snakebot.motor_stiffness as f32,
                scenario.snakebot.motor_damping as f32,
            ),
            actuator_max_torque: scenario.snakebot.motor_max_torque as f32,
            capture_distance: scenario.docking.capture_distance as f32,
            capture_cos: (scenario.docking.capture_angle_deg as f32)
                .to_radians()
                .cos(),
            chain_extra_iterations: scenario.snakebot.extra_solver_iterations,
        }
    }

    /// Brakes each shell's rotation about its own axle line: the low-slung shell
    /// otherwise rocks like an undamped pendulum after every change of speed, where
    /// a real robot's gearbox and rolling resistance would stop it. Yaw and roll
    /// stay free, so turns on the spot are not slowed.
    fn damp_pitch(&mut self) {
        let c = self.pitch_damping;
        for robot in &self.robots {
            let body = &mut self.world.bodies[robot.shell];
            let axle = *body.rotation() * Vec3::Y;
            let rate = body.angvel().dot(axle);
            body.reset_torques(false);
            body.add_torque(axle * (-c * rate), true);
        }
    }

    fn shell(&self, i: usize) -> &RigidBody {
        &self.world.bodies[self.robots[i].shell]
    }

    /// A chain of docked modules needs more solver iterations than free robots: with
    /// two, its joints gave enough that the whole chain rolled over onto its side.
    /// rapier gives the extra iterations to the chain's island only.
    fn update_chain_solver(&mut self, i: usize) {
        let docked = self.robots[i].front.is_some() || self.robots[i].rear.is_some();
        let extra = if docked {
            self.chain_extra_iterations
        } else {
            0
        };
        self.world.bodies[self.robots[i].shell].set_additional_solver_iterations(extra);
    }

    /// Releases whatever robot `b`'s front connector holds.
    fn undock(&mut self, b: usize) {
        if let Some((a, handle)) = self.robots[b].front.take() {
            self.world.remove_impulse_joint(handle);
            self.robots[a].rear = None;
            self.update_chain_solver(a);
            self.update_chain_solver(b);
        }
    }

    fn connector_point(&self, i: usize, which: Connector) -> Vec3 {
        self.shell(i)
            .position()
            .transform_point(self.connectors[which as usize])
    }
}

impl Engine for Rapier3d {
    fn robot_count(&self) -> usize {
        self.robots.len()
    }

    fn set_wheel_speeds(&mut self, i: usize, left: f64, right: f64) {
        let robot = &self.robots[i];
        if robot.motors.is_none() {
            self.drive.command(i, left as f32, right as f32);
            if self.drive.commands[i] != [0.0; 2] || self.drive.speeds[i] != [0.0; 2] {
                // Nothing else wakes a contact-driven robot that has fallen asleep;
                // one whose wheels have stopped may sleep on.
                self.world.bodies[robot.shell].wake_up(true);
            }
        }
        for (handle, speed) in robot.motors.iter().flatten().zip([left, right]) {
            if let Some(joint) = self.world.impulse_joints.get_mut(*handle, true) {
                // The wheel turns about the shell's +y (left) axis; positive spin
                // about it rolls the robot forward.
                joint.data.set_motor_velocity(
                    JointAxis::AngX,
                    speed as f32 / self.wheel_radius,
                    self.motor_factor,
                );
            }
        }
    }

    // All physics sub-steps of one control step.
    fn step(&mut self) {
        self.drive.follow_commands();
        for _ in 0..self.substeps {
            self.damp_pitch();
            self.world.step_with_events(&self.drive, &());
        }
    }

    fn pose(&self, i: usize) -> Pose {
        let body = self.shell(i);
        let t = body.translation();
        let rot = *body.rotation();
        let forward = rot * Vec3::X;
        let up = rot * Vec3::Z;
        let lateral = rot * Vec3::Y;
        Pose {
            position: [t.x as f64, t.y as f64, t.z as f64],
            heading: (forward.y as f64).atan2(forward.x as f64),
            tilt: (up.z.clamp(-1.0, 1.0) as f64).acos(),
            roll: (lateral.z.clamp(-1.0, 1.0) as f64).asin(),
        }
    }

    // The rays are cast level, at the shell centre's height, along the robot's
    // heading: the sensors are taken to sit on a level mount, so the shell's
    // pendulum sway does not point them at the floor.
    fn ir(&self, i: usize, out: &mut [Option<f64>]) {
        let body = self.shell(i);
        let centre = body.translation();
        let yaw = Rotation::from_rotation_z(self.pose(i).heading as f32);
        let filter = QueryFilter::default().exclude_rigid_body(self.robots[i].shell);
        let query = self.world.query_pipeline_with_filter(filter);
        for (dir, slot) in self.ir_dirs.iter().zip(out.iter_mut()) {
            let d = yaw * *dir;
            let ray = Ray::new(centre + d * self.shell_radius, d);
            *slot = query
                .cast_ray(&ray, self.ir_range, true)
                .map(|(_, toi)| toi as f64);
        }
    }

    // The wheels' spin relative to the shell.
    fn wheel_speeds(&self, i: usize) -> (f64, f64) {
        let robot = &self.robots[i];
        let Some([left, right]) = robot.motors else {
            // A wheel driven through its contacts spins as its motor drives it;
            // any slip is at the floor, where an encoder does not see it either.
            let [left, right] = self.drive.speeds[i];
            return (left as f64, right as f64);
        };
        let shell = self.shell(i);
        let axle = *shell.rotation() * Vec3::Y;
        let rim = |h: ImpulseJointHandle| {
            let wheel = self.world.impulse_joints.get(h).map(|j| j.body2());
            wheel.map_or(0.0, |w| {
                let spin = (self.world.bodies[w].angvel() - shell.angvel()).dot(axle);
                (spin * self.wheel_radius) as f64
            })
        };
        (rim(left), rim(right))
    }

    fn front_partner(&self, i: usize) -> Option<usize> {
        self.robots[i].front.map(|(a, _)| a)
    }

    fn dock_yaw(&self, b: usize) -> Option<f64> {
        let (a, _) = self.robots[b].front?;
        let forward_b = *self.shell(b).rotation() * Vec3::X;
        let seen_from_a = self.shell(a).rotation().inverse() * forward_b;
        Some((seen_from_a.y as f64).clamp(-1.0, 1.0).asin())
    }

    fn rear_partner(&self, i: usize) -> Option<usize> {
        self.robots[i].rear
    }

    fn set_front_connector(&mut self, b: usize, on: bool) -> Option<usize> {
        if !on {
            self.undock(b);
            return None;
        }
        if self.robots[b].front.is_some() {
            return None;
        }
        let front = self.connector_point(b, Connector::Front);
        let forward_b = *self.shell(b).rotation() * Vec3::X;
        let a = (0..self.robots.len()).find(|&a| {
            a != b
                && self.robots[a].rear.is_none()
                && self.connector_point(a, Connector::Rear).distance(front) <= self.capture_distance
                && (*self.shell(a).rotation() * Vec3::X).dot(forward_b) >= self.capture_cos
        })?;
        self.dock(b, a);
        Some(a)
    }

    // A hinge about `b`'s lateral axis through the two connector points, driven
    // by `b`'s pitch actuator; the locked yaw also pulls a docker that caught
    // slightly askew into line. One free axis per joint: rapier measures the
    // angle of a motor exactly only when it is the joint's one free rotation.
    fn dock(&mut self, b: usize, a: usize) {
        let (stiffness, damping) = self.actuator_motor;
        let joint = RevoluteJointBuilder::new(Vec3::Y)
            .local_anchor1(self.connectors[Connector::Rear as usize])
            .local_anchor2(self.connectors[Connector::Front as usize])
            .contacts_enabled(false)
            .motor_position(0.0, stiffness, damping)
            .motor_max_force(self.actuator_max_torque);
        let handle =
            self.world
                .insert_impulse_joint(self.robots[a].shell, self.robots[b].shell, joint);
        self.robots[b].front = Some((a, handle));
        self.robots[a].rear = Some(b);
        self.update_chain_solver(a);
        self.update_chain_solver(b);
    }

    fn set_pitch(&mut self, b: usize, pitch: f64) {
        let Some((_, handle)) = self.robots[b].front else {
            return;
        };
        let (stiffness, damping) = self.actuator_motor;
        if let Some(joint) = self.world.impulse_joints.get_mut(handle, true) {
            // A positive turn about the lateral (+y) axis dips the nose.
            joint
                .data
                .set_motor_position(JointAxis::AngX, -pitch as f32, stiffness, damping);
        }
    }

    fn connector(&self, i: usize, which: Connector) -> [f64; 3] {
        let p = self.connector_point(i, which);
        [p.x as f64, p.y as f64, p.z as f64]
    }
}

/// The physics hook that drives contact-modelled wheels: each wheel contact's
/// surface moves as a rim spinning at its motor's speed about the axle would,
/// and the friction solver does the rest, slip included.
///
/// The motors are calibrated to respond as the wheel bodies of `"bodies"` do
/// (docs/performance.md): the rims follow their command with a first-order lag,
/// and their difference, which turns the robot, is scaled down as those wheels'
/// slip scales down the turn.
struct WheelDrive {
    /// Rim speeds the controller asked for, m/s, left and right, per robot, with
    /// the turn scaled; empty when the wheels are bodies.
    commands: Vec<[f32; 2]>,
    /// Rim speeds now, m/s, left and right, per robot.
    speeds: Vec<[f32; 2]>,
    /// The share of the gap to its command that a rim closes in one control step.
    follow: f32,
    turn_scale: f32,
    wheel_radius: f32,
}

impl WheelDrive {
    /// Below this a rim told to stop has stopped, m/s; without it, the lag would
    /// leave it turning at a vanishing speed for ever.
    const STOPPED: f32 = 1e-4;

    fn command(&mut self, robot: usize, left: f32, right: f32) {
        let (mean, half_difference) = ((left + right) / 2.0, (right - left) / 2.0);
        let turn = half_difference * self.turn_scale;
        self.commands[robot] = [mean - turn, mean + turn];
    }

    /// Moves every rim one control step toward its command.
    fn follow_commands(&mut self) {
        for (speeds, commands) in self.speeds.iter_mut().zip(&self.commands) {
            for (speed, &command) in speeds.iter_mut().zip(commands) {
                *speed += (command - *speed) * self.follow;
                if command == 0.0 && speed.abs() < Self::STOPPED {
                    *speed = 0.0;
                }
            }
        }
    }

    /// A wheel collider's `user_data`: robot and side, plus one so that 0 marks
    /// every other collider.
    fn tag(robot: usize, side: usize) -> u128 {
        (robot * 2 + side + 1) as u128
    }
}

impl PhysicsHooks for WheelDrive {
    fn modify_solver_contacts(&self, ctx: &mut ContactModificationContext) {
        let (c1, c2) = (&ctx.colliders[ctx.collider1], &ctx.colliders[ctx.collider2]);
        let (wheel, wheel_first) = match (c1.user_data, c2.user_data) {
            (0, 0) => return,
            (0, _) => (c2, false),
            _ => (c1, true),
        };
        let tag = (wheel.user_data - 1) as usize;
        let spin = self.speeds[tag / 2][tag % 2] / self.wheel_radius;
        let axle = wheel.rotation() * Vec3::Y;
        let centre = wheel.translation();
        let Some(rigid) = ctx.rigid_mut() else {
            return;
        };
        let normal = *rigid.normal;
        for contact in rigid.solver_contacts.iter_mut() {
            let at = if wheel_first {
                contact.anchor1
            } else {
                contact.anchor2
            };
            // The rim's surface moves backward at the bottom when the wheel rolls
            // the robot forward; rapier takes it as extra motion of body 1's surface.
            let surface = spin * axle.cross(at - centre);
            let along = surface - normal * normal.dot(surface);
            contact.tangent_velocity = if wheel_first { along } else { -along };
        }
    }
}
