//! Snakebot locomotion (§3.2): every module of a docked chain drives its pitch
//! actuator with Equation 1, from its ID and a timer synchronised over the chain,
//! with the yaw actuators locked, so that a sine wave runs along the chain and the
//! Snakebot crawls rectilinearly.

use super::Actuation;
use crate::scenario::SnakebotSpec;

/// Equation 1: the pitch target of module `id` in a Snakebot of `size` modules,
/// `t` seconds after the chain's synchronised start,
/// `-a (id' - k) pi sin(id' + w t + phi)`, clamped to the actuator's range. `id'` is
/// the ID counted from the head (the paper) or, with `ids_from_tail`, from the tail,
/// which reverses the direction the wave runs.
pub fn pitch_target(spec: &SnakebotSpec, id: usize, size: usize, t: f64) -> f64 {
    let id = gait_index(spec, id, size) as f64;
    let pitch = -spec.amplitude
        * (id - spec.amplitude_origin)
        * std::f64::consts::PI
        * (id + spec.frequency * t + spec.phase).sin();
    pitch.clamp(-spec.pitch_limit, spec.pitch_limit)
}

/// The index Equation 1 uses for module `id` of a chain of `size`.
fn gait_index(spec: &SnakebotSpec, id: usize, size: usize) -> usize {
    if spec.ids_from_tail {
        size.saturating_sub(1).saturating_sub(id)
    } else {
        id
    }
}

/// One module's part of the Snakebot gait: its ID, the chain's size and the
/// synchronised timer.
#[derive(Clone, Debug, PartialEq)]
pub struct Gait {
    spec: SnakebotSpec,
    id: usize,
    size: usize,
    t0: f64,
    clock_offset: f64,
}

impl Gait {
    /// The gait of module `id` (0 = head) in a chain of `size`, whose timer started
    /// at `t0` on the clock of the module that sent the start; `clock_offset` is that
    /// clock minus this module's own clock (0 for the sender itself).
    pub fn new(spec: SnakebotSpec, id: usize, size: usize, t0: f64, clock_offset: f64) -> Self {
        Self {
            spec,
            id,
            size,
            t0,
            clock_offset,
        }
    }

    /// The module's ID, counted from the head.
    pub fn id(&self) -> usize {
        self.id
    }

    /// The number of modules in the chain.
    pub fn size(&self) -> usize {
        self.size
    }

    /// Whether this module is the head, whose front connector is free.
    pub fn is_head(&self) -> bool {
        self.id == 0
    }

    /// Seconds on the chain's synchronised timer when this module's own clock reads `time`.
    pub fn chain_time(&self, time: f64) -> f64 {
        time + self.clock_offset - self.t0
    }

    /// Sets the chain's size, when a module has left it.
    pub fn set_size(&mut self, size: usize) {
        self.size = size;
    }

    /// Drives the module for one step at its own clock's `time` and compass
    /// `heading`: Equation 1 on the pitch, the front connector held on everywhere
    /// but at the head, and the wheels at the gait's speed, each module turning
    /// them a little apart to steer the chain east, the way it was set off.
    pub fn actuate(&self, time: f64, heading: f64, a: &mut Actuation) {
        a.pitch = pitch_target(&self.spec, self.id, self.size, self.chain_time(time));
        let steer = self.spec.steer_gain * super::wrap_angle(-heading);
        a.left = self.spec.wheel_speed - steer;
        a.right = self.spec.wheel_speed + steer;
        a.front_connector = !self.is_head();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::Scenario;
    use std::f64::consts::PI;

    fn spec() -> SnakebotSpec {
        Scenario::corridor().snakebot
    }

    #[test]
    fn equation_one_matches_the_paper_where_it_stays_in_range() {
        let mut s = spec();
        s.pitch_limit = 10.0;
        // id 15, t 0: -0.1 (15 - 16) pi sin(15 - 1) = 0.1 pi sin 14.
        let expected = 0.1 * PI * 14f64.sin();
        assert!((pitch_target(&s, 15, 15, 0.0) - expected).abs() < 1e-12);
        // id 10, t 2: -0.1 (-6) pi sin(10 + 6 - 1) = 0.6 pi sin 15.
        let expected = 0.6 * PI * 15f64.sin();
        assert!((pitch_target(&s, 10, 15, 2.0) - expected).abs() < 1e-12);
        // id 1 at the zero of the sine: sin(1 + 3t - 1) = 0 at t = 0.
        assert!(pitch_target(&s, 1, 15, 0.0).abs() < 1e-12);
    }

    #[test]
    fn the_pitch_is_clamped_to_the_actuator_range() {
        let s = spec();
        // id 0 at t = (pi/2 + 1) / 3: sin = 1, so 1.6 pi, far over the limit.
        let t = (PI / 2.0 + 1.0) / 3.0;
        assert_eq!(pitch_target(&s, 0, 15, t), s.pitch_limit);
        let t = (-PI / 2.0 + 1.0) / 3.0;
        assert_eq!(pitch_target(&s, 0, 15, t), -s.pitch_limit);
        for k in 0..200 {
            let p = pitch_target(&s, k % 15, 15, k as f64 * 0.037);
            assert!(p.abs() <= s.pitch_limit);
        }
    }

    #[test]
    fn counting_from_the_tail_swaps_the_ends() {
        let mut s = spec();
        s.pitch_limit = 10.0;
        let from_head = pitch_target(&s, 0, 6, 0.7);
        s.ids_from_tail = true;
        assert_eq!(pitch_target(&s, 5, 6, 0.7), from_head);
        assert_ne!(pitch_target(&s, 0, 6, 0.7), from_head);
    }

    #[test]
    fn a_module_follows_the_chain_timer_and_holds_its_front_unless_head() {
        let s = spec();
        // The sender's clock runs 0.5 s ahead of this module's; it started at 10.
        let g = Gait::new(s.clone(), 2, 4, 10.0, 0.5);
        assert!((g.chain_time(9.5) - 0.0).abs() < 1e-12);
        let mut a = Actuation::default();
        g.actuate(11.5, 0.0, &mut a);
        assert_eq!(a.pitch, pitch_target(&s, 2, 4, 2.0));
        assert_eq!(
            (a.left, a.right),
            (s.wheel_speed, s.wheel_speed),
            "facing east: no steering"
        );
        assert!(a.front_connector);
        g.actuate(11.5, 0.3, &mut a);
        assert!(a.left > a.right, "heading north of east, it turns right");
        Gait::new(s, 0, 4, 0.0, 0.0).actuate(1.0, 0.0, &mut a);
        assert!(!a.front_connector, "the head's front is free");
    }
}
