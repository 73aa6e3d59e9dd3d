//! Hormone-inspired behaviour switching (§4): each robot keeps an *impatience*
//! value that decays every step and grows by what its increment rule secretes;
//! when it reaches the threshold the robot changes state and the value is spent.
//!
//! The five states and the transitions the hormone fires (Figure 3):
//! 0 -> 2, 2 -> 3, and 1, 3 or 4 -> 0. The others follow events of the
//! reconfiguration protocol: 2 -> 4 on docking, 3 -> 0 for a head nobody answers,
//! 3 or 4 -> 1 when the chain starts.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::docking::{Docking, DockingEvent, DockingParams, ModuleSizes, Phase};
use super::increment::{HormonePerception, Rule};
use super::swarm::SwarmParams;
use super::{Actuation, Brain, Message, Perception, RobotId, State, SwarmBrain};
use crate::scenario::{HormoneSpec, Scenario};

/// The impatience value: its decay, its threshold and its current level.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Impatience {
    /// Fraction kept every step (paper: 0.95).
    pub decay: f64,
    /// Level at which a transition fires (paper: 50).
    pub threshold: f64,
    /// The current level.
    pub value: f64,
}

impl Impatience {
    /// At rest (0).
    pub fn new(decay: f64, threshold: f64) -> Self {
        Self {
            decay,
            threshold,
            value: 0.0,
        }
    }

    /// One step: decay, then `secrete(decayed level)` is added; the level stays at
    /// 0 or above. Returns true, and resets to 0, when the threshold is reached.
    pub fn step(&mut self, secrete: impl FnOnce(f64) -> f64) -> bool {
        let decayed = self.decay * self.value;
        self.value = (decayed + secrete(decayed)).max(0.0);
        if self.value >= self.threshold {
            self.value = 0.0;
            true
        } else {
            false
        }
    }
}

/// The state the hormone moves a robot to when its impatience fires in `state`.
pub fn fired(state: State) -> State {
    match state {
        State::Swarming => State::ReadyToJoin,
        State::ReadyToJoin => State::Initiating,
        State::Snakebot | State::Initiating | State::Docked => State::Swarming,
    }
}

/// What the hormone brain records of one robot, for timelines.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct HormoneReading {
    /// The impatience level after this step.
    pub impatience: f64,
    /// What the robot perceived this step.
    pub perception: HormonePerception,
}

/// The `hormone` controller of one robot: the swarm brain, the docking protocol
/// and the Snakebot gait, switched by impatience.
#[derive(Clone, Debug)]
pub struct HormoneBrain {
    swarm: SwarmBrain,
    docking: Docking,
    sizes: ModuleSizes,
    rule: Rule,
    impatience: Impatience,
    /// The state outside the protocol's own (0 or 2); the protocol's phase decides
    /// while the robot takes part in a reconfiguration.
    swarming: State,
    requests: u32,
    last_state: State,
    reading: HormoneReading,
    /// Seconds between hormone updates, and when the next is due.
    update_interval: f64,
    next_update: f64,
    /// The stream of the rule's random input.
    rng: ChaCha8Rng,
}

impl HormoneBrain {
    /// Robot `me`'s brain, secreting by `rule`; `seed` drives its swarming.
    pub fn new(scenario: &Scenario, me: RobotId, rule: Rule, seed: u64) -> Self {
        let h: &HormoneSpec = &scenario.hormone;
        let mut docking = Docking::new(DockingParams::from_scenario(scenario), me);
        let swarming = if h.initial_state == 2 {
            State::ReadyToJoin
        } else {
            State::Swarming
        };
        if swarming == State::ReadyToJoin {
            docking.make_available();
        }
        Self {
            swarm: SwarmBrain::new(SwarmParams::from_scenario(scenario), seed),
            docking,
            sizes: ModuleSizes::new(scenario.docking.chain_memory),
            rule,
            impatience: Impatience::new(h.decay, h.threshold),
            swarming,
            requests: 0,
            last_state: swarming,
            reading: HormoneReading::default(),
            update_interval: h.update_interval,
            next_update: 0.0,
            rng: ChaCha8Rng::seed_from_u64(crate::seed::mix(seed)),
        }
    }

    /// What the robot perceived and its impatience, as of the last step.
    pub fn reading(&self) -> HormoneReading {
        self.reading
    }

