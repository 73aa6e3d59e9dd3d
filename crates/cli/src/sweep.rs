//! `snakeswarm sweep`: the mission over a grid of scenario overrides, each point
//! over the same seeds, with the figures of `experiment heads` per point.

use std::path::PathBuf;
use std::sync::Arc;

use anyhow::{Result, bail};
use clap::Args;
use serde::Serialize;
use snakeswarm_sim::scenario::{EngineKind, override_value};
use snakeswarm_sim::{Outcome, World};

use crate::experiment::SeedFigures;
use crate::output::{
    KeptTrials, TrialKey, load_scenario_on, run_kept_trials, trial_identity, write_atomic,
};

/// Arguments of `snakeswarm sweep`.
#[derive(Args)]
pub struct SweepArgs {
    /// A dotted scenario key and the values to try, e.g.
    /// `hormone.pheromone_ceiling=400,600,800`; repeat for a grid. A value is read
    /// as TOML (`0.5`, `true`, `"flat"`) or else as a plain string.
    #[arg(long = "set", value_name = "KEY=V1,V2,..", required = true)]
    set: Vec<String>,
    /// A built-in scenario's name or a scenario file.
    #[arg(long, default_value = "corridor")]
    scenario: String,
    /// The engine: 3d or flat (default: the scenario's).
    #[arg(long)]
    engine: Option<EngineKind>,
    /// Seeds per point.
    #[arg(long, default_value_t = 10)]
    seeds: u64,
    /// The first seed; the seeds are N..N+seeds-1.
    #[arg(long, default_value_t = 1)]
    first_seed: u64,
    /// Simulated seconds per trial (default: the scenario's).
    #[arg(long)]
    seconds: Option<f64>,
    /// Trials at once (0: one per core); results do not depend on it.
    #[arg(long, default_value_t = 0)]
    threads: usize,
    /// Print one JSON object with a `rows` list; each row carries its figures and,
    /// in `trials`, every seed's summary.
    #[arg(long, conflicts_with = "csv")]
    json: bool,
    /// Also write the rows to FILE as CSV.
    #[arg(long, value_name = "FILE")]
    csv: Option<PathBuf>,
    /// Keep each finished trial's summary in DIR, one JSON file each; run again with
    /// the same DIR, an interrupted sweep picks up where it stopped.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
}

/// One point of the grid, its figures and the trials they come from.
#[derive(Serialize)]
struct Row<'a> {
    /// The overridden keys and their values, in `--set` order.
    #[serde(serialize_with = "as_map")]
    set: Vec<(String, String)>,
    #[serde(flatten)]
    figures: SeedFigures,
    trials: &'a [Outcome],
}

fn as_map<S: serde::Serializer>(set: &[(String, String)], s: S) -> Result<S::Ok, S::Error> {
    s.collect_map(set.iter().map(|(k, v)| (k, v)))
}

/// `KEY=V1,V2,..` as the key and its values. Commas inside brackets belong to
/// the value, so `arena.walls[2].gaps=[[0.0,0.2]]` is one value.
fn parse_set(arg: &str) -> Result<(String, Vec<String>)> {
    let Some((key, values)) = arg.split_once('=') else {
        bail!("--set {arg}: expected KEY=V1,V2,.. such as hormone.head_modules=1,2");
    };
    let mut out = Vec::new();
    let (mut depth, mut start) = (0i32, 0);
    for (i, c) in values.char_indices() {
        match c {
            '[' => depth += 1,
            ']' => depth -= 1,
            ',' if depth == 0 => {
                out.push(values[start..i].trim().to_string());
                start = i + 1;
            }
            _ => {}
        }
    }
    out.push(values[start..].trim().to_string());
    if key.trim().is_empty() || out.iter().any(|v| v.is_empty()) {
        bail!("--set {arg}: expected KEY=V1,V2,.. with no empty key or value");
    }
    Ok((key.trim().to_string(), out))
}

