//! The secretion rule of the impatience hormone (§4, §5): how much impatience a
//! robot adds in one step, from what it perceives (Table 2) and its state. The
//! hand-coded rule is the paper's Algorithm 1; an evolved genome is another rule.

use std::fmt;
use std::sync::Arc;

use super::State;
use crate::scenario::HormoneSpec;

/// Table 2: what a robot perceives that may change its impatience.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct HormonePerception {
    /// `lowestPH`: the lowest pheromone concentration sensed this step.
    pub lowest_ph: f64,
    /// `requests`: docking requests heard since the robot last changed state.
    pub requests: f64,
    /// `largestModuleSize`: the largest active Snakebot the robot knows of (an
    /// initiator alone counts 1); 0 when it knows of none.
    pub largest_module_size: f64,
    /// `moduleImpact`: `largestModuleSize` minus the size of the robot's own
    /// Snakebot (0 when it is in none).
    pub module_impact: f64,
    /// A fresh uniform number in [0, 1) from the robot's own stream, for evolved
    /// rules with a random input (the paper's Discussion); Algorithm 1 ignores it.
    pub random: f64,
}

/// A secretion rule, as something a robot can evaluate. Implemented by Algorithm 1
/// here and by evolved genomes.
pub trait Increment: Send + Sync + fmt::Debug {
    /// What to add to `impatience` (already decayed this step) in `state`.
    fn increment(&self, p: &HormonePerception, state: State, impatience: f64) -> f64;
}

/// The increment rule a hormone brain runs: Algorithm 1 or any other [`Increment`]
/// (an evolved genome), shared by all robots of a trial.
#[derive(Clone, Debug)]
pub enum Rule {
    /// The paper's hand-coded rule.
    Algorithm1(Algorithm1),
    /// Any other rule.
    Custom(Arc<dyn Increment>),
}

impl Rule {
    /// What to add to `impatience` in `state` given `p`.
    pub fn increment(&self, p: &HormonePerception, state: State, impatience: f64) -> f64 {
        match self {
            Self::Algorithm1(a) => a.increment(p, state, impatience),
            Self::Custom(r) => r.increment(p, state, impatience),
        }
    }
}

/// Algorithm 1 of the paper, literally, with its three constants.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Algorithm1 {
    /// PHEROMONECEILING (paper: 600).
    pub pheromone_ceiling: f64,
    /// REQUESTCEILING (paper: 100).
    pub request_ceiling: f64,
    /// NHEADMODULES (paper: 1).
    pub head_modules: f64,
}

impl Algorithm1 {
    /// The constants a scenario sets.
    pub fn from_spec(spec: &HormoneSpec) -> Self {
        Self {
            pheromone_ceiling: spec.pheromone_ceiling,
            request_ceiling: spec.request_ceiling,
            head_modules: spec.head_modules as f64,
        }
    }
}

impl Increment for Algorithm1 {
    // Kept branch by branch as Algorithm 1 prints them, so it can be read against
    // the paper line by line.
    #[allow(clippy::if_same_then_else)]
    fn increment(&self, p: &HormonePerception, state: State, impatience: f64) -> f64 {
        // Line 1: only an explored neighbourhood or much asking stirs impatience.
        if !(p.lowest_ph > self.pheromone_ceiling || p.requests > self.request_ceiling) {
            return 0.0;
        }
        // Line 2.
        let mut add = 2.0;
        // Lines 3-10: the first branch that applies adds its share. The check on
        // line 3 reads the impatience after line 2's addition.
        if state == State::Snakebot && impatience + add >= 39.9 {
            add += 0.5001;
        } else if matches!(state, State::Snakebot | State::Initiating | State::Docked)
            && p.module_impact > 0.0
        {
            add += 5.0;
        } else if state == State::Swarming && p.largest_module_size < 6.0 {
            add += 5.0;
        } else if state == State::ReadyToJoin && p.largest_module_size < self.head_modules {
            add += 5.0;
        }
        add
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const RULE: Algorithm1 = Algorithm1 {
        pheromone_ceiling: 600.0,
        request_ceiling: 100.0,
        head_modules: 1.0,
    };

    fn seen(lowest_ph: f64, requests: f64, largest: f64, impact: f64) -> HormonePerception {
        HormonePerception {
            lowest_ph,
            requests,
            largest_module_size: largest,
            module_impact: impact,
            random: 0.0,
        }
    }

    #[test]
    fn each_branch_of_algorithm_one_adds_what_the_paper_says() {
        use State::*;
        // Line 1 false: nothing, whatever the state.
        for s in [Swarming, Snakebot, ReadyToJoin, Initiating, Docked] {
            assert_eq!(RULE.increment(&seen(599.0, 100.0, 0.0, 3.0), s, 45.0), 0.0);
        }
        // Line 1 by pheromone or by requests; no sub-condition: 2.
        assert_eq!(
            RULE.increment(&seen(601.0, 0.0, 9.0, 0.0), Swarming, 0.0),
            2.0
        );
        assert_eq!(
            RULE.increment(&seen(0.0, 101.0, 9.0, 0.0), Swarming, 0.0),
            2.0
        );
        // Lines 3-4: a moving Snakebot module near the ceiling.
        assert_eq!(
            RULE.increment(&seen(700.0, 0.0, 15.0, 0.0), Snakebot, 37.9),
            2.0 + 0.5001
        );
        assert_eq!(
            RULE.increment(&seen(700.0, 0.0, 15.0, 0.0), Snakebot, 37.8),
            2.0
        );
        // Line 3 wins over line 5 for state 1 near the ceiling.
        assert_eq!(
            RULE.increment(&seen(700.0, 0.0, 15.0, 4.0), Snakebot, 38.0),
            2.0 + 0.5001
        );
        // Lines 5-6: a smaller chain than the largest known, in states 1, 3 and 4.
        for s in [Snakebot, Initiating, Docked] {
            assert_eq!(RULE.increment(&seen(700.0, 0.0, 8.0, 3.0), s, 0.0), 7.0);
            assert_eq!(RULE.increment(&seen(700.0, 0.0, 8.0, 0.0), s, 0.0), 2.0);
        }
        // Lines 7-8: swarming with no large Snakebot about.
        assert_eq!(
            RULE.increment(&seen(700.0, 0.0, 5.0, 5.0), Swarming, 0.0),
            7.0
        );
        assert_eq!(
            RULE.increment(&seen(700.0, 0.0, 6.0, 6.0), Swarming, 0.0),
            2.0
        );
        // Lines 9-10: ready to join, fewer heads than NHEADMODULES.
        assert_eq!(
            RULE.increment(&seen(700.0, 0.0, 0.0, 0.0), ReadyToJoin, 0.0),
            7.0
        );
        assert_eq!(
            RULE.increment(&seen(700.0, 0.0, 1.0, 1.0), ReadyToJoin, 0.0),
            2.0
        );
        let two_heads = Algorithm1 {
            head_modules: 2.0,
            ..RULE
        };
        assert_eq!(
            two_heads.increment(&seen(700.0, 0.0, 1.0, 1.0), ReadyToJoin, 0.0),
            7.0
        );
    }
}
