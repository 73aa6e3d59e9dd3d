//! Evolution over MPI ranks (`--features mpi`): the same files as one process, for
//! 2 and 3 ranks and for `experiment evolve`'s runs sharing the ranks; a rank killed with SIGKILL ends the job with the checkpoint
//! whole, and resuming it gives the uninterrupted run; a stopped rank is caught by
//! `--rank-timeout`.
//!
//! `.ci/run` installs Debian's Open MPI and sets `SNAKESWARM_MPI_TESTS=require`;
//! elsewhere the tests say they are skipped when `mpirun` is missing.
#![cfg(feature = "mpi")]

use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::thread::sleep;
use std::time::{Duration, Instant};

use serde_json::Value;

/// A tiny evolution on the flat engine: eight individuals, 30 s trials.
const EVOLUTION: &[&str] = &[
    "--population",
    "8",
    "--elite",
    "1",
    "--trial-seconds",
    "30",
    "--engine",
    "flat",
    "--seed",
    "3",
];

fn bin() -> &'static str {
    env!("CARGO_BIN_EXE_snakeswarm")
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("snakeswarm-mpi-{}-{name}", std::process::id()));
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).unwrap();
    dir
}

/// Whether Open MPI is here; a test that needs it returns early when it is not,
/// unless `.ci/run` requires it.
fn have_mpirun() -> bool {
    let found = Command::new("mpirun")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    if !found {
        assert!(
            std::env::var("SNAKESWARM_MPI_TESTS").as_deref() != Ok("require"),
            "SNAKESWARM_MPI_TESTS=require, but mpirun is not installed"
        );
        eprintln!("skipped: mpirun (Open MPI) is not installed");
    }
    found
}

