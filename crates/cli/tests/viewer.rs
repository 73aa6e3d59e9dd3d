//! The replay viewer in a real browser: headless Chromium driven over WebDriver
//! (chromedriver) loads the page for a short recorded trial and is checked against
//! the replay file itself.
//!
//! `.ci/run` installs Debian's `chromium` and `chromium-driver` and sets
//! `SNAKESWARM_BROWSER_TESTS=require`; elsewhere the test says it is skipped when
//! chromedriver is missing.

use std::io::{BufRead, BufReader, Read, Write};
use std::net::{TcpListener, TcpStream};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use serde_json::{Value, json};
use snakeswarm_sim::record::replay::Replay;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_snakeswarm"))
}

/// Kills a child process when the test ends, however it ends.
struct Killed(Child);

impl Drop for Killed {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

fn free_port() -> u16 {
    TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

/// One WebDriver call: plain HTTP/1.1 to chromedriver on loopback.
fn webdriver(port: u16, method: &str, path: &str, body: Option<Value>) -> Value {
    let body = body.map(|b| b.to_string()).unwrap_or_default();
    let mut s = TcpStream::connect(("127.0.0.1", port)).expect("chromedriver is listening");
    s.set_read_timeout(Some(Duration::from_secs(60))).unwrap();
    write!(
        s,
        "{method} {path} HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nContent-Type: application/json\r\nContent-Length: {}\r\nConnection: close\r\n\r\n{body}",
        body.len()
    )
    .unwrap();
    // chromedriver keeps the connection open, so read exactly Content-Length bytes.
    let mut reader = BufReader::new(s);
    let mut length = 0;
    loop {
        let mut line = String::new();
        reader.read_line(&mut line).unwrap();
        if line.trim().is_empty() {
            break;
        }
        if let Some((name, value)) = line.split_once(':')
            && name.eq_ignore_ascii_case("content-length")
        {
            length = value.trim().parse().unwrap();
        }
    }
    let mut raw = vec![0; length];
    reader.read_exact(&mut raw).unwrap();
    let rest = String::from_utf8_lossy(&raw);
    let v: Value = serde_json::from_str(&rest).unwrap_or_else(|e| panic!("{e}: {rest}"));
    assert!(
        v["value"].get("error").is_none(),
        "{method} {path}: {}",
        v["value"]
    );
    v["value"].clone()
}

fn chromedriver() -> Option<PathBuf> {
    ["/usr/bin/chromedriver", "/usr/local/bin/chromedriver"]
        .iter()
        .map(PathBuf::from)
        .find(|p| p.exists())
}

fn chromium() -> Option<PathBuf> {
    ["/usr/bin/chromium", "/usr/bin/chromium-browser"]
        .iter()
        .map(PathBuf::from)
        .find(|p| p.exists())
}

/// The summary of a short trial, without its timings; with `record`, the trial's
/// replay goes to `dir/trial.ssr`.
fn summary(dir: &Path, record: bool) -> Value {
    let path = dir.join("trial.ssr");
    let mut args = vec!["run", "--seed", "1", "--seconds", "70", "--json"];
    if record {
        args.extend_from_slice(&["--record", path.to_str().unwrap()]);
    }
    let out = bin().args(&args).output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let mut v: Value = serde_json::from_slice(&out.stdout).unwrap();
    let o = v.as_object_mut().unwrap();
    o.remove("wall_s");
    o.remove("realtime_factor");
    v
}

#[test]
fn the_viewer_draws_a_recorded_trial_and_scrubs_to_what_the_replay_holds() {
    let dir = tempdir();
    // Recording never changes the trial.
    let plain = summary(&dir, false);
    let recorded = summary(&dir, true);
    assert_eq!(plain, recorded, "the same trial with and without --record");
    let path = dir.join("trial.ssr");
    let replay = Replay::read(&path).unwrap();

    let (Some(driver), Some(browser)) = (chromedriver(), chromium()) else {
        assert!(
            std::env::var("SNAKESWARM_BROWSER_TESTS").as_deref() != Ok("require"),
            "SNAKESWARM_BROWSER_TESTS=require but chromium or chromedriver is missing"
        );
        eprintln!("skipped: no chromium and chromedriver (apt install chromium chromium-driver)");
        return;
    };

    let mut server = bin()
        .args(["view", path.to_str().unwrap(), "--port", "0", "--no-open"])
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    let mut first = String::new();
    // Kept open until the test ends, as a terminal would be.
    let mut output = BufReader::new(server.stdout.take().unwrap());
    output.read_line(&mut first).unwrap();
    let _server = Killed(server);
    let url = first.trim().to_string();
    assert!(url.starts_with("http://127.0.0.1:"), "first line: {url}");

    let port = free_port();
    let _driver = Killed(
        Command::new(driver)
            .arg(format!("--port={port}"))
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap(),
    );
    let up = Instant::now();
    while TcpStream::connect(("127.0.0.1", port)).is_err() {
        assert!(
            up.elapsed() < Duration::from_secs(20),
            "chromedriver did not start"
        );
        std::thread::sleep(Duration::from_millis(100));
    }
    let profile = dir.join("profile");
    let caps = json!({"capabilities": {"alwaysMatch": {
        "browserName": "chrome",
        "goog:loggingPrefs": {"browser": "ALL"},
        "goog:chromeOptions": {
            "binary": browser,
            "args": ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
                     "--no-first-run", "--disable-background-networking",
                     "--disable-component-update", "--disable-sync",
                     "--window-size=1300,1000",
                     format!("--user-data-dir={}", profile.display())],
        }
    }}});
    let session = webdriver(port, "POST", "/session", Some(caps));
    let id = session["sessionId"].as_str().unwrap().to_string();
    let call = |method: &str, path: &str, body: Option<Value>| {
        webdriver(port, method, &format!("/session/{id}{path}"), body)
    };
    let script = |js: &str| {
        call(
            "POST",
            "/execute/sync",
            Some(json!({"script": js, "args": []})),
        )
    };

    call("POST", "/url", Some(json!({"url": url})));
    let loading = Instant::now();
    while script("return document.body.dataset.ready") != json!("1") {
        let error = script("return document.getElementById('error').textContent");
        assert!(error == json!(""), "the page says: {error}");
        assert!(
            loading.elapsed() < Duration::from_secs(20),
            "the page never became ready"
        );
        std::thread::sleep(Duration::from_millis(100));
    }

    // What the page draws and shows now: a checksum of the arena canvas, how much
    // of it is not background, the frame and the state counts.
    let look = || {
        script(
            "const c = document.getElementById('arena');
             const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
             let sum = 0, ink = 0;
             for (let i = 0; i < d.length; i += 4) {
               sum = (sum * 31 + d[i] + 7 * d[i + 1] + 13 * d[i + 2]) % 1000000007;
               if (d[i] < 250 || d[i + 1] < 250 || d[i + 2] < 250) ink++;
             }
             const counts = [0, 1, 2, 3, 4].map(s => Number(document.getElementById('count-' + s).textContent));
             return {sum, ink, pixels: d.length / 4, frame: Number(document.body.dataset.frame), counts};",
        )
    };
    let check_counts = |seen: &Value| {
        let frame = seen["frame"].as_u64().unwrap() as usize;
        let counts: Vec<usize> = replay.state_counts(frame).to_vec();
        assert_eq!(
            seen["counts"],
            json!(counts),
            "state counts at frame {frame}"
        );
    };
    let start = look();
    assert_eq!(start["frame"], json!(0));
    assert!(
        start["ink"].as_u64().unwrap() * 20 > start["pixels"].as_u64().unwrap(),
        "the arena is nearly blank: {start}"
    );
    check_counts(&start);

    // Scrub as a user drags the slider: to the last frame, where the robots have
    // moved and changed state.
    let last = replay.header.frames - 1;
    assert_ne!(
        replay.state_counts(0),
        replay.state_counts(last),
        "the trial is long enough for some robot to change state"
    );
    script(&format!(
        "const s = document.getElementById('scrub'); s.value = '{last}';
         s.dispatchEvent(new Event('input', {{bubbles: true}})); return 0;"
    ));
    let end = look();
    assert_eq!(end["frame"], json!(last));
    assert_ne!(
        start["sum"], end["sum"],
        "scrubbing did not change the drawing"
    );
    check_counts(&end);

    // The next-event button lands on an event of the replay.
    script(
        "document.getElementById('scrub').value = '0'; document.getElementById('scrub').dispatchEvent(new Event('input')); document.getElementById('next').click(); return 0;",
    );
    let jumped = look();
    let t = replay.frame_times[jumped["frame"].as_u64().unwrap() as usize];
    let next = replay
        .header
        .events
        .iter()
        .map(|e| e.time())
        .find(|&e| e > replay.frame_times[0] + 1e-6)
        .unwrap();
    assert!(
        t <= next + 1e-9 && next - t < 0.2,
        "next event went to {t} s, the next event is at {next} s"
    );
    check_counts(&jumped);

    let logs = call("POST", "/se/log", Some(json!({"type": "browser"})));
    let severe: Vec<&Value> = logs
        .as_array()
        .unwrap()
        .iter()
        .filter(|e| e["level"] == json!("SEVERE"))
        .collect();
    assert!(severe.is_empty(), "console errors: {severe:?}");
    call("DELETE", "", None);
}

fn tempdir() -> PathBuf {
    tempdir_named("browser")
}

fn tempdir_named(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("snakeswarm-viewer-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn a_replay_draws_the_snapshot_run_draws_and_damage_is_refused_with_its_offset() {
    let dir = tempdir_named("snapshot");
    let path = dir.join("trial.ssr");
    let (p, d) = (path.to_str().unwrap(), dir.to_str().unwrap());
    // 930 control steps: a frame (every 3) and a field (every 31) fall on it.
    let at = "29.76";
    let out = bin()
        .args(["run", "--seed", "1", "--seconds", "31", "--record", p])
        .args(["--out", d, "--snapshots", at])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let from_run = std::fs::read(dir.join("snapshot_00029.8s.png")).unwrap();
    let replayed = dir.join("replayed");
    let out = bin()
        .args([
            "snapshot",
            p,
            "--at",
            at,
            "--out",
            replayed.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let from_replay = std::fs::read(replayed.join("snapshot_00029.8s.png")).unwrap();
    let (a, b) = (
        tiny_skia::Pixmap::decode_png(&from_run).unwrap(),
        tiny_skia::Pixmap::decode_png(&from_replay).unwrap(),
    );
    assert_eq!((a.width(), a.height()), (b.width(), b.height()));
    let differ = a
        .pixels()
        .iter()
        .zip(b.pixels())
        .filter(|(x, y)| x != y)
        .count();
    // Only the pheromone levels, kept in tenths, may round a shade differently.
    assert!(
        differ * 1000 < a.pixels().len(),
        "{differ} of {} pixels differ",
        a.pixels().len()
    );

    let bytes = std::fs::read(&path).unwrap();
    let cut = dir.join("cut.ssr");
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
    for command in [
        &["view", "--no-open"][..],
        &["snapshot", "--at", "1", "--out", d],
    ] {
        let out = bin()
            .args(&command[..1])
            .arg(&cut)
            .args(&command[1..])
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success());
        assert!(
            err.contains("cut.ssr") && err.contains("truncated at byte"),
            "{command:?}: {err}"
        );
    }

    let busy = TcpListener::bind("127.0.0.1:0").unwrap();
    let port = busy.local_addr().unwrap().port().to_string();
    let out = bin()
        .args(["view", p, "--no-open", "--port", &port])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(err.contains("in use") && err.contains("--port"), "{err}");
}
