//! `snakeswarm fuzz`: mutates example files and feeds them to every reader of
//! user files (scenarios, flat calibration tables, genomes, evolve checkpoints, replays,
//! run files), counting panics, slow cases and errors that do not name the file.
//!
//! A purpose-built mutator rather than cargo-fuzz or AFL: both need nightly
//! Rust or a compiler plugin, and this machine has only the stable toolchain.
//! The mutations know the formats' tokens (numbers, quoted strings, lines), so
//! most cases get past the first syntax check into the validation behind it.
//! Case `k` is generated from the seed and `k` alone, so a run is the same
//! whatever the thread count, and any case can be generated again.

use std::cell::RefCell;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use anyhow::{Context, Result, bail};
use clap::Args;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use snakeswarm_gp::evolve::Run;
use snakeswarm_sim::Scenario;
use snakeswarm_sim::engine::flat::FlatCalibration;
use snakeswarm_sim::record::replay::Replay;
use snakeswarm_sim::robot::{GenomeRule, HormonePerception, Increment, State};

use crate::output::{ensure_dir, progress_bar, write_atomic};

/// Arguments of `snakeswarm fuzz`.
#[derive(Args)]
pub struct FuzzArgs {
    /// Example files to mutate, besides the built-in scenarios and flat table:
    /// scenarios and flat calibration tables (.toml), genomes (.xml), evolve
    /// checkpoints (checkpoint.json), run files (run.json) and replays (.ssr).
    files: Vec<PathBuf>,
    /// Cases to run.
    #[arg(long, default_value_t = 100_000)]
    cases: u64,
    /// Seed of the mutations.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Threads (0: one per core); the cases and counts do not depend on it.
    #[arg(long, default_value_t = 0)]
    threads: usize,
    /// Folder to write each finding into: the input and what went wrong.
    #[arg(long, default_value = "target/fuzz-findings")]
    findings: PathBuf,
    /// A case slower than this, milliseconds, is a finding.
    #[arg(long, default_value_t = 100.0)]
    slow_ms: f64,
}

/// What reads a file of the example's kind.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Reader {
    Scenario,
    FlatTable,
    Genome,
    Checkpoint,
    RunFile,
    Replay,
}

impl Reader {
    const ALL: [Reader; 6] = [
        Reader::Scenario,
        Reader::FlatTable,
        Reader::Genome,
        Reader::Checkpoint,
        Reader::RunFile,
        Reader::Replay,
    ];

    /// The reader of a file, by its name and, for TOML, its content.
    fn of(path: &Path, text: &[u8]) -> Option<Self> {
        let name = path.file_name()?.to_string_lossy();
        let ext = path.extension().map(|e| e.to_string_lossy().to_lowercase());
        match (name.as_ref(), ext.as_deref()) {
            ("checkpoint.json", _) => Some(Self::Checkpoint),
            ("run.json", _) => Some(Self::RunFile),
            (_, Some("xml")) => Some(Self::Genome),
            (_, Some("ssr")) => Some(Self::Replay),
            (_, Some("toml")) if String::from_utf8_lossy(text).contains("[arena]") => {
                Some(Self::Scenario)
            }
            (_, Some("toml")) => Some(Self::FlatTable),
            _ => None,
        }
    }

