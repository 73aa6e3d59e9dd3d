//! An evolved impatience rule (§5): a genome of GP trees over Table 2's four
//! perceptions, constants, and optionally a random input, evaluated as the
//! increment of Algorithm 1's place.
//!
//! A genome holds one tree per state (`state0` .. `state4`, DESIGN §2), or a
//! single tree (`increment`) that all states share.

use std::path::Path;
use std::sync::Arc;

use snakeswarm_gp::{Erc, Genome, Limits, PrimitiveSet, Program, Tree, XmlError};

use super::State;
use super::increment::{HormonePerception, Increment, Rule};
use crate::scenario::{ControllerKind, Scenario};

/// The terminals an evolved rule reads, in the order they are bound.
pub const PERCEPTIONS: [&str; 4] = ["lowestPH", "requests", "largestModuleSize", "moduleImpact"];

/// Names of the trees of a per-state genome.
pub const STATE_TREES: [&str; 5] = ["state0", "state1", "state2", "state3", "state4"];

/// Name of the tree of a single-tree genome.
pub const SINGLE_TREE: &str = "increment";

/// Why a genome cannot be used as an increment rule.
#[derive(Debug, thiserror::Error)]
pub enum EvolvedError {
    /// The file could not be read.
    #[error("{file}: cannot read: {message}")]
    Io {
        /// The file.
        file: String,
        /// What the operating system said.
        message: String,
    },
    /// The XML is malformed or does not fit the primitive set.
    #[error("{file}: line {}: {}", .error.line, .error.kind)]
    Xml {
        /// The file.
        file: String,
        /// Where and why.
        error: XmlError,
    },
    /// The trees are not one per state nor a single one.
    #[error("{file}: expected trees {STATE_TREES:?} or [\"{SINGLE_TREE}\"], found {found:?}")]
    Trees {
        /// The file.
        file: String,
        /// The tree names found.
        found: Vec<String>,
    },
    /// A tree does not compile against the primitive set.
    #[error("{file}: {message}")]
    Compile {
        /// The file.
        file: String,
        /// Why.
        message: String,
    },
}

/// The primitive set of evolved rules: `+ - * /` (protected) over the four
/// perceptions, float constants in [0, 1], integer constants in [0, 100], and the
/// random input in [0, 1] when `random` is set.
pub fn primitive_set(random: bool) -> PrimitiveSet {
    PrimitiveSet::arithmetic(&PERCEPTIONS, Erc::paper_defaults(), random)
        .expect("the built-in set is valid")
}

/// An evolved increment rule, compiled for speed.
#[derive(Debug)]
pub struct GenomeRule {
    /// One program per state, or one for all.
    programs: Vec<Program>,
    /// The trees the programs were compiled from, to print them.
    trees: Vec<Tree>,
}

impl GenomeRule {
    /// Compiles `genome`, whose trees are one per state or a single one.
    pub fn new(genome: &Genome, set: &PrimitiveSet, origin: &str) -> Result<Self, EvolvedError> {
        if genome.trees.len() != STATE_TREES.len() && genome.trees.len() != 1 {
            return Err(EvolvedError::Trees {
                file: origin.to_owned(),
                found: (0..genome.trees.len())
                    .map(|t| format!("tree{t}"))
                    .collect(),
            });
        }
        let programs = genome
            .trees
            .iter()
            .map(|t| Program::compile(t, set))
            .collect::<Result<_, _>>()
            .map_err(|e| EvolvedError::Compile {
                file: origin.to_owned(),
                message: e.to_string(),
            })?;
        Ok(Self {
            programs,
            trees: genome.trees.clone(),
        })
    }

    /// Each tree's name (`state0`..`state4`, or `increment`) and its formula,
    /// simplified for reading ([`snakeswarm_gp::show`]).
    pub fn formulas(&self) -> Vec<(&'static str, String)> {
        let set = primitive_set(true);
        let names: &[&'static str] = match self.trees.len() {
            1 => &[SINGLE_TREE],
            _ => &STATE_TREES,
        };
        names
            .iter()
            .zip(&self.trees)
            .map(|(name, tree)| (*name, snakeswarm_gp::infix(tree, &set)))
            .collect()
    }

    /// Reads and compiles a genome written by the evolution (XML); `origin` names
    /// the source in errors.
    pub fn from_xml(text: &str, origin: &str) -> Result<Self, EvolvedError> {
        let set = primitive_set(true);
        let xml = |error| EvolvedError::Xml {
            file: origin.to_owned(),
            error,
        };
        let (names, _, genome) =
            snakeswarm_gp::xml::read_genome_named(text, &set, &Limits::default()).map_err(xml)?;
        let per_state = names.iter().map(String::as_str).eq(STATE_TREES);
        if !per_state && names != [SINGLE_TREE] {
            return Err(EvolvedError::Trees {
                file: origin.to_owned(),
                found: names,
            });
        }
        Self::new(&genome, &set, origin)
    }

    /// Reads and compiles a genome file.
    pub fn from_file(path: &Path) -> Result<Self, EvolvedError> {
        let origin = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| EvolvedError::Io {
            file: origin.clone(),
            message: e.to_string(),
        })?;
        Self::from_xml(&text, &origin)
    }
}

