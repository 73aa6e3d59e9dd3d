//! What the commands share: loading scenarios, progress bars, and writing files
//! so that a reader never sees half of one.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::{Duration, UNIX_EPOCH};

use anyhow::{Context, Result};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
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

/// Finished trials kept in a folder, one JSON file each, so that a long command
/// (`experiment heads`, `sweep`, `check`) that is interrupted picks up where it
/// stopped, and every trial's result stays on disk to study.
///
/// A kept trial is taken again only for the same identity (the whole scenario as
/// TOML, the seed, the length and whatever else the command folds in) and from the
/// same `snakeswarm` executable, since a trial's bits are the same only for the same
/// binary. Anything else, or a file that does not read, runs afresh and is
/// overwritten.
pub struct KeptTrials {
    dir: PathBuf,
    build: String,
}

/// How one trial is named on disk and recognised again.
pub struct TrialKey {
    /// The start of the file's name, e.g. `heads-2-seed-7`.
    pub label: String,
    /// Everything the trial's result depends on but the binary.
    pub identity: String,
}

/// A kept trial's file.
#[derive(Serialize, Deserialize)]
struct KeptTrial<T> {
    build: String,
    identity: String,
    result: T,
}

impl KeptTrials {
    /// Keeps trials in `dir`, created if missing.
    pub fn open(dir: &Path) -> Result<Self> {
        ensure_dir(dir)?;
        // The running executable's size and modification time: every build differs.
        let exe = std::env::current_exe().context("cannot find the running executable")?;
        let meta =
            std::fs::metadata(&exe).with_context(|| format!("cannot read {}", exe.display()))?;
        let modified = meta
            .modified()
            .ok()
            .and_then(|t| t.duration_since(UNIX_EPOCH).ok())
            .map_or(0, |d| d.as_nanos());
        Ok(Self {
            dir: dir.to_owned(),
            build: format!(
                "{} {} bytes {modified}",
                env!("CARGO_PKG_VERSION"),
                meta.len()
            ),
        })
    }

    fn path(&self, key: &TrialKey) -> PathBuf {
        self.dir.join(format!(
            "{}-{:016x}.json",
            key.label,
            fnv1a(key.identity.as_bytes())
        ))
    }

    fn get<T: DeserializeOwned>(&self, key: &TrialKey) -> Option<T> {
        let text = std::fs::read_to_string(self.path(key)).ok()?;
        let kept: KeptTrial<T> = serde_json::from_str(&text).ok()?;
        (kept.build == self.build && kept.identity == key.identity).then_some(kept.result)
    }

    fn put<T: Serialize>(&self, key: &TrialKey, result: &T) -> Result<()> {
        let kept = KeptTrial {
            build: self.build.clone(),
            identity: key.identity.clone(),
            result,
        };
        write_atomic(&self.path(key), &serde_json::to_vec(&kept)?)
    }
}

/// What a trial of `scenario` on `seed` for `seconds` depends on, for [`TrialKey`].
pub fn trial_identity(scenario: &Scenario, seed: u64, seconds: f64) -> String {
    format!(
        "{}\n# trial\nseed = {seed}\nseconds = {seconds:?}\n",
        scenario.to_toml()
    )
}

/// The 64-bit FNV-1a hash: stable across Rust versions and platforms, unlike the
/// standard library's hasher, so kept trials keep their names.
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ b as u64).wrapping_mul(0x0100_0000_01b3)
    })
}

/// [`run_trials`] for trials that may fail, taking from `kept` the trials it already
/// holds and adding each new one as soon as it ends.
pub fn run_kept_trials<I: Sync, T: Send + Serialize + DeserializeOwned>(
    threads: usize,
    items: &[I],
    kept: Option<&KeptTrials>,
    key: impl Fn(&I) -> TrialKey + Sync,
    trial: impl Fn(&I) -> Result<T> + Sync,
) -> Result<Vec<T>> {
    let mut results: Vec<Option<T>> = items
        .iter()
        .map(|i| kept.and_then(|kept| kept.get(&key(i))))
        .collect();
    let todo: Vec<usize> = (0..items.len()).filter(|&k| results[k].is_none()).collect();
    if let Some(kept) = kept.filter(|_| todo.len() < items.len()) {
        eprintln!(
            "{} of {} trials taken from {}, {} to run",
            items.len() - todo.len(),
            items.len(),
            kept.dir.display(),
            todo.len()
        );
    }
    let fresh = run_trials(threads, &todo, |&k| -> Result<T> {
        let result = trial(&items[k])?;
        if let Some(kept) = kept {
            kept.put(&key(&items[k]), &result)?;
        }
        Ok(result)
    })?;
    for (k, result) in todo.into_iter().zip(fresh) {
        results[k] = Some(result?);
    }
    Ok(results.into_iter().flatten().collect())
}