    fn name(self) -> &'static str {
        match self {
            Self::Scenario => "scenario",
            Self::FlatTable => "flat table",
            Self::Genome => "genome",
            Self::Checkpoint => "checkpoint",
            Self::RunFile => "run file",
            Self::Replay => "replay",
        }
    }

    fn file_name(self) -> &'static str {
        match self {
            Self::Scenario => "scenario.toml",
            Self::FlatTable => "flat_calibration.toml",
            Self::Genome => "genome.xml",
            Self::Checkpoint => "checkpoint.json",
            Self::RunFile => "run.json",
            Self::Replay => "replay.ssr",
        }
    }

    /// Reads `bytes` as the command line would read such a file, named `origin`.
    /// Returns the error's whole message, or `None` when the input is accepted.
    fn read(self, bytes: &[u8], origin: &Path) -> Option<String> {
        let name = origin.display().to_string();
        // Files are read as UTF-8 and refused otherwise with the file's name; the
        // lossy text takes the rest of the input on into the parser.
        let text = String::from_utf8_lossy(bytes);
        match self {
            Self::Scenario => Scenario::from_toml_str(&text, &name)
                .err()
                .map(|e| e.to_string()),
            Self::FlatTable => FlatCalibration::from_toml_str(&text, &name)
                .err()
                .map(|e| e.to_string()),
            Self::Genome => match GenomeRule::from_xml(&text, &name) {
                Ok(rule) => {
                    // An accepted genome must also run.
                    for state in State::ALL {
                        rule.increment(&HormonePerception::default(), state, 0.0);
                    }
                    None
                }
                Err(e) => Some(e.to_string()),
            },
            Self::Checkpoint => Run::check_checkpoint(bytes, origin)
                .err()
                .map(|e| e.to_string()),
            Self::RunFile => crate::evolve::parse_run_file(&text, origin)
                .err()
                .map(|e| format!("{e:#}")),
            Self::Replay => Replay::from_bytes(bytes, origin)
                .err()
                .map(|e| e.to_string()),
        }
    }
}

/// One example to mutate.
struct Example {
    reader: Reader,
    bytes: Vec<u8>,
}

/// What went wrong with one case.
enum Finding {
    Panic(String),
    Slow(f64),
    Unnamed(String),
}

