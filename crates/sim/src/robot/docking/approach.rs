//! The docker's drive to the waiting robot's rear connector: localise it by
//! trilateration, reach a standoff point behind it, align and close in.

use super::*;

/// A docker's drive to the waiting robot's rear connector.
#[derive(Clone, Debug)]
pub(super) struct Approach {
    pub(super) chain: RobotId,
    pub(super) waiter: RobotId,
    /// The waiting robot's heading, from its guides.
    pub(super) heading: f64,
    /// Modules in the waiting robot's chain, to steer round it.
    pub(super) chain_size: usize,
    pub(super) samples: Trilateration,
    /// The waiting robot's centre in this robot's odometry frame, once trusted.
    pub(super) target: Option<DVec2>,
    pub(super) last_range: Option<f64>,
    pub(super) stage: Stage,
    pub(super) heard: f64,
    pub(super) next_keepalive: f64,
    pub(super) docked_since: Option<f64>,
    /// Steering round an obstacle: turn direction, end of the turn, end of the
    /// straight run past it.
    pub(super) detour: Option<(f64, f64, f64)>,
    /// Missed docks in a row so far, each ending with ranges that gave no fix of
    /// the waiting robot; reset by a fix or by localising afresh.
    pub(super) misses_without_fix: usize,
}

#[derive(Clone, Copy, Debug)]
pub(super) enum Stage {
    /// Driving an S-shaped path to give the trilateration a baseline.
    Localising { since: f64 },
    /// Driving to the standoff point behind the waiting robot.
    ToStandoff,
    /// At the standoff point, turning to the waiting robot's heading.
    Align,
    /// Creeping straight in with the connector on; the best range so far and when.
    Final { since: f64, best: f64, best_at: f64 },
    /// Reversing away after a missed dock, until the given time; then back to the
    /// standoff point, or localising afresh after the second miss in a row whose
    /// ranges gave no fix of the waiting robot.
    BackOff { until: f64 },
}

/// Creeping speed of the final straight approach, m/s: slow enough for the IR
/// centring to act; the electromagnet's 3 cm reach forgives the rest.
pub(super) const CREEP: f64 = 0.1;
/// Speed over the last stretch to the standoff point, m/s.
pub(super) const ARRIVE: f64 = 0.08;
/// The last stretch to the standoff point, metres: driven slowly and without
/// steering round what the IR rays see.
pub(super) const ARRIVE_WITHIN: f64 = 0.05;
/// Lateral clearance kept from the waiting chain's axis when steering round it, metres.
pub(super) const CHAIN_CLEARANCE: f64 = 0.10;
/// Missed docks in a row, each leaving no fix of the waiting robot, after which a
/// docker forgets its ranges and localises afresh. A miss that leaves no fix happens
/// on a good fix too, and a retry on it is quicker than localising: localising
/// after the first made the flat engine's reconfigurations longer in 11 of 12 rows
/// of `experiment heads --engine flat` (seeds 1 to 30 and 41 to 50), where after
/// the second its trials are the same to the bit as with no localising at all.
pub(super) const MISSES_BEFORE_RELOCALISING: usize = 2;

impl Approach {
    pub(super) fn new(chain: RobotId, waiter: RobotId, heading: f64, time: f64) -> Self {
        Self {
            chain,
            waiter,
            heading,
            chain_size: 1,
            samples: Trilateration::new(40, 0.01),
            target: None,
            last_range: None,
            stage: Stage::Localising { since: time },
            heard: time,
            next_keepalive: time,
            docked_since: None,
            detour: None,
            misses_without_fix: 0,
        }
    }

    pub(super) fn axis(&self) -> (DVec2, DVec2) {
        let u = DVec2::from_angle(self.heading);
        (u, u.perp())
    }

    /// The docked position: one diameter behind the waiting robot's centre.
    pub(super) fn dock_point(&self, params: &DockingParams, target: DVec2) -> DVec2 {
        let (u, _) = self.axis();
        target - u * params.diameter
    }