/// `snakeswarm sweep`.
pub fn sweep(a: SweepArgs) -> Result<()> {
    let base = load_scenario_on(&a.scenario, a.engine)?;
    let seconds = a.seconds.unwrap_or(base.trial_seconds);
    if a.seeds == 0 || !(seconds.is_finite() && seconds > 0.0) {
        bail!("--seeds and --seconds must be positive");
    }
    let axes: Vec<(String, Vec<String>)> =
        a.set.iter().map(|s| parse_set(s)).collect::<Result<_>>()?;
    // The grid, the last --set varying fastest.
    let mut points: Vec<Vec<(String, String)>> = vec![Vec::new()];
    for (key, values) in &axes {
        points = points
            .into_iter()
            .flat_map(|p| {
                values.iter().map(move |v| {
                    let mut q = p.clone();
                    q.push((key.clone(), v.clone()));
                    q
                })
            })
            .collect();
    }
    let scenarios = points
        .iter()
        .map(|point| {
            let overrides: Vec<_> = point
                .iter()
                .map(|(k, v)| (k.clone(), override_value(v)))
                .collect();
            Ok(Arc::new(base.with_overrides(&overrides, "--set")?))
        })
        .collect::<Result<Vec<_>>>()?;
    let trials: Vec<(usize, u64)> = (0..points.len())
        .flat_map(|k| (a.first_seed..a.first_seed + a.seeds).map(move |seed| (k, seed)))
        .collect();
    let kept = a.out.as_deref().map(KeptTrials::open).transpose()?;
    let key = |&(k, seed): &(usize, u64)| TrialKey {
        label: format!("point-{k}-seed-{seed}"),
        identity: trial_identity(&scenarios[k], seed, seconds),
    };
    let outcomes: Vec<Outcome> =
        run_kept_trials(a.threads, &trials, kept.as_ref(), key, |&(k, seed)| {
            let mut w = World::new(scenarios[k].clone(), seed);
            w.run_until(seconds, |_| {});
            Ok(w.outcome())
        })?;
    let rows: Vec<Row> = points
        .into_iter()
        .zip(outcomes.chunks(a.seeds as usize))
        .map(|(set, o)| Row {
            set,
            figures: SeedFigures::of(o),
            trials: o,
        })
        .collect();
    if let Some(path) = &a.csv {
        write_atomic(path, csv(&rows)?.as_bytes())?;
    }
    if a.json {
        let report = serde_json::json!({
            "scenario": base.name,
            "engine": base.engine,
            "seconds": seconds,
            "first_seed": a.first_seed,
            "rows": rows,
        });
        println!("{report}");
        return Ok(());
    }
    println!(
        "{} on {}, {} engine (seeds {}..={} x {} s):",
        a.set.join(" "),
        base.name,
        base.engine,
        a.first_seed,
        a.first_seed + a.seeds - 1,
        seconds
    );
    let named: Vec<(String, &SeedFigures)> = rows
        .iter()
        .map(|r| {
            let values: Vec<&str> = r.set.iter().map(|(_, v)| v.as_str()).collect();
            (values.join(" "), &r.figures)
        })
        .collect();
    let keys: Vec<&str> = axes.iter().map(|(k, _)| k.as_str()).collect();
    SeedFigures::print_table(&keys.join(" "), &named);
    Ok(())
}

/// The rows as CSV: one column per key, then one per figure.
fn csv(rows: &[Row]) -> Result<String> {
    let mut out = String::new();
    for (i, row) in rows.iter().enumerate() {
        let serde_json::Value::Object(figures) = serde_json::to_value(&row.figures)? else {
            unreachable!("figures serialise to an object");
        };
        if i == 0 {
            let mut header: Vec<String> = row.set.iter().map(|(k, _)| k.clone()).collect();
            header.extend(figures.keys().cloned());
            out.push_str(&header.join(","));
            out.push('\n');
        }
        let mut cells: Vec<String> = row.set.iter().map(|(_, v)| quote(v)).collect();
        cells.extend(figures.values().map(|v| match v {
            serde_json::Value::Null => String::new(),
            other => other.to_string(),
        }));
        out.push_str(&cells.join(","));
        out.push('\n');
    }
    Ok(out)
}

fn quote(v: &str) -> String {
    if v.contains([',', '"', '\n']) {
        format!("\"{}\"", v.replace('"', "\"\""))
    } else {
        v.to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_set_splits_on_commas_outside_brackets() {
        let (k, v) = parse_set("hormone.pheromone_ceiling=400, 600,800").unwrap();
        assert_eq!(k, "hormone.pheromone_ceiling");
        assert_eq!(v, ["400", "600", "800"]);
        let (_, v) = parse_set("arena.walls[2].gaps=[[0.0,0.2]],[[0.0,0.3]]").unwrap();
        assert_eq!(v, ["[[0.0,0.2]]", "[[0.0,0.3]]"]);
        assert!(parse_set("hormone.head_modules").is_err());
        assert!(parse_set("hormone.head_modules=1,,2").is_err());
    }
}