/// Runs `snakeswarm fuzz`.
pub fn fuzz(a: FuzzArgs) -> Result<()> {
    if a.cases == 0 {
        bail!("--cases must be at least 1");
    }
    if !(a.slow_ms.is_finite() && a.slow_ms > 0.0) {
        bail!("--slow-ms must be a positive number of milliseconds");
    }
    let examples = Arc::new(examples(&a.files)?);
    // A case that never ends cannot report itself: a watchdog regenerates it
    // from its number and stops the run.
    let running: Arc<Vec<AtomicU64>> = Arc::new((0..64).map(|_| AtomicU64::new(0)).collect());
    let started = Instant::now();
    spawn_watchdog(
        running.clone(),
        examples.clone(),
        a.seed,
        a.findings.clone(),
        started,
    );

    let findings: Mutex<Vec<(u64, Reader, Finding)>> = Mutex::new(Vec::new());
    // Mutants each reader accepted: a fuzzer whose mutants all fail the first
    // syntax check never reaches the validation behind it.
    let accepted: Vec<AtomicU64> = Reader::ALL.iter().map(|_| AtomicU64::new(0)).collect();
    let counts: Vec<AtomicU64> = Reader::ALL.iter().map(|_| AtomicU64::new(0)).collect();
    let slowest = Mutex::new((0.0_f64, 0_u64));
    let bar = progress_bar(a.cases, "cases");
    let previous_hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(|info| {
        PANIC.with(|p| *p.borrow_mut() = info.to_string());
    }));
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(a.threads)
        .build()?;
    pool.install(|| {
        use rayon::prelude::*;
        (0..a.cases).into_par_iter().for_each(|k| {
            let slot = rayon::current_thread_index().unwrap_or(0) % running.len();
            let now = started.elapsed().as_millis() as u64;
            running[slot].store(((k + 1) << 24) | (now & 0xFF_FFFF), Ordering::Relaxed);
            let (reader, input) = case(&examples, a.seed, k);
            let origin = PathBuf::from(format!("fuzz-case-{k}/{}", reader.file_name()));
            let t0 = Instant::now();
            let result = catch_unwind(AssertUnwindSafe(|| reader.read(&input, &origin)));
            let ms = t0.elapsed().as_secs_f64() * 1000.0;
            running[slot].store(0, Ordering::Relaxed);
            {
                let mut s = slowest.lock().expect("no panic holds it");
                if ms > s.0 {
                    *s = (ms, k);
                }
            }
            counts[reader as usize].fetch_add(1, Ordering::Relaxed);
            if matches!(result, Ok(None)) {
                accepted[reader as usize].fetch_add(1, Ordering::Relaxed);
            }
            let finding = match result {
                Err(_) => Some(Finding::Panic(PANIC.with(|p| p.borrow().clone()))),
                Ok(_) if ms > a.slow_ms => Some(Finding::Slow(ms)),
                Ok(Some(message)) if !message.contains(&origin.display().to_string()) => {
                    Some(Finding::Unnamed(message))
                }
                Ok(_) => None,
            };
            if let Some(f) = finding {
                findings
                    .lock()
                    .expect("no panic holds it")
                    .push((k, reader, f));
            }
            bar.inc(1);
        });
    });
    std::panic::set_hook(previous_hook);
    bar.finish_and_clear();

    let mut findings = findings.into_inner().expect("no panic holds it");
    findings.sort_by_key(|f| f.0);
    let (mut panics, mut slow, mut unnamed) = (0, 0, 0);
    for (k, reader, f) in &findings {
        let (what, detail) = match f {
            Finding::Panic(m) => {
                panics += 1;
                ("panic", m.clone())
            }
            Finding::Slow(ms) => {
                slow += 1;
                ("slow", format!("{ms:.1} ms"))
            }
            Finding::Unnamed(m) => {
                unnamed += 1;
                ("error without the file's name", m.clone())
            }
        };
        let (_, input) = case(&examples, a.seed, *k);
        let stem = a.findings.join(format!("case-{k}"));
        ensure_dir(&stem)?;
        write_atomic(&stem.join(reader.file_name()), &input)?;
        write_atomic(
            &stem.join("finding.txt"),
            format!("{what} in the {} reader: {detail}\n", reader.name()).as_bytes(),
        )?;
        eprintln!(
            "case {k} ({}): {what}: {detail}; input in {}",
            reader.name(),
            stem.display()
        );
    }
    let wall = started.elapsed().as_secs_f64();
    let (ms, k) = *slowest.lock().expect("no panic holds it");
    let per_reader: Vec<String> = Reader::ALL
        .iter()
        .map(|r| {
            let i = *r as usize;
            format!(
                "{} {} ({} accepted)",
                r.name(),
                counts[i].load(Ordering::Relaxed),
                accepted[i].load(Ordering::Relaxed)
            )
        })
        .collect();
    println!("cases per reader: {}", per_reader.join(", "));
    println!(
        "{:.0} cases/s over {wall:.1} s; slowest case {ms:.2} ms (case {k}); {slow} slower than {} ms; {unnamed} errors without the file's name",
        a.cases as f64 / wall.max(1e-9),
        a.slow_ms
    );
    println!("fuzz: {} cases, {panics} panics", a.cases);
    if panics + slow + unnamed > 0 {
        bail!(
            "{} findings, written to {}",
            panics + slow + unnamed,
            a.findings.display()
        );
    }
    Ok(())
}

thread_local! {
    /// The message of the last panic on this thread, caught instead of printed.
    static PANIC: RefCell<String> = const { RefCell::new(String::new()) };
}

/// The built-in scenarios and flat table, and the files given.
fn examples(files: &[PathBuf]) -> Result<Vec<Example>> {
    let mut examples = vec![
        Example {
            reader: Reader::Scenario,
            bytes: snakeswarm_sim::scenario::CORRIDOR_TOML.as_bytes().to_vec(),
        },
        Example {
            reader: Reader::FlatTable,
            bytes: snakeswarm_sim::engine::flat::BUILT_IN_TOML
                .as_bytes()
                .to_vec(),
        },
    ];
    for name in Scenario::BUILT_IN {
        let s = Scenario::built_in(name).context("a built-in scenario")?;
        examples.push(Example {
            reader: Reader::Scenario,
            bytes: s.to_toml().into_bytes(),
        });
    }
    for path in files {
        let bytes =
            std::fs::read(path).with_context(|| format!("cannot read {}", path.display()))?;
        let Some(reader) = Reader::of(path, &bytes) else {
            bail!(
                "{}: not a file any reader takes (scenario or flat table .toml, genome .xml, checkpoint.json, run.json, replay .ssr)",
                path.display()
            );
        };
        if let Some(e) = reader.read(&bytes, path) {
            bail!("{}: the example itself is refused: {e}", path.display());
        }
        examples.push(Example { reader, bytes });
    }
    Ok(examples)
}