    pub(super) fn standoff_point(&self, params: &DockingParams, target: DVec2) -> DVec2 {
        let (u, _) = self.axis();
        target - u * (params.diameter + params.spec.standoff)
    }

    pub(super) fn drive(&mut self, params: &DockingParams, p: &Perception, a: &mut Actuation) {
        a.front_connector = false;
        if p.front_docked {
            self.docked_since.get_or_insert(p.time);
            hold_still(a, true);
            return;
        }
        self.docked_since = None;
        let fix = self.samples.estimate();
        if let Some(t) = fix {
            self.target = Some(t);
        }
        let me = DVec2::from(p.odometry);
        let stage = self.stage;
        self.stage = match (stage, self.target) {
            (Stage::Localising { since }, None) => {
                // Alternate arcs every 3 s: an S path, never a straight line.
                let side = if ((p.time - since) / 3.0).floor() as i64 % 2 == 0 {
                    1.0
                } else {
                    -1.0
                };
                self.avoiding_or(params, p, a, |a| set_wheels(a, params, 0.1, 1.0 * side));
                stage
            }
            (Stage::Localising { .. }, Some(_)) => Stage::ToStandoff,
            (_, None) => Stage::Localising { since: p.time },
            (Stage::ToStandoff, Some(t)) => self.drive_to_standoff(params, p, a, t),
            (Stage::Align, Some(t)) => {
                if me.distance(self.standoff_point(params, t)) > 0.03 {
                    Stage::ToStandoff
                } else {
                    let error = wrap_angle(self.heading - p.heading);
                    set_wheels(a, params, 0.0, (4.0 * error).clamp(-1.5, 1.5));
                    if error.abs() < 5f64.to_radians() {
                        Stage::Final {
                            since: p.time,
                            best: f64::INFINITY,
                            best_at: p.time,
                        }
                    } else {
                        Stage::Align
                    }
                }
            }
            (
                Stage::Final {
                    since,
                    best,
                    best_at,
                },
                Some(t),
            ) => self.final_approach(params, p, a, t, since, best, best_at),
            (Stage::BackOff { until }, Some(_)) => {
                set_wheels(a, params, -0.05, 0.0);
                if p.time < until {
                    stage
                } else if fix.is_some() {
                    self.misses_without_fix = 0;
                    Stage::ToStandoff
                } else if self.misses_without_fix + 1 < MISSES_BEFORE_RELOCALISING {
                    self.misses_without_fix += 1;
                    Stage::ToStandoff
                } else {
                    // The ranges since the last fix were all taken along the one line
                    // of the creep in, which cannot tell a fix that is off to one side,
                    // so a wrong one would lead every retry to the same miss. Seed 95
                    // of the corridor: a fix 4.6 cm off, six misses in 50 s.
                    self.misses_without_fix = 0;
                    self.samples.clear();
                    self.target = None;
                    Stage::Localising { since: p.time }
                }
            }
        };
    }

    /// Drives round the waiting chain (planned) and round anything else the IR rays
    /// see (reactive) to the standoff point, and directly at it over the last
    /// stretch.
    pub(super) fn drive_to_standoff(
        &mut self,
        params: &DockingParams,
        p: &Perception,
        a: &mut Actuation,
        target: DVec2,
    ) -> Stage {
        let me = DVec2::from(p.odometry);
        let to_go = me.distance(self.standoff_point(params, target));
        if to_go < 0.01 {
            a.left = 0.0;
            a.right = 0.0;
            return Stage::Align;
        }
        let waypoint = self.waypoint(params, me, target);
        if to_go < ARRIVE_WITHIN {
            // What the IR rays see this close is the waiting robot, or a wall beside
            // it: steering away from that would undo the approach every time.
            self.detour = None;
            go_to(a, params, p, waypoint, ARRIVE);
        } else {
            self.avoiding_or(params, p, a, |a| {
                go_to(a, params, p, waypoint, params.max_speed)
            });
        }
        Stage::ToStandoff
    }

