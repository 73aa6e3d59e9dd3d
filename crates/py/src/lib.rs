//! The snakeswarm simulator from Python: scenarios, trials whose summaries are
//! those of `snakeswarm run --json`, many trials in parallel with the GIL
//! released, and impatience rules written in Python.
//!
//! Built by maturin as the extension module `snakeswarm` (see `pyproject.toml`);
//! `snakeswarm.pyi` beside this crate gives its types to editors and checkers.

mod rule;
mod scenario;

use std::panic;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, mpsc};
use std::time::{Duration, Instant};

use pyo3::exceptions::{PyKeyboardInterrupt, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rayon::prelude::*;
use snakeswarm_sim::record::timeline::{COLUMNS, Timeline};
use snakeswarm_sim::robot::{self, ControllerError, Rule};
use snakeswarm_sim::scenario::{ControllerKind, EngineKind};
use snakeswarm_sim::{Outcome, Scenario, World};

use rule::{Perception, PythonRule};
use scenario::PyScenario;

/// What every trial of a call shares: the scenario, the rule and the length.
struct Trial {
    scenario: Arc<Scenario>,
    rule: Option<Rule>,
    /// The Python rule, if it is one, to stop a trial as soon as it raises.
    python: Option<Arc<PythonRule>>,
    seconds: f64,
}

/// One finished trial.
struct Finished {
    outcome: Outcome,
    wall_s: f64,
    timeline: Option<Timeline>,
}

/// Why a trial stopped before its end.
enum Stopped {
    /// Ctrl-C (or another signal) reached the interpreter.
    Interrupted,
    /// The Python rule raised.
    RuleFailed,
}

impl Trial {
    /// Resolves `run`'s and `evaluate_many`'s arguments; with no controller, the
    /// scenario's runs, as on the command line.
    fn new(
        scenario: &Bound<'_, PyAny>,
        controller: Option<&Bound<'_, PyAny>>,
        seconds: Option<f64>,
        engine: Option<&str>,
    ) -> PyResult<Self> {
        let mut scenario = scenario_argument(scenario)?;
        if let Some(engine) = engine {
            scenario.engine = engine
                .parse::<EngineKind>()
                .map_err(PyValueError::new_err)?;
        }
        let (rule, python) = match controller {
            Some(c) => set_controller(&mut scenario, c)?,
            None => (None, None),
        };
        let seconds = seconds.unwrap_or(scenario.trial_seconds);
        if !(seconds.is_finite() && seconds > 0.0) {
            return Err(PyValueError::new_err(format!(
                "seconds must be a positive number of simulated seconds, is {seconds}"
            )));
        }
        Ok(Self {
            scenario: Arc::new(scenario),
            rule,
            python,
            seconds,
        })
    }

    /// Runs the trial on `seed`, sampling the timeline once a simulated second
    /// if asked, and checking `cancel` as often.
    fn run(&self, seed: u64, timeline: bool, cancel: &AtomicBool) -> Result<Finished, Stopped> {
        if self.python.is_none() {
            return self.run_here(seed, timeline, cancel);
        }
        // A Python rule attaches to the interpreter at every call. Giving this
        // thread its Python thread state once, for the whole trial, and releasing
        // the GIL at once, makes each of those a plain take of the GIL rather
        // than the making and freeing of a thread state.
        Python::attach(|py| py.detach(|| self.run_here(seed, timeline, cancel)))
    }

    /// [`Trial::run`] on this thread as it is.
    fn run_here(
        &self,
        seed: u64,
        timeline: bool,
        cancel: &AtomicBool,
    ) -> Result<Finished, Stopped> {
        let started = Instant::now();
        let mut world = match &self.rule {
            Some(rule) => World::with_rule(self.scenario.clone(), seed, rule.clone()),
            None => World::new(self.scenario.clone(), seed),
        };
        let end = world.scenario().steps_for(self.seconds);
        let per_second = world.scenario().steps_for(1.0).max(1);
        let mut samples = timeline.then(Timeline::new);
        if let Some(t) = &mut samples {
            t.record(&world);
        }
        while world.steps() < end {
            world.step();
            if self.python.as_ref().is_some_and(|p| p.has_failed()) {
                return Err(Stopped::RuleFailed);
            }
            if world.steps().is_multiple_of(per_second) {
                if cancel.load(Ordering::Relaxed) {
                    return Err(Stopped::Interrupted);
                }
                if let Some(t) = &mut samples {
                    t.record(&world);
                }
            }
        }
        Ok(Finished {
            outcome: world.outcome(),
            wall_s: started.elapsed().as_secs_f64(),
            timeline: samples,
        })
    }

    /// The exception a stopped trial raises. (An interrupted one raises what the
    /// signal handler raised, which [`interruptible`] keeps.)
    fn stopped(&self, why: Stopped) -> PyErr {
        match why {
            Stopped::RuleFailed => self
                .python
                .as_ref()
                .and_then(|p| p.take_error())
                .unwrap_or_else(|| PyValueError::new_err("the increment rule failed")),
            Stopped::Interrupted => PyKeyboardInterrupt::new_err("interrupted"),
        }
    }
}

/// The scenario a `scenario` argument names: a `Scenario`, or a built-in name or
/// file path to load.
fn scenario_argument(value: &Bound<'_, PyAny>) -> PyResult<Scenario> {
    if let Ok(s) = value.cast::<PyScenario>() {
        return Ok(s.get().inner.as_ref().clone());
    }
    let path: std::path::PathBuf = value.extract().map_err(|_| {
        PyTypeError::new_err("scenario must be a Scenario, a built-in name or a file path")
    })?;
    Scenario::load(&path.to_string_lossy()).map_err(scenario::value_error)
}

/// Puts the controller a `controller` argument names into `scenario`: a built-in
/// name, a genome file whose evolved rule the hormone controller runs, or a
/// Python callable that does the same.
fn set_controller(
    scenario: &mut Scenario,
    value: &Bound<'_, PyAny>,
) -> PyResult<(Option<Rule>, Option<Arc<PythonRule>>)> {
    if let Ok(path) = value.extract::<std::path::PathBuf>() {
        let text = path.to_string_lossy();
        return match robot::set_controller(scenario, &text) {
            Ok(rule) => Ok((rule, None)),
            Err(ControllerError::Unknown(_)) => Err(PyValueError::new_err(format!(
                "controller: unknown controller `{text}` (known: hormone, swarm, assemble, a genome .xml file, or a callable)"
            ))),
            Err(e) => Err(PyValueError::new_err(e.to_string())),
        };
    }
    if value.is_callable() {
        let python = Arc::new(PythonRule::new(value.clone().unbind()));
        scenario.controller = ControllerKind::Hormone;
        return Ok((Some(Rule::Custom(python.clone())), Some(python)));
    }
    Err(PyTypeError::new_err(
        "controller must be a controller name, a genome file path, or a callable rule(p, state) -> float",
    ))
}

/// Runs `work` off the interpreter's thread with the GIL released, while this
/// thread watches for Ctrl-C. On one, it sets `cancel`, so that the work stops at
/// its next check, and raises what the signal handler raised.
fn interruptible<T: Send>(
    py: Python<'_>,
    cancel: &AtomicBool,
    work: impl FnOnce() -> T + Send,
) -> PyResult<T> {
    std::thread::scope(|s| {
        let (done, mut wait) = mpsc::channel();
        let worker = s.spawn(move || {
            let _ = done.send(work());
        });
        let mut signalled = None;
        loop {
            // The receiver goes with the wait and comes back: it may not be shared.
            let answer;
            (answer, wait) =
                py.detach(move || (wait.recv_timeout(Duration::from_millis(100)), wait));
            match answer {
                Ok(out) => return signalled.map_or(Ok(out), Err),
                Err(mpsc::RecvTimeoutError::Timeout) => {
                    if signalled.is_none()
                        && let Err(e) = py.check_signals()
                    {
                        cancel.store(true, Ordering::Relaxed);
                        signalled = Some(e);
                    }
                }
                // The worker panicked before it could answer: raise its panic here.
                Err(mpsc::RecvTimeoutError::Disconnected) => match worker.join() {
                    Err(payload) => panic::resume_unwind(payload),
                    Ok(()) => unreachable!("a worker that finished has answered"),
                },
            }
        }
    })
}

/// A summary as `snakeswarm run --json` prints it, as a dict.
fn summary<'py>(py: Python<'py>, f: &Finished) -> PyResult<Bound<'py, PyAny>> {
    let mut json = serde_json::to_value(&f.outcome)
        .map_err(|e| PyValueError::new_err(format!("summary: {e}")))?;
    if let Some(map) = json.as_object_mut() {
        map.insert("wall_s".into(), f.wall_s.into());
        let factor = f.outcome.simulated_s / f.wall_s.max(1e-9);
        map.insert("realtime_factor".into(), factor.into());
    }
    // Through JSON text, so that the dict is exactly what the command line prints.
    py.import("json")?
        .call_method1("loads", (json.to_string(),))
}