impl Increment for GenomeRule {
    fn increment(&self, p: &HormonePerception, state: State, _impatience: f64) -> f64 {
        let program = match self.programs.len() {
            1 => &self.programs[0],
            _ => &self.programs[state as usize],
        };
        program.eval(&[
            p.lowest_ph,
            p.requests,
            p.largest_module_size,
            p.module_impact,
            p.random,
        ])
    }
}

/// Why a controller argument names no controller.
#[derive(Debug, thiserror::Error)]
pub enum ControllerError {
    /// Neither a built-in controller's name nor a genome file.
    #[error("unknown controller `{0}` (known: hormone, swarm, assemble, or a genome .xml file)")]
    Unknown(String),
    /// A genome file that cannot be used as a rule.
    #[error(transparent)]
    Genome(#[from] EvolvedError),
}

/// Puts the controller that `value` names into `scenario`, as `--controller` and the
/// Python package's `controller=` take it: a built-in controller's name, or a genome
/// file (a name ending in `.xml`, or any file that exists). A genome switches the
/// scenario to the hormone controller and comes back as the rule to build the world
/// with.
pub fn set_controller(
    scenario: &mut Scenario,
    value: &str,
) -> Result<Option<Rule>, ControllerError> {
    if let Ok(kind) = value.parse::<ControllerKind>() {
        scenario.controller = kind;
        return Ok(None);
    }
    let path = Path::new(value);
    if value.ends_with(".xml") || path.is_file() {
        let rule = GenomeRule::from_file(path)?;
        scenario.controller = ControllerKind::Hormone;
        return Ok(Some(Rule::Custom(Arc::new(rule))));
    }
    Err(ControllerError::Unknown(value.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_controller_argument_is_a_name_or_a_genome_file() {
        let mut scenario = Scenario::load("corridor").unwrap();
        assert!(set_controller(&mut scenario, "swarm").unwrap().is_none());
        assert_eq!(scenario.controller, ControllerKind::Swarm);
        let genome = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../genomes/hand_written.xml"
        );
        assert!(set_controller(&mut scenario, genome).unwrap().is_some());
        assert_eq!(scenario.controller, ControllerKind::Hormone);
        assert!(matches!(
            set_controller(&mut scenario, "swarmm"),
            Err(ControllerError::Unknown(v)) if v == "swarmm"
        ));
        assert!(matches!(
            set_controller(&mut scenario, "missing.xml"),
            Err(ControllerError::Genome(EvolvedError::Io { .. }))
        ));
    }

    fn genome_xml(trees: &[(&str, &str)]) -> String {
        let mut s = format!(
            "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<genome xmlns=\"{}\" trees=\"{}\">\n",
            snakeswarm_gp::xml::NAMESPACE,
            trees.len()
        );
        for (name, body) in trees {
            s += &format!("  <tree name=\"{name}\">\n    {body}\n  </tree>\n");
        }
        s + "</genome>\n"
    }

    fn seen(lowest_ph: f64) -> HormonePerception {
        HormonePerception {
            lowest_ph,
            requests: 3.0,
            largest_module_size: 4.0,
            module_impact: 1.0,
            random: 0.5,
        }
    }

    #[test]
    fn a_per_state_genome_adds_its_state_s_tree() {
        let trees: Vec<(String, String)> = (0..5)
            .map(|s| {
                (
                    format!("state{s}"),
                    format!("<const type=\"int\">{s}</const>"),
                )
            })
            .collect();
        let refs: Vec<(&str, &str)> = trees
            .iter()
            .map(|(a, b)| (a.as_str(), b.as_str()))
            .collect();
        let rule = GenomeRule::from_xml(&genome_xml(&refs), "g.xml").unwrap();
        assert_eq!(rule.increment(&seen(0.0), State::Swarming, 0.0), 0.0);
        assert_eq!(rule.increment(&seen(0.0), State::Docked, 0.0), 4.0);
    }

    #[test]
    fn a_single_tree_reads_the_perceptions_and_the_random_input() {
        let body = "<add><div><var name=\"lowestPH\"/><const type=\"int\">100</const></div><random/></add>";
        let rule = GenomeRule::from_xml(&genome_xml(&[(SINGLE_TREE, body)]), "g.xml").unwrap();
        assert_eq!(rule.increment(&seen(700.0), State::Snakebot, 0.0), 7.5);
    }

    #[test]
    fn bad_genomes_are_refused_naming_the_file_and_the_reason() {
        let unknown = genome_xml(&[(SINGLE_TREE, "<var name=\"temperature\"/>")]);
        let e = GenomeRule::from_xml(&unknown, "bad.xml")
            .unwrap_err()
            .to_string();
        assert!(e.contains("bad.xml") && e.contains("temperature"), "{e}");
        let arity = genome_xml(&[(SINGLE_TREE, "<add><var name=\"requests\"/></add>")]);
        let e = GenomeRule::from_xml(&arity, "bad.xml")
            .unwrap_err()
            .to_string();
        assert!(e.contains("bad.xml") && e.contains("children"), "{e}");
        let four: Vec<(String, &str)> = (0..4)
            .map(|s| (format!("state{s}"), "<var name=\"requests\"/>"))
            .collect();
        let refs: Vec<(&str, &str)> = four.iter().map(|(a, b)| (a.as_str(), *b)).collect();
        let e = GenomeRule::from_xml(&genome_xml(&refs), "bad.xml")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("bad.xml") && e.contains("state4"),
            "a tree missing for a state: {e}"
        );
    }
}