    /// The next point to drive to: the standoff point when the way is clear of the
    /// chain, else the corner beside and behind the chain on this robot's side, else
    /// a point straight out to that side.
    pub(super) fn waypoint(&self, params: &DockingParams, me: DVec2, target: DVec2) -> DVec2 {
        let standoff = self.standoff_point(params, target);
        let (u, n) = self.axis();
        let length = (self.chain_size.max(1) - 1) as f64 * params.diameter;
        let chain = (target, target + u * length);
        let reach = params.diameter + CHAIN_CLEARANCE * 0.5;
        let blocked = |to: DVec2| segment_distance((me, to), chain) < reach;
        if !blocked(standoff) {
            return standoff;
        }
        let offset = me - target;
        let side = if offset.dot(n) >= 0.0 { 1.0 } else { -1.0 };
        let out = params.diameter + CHAIN_CLEARANCE;
        let corner = standoff + n * (side * out);
        if !blocked(corner) {
            return corner;
        }
        let along = offset.dot(u);
        target + (u * along + n * (side * (out + 0.02)))
    }

    #[allow(clippy::too_many_arguments)]
    pub(super) fn final_approach(
        &mut self,
        params: &DockingParams,
        p: &Perception,
        a: &mut Actuation,
        target: DVec2,
        since: f64,
        mut best: f64,
        mut best_at: f64,
    ) -> Stage {
        let (u, n) = self.axis();
        let rel = DVec2::from(p.odometry) - self.dock_point(params, target);
        let (behind, lateral) = (-rel.dot(u), rel.dot(n));
        let range = self.last_range.unwrap_or(f64::INFINITY);
        if range < best - 0.003 {
            best = range;
            best_at = p.time;
        }
        let overshot = behind < -0.015;
        let off_line = lateral.abs() > 0.04;
        let stalled = p.time - best_at > 3.0;
        let too_long = p.time - since > 2.0 * (params.spec.standoff + 0.05) / CREEP;
        if overshot || off_line || stalled || too_long {
            return Stage::BackOff {
                until: p.time + 1.5,
            };
        }
        // Aim back onto the line behind the rear connector, then refine with the two
        // central IR rays, which see the waiting robot's shell near the end.
        let correction = (-lateral).atan2(behind.max(0.05)).clamp(-0.3, 0.3);
        let mut turn = 4.0 * wrap_angle(self.heading + correction - p.heading);
        turn += self.ir_centring(params, p);
        a.front_connector = true;
        set_wheels(a, params, CREEP, turn.clamp(-1.0, 1.0));
        Stage::Final {
            since,
            best,
            best_at,
        }
    }

    /// A turn rate toward the side whose central IR ray sees the target nearer.
    pub(super) fn ir_centring(&self, params: &DockingParams, p: &Perception) -> f64 {
        let central = |left: bool| {
            params
                .ir_angles
                .iter()
                .zip(p.ir.rays())
                .filter(|(angle, _)| angle.abs() < 0.35 && (**angle > 0.0) == left)
                .filter_map(|(_, d)| *d)
                .fold(f64::INFINITY, f64::min)
        };
        let (left, right) = (central(true), central(false));
        if left.is_finite() && right.is_finite() {
            (8.0 * (right - left)).clamp(-0.3, 0.3)
        } else {
            0.0
        }
    }

    /// Subsumption: steering round what the IR rays see overrides `drive`. The
    /// robot turns away until clear, then runs straight on for a second, so it gets
    /// past the obstacle instead of turning straight back into it.
    pub(super) fn avoiding_or(
        &mut self,
        params: &DockingParams,
        p: &Perception,
        a: &mut Actuation,
        drive: impl FnOnce(&mut Actuation),
    ) {
        let (left, right) = ir_closeness(p.ir.rays(), &params.ir_angles, params.avoid_distance);
        if left > 0.0 || right > 0.0 {
            let dir = match self.detour {
                Some((dir, _, _)) => dir,
                None if left > right => -1.0,
                None => 1.0,
            };
            self.detour = Some((dir, p.time + 0.3, p.time + 1.3));
        }
        match self.detour {
            Some((dir, turn_until, _)) if p.time < turn_until => {
                set_wheels(a, params, 0.0, 2.0 * dir)
            }
            Some((_, _, run_until)) if p.time < run_until => {
                set_wheels(a, params, params.max_speed, 0.0)
            }
            _ => {
                self.detour = None;
                drive(a);
            }
        }
    }
}