/// The timeline as a dict of numpy arrays, one per column of `timeline.csv`.
fn timeline_arrays<'py>(py: Python<'py>, t: &Timeline) -> PyResult<Bound<'py, PyDict>> {
    let np = py.import("numpy")?;
    let out = PyDict::new(py);
    let array = |values: Bound<'py, PyAny>, dtype: &str| -> PyResult<Bound<'py, PyAny>> {
        let kwargs = PyDict::new(py);
        kwargs.set_item("dtype", dtype)?;
        np.call_method("asarray", (values,), Some(&kwargs))
    };
    let floats = |v: &Vec<f64>| array(v.clone().into_pyobject(py)?.into_any(), "float64");
    for name in COLUMNS {
        let column = match name {
            "time_s" => floats(&t.time_s)?,
            "robot" => array(t.robot.clone().into_pyobject(py)?.into_any(), "int64")?,
            // Widened, since a Vec<u8> would come over as bytes.
            "state" => {
                let states: Vec<u32> = t.state.iter().map(|&s| s.into()).collect();
                array(states.into_pyobject(py)?.into_any(), "int64")?
            }
            "impatience" => floats(&t.impatience)?,
            "x" => floats(&t.x)?,
            "y" => floats(&t.y)?,
            "z" => floats(&t.z)?,
            "lowestPH" => floats(&t.lowest_ph)?,
            "requests" => floats(&t.requests)?,
            "largestModuleSize" => floats(&t.largest_module_size)?,
            "moduleImpact" => floats(&t.module_impact)?,
            "activity" => array(t.activity.clone().into_pyobject(py)?.into_any(), "str")?,
            other => unreachable!("timeline column {other} has no array"),
        };
        out.set_item(name, column)?;
    }
    Ok(out)
}