    fn perceive(&mut self, p: &Perception) -> HormonePerception {
        self.sizes.observe(p.time, p.inbox);
        self.requests += p
            .inbox
            .iter()
            .filter(|r| matches!(r.message, Message::DockRequest { .. }))
            .count() as u32;
        // The own chain's size: what the module knows from the protocol, or what its
        // head last broadcast, which is newer for modules that joined early.
        let own = self.docking.chain().map_or(0, |chain| {
            let heard = self.sizes.size_of(chain, p.time).unwrap_or(0);
            self.docking.chain_size().max(heard)
        });
        let largest = self.sizes.largest(p.time).max(own);
        HormonePerception {
            lowest_ph: p.pheromone.lowest() as f64,
            requests: self.requests as f64,
            largest_module_size: largest as f64,
            module_impact: largest.saturating_sub(own) as f64,
            random: self.rng.random(),
        }
    }

    /// Carries out the transition the hormone fired in `state`.
    fn fire(&mut self, state: State, time: f64) {
        match fired(state) {
            State::ReadyToJoin => {
                self.swarming = State::ReadyToJoin;
                self.docking.make_available();
            }
            State::Initiating => self.docking.initiate(time),
            _ => {
                // Leaving a chain or a reconfiguration: the front connector is
                // released and the robot swarms again.
                self.docking.leave();
                self.swarming = State::Swarming;
            }
        }
    }
}

impl Brain for HormoneBrain {
    fn step(&mut self, p: &Perception) -> Actuation {
        let mut a = Actuation::default();
        if let Some(DockingEvent::GaveUp) = self.docking.step(p, &mut a) {
            // A head nobody answered returns to the swarm (state 0).
            self.swarming = State::Swarming;
        }
        let state = self.state();
        if state != self.last_state {
            // `requests` counts only since the last change of state.
            self.requests = 0;
            self.last_state = state;
        }
        let perception = self.perceive(p);
        if p.time + 1e-9 >= self.next_update {
            self.next_update += self.update_interval;
            let rule = &self.rule;
            if self
                .impatience
                .step(|level| rule.increment(&perception, state, level))
            {
                // A robot that has answered a request or is driving to dock has
                // already chosen to join: its impatience is consumed without
                // action. Firing 2 -> 3 there abandoned the dock half-way, and with
                // NHEADMODULES = 2 every docker did so until no dock ever finished.
                let joining = matches!(self.docking.phase(), Phase::Answered | Phase::Approaching);
                if !joining {
                    self.fire(state, p.time);
                    self.requests = 0;
                    self.last_state = self.state();
                }
            }
        }
        self.reading = HormoneReading {
            impatience: self.impatience.value,
            perception,
        };
        if !self.docking.controls_motion() {
            let s = self.swarm.step(p);
            a.left = s.left;
            a.right = s.right;
        }
        a
    }

    fn state(&self) -> State {
        self.docking.state().unwrap_or(self.swarming)
    }

    fn chain(&self) -> Option<RobotId> {
        self.docking.chain()
    }

    fn module_id(&self) -> Option<usize> {
        self.docking.module_id()
    }

