//! The robots' radio (§3.3): broadcast and addressed messages with a range,
//! delivered at the next control step, with a received signal strength that falls
//! with distance and from which a receiver estimates how far the sender is.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::scenario::RadioSpec;

/// A robot's radio address: its index in the trial.
pub type RobotId = usize;

/// The messages of the reconfiguration protocol and the chain broadcasts. `chain`
/// always names the chain's head, which identifies the chain.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Message {
    /// A robot whose rear connector is free asks for a robot to dock to it;
    /// `size` is the number of modules in its chain so far.
    DockRequest {
        /// The chain's head.
        chain: RobotId,
        /// Modules in the chain so far.
        size: usize,
    },
    /// An available robot answers a request.
    DockReply {
        /// The chain asked about.
        chain: RobotId,
    },
    /// The waiting robot to the replier it chose: dock to me. Repeated as the
    /// keep-alive; `heading` is the waiting robot's compass heading.
    Guide {
        /// The waiting robot's chain.
        chain: RobotId,
        /// The waiting robot's heading, radians.
        heading: f64,
    },
    /// The waiting robot to a replier it did not choose or has given up on.
    Release {
        /// The waiting robot's chain.
        chain: RobotId,
    },
    /// The waiting robot confirms a dock and gives the new module its ID, counted
    /// from the head (0).
    Welcome {
        /// The chain joined.
        chain: RobotId,
        /// The new module's ID.
        id: usize,
    },
    /// The tail that got no answer tells its chain to move: every module sets its
    /// gait clock to `t0` now and knows the chain's `size`.
    Start {
        /// The chain.
        chain: RobotId,
        /// Modules in the chain.
        size: usize,
        /// The sender's clock when sent; receivers add one control step.
        t0: f64,
    },
    /// A chain's size, broadcast by its head so that others learn
    /// `largestModuleSize` (an initiator alone counts 1).
    ChainSize {
        /// The chain.
        chain: RobotId,
        /// Modules in it.
        size: usize,
    },
    /// A module left its chain by releasing its front connector.
    Left {
        /// The chain left.
        chain: RobotId,
        /// The ID the module had.
        id: usize,
    },
}

/// A message as sent: to one robot, or to every robot in range.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Outgoing {
    /// The addressee; `None` broadcasts.
    pub to: Option<RobotId>,
    /// The content.
    pub message: Message,
}

/// A message as received.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Received {
    /// The sender.
    pub from: RobotId,
    /// Whether it was addressed to this robot (rather than broadcast).
    pub addressed: bool,
    /// The content.
    pub message: Message,
    /// Received signal strength, dBm.
    pub strength_dbm: f64,
}

/// How signal strength falls with distance: the log-distance path-loss model,
/// `strength = tx_power_dbm - 10 * path_loss_exponent * log10(d / 1 m)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SignalModel {
    /// Strength at 1 m, dBm.
    pub tx_power_dbm: f64,
    /// 2 in free space; higher indoors.
    pub path_loss_exponent: f64,
}

impl SignalModel {
    /// The model a scenario sets.
    pub fn from_spec(spec: &RadioSpec) -> Self {
        Self {
            tx_power_dbm: spec.tx_power_dbm,
            path_loss_exponent: spec.path_loss_exponent,
        }
    }

    /// Strength received at distance `d` metres. Distances under 1 cm read as 1 cm:
    /// the antennas cannot come closer.
    pub fn strength_at(&self, d: f64) -> f64 {
        self.tx_power_dbm - 10.0 * self.path_loss_exponent * d.max(0.01).log10()
    }

    /// The distance a receiver infers from a strength, the inverse of [`Self::strength_at`].
    pub fn distance_from(&self, strength_dbm: f64) -> f64 {
        10f64.powf((self.tx_power_dbm - strength_dbm) / (10.0 * self.path_loss_exponent))
    }
}

/// The medium: what was sent during one step, delivered at the next.
#[derive(Clone, Debug)]
pub struct Radio {
    range: f64,
    loss: f64,
    signal: SignalModel,
    rng: ChaCha8Rng,
    in_flight: Vec<(RobotId, Outgoing)>,
}

impl Radio {
    /// A silent medium; `seed` drives message loss.
    pub fn new(spec: &RadioSpec, seed: u64) -> Self {
        Self {
            range: spec.range,
            loss: spec.loss,
            signal: SignalModel::from_spec(spec),
            rng: ChaCha8Rng::seed_from_u64(seed),
            in_flight: Vec::new(),
        }
    }

    /// The signal model receivers use to estimate distances.
    pub fn signal(&self) -> SignalModel {
        self.signal
    }