fn one_process(out: &Path, generations: usize) -> Output {
    let o = Command::new(bin())
        .args(["evolve", "--out"])
        .arg(out)
        .args(EVOLUTION)
        .args(["--generations", &generations.to_string(), "--threads", "2"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    o
}

/// `mpirun -n ranks snakeswarm args...`; --oversubscribe since this machine may
/// have fewer cores than ranks, and root is allowed as CI runs as root.
fn mpirun(ranks: usize, args: &[&str]) -> Command {
    let mut c = Command::new("mpirun");
    c.args(["-n", &ranks.to_string(), "--oversubscribe", bin()])
        .args(args)
        .env("OMPI_ALLOW_RUN_AS_ROOT", "1")
        .env("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1");
    c
}

fn evolve_under_mpi(ranks: usize, out: &Path, generations: usize, extra: &[&str]) -> Command {
    let generations = generations.to_string();
    let mut args = vec!["evolve", "--out", out.to_str().unwrap()];
    args.extend_from_slice(EVOLUTION);
    args.extend_from_slice(&["--generations", &generations]);
    args.extend_from_slice(extra);
    mpirun(ranks, &args)
}

/// The logbook without its wall-clock column.
fn logbook(dir: &Path) -> Vec<String> {
    let text = fs::read_to_string(dir.join("logbook.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let wall = header.iter().position(|c| *c == "wall_seconds").unwrap();
    text.lines()
        .map(|l| {
            let mut cells: Vec<&str> = l.split(',').collect();
            cells.remove(wall);
            cells.join(",")
        })
        .collect()
}

/// The checkpoint with every wall-clock figure taken out.
fn checkpoint(dir: &Path) -> Value {
    fn strip(v: &mut Value) {
        match v {
            Value::Object(map) => {
                map.remove("wall_seconds");
                map.values_mut().for_each(strip);
            }
            Value::Array(items) => items.iter_mut().for_each(strip),
            _ => {}
        }
    }
    let mut v: Value =
        serde_json::from_slice(&fs::read(dir.join("checkpoint.json")).unwrap()).unwrap();
    strip(&mut v);
    v
}

/// Everything a run leaves that must not depend on how it was run.
fn assert_same_run(a: &Path, b: &Path) {
    assert_eq!(
        logbook(a),
        logbook(b),
        "{} and {}",
        a.display(),
        b.display()
    );
    assert_eq!(checkpoint(a), checkpoint(b));
    for name in ["best.xml", "hall_of_fame.json"] {
        assert_eq!(
            fs::read(a.join(name)).unwrap(),
            fs::read(b.join(name)).unwrap(),
            "{name}"
        );
    }
    let mut generations: Vec<_> = fs::read_dir(a.join("best")).unwrap().flatten().collect();
    generations.sort_by_key(|e| e.file_name());
    assert!(!generations.is_empty());
    for g in generations {
        let other = b.join("best").join(g.file_name());
        assert_eq!(
            fs::read(g.path()).unwrap(),
            fs::read(&other).unwrap(),
            "{}",
            other.display()
        );
    }
}

#[test]
fn two_and_three_ranks_give_the_one_process_run() {
    if !have_mpirun() {
        return;
    }
    let dir = scratch("same");
    one_process(&dir.join("one"), 4);
    for ranks in [2, 3] {
        let out = dir.join(format!("ranks-{ranks}"));
        let o = evolve_under_mpi(ranks, &out, 4, &[]).output().unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        assert_same_run(&dir.join("one"), &out);
    }
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn experiment_evolve_shares_the_ranks_among_its_runs_with_the_same_results() {
    if !have_mpirun() {
        return;
    }
    let dir = scratch("experiment");
    let mut args = vec!["experiment", "evolve", "--runs", "3", "--rerun-seeds", "2"];
    args.extend_from_slice(EVOLUTION);
    args.extend_from_slice(&["--generations", "3", "--json", "--out"]);
    let summary = |o: Output| {
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        serde_json::from_slice::<Value>(&o.stdout).unwrap()
    };
    let one = summary(
        Command::new(bin())
            .args(&args)
            .arg(dir.join("one"))
            .output()
            .unwrap(),
    );
    let out = dir.join("three");
    args.push(out.to_str().unwrap());
    let three = summary(mpirun(3, &args).output().unwrap());
    assert_eq!(one, three);
    for run in ["run-00", "run-01", "run-02"] {
        assert_same_run(&dir.join("one").join(run), &out.join(run));
    }
    let _ = fs::remove_dir_all(&dir);
}

/// The process of MPI rank `rank` among `mpirun`'s children, once it has started.
fn rank_pid(mpirun: &Child, rank: usize) -> u32 {
    let wanted = format!("OMPI_COMM_WORLD_RANK={rank}");
    let deadline = Instant::now() + Duration::from_secs(30);
    while Instant::now() < deadline {
        for entry in fs::read_dir("/proc").unwrap().flatten() {
            let Ok(pid) = entry.file_name().to_string_lossy().parse::<u32>() else {
                continue;
            };
            let stat = fs::read_to_string(entry.path().join("stat")).unwrap_or_default();
            // The parent's pid is the fourth field, after the command in parentheses.
            let parent = stat
                .rsplit_once(')')
                .and_then(|(_, rest)| rest.split_whitespace().nth(1))
                .and_then(|p| p.parse::<u32>().ok());
            let environ = fs::read(entry.path().join("environ")).unwrap_or_default();
            if parent == Some(mpirun.id())
                && environ.split(|b| *b == 0).any(|v| v == wanted.as_bytes())
            {
                return pid;
            }
        }
        sleep(Duration::from_millis(20));
    }
    panic!("no process of rank {rank} under mpirun");
}

/// Starts an evolution under 3 ranks, waits for its first checkpoint, sends rank 2
/// `signal`, and gives how the job ended and how long after the signal.
fn signal_a_rank(out: &Path, signal: &str, extra: &[&str]) -> (Output, Duration) {
    let child = evolve_under_mpi(3, out, 40, extra)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let victim = rank_pid(&child, 2);
    while !out.join("checkpoint.json").exists() {
        sleep(Duration::from_millis(10));
    }
    let sent = Instant::now();
    let killed = Command::new("kill")
        .args([signal, &victim.to_string()])
        .status()
        .unwrap();
    assert!(killed.success());
    let o = child.wait_with_output().unwrap();
    (o, sent.elapsed())
}

#[test]
fn a_killed_rank_ends_the_job_and_resuming_gives_the_uninterrupted_run() {
    if !have_mpirun() {
        return;
    }
    let dir = scratch("kill");
    let (o, took) = signal_a_rank(&dir.join("killed"), "-KILL", &[]);
    assert!(!o.status.success(), "the job went on without a rank");
    assert!(
        took < Duration::from_secs(10),
        "the job took {took:?} to end"
    );
    // The checkpoint is whole, and the run takes up from it in one process.
    let resumed = Command::new(bin())
        .args(["evolve", "--resume"])
        .arg(dir.join("killed"))
        .output()
        .unwrap();
    assert!(
        resumed.status.success(),
        "{}",
        String::from_utf8_lossy(&resumed.stderr)
    );
    one_process(&dir.join("uninterrupted"), 40);
    assert_same_run(&dir.join("uninterrupted"), &dir.join("killed"));
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn a_hung_rank_is_caught_by_the_timeout() {
    if !have_mpirun() {
        return;
    }
    let dir = scratch("hang");
    let (o, took) = signal_a_rank(&dir.join("hung"), "-STOP", &["--rank-timeout", "2"]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "{stderr}");
    assert!(stderr.contains("--rank-timeout"), "{stderr}");
    assert!(
        took < Duration::from_secs(12),
        "the job took {took:?} to end"
    );
    let _ = fs::remove_dir_all(&dir);
}