/// Case `k`: the reader and the mutated input.
fn case(examples: &[Example], seed: u64, k: u64) -> (Reader, Vec<u8>) {
    let mut rng = ChaCha8Rng::seed_from_u64(snakeswarm_sim::seed::derive(seed, k));
    let example = &examples[rng.random_range(0..examples.len())];
    let mut bytes = example.bytes.clone();
    // Half the cases carry one mutation, which most often keeps the file readable
    // enough to reach the validation; the rest stack two to four.
    let mutations = if rng.random_bool(0.5) {
        1
    } else {
        rng.random_range(2..=4)
    };
    for _ in 0..mutations {
        mutate(&mut bytes, examples, &mut rng);
    }
    (example.reader, bytes)
}

/// Values that break careless number handling.
const NUMBERS: &[&str] = &[
    "0",
    "-0",
    "-1",
    "1",
    "0.0",
    "-0.0",
    "1e-320",
    "1e309",
    "-1e309",
    "nan",
    "inf",
    "-inf",
    "NaN",
    "1.7976931348623157e308",
    "4294967296",
    "9223372036854775807",
    "-9223372036854775808",
    "18446744073709551615",
    "18446744073709551616",
    "99999999999999999999999",
    "1e9",
    "0x10",
    "1_000",
    "1.",
    ".5",
    "+1",
];

/// Bytes that mean something in TOML, XML or JSON.
const SYNTAX: &[u8] = b"\"'[]{}<>/=,:.#-+e\n\r\t\\&;!? 0\x00\xff";

fn mutate(bytes: &mut Vec<u8>, examples: &[Example], rng: &mut ChaCha8Rng) {
    let len = bytes.len();
    let at = |rng: &mut ChaCha8Rng| rng.random_range(0..=len);
    match rng.random_range(0..10) {
        0 if len > 0 => {
            let i = rng.random_range(0..len);
            bytes[i] ^= 1 << rng.random_range(0..8);
        }
        1 if len > 0 => {
            let i = rng.random_range(0..len);
            bytes[i] = SYNTAX[rng.random_range(0..SYNTAX.len())];
        }
        2 => {
            let i = at(rng);
            let n = rng.random_range(1..=8);
            let new: Vec<u8> = (0..n)
                .map(|_| SYNTAX[rng.random_range(0..SYNTAX.len())])
                .collect();
            bytes.splice(i..i, new);
        }
        3 if len > 0 => {
            let i = rng.random_range(0..len);
            let j = (i + rng.random_range(1..=64)).min(len);
            bytes.drain(i..j);
        }
        4 if len > 0 => {
            let i = rng.random_range(0..len);
            let j = (i + rng.random_range(1..=256)).min(len);
            let copy = bytes[i..j].to_vec();
            let k = at(rng);
            bytes.splice(k..k, copy);
        }
        5 => bytes.truncate(at(rng)),
        6 => {
            // A number token replaced by an awkward one.
            let numbers = spans(bytes, |b| b.is_ascii_digit() || b == b'.' || b == b'-');
            if let Some(&(i, j)) = pick_from(&numbers, rng) {
                let n = NUMBERS[rng.random_range(0..NUMBERS.len())];
                bytes.splice(i..j, n.bytes());
            }
        }
        7 => {
            // A line deleted, repeated, or moved.
            let lines = spans(bytes, |b| b != b'\n');
            if let (Some(&(i, j)), Some(&(k, _))) = (pick_from(&lines, rng), pick_from(&lines, rng))
            {
                let line: Vec<u8> = bytes[i..j].iter().copied().chain([b'\n']).collect();
                match rng.random_range(0..3) {
                    0 => {
                        bytes.drain(i..j);
                    }
                    1 => {
                        bytes.splice(k..k, line);
                    }
                    _ => {
                        bytes.splice(k..k, line);
                        let shift = if k <= i { j - i + 1 } else { 0 };
                        bytes.drain(i + shift..j + shift);
                    }
                }
            }
        }
        8 => {
            // A stretch of another example spliced in.
            let other = &examples[rng.random_range(0..examples.len())].bytes;
            if !other.is_empty() {
                let i = rng.random_range(0..other.len());
                let j = (i + rng.random_range(1..=128)).min(other.len());
                let k = at(rng);
                let l = (k + rng.random_range(0..=64)).min(len);
                bytes.splice(k..l, other[i..j].iter().copied());
            }
        }
        _ => {
            // A quoted string's content swapped for another's.
            let quoted = quoted_spans(bytes);
            if let (Some(&(i, j)), Some(&(k, l))) =
                (pick_from(&quoted, rng), pick_from(&quoted, rng))
            {
                let content = bytes[k..l].to_vec();
                bytes.splice(i..j, content);
            }
        }
    }
}

