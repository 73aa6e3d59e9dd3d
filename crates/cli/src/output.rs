//! What the commands share: loading scenarios, progress bars, and writing files
//! so that a reader never sees half of one.

use std::io::Write;
use std::path::Path;
use std::time::Duration;

use anyhow::{Context, Result};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use snakeswarm_sim::Scenario;
use snakeswarm_sim::scenario::EngineKind;

/// A built-in scenario by name, or a scenario file.
pub fn load_scenario(name_or_path: &str) -> Result<Scenario> {
    // The error already names the file, the key and the reason.
    Ok(Scenario::load(name_or_path)?)
}

/// [`load_scenario`], on `engine` where one is given.
pub fn load_scenario_on(name_or_path: &str, engine: Option<EngineKind>) -> Result<Scenario> {
    let mut scenario = load_scenario(name_or_path)?;
    if let Some(engine) = engine {
        scenario.engine = engine;
    }
    Ok(scenario)
}

/// A progress bar over `total` units on standard error, drawn only when standard
/// error is a terminal.
pub fn progress_bar(total: u64, unit: &str) -> ProgressBar {
    let bar = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stderr());
    let template = format!(
        "{{bar:40.cyan/blue}} {{pos}}/{{len}} {unit} · {{per_sec}} · {{elapsed_precise}} elapsed · {{eta}} left"
    );
    bar.set_style(
        ProgressStyle::with_template(&template)
            .expect("a valid template")
            .progress_chars("█▉▊▋▌▍▎▏ "),
    );
    bar.enable_steady_tick(Duration::from_millis(250));
    bar
}

/// Writes `bytes` to `path` through a temporary file in the same folder and a
/// rename, so the file is either absent, the old one, or complete.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .context("an output path needs a file name")?
        .to_string_lossy();
    let tmp = dir.join(format!(".{name}.{}.tmp", std::process::id()));
    let result = (|| -> std::io::Result<()> {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.with_context(|| format!("cannot write {}", path.display()))
}

/// Creates the output folder if it is missing.
pub fn ensure_dir(dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir)
        .with_context(|| format!("cannot create the output folder {}", dir.display()))
}

/// Runs `trial` on every item, `threads` at a time (0: one per core), with a
/// progress bar; results come back in item order, whatever the thread count.
pub fn run_trials<I: Sync, T: Send>(
    threads: usize,
    items: &[I],
    trial: impl Fn(&I) -> T + Sync,
) -> Result<Vec<T>> {
    use rayon::prelude::*;
    let bar = progress_bar(items.len() as u64, "trials");
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()?;
    let results = pool.install(|| {
        items
            .par_iter()
            .map(|item| {
                let result = trial(item);
                bar.inc(1);
                result
            })
            .collect()
    });
    bar.finish_and_clear();
    Ok(results)
}
