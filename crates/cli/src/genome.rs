//! `snakeswarm genome`: an evolved rule's trees as formulas, to read what it does.

use anyhow::Result;
use clap::Args;
use snakeswarm_sim::robot::hormone::fired;
use snakeswarm_sim::robot::{GenomeRule, State};

use crate::output::load_scenario;

/// Arguments of `snakeswarm genome`.
#[derive(Args)]
pub struct GenomeArgs {
    /// The genome file (XML).
    genome: std::path::PathBuf,
    /// The scenario whose hormone decay and threshold the printout states.
    #[arg(long, default_value = "corridor")]
    scenario: String,
    /// Print one JSON object, tree name to formula.
    #[arg(long)]
    json: bool,
}

/// Runs `snakeswarm genome`.
pub fn genome(a: GenomeArgs) -> Result<()> {
    let rule = GenomeRule::from_file(&a.genome)?;
    let hormone = load_scenario(&a.scenario)?.hormone;
    let formulas = rule.formulas();
    if a.json {
        let trees: serde_json::Map<String, serde_json::Value> = formulas
            .into_iter()
            .map(|(name, f)| (name.to_owned(), f.into()))
            .collect();
        println!(
            "{}",
            serde_json::json!({ "genome": a.genome.display().to_string(), "trees": trees })
        );
        return Ok(());
    }
    println!("{}", a.genome.display());
    println!(
        "at every hormone update: impatience = {} * impatience + increment, never below 0;\n\
         at {} the robot changes state (simplified formulas; the XML is what runs)",
        hormone.decay, hormone.threshold
    );
    if let [(_, formula)] = formulas.as_slice() {
        println!("  increment, in every state = {formula}");
        return Ok(());
    }
    for (state, (_, formula)) in State::ALL.iter().zip(&formulas) {
        let label = format!(
            "state {} ({}, fires to {})",
            state.number(),
            state.describe(),
            fired(*state).number()
        );
        println!("  {label:<52} += {formula}");
    }
    Ok(())
}