    fn activity(&self) -> &'static str {
        self.docking.phase().name()
    }

    fn hormone(&self) -> Option<HormoneReading> {
        Some(self.reading)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pheromone::Sample;
    use crate::radio::Received;
    use crate::robot::Ir;
    use crate::robot::increment::Algorithm1;

    fn brain() -> (HormoneBrain, f64) {
        let s = Scenario::corridor();
        let rule = Rule::Algorithm1(Algorithm1::from_spec(&s.hormone));
        (HormoneBrain::new(&s, 3, rule, 1), s.physics.control_step)
    }

    /// One step of `b` at `time` with every pheromone cell at `ph` and `inbox`.
    fn step(b: &mut HormoneBrain, time: f64, ph: f32, inbox: &[Received]) -> HormoneReading {
        let pheromone = Sample {
            centre: ph,
            neighbours: [Some(ph); 8],
        };
        let p = Perception {
            me: 3,
            time,
            ir: Ir::seen(&[None; 4]),
            heading: 0.0,
            pheromone,
            odometry: [0.0; 2],
            front_docked: false,
            rear_docked: false,
            inbox,
        };
        b.step(&p);
        b.reading()
    }

    fn heard(message: Message) -> Received {
        Received {
            from: 7,
            addressed: false,
            message,
            strength_dbm: -45.0,
        }
    }

    #[test]
    fn requests_count_only_since_the_last_change_of_state() {
        let (mut b, dt) = brain();
        let request = [heard(Message::DockRequest { chain: 7, size: 2 })];
        let mut t = 0.0;
        for _ in 0..5 {
            step(&mut b, t, 100.0, &request);
            t += dt;
        }
        assert_eq!(b.reading().perception.requests, 5.0);
        assert_eq!(b.state(), State::ReadyToJoin);
        // An explored neighbourhood and no chain known: 2 -> 3 fires soon.
        while b.state() == State::ReadyToJoin {
            assert!(t < 30.0, "impatience never fired");
            step(&mut b, t, 900.0, &[]);
            t += dt;
        }
        assert_eq!(b.state(), State::Initiating);
        assert_eq!(
            step(&mut b, t, 900.0, &[]).perception.requests,
            0.0,
            "the count restarts"
        );
        assert_eq!(
            step(&mut b, t + dt, 900.0, &request).perception.requests,
            1.0
        );
    }

    #[test]
    fn a_robot_driving_to_dock_never_initiates_however_impatient() {
        let (mut b, dt) = brain();
        // Chosen by robot 7 at once, and kept on by its guides: the robot drives to
        // dock on explored ground with no chain of 2 known, where a free robot
        // fires 2 -> 3 within seconds (the test above).
        let guide = Received {
            addressed: true,
            ..heard(Message::Guide {
                chain: 7,
                heading: 0.0,
            })
        };
        let mut t = 0.0;
        while t < 30.0 {
            step(&mut b, t, 900.0, std::slice::from_ref(&guide));
            assert_eq!(b.state(), State::ReadyToJoin, "initiated at {t:.1} s");
            assert_eq!(b.docking.phase(), Phase::Approaching);
            t += dt;
        }
    }

    #[test]
    fn largest_module_size_expires_when_chain_broadcasts_stop() {
        let (mut b, dt) = brain();
        let memory = Scenario::corridor().docking.chain_memory;
        let r = step(
            &mut b,
            0.0,
            100.0,
            &[heard(Message::ChainSize { chain: 7, size: 4 })],
        );
        assert_eq!(r.perception.largest_module_size, 4.0);
        assert_eq!(
            r.perception.module_impact, 4.0,
            "not in a chain: the whole size"
        );
        let later = step(&mut b, memory * 0.5, 100.0, &[]);
        assert_eq!(
            later.perception.largest_module_size, 4.0,
            "remembered a while"
        );
        let gone = step(&mut b, memory + dt, 100.0, &[]);
        assert_eq!(
            gone.perception.largest_module_size, 0.0,
            "forgotten without broadcasts"
        );
    }

    fn run(increment: f64, steps: usize) -> (Impatience, Option<usize>) {
        let mut imp = Impatience::new(0.95, 50.0);
        for k in 0..steps {
            if imp.step(|_| increment) {
                return (imp, Some(k));
            }
        }
        (imp, None)
    }

    #[test]
    fn a_constant_two_levels_off_at_forty_and_never_fires() {
        let (imp, fired) = run(2.0, 10_000);
        assert_eq!(fired, None);
        assert!((imp.value - 40.0).abs() < 1e-9, "{}", imp.value);
    }

    #[test]
    fn the_papers_ceilings_hold_and_a_firing_resets() {
        // 2 / 0.05 = 40 is the ceiling of 2 a step; 2.5001 / 0.05 = 50.002 just
        // clears the threshold, so it fires, and the level is spent.
        let (imp, fired) = run(2.5001, 10_000);
        let k = fired.expect("2.5001 a step fires");
        assert_eq!(imp.value, 0.0, "a firing resets to 0");
        assert!(k > 100, "it takes a while to get there: {k} steps");
        assert_eq!(
            run(2.4999, 10_000).1,
            None,
            "just under 2.5 a step never fires"
        );
        // Large increments fire within a few steps: 7 a step from rest, in the
        // n steps that take 140 (1 - 0.95^n) past 50.
        let n = ((1.0 - 50.0 / 140.0_f64).ln() / 0.95_f64.ln()).ceil() as usize;
        assert_eq!(run(7.0, 100).1, Some(n - 1));
    }

    #[test]
    fn negative_secretion_never_takes_impatience_below_zero() {
        let mut imp = Impatience::new(0.95, 50.0);
        imp.step(|_| 10.0);
        imp.step(|_| -100.0);
        assert_eq!(imp.value, 0.0);
    }

    #[test]
    fn each_firing_moves_to_the_paper_s_next_state() {
        use State::*;
        assert_eq!(fired(Swarming), ReadyToJoin);
        assert_eq!(fired(ReadyToJoin), Initiating);
        for s in [Snakebot, Initiating, Docked] {
            assert_eq!(fired(s), Swarming);
        }
    }
}