/// Go-to-point: turn on the spot when the point is well off to a side, else drive
/// at it while steering, slowing down on arrival.
pub(super) fn go_to(
    a: &mut Actuation,
    params: &DockingParams,
    p: &Perception,
    point: DVec2,
    speed: f64,
) {
    let d = point - DVec2::from(p.odometry);
    let error = wrap_angle(d.y.atan2(d.x) - p.heading);
    let turn = (4.0 * error).clamp(-2.0, 2.0);
    let forward = if error.abs() > 0.6 {
        0.0
    } else {
        speed.min(d.length()) * error.cos()
    };
    set_wheels(a, params, forward, turn);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::{Ir, Sample};
    use crate::scenario::Scenario;

    /// What a docker backing off at `odometry`, facing east, perceives at `time`.
    fn backing_off(time: f64, odometry: [f64; 2]) -> Perception<'static> {
        Perception {
            me: 1,
            time,
            ir: Ir::seen(&[None; 4]),
            heading: 0.0,
            pheromone: Sample::default(),
            odometry,
            front_docked: false,
            rear_docked: false,
            inbox: &[],
        }
    }

    /// A docker that missed, whose fix was made earlier and is off to one side, and
    /// whose ranges since were all taken on the one line it crept in along.
    fn missed_on_a_stale_fix(params: &DockingParams, truth: DVec2) -> Approach {
        let mut ap = Approach::new(0, 0, 0.0, 0.0);
        ap.target = Some(truth + DVec2::new(0.0, 0.046));
        for k in 0..12 {
            let at = truth - DVec2::X * (params.diameter + 0.01 * k as f64);
            ap.samples.add(at, at.distance(truth));
        }
        ap.stage = Stage::BackOff { until: 2.0 };
        ap
    }

    #[test]
    fn a_docker_whose_misses_give_no_new_fix_localises_afresh() {
        let params = DockingParams::from_scenario(&Scenario::corridor());
        let truth = DVec2::new(0.4, 0.1);
        let mut ap = missed_on_a_stale_fix(&params, truth);
        assert_eq!(ap.samples.estimate(), None, "ranges on a line give no fix");
        let mut a = Actuation::default();
        let at = (truth - DVec2::X * 0.2).into();
        ap.drive(&params, &backing_off(1.0, at), &mut a);
        assert!(matches!(ap.stage, Stage::BackOff { .. }), "{:?}", ap.stage);
        // The first miss without a fix is retried on the old fix, the second is not.
        ap.drive(&params, &backing_off(2.0, at), &mut a);
        assert!(matches!(ap.stage, Stage::ToStandoff), "{:?}", ap.stage);
        assert!(ap.target.is_some());
        ap.stage = Stage::BackOff { until: 4.0 };
        ap.drive(&params, &backing_off(4.0, at), &mut a);
        let localising = matches!(ap.stage, Stage::Localising { .. });
        assert!(localising, "{:?}", ap.stage);
        assert_eq!((ap.target, ap.samples.len()), (None, 0));

        // Ranges that fix the target again send it straight back to the standoff
        // point, on the new fix.
        let mut ap = missed_on_a_stale_fix(&params, truth);
        ap.misses_without_fix = 1;
        for k in 0..8 {
            let at = truth - DVec2::from_angle(0.3 * k as f64 - 1.0) * 0.25;
            ap.samples.add(at, at.distance(truth));
        }
        ap.drive(&params, &backing_off(2.0, at), &mut a);
        assert!(matches!(ap.stage, Stage::ToStandoff), "{:?}", ap.stage);
        assert!(ap.target.expect("a fix").distance(truth) < 0.005);
        assert_eq!(ap.misses_without_fix, 0);
    }
}