    /// Queues what robot `from` sends this step.
    pub fn send(&mut self, from: RobotId, messages: &[Outgoing]) {
        self.in_flight.extend(messages.iter().map(|m| (from, *m)));
    }

    /// Delivers everything queued since the last call to the robots at `positions`
    /// (indexed by address) within range: each inbox is cleared first, then filled
    /// in sending order. A robot never hears itself.
    pub fn deliver(&mut self, positions: &[[f64; 3]], inboxes: &mut [Vec<Received>]) {
        inboxes.iter_mut().for_each(Vec::clear);
        for (from, out) in self.in_flight.drain(..) {
            let targets = match out.to {
                Some(to) if to < positions.len() => to..to + 1,
                Some(_) => continue,
                None => 0..positions.len(),
            };
            for to in targets {
                if to == from {
                    continue;
                }
                let d = distance(positions[from], positions[to]);
                // Every delivery draws, lossy or not, so that the stream does not
                // depend on which messages happen to be in range.
                let lost = self.rng.random::<f64>() < self.loss;
                if d > self.range || lost {
                    continue;
                }
                inboxes[to].push(Received {
                    from,
                    addressed: out.to.is_some(),
                    message: out.message,
                    strength_dbm: self.signal.strength_at(d),
                });
            }
        }
    }
}

fn distance(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn radio(loss: f64) -> Radio {
        let spec = RadioSpec {
            range: 2.0,
            loss,
            tx_power_dbm: -40.0,
            path_loss_exponent: 2.0,
        };
        Radio::new(&spec, 3)
    }

    const HELLO: Message = Message::ChainSize { chain: 0, size: 1 };

    #[test]
    fn broadcasts_reach_robots_in_range_at_the_next_delivery_only() {
        let mut r = radio(0.0);
        let positions = [
            [0.0, 0.0, 0.0],
            [1.9, 0.0, 0.0],
            [2.1, 0.0, 0.0],
            [0.0, 1.0, 0.0],
        ];
        let mut inboxes = vec![Vec::new(); 4];
        r.send(
            0,
            &[Outgoing {
                to: None,
                message: HELLO,
            }],
        );
        assert!(
            inboxes.iter().all(Vec::is_empty),
            "nothing arrives before the next step"
        );
        r.deliver(&positions, &mut inboxes);
        assert!(inboxes[0].is_empty(), "a robot does not hear itself");
        assert_eq!(inboxes[1].len(), 1);
        assert!(inboxes[2].is_empty(), "beyond the range");
        assert_eq!(inboxes[3][0].from, 0);
        assert!(!inboxes[3][0].addressed);
        r.deliver(&positions, &mut inboxes);
        assert!(inboxes.iter().all(Vec::is_empty), "a message arrives once");
    }

    #[test]
    fn addressed_messages_reach_only_their_addressee() {
        let mut r = radio(0.0);
        let positions = [[0.0; 3], [0.5, 0.0, 0.0], [0.6, 0.0, 0.0]];
        let mut inboxes = vec![Vec::new(); 3];
        r.send(
            1,
            &[
                Outgoing {
                    to: Some(2),
                    message: HELLO,
                },
                Outgoing {
                    to: Some(9),
                    message: HELLO,
                },
            ],
        );
        r.deliver(&positions, &mut inboxes);
        assert!(inboxes[0].is_empty());
        assert!(inboxes[2][0].addressed);
    }

    #[test]
    fn distance_is_estimated_from_strength_within_ten_percent() {
        let mut r = radio(0.0);
        let mut inboxes = vec![Vec::new(); 2];
        for d in [0.05, 0.1, 0.3, 0.77, 1.5, 1.99] {
            r.send(
                0,
                &[Outgoing {
                    to: Some(1),
                    message: HELLO,
                }],
            );
            r.deliver(&[[0.0; 3], [d * 0.6, d * 0.8, 0.0]], &mut inboxes);
            let estimate = r.signal().distance_from(inboxes[1][0].strength_dbm);
            assert!(
                (estimate - d).abs() < 0.1 * d,
                "{d} m estimated as {estimate} m"
            );
        }
    }

    #[test]
    fn loss_drops_about_its_share_of_messages() {
        let mut r = radio(0.3);
        let mut inboxes = vec![Vec::new(); 2];
        let mut received = 0;
        for _ in 0..2000 {
            r.send(
                0,
                &[Outgoing {
                    to: None,
                    message: HELLO,
                }],
            );
            r.deliver(&[[0.0; 3], [0.1, 0.0, 0.0]], &mut inboxes);
            received += inboxes[1].len();
        }
        assert!(
            (1300..1500).contains(&received),
            "{received} of 2000 arrived at 30% loss"
        );
    }
}