/// Maximal runs of bytes for which `keep` holds, as half-open ranges.
fn spans(bytes: &[u8], keep: impl Fn(u8) -> bool) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut start = None;
    for i in 0..=bytes.len() {
        match (bytes.get(i).is_some_and(|&b| keep(b)), start) {
            (true, None) => start = Some(i),
            (false, Some(s)) => {
                out.push((s, i));
                start = None;
            }
            _ => {}
        }
    }
    out
}

/// The contents of "..." strings, as half-open ranges.
fn quoted_spans(bytes: &[u8]) -> Vec<(usize, usize)> {
    let quotes: Vec<usize> = bytes
        .iter()
        .enumerate()
        .filter(|(_, b)| **b == b'"')
        .map(|(i, _)| i)
        .collect();
    quotes.chunks_exact(2).map(|q| (q[0] + 1, q[1])).collect()
}

fn pick_from<'a, T>(items: &'a [T], rng: &mut ChaCha8Rng) -> Option<&'a T> {
    (!items.is_empty()).then(|| &items[rng.random_range(0..items.len())])
}

/// Stops the run when a case has run for over ten seconds: it writes the case,
/// regenerated from its number, into the findings folder first.
fn spawn_watchdog(
    running: Arc<Vec<AtomicU64>>,
    examples: Arc<Vec<Example>>,
    seed: u64,
    findings: PathBuf,
    started: Instant,
) {
    const HANG: Duration = Duration::from_secs(10);
    std::thread::spawn(move || {
        loop {
            std::thread::sleep(Duration::from_secs(1));
            let now = started.elapsed().as_millis() as u64 & 0xFF_FFFF;
            for slot in running.iter() {
                let v = slot.load(Ordering::Relaxed);
                if v == 0 {
                    continue;
                }
                let since = v & 0xFF_FFFF;
                if (now.wrapping_sub(since) & 0xFF_FFFF) > HANG.as_millis() as u64 {
                    let k = (v >> 24) - 1;
                    let (reader, input) = case(&examples, seed, k);
                    let dir = findings.join(format!("case-{k}"));
                    let _ = std::fs::create_dir_all(&dir);
                    let _ = std::fs::write(dir.join(reader.file_name()), &input);
                    eprintln!(
                        "case {k} ({}): hangs (over {} s); input in {}",
                        reader.name(),
                        HANG.as_secs(),
                        dir.display()
                    );
                    std::process::exit(2);
                }
            }
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_case_is_the_same_whenever_it_is_generated() {
        let examples = examples(&[]).unwrap();
        for k in [0, 1, 17, 99_999] {
            assert_eq!(case(&examples, 7, k).1, case(&examples, 7, k).1);
        }
        assert_ne!(case(&examples, 7, 3).1, case(&examples, 8, 3).1);
    }

    #[test]
    fn spans_find_numbers_and_lines() {
        let text = b"a = 12.5\nb = -3\n";
        let numbers = spans(text, |b| b.is_ascii_digit() || b == b'.' || b == b'-');
        assert_eq!(numbers, vec![(4, 8), (13, 15)]);
        assert_eq!(spans(text, |b| b != b'\n'), vec![(0, 8), (9, 15)]);
        assert_eq!(quoted_spans(b"x = \"ab\" \"c\""), vec![(5, 7), (10, 11)]);
    }
}
