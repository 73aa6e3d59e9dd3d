//! `snakeswarm plot`: the fitness convergence of one evolution or of many, as in
//! the paper's Figure 6, written as PNG and SVG.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use clap::Args;
use snakeswarm_sim::record::plot::{Band, Chart, Curve, chart_png, chart_svg};

use crate::output::write_atomic;

/// Arguments of `snakeswarm plot`.
#[derive(Args)]
pub struct PlotArgs {
    /// An evolution's folder (with logbook.csv), or a folder of them (run-*/).
    dir: PathBuf,
}

/// One logbook's best, mean and standard deviation per generation.
struct Logbook {
    best: Vec<(f64, f64)>,
    mean: Vec<(f64, f64, f64)>,
}

fn read_logbook(path: &Path) -> Result<Logbook> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().context("empty logbook")?.split(',').collect();
    let col = |name: &str| {
        header
            .iter()
            .position(|c| *c == name)
            .with_context(|| format!("{}: no `{name}` column", path.display()))
    };
    let (g, b, m, s) = (col("generation")?, col("best")?, col("mean")?, col("std")?);
    let mut out = Logbook {
        best: Vec::new(),
        mean: Vec::new(),
    };
    for (n, line) in lines.enumerate() {
        let f: Vec<&str> = line.split(',').collect();
        let num = |i: usize| -> Result<f64> {
            f.get(i).and_then(|v| v.parse().ok()).with_context(|| {
                format!(
                    "{}: line {}: column {} is not a number",
                    path.display(),
                    n + 2,
                    header[i]
                )
            })
        };
        let (gen_, best, mean, std) = (num(g)?, num(b)?, num(m)?, num(s)?);
        out.best.push((gen_, best));
        out.mean.push((gen_, mean - std, mean + std));
    }
    Ok(out)
}

const BLUE: [u8; 3] = [0, 114, 178];
const ORANGE: [u8; 3] = [213, 94, 0];
const GREY: [u8; 3] = [170, 170, 170];

/// Runs `snakeswarm plot`.
pub fn plot(a: PlotArgs) -> Result<()> {
    let single = a.dir.join("logbook.csv");
    let mut chart = Chart {
        x_label: "generation".into(),
        y_label: "fitness (Eq. 2)".into(),
        // Figure 6's marks: about where the first and second low walls are crossed.
        guides: vec![
            (60.0, "first low wall".into()),
            (80.0, "second low wall".into()),
        ],
        ..Chart::default()
    };
    if single.is_file() {
        let log = read_logbook(&single)?;
        chart.title = format!("fitness convergence: {}", a.dir.display());
        chart.bands.push(Band {
            points: log.mean.clone(),
            colour: ORANGE,
        });
        let mean = log.mean.iter().map(|p| (p.0, (p.1 + p.2) / 2.0)).collect();
        chart.curves.push(Curve {
            label: "population mean".into(),
            points: mean,
            colour: ORANGE,
            width: 2.0,
            dashed: false,
        });
        chart.curves.push(Curve {
            label: "best".into(),
            points: log.best,
            colour: BLUE,
            width: 3.0,
            dashed: false,
        });
    } else {
        let mut runs: Vec<PathBuf> = std::fs::read_dir(&a.dir)
            .with_context(|| format!("cannot read {}", a.dir.display()))?
            .filter_map(|e| e.ok().map(|e| e.path().join("logbook.csv")))
            .filter(|p| p.is_file())
            .collect();
        runs.sort();
        if runs.is_empty() {
            bail!(
                "{}: neither logbook.csv nor run folders with one",
                a.dir.display()
            );
        }
        let logs: Vec<Logbook> = runs
            .iter()
            .map(|p| read_logbook(p))
            .collect::<Result<_>>()?;
        chart.title = format!(
            "fitness convergence of {} runs: {}",
            logs.len(),
            a.dir.display()
        );
        let generations = logs.iter().map(|l| l.best.len()).min().unwrap_or(0);
        let across: Vec<(f64, f64, f64)> = (0..generations)
            .map(|g| {
                let v: Vec<f64> = logs.iter().map(|l| l.best[g].1).collect();
                let mean = v.iter().sum::<f64>() / v.len() as f64;
                let sd =
                    (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / v.len() as f64).sqrt();
                (g as f64, mean, sd)
            })
            .collect();
        chart.bands.push(Band {
            points: across.iter().map(|p| (p.0, p.1 - p.2, p.1 + p.2)).collect(),
            colour: BLUE,
        });
        for (i, l) in logs.iter().enumerate() {
            let label = if i == 0 {
                "each run's best".into()
            } else {
                String::new()
            };
            chart.curves.push(Curve {
                label,
                points: l.best.clone(),
                colour: GREY,
                width: 1.5,
                dashed: false,
            });
        }
        let mean = across.iter().map(|p| (p.0, p.1)).collect();
        chart.curves.push(Curve {
            label: "average of runs".into(),
            points: mean,
            colour: BLUE,
            width: 4.0,
            dashed: true,
        });
    }
    let png = chart_png(&chart, 1200, 700)?;
    let svg = chart_svg(&chart, 1200, 700)?;
    write_atomic(&a.dir.join("convergence.png"), &png)?;
    write_atomic(&a.dir.join("convergence.svg"), svg.as_bytes())?;
    println!("{}", a.dir.join("convergence.png").display());
    println!("{}", a.dir.join("convergence.svg").display());
    Ok(())
}
