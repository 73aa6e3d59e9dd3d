//! Replays on the command line: recording trials, `snakeswarm view` (the web viewer)
//! and `snakeswarm snapshot` (PNGs drawn from a replay).

use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use clap::Args;
use snakeswarm_sim::record::replay::{Recorder, Replay};
use snakeswarm_sim::record::snapshot::render_png;
use snakeswarm_sim::{Outcome, World};

use crate::output::{ensure_dir, write_atomic};

/// The viewer's page and script, built into the binary so it needs nothing else.
const INDEX_HTML: &str = include_str!("viewer/index.html");
const VIEWER_JS: &str = include_str!("viewer/viewer.js");

/// Runs `world` for `seconds` and returns its outcome; with `record`, also writes
/// the trial's replay there.
pub fn run_trial(mut world: World, seconds: f64, record: Option<&Path>) -> Result<Outcome> {
    let Some(path) = record else {
        world.run_until(seconds, |_| {});
        return Ok(world.outcome());
    };
    let end = world.scenario().steps_for(seconds);
    let mut recorder = Recorder::new(&world);
    while world.steps() < end {
        world.step();
        recorder.observe(&world);
    }
    write_atomic(path, &recorder.finish(&world).to_bytes())?;
    Ok(world.outcome())
}

/// Where `--record-dir` puts the replay of one trial.
pub fn replay_path(dir: &Path, name: &str) -> PathBuf {
    dir.join(format!("{name}.ssr"))
}

/// Arguments of `snakeswarm view`.
#[derive(Args)]
pub struct ViewArgs {
    /// The replay, as written by `run --record`.
    file: PathBuf,
    /// The port on 127.0.0.1 to serve the viewer on; 0 picks a free one.
    #[arg(long, default_value_t = 8765)]
    port: u16,
    /// Print the address but do not open a browser.
    #[arg(long)]
    no_open: bool,
}

/// `snakeswarm view`: serves the viewer and the replay on 127.0.0.1 until stopped.
pub fn view(a: ViewArgs) -> Result<()> {
    // Read and check the replay first, so a damaged file is refused here with its
    // offset rather than half-drawn in the browser.
    let bytes =
        std::fs::read(&a.file).with_context(|| format!("cannot read {}", a.file.display()))?;
    Replay::from_bytes(&bytes, &a.file)?;
    let server = match tiny_http::Server::http(("127.0.0.1", a.port)) {
        Ok(s) => s,
        Err(e)
            if e.downcast_ref::<std::io::Error>()
                .is_some_and(|e| e.kind() == std::io::ErrorKind::AddrInUse) =>
        {
            bail!(
                "port {} on 127.0.0.1 is already in use: choose another with --port (0 picks a free one)",
                a.port
            )
        }
        Err(e) => bail!("cannot serve on 127.0.0.1:{}: {e}", a.port),
    };
    let port = server
        .server_addr()
        .to_ip()
        .map(|addr| addr.port())
        .context("the server has no IP address")?;
    let url = format!("http://127.0.0.1:{port}/");
    // Whoever started the server may stop reading once it has the address (a
    // script, a test); a closed stdout is no reason to stop serving.
    let mut out = std::io::stdout();
    let _ = writeln!(out, "{url}")
        .and_then(|_| {
            writeln!(
                out,
                "viewing {} (Ctrl-C stops the server)",
                a.file.display()
            )
        })
        .and_then(|_| out.flush());
    if !a.no_open {
        open_browser(&url);
    }
    for request in server.incoming_requests() {
        let path = request.url().split('?').next().unwrap_or("");
        let (body, kind): (&[u8], &str) = match path {
            "/" | "/index.html" => (INDEX_HTML.as_bytes(), "text/html; charset=utf-8"),
            "/viewer.js" => (VIEWER_JS.as_bytes(), "text/javascript; charset=utf-8"),
            "/replay.ssr" => (&bytes, "application/octet-stream"),
            _ => {
                let _ = request.respond(tiny_http::Response::empty(404));
                continue;
            }
        };
        let header = tiny_http::Header::from_bytes("Content-Type", kind)
            .expect("the content types are valid headers");
        // A browser that went away mid-response is no reason to stop serving.
        let _ = request.respond(tiny_http::Response::from_data(body).with_header(header));
    }
    Ok(())
}

/// Asks the desktop to open `url`; where that fails, the printed address does.
fn open_browser(url: &str) {
    let opener = if cfg!(target_os = "macos") {
        "open"
    } else if cfg!(windows) {
        "explorer"
    } else {
        "xdg-open"
    };
    let opened = std::process::Command::new(opener)
        .arg(url)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .is_ok();
    if !opened {
        eprintln!("could not start {opener}: open {url} in a browser");
    }
}

/// Arguments of `snakeswarm snapshot`.
#[derive(Args)]
pub struct SnapshotArgs {
    /// The replay, as written by `run --record`.
    file: PathBuf,
    /// Simulated times, seconds, to draw, e.g. 10,78,260.
    #[arg(long, value_delimiter = ',', required = true)]
    at: Vec<f64>,
    /// Folder for the PNGs.
    #[arg(long)]
    out: PathBuf,
    /// The x range, metres, to show, e.g. 0,8 (default: the whole arena).
    #[arg(long, value_delimiter = ',', value_name = "X0,X1")]
    view: Option<Vec<f64>>,
}

/// `snakeswarm snapshot`: PNGs of a replay, drawn as `run --snapshots` draws them.
pub fn snapshot(a: SnapshotArgs) -> Result<()> {
    let replay = Replay::read(&a.file)?;
    let end = replay.frame_times.last().copied().unwrap_or(0.0);
    if let Some(t) =
        a.at.iter()
            .find(|t| !(t.is_finite() && **t >= 0.0 && **t <= end + 1e-9))
    {
        bail!(
            "--at: {t} s is not within {}'s 0 to {end:.1} s",
            a.file.display()
        );
    }
    let view = check_view(a.view.as_deref())?;
    ensure_dir(&a.out)?;
    for &t in &a.at {
        let mut scene = replay.scene_at(t);
        if let Some(v) = view {
            scene.view_x = v;
        }
        let path = snapshot_path(&a.out, t);
        write_atomic(&path, &render_png(&scene, SNAPSHOT_WIDTH)?)?;
        println!("{}", path.display());
    }
    Ok(())
}

/// Width of snapshot PNGs, pixels.
pub const SNAPSHOT_WIDTH: u32 = 2400;

/// The file a snapshot at `time` goes to in `dir`.
pub fn snapshot_path(dir: &Path, time: f64) -> PathBuf {
    dir.join(format!("snapshot_{time:07.1}s.png"))
}

/// A `--view X0,X1` value as a range to draw.
pub fn check_view(v: Option<&[f64]>) -> Result<Option<(f32, f32)>> {
    match v {
        None => Ok(None),
        Some(&[x0, x1]) if x0 < x1 => Ok(Some((x0 as f32, x1 as f32))),
        Some(_) => bail!("--view takes the west and east ends of the view, X0,X1 with X0 < X1"),
    }
}
