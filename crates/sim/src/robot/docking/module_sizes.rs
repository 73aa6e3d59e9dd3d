//! `largestModuleSize` as a robot learns it from the radio.

use crate::radio::{Message, Received, RobotId};

/// `largestModuleSize` (Table 2): the sizes chain heads broadcast, each forgotten
/// `chain_memory` seconds after it was last heard.
#[derive(Clone, Debug, Default)]
pub struct ModuleSizes {
    memory: f64,
    /// `(chain, size, when)`, one per chain: a robot hears a handful, so a list
    /// costs less to keep than a map.
    heard: Vec<(RobotId, usize, f64)>,
}

impl ModuleSizes {
    /// Remembers each chain for `memory` seconds.
    pub fn new(memory: f64) -> Self {
        Self {
            memory,
            heard: Vec::new(),
        }
    }

    /// Takes in this step's chain broadcasts and forgets the expired ones.
    pub fn observe(&mut self, time: f64, inbox: &[Received]) {
        for r in inbox {
            if let Message::ChainSize { chain, size } = r.message {
                match self.heard.iter_mut().find(|(c, _, _)| *c == chain) {
                    Some(entry) => *entry = (chain, size, time),
                    None => self.heard.push((chain, size, time)),
                }
            }
        }
        let memory = self.memory;
        self.heard.retain(|(_, _, at)| time - *at <= memory);
    }

    /// The largest chain size heard within the memory, 0 when none.
    pub fn largest(&self, time: f64) -> usize {
        self.heard
            .iter()
            .filter(|(_, _, at)| time - *at <= self.memory)
            .map(|(_, size, _)| *size)
            .max()
            .unwrap_or(0)
    }

    /// The size last heard from `chain`, if still remembered.
    pub fn size_of(&self, chain: RobotId, time: f64) -> Option<usize> {
        self.heard
            .iter()
            .find(|(c, _, at)| *c == chain && time - *at <= self.memory)
            .map(|(_, s, _)| *s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn module_sizes_remember_the_largest_chain_until_it_goes_quiet() {
        let msg = |chain, size| Received {
            from: chain,
            addressed: false,
            message: Message::ChainSize { chain, size },
            strength_dbm: -40.0,
        };
        let mut m = ModuleSizes::new(5.0);
        m.observe(0.0, &[msg(3, 4), msg(7, 2)]);
        assert_eq!(m.largest(0.0), 4);
        m.observe(3.0, &[msg(7, 2)]);
        assert_eq!(m.largest(4.9), 4);
        m.observe(5.5, &[]);
        assert_eq!(m.largest(5.5), 2, "chain 3 went quiet 5.5 s ago");
        assert_eq!(m.size_of(3, 5.5), None);
        m.observe(9.0, &[]);
        assert_eq!(m.largest(9.0), 0);
    }
}