/// Runs one trial and returns its summary, the dict `snakeswarm run --json`
/// prints. What is left out is the scenario's: its seed, controller, length
/// and engine. With `timeline=True`, returns `(summary, timeline)`, the timeline a
/// dict of numpy arrays, one per column of `timeline.csv`.
#[pyfunction]
#[pyo3(signature = (scenario, seed=None, controller=None, seconds=None, engine=None, timeline=false))]
fn run<'py>(
    py: Python<'py>,
    scenario: &Bound<'py, PyAny>,
    seed: Option<u64>,
    controller: Option<&Bound<'py, PyAny>>,
    seconds: Option<f64>,
    engine: Option<&str>,
    timeline: bool,
) -> PyResult<Bound<'py, PyAny>> {
    let trial = Trial::new(scenario, controller, seconds, engine)?;
    let seed = seed.unwrap_or(trial.scenario.seed);
    let cancel = AtomicBool::new(false);
    let finished = interruptible(py, &cancel, || trial.run(seed, timeline, &cancel))?
        .map_err(|why| trial.stopped(why))?;
    let summary = summary(py, &finished)?;
    match &finished.timeline {
        Some(t) => Ok((summary, timeline_arrays(py, t)?)
            .into_pyobject(py)?
            .into_any()),
        None => Ok(summary),
    }
}

/// Runs a trial on each seed, in parallel on `threads` threads (0: one per
/// core) with the GIL released, and returns their summaries in the order of
/// `seeds`. Each is what `snakeswarm run --json` gives for its seed, whatever
/// the thread count.
#[pyfunction]
#[pyo3(signature = (scenario, seeds, controller=None, threads=0, seconds=None, engine=None))]
fn evaluate_many<'py>(
    py: Python<'py>,
    scenario: &Bound<'py, PyAny>,
    seeds: Vec<u64>,
    controller: Option<&Bound<'py, PyAny>>,
    threads: usize,
    seconds: Option<f64>,
    engine: Option<&str>,
) -> PyResult<Vec<Bound<'py, PyAny>>> {
    let trial = Trial::new(scenario, controller, seconds, engine)?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| PyValueError::new_err(format!("threads: {e}")))?;
    let cancel = AtomicBool::new(false);
    let finished = interruptible(py, &cancel, || {
        pool.install(|| {
            seeds
                .par_iter()
                .map(|&seed| trial.run(seed, false, &cancel))
                .collect::<Result<Vec<_>, _>>()
        })
    })?
    .map_err(|why| trial.stopped(why))?;
    finished.iter().map(|f| summary(py, f)).collect()
}

/// The snakeswarm simulator: a swarm of small robots that explores, docks into a
/// Snakebot to climb, and splits up again, each switching behaviour by its
/// impatience hormone.
#[pymodule]
fn snakeswarm(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<PyScenario>()?;
    m.add_class::<Perception>()?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(evaluate_many, m)?)?;
    Ok(())
}
