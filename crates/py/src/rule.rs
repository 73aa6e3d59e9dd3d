//! An impatience rule written in Python: `rule(p, state) -> float`, called at
//! each hormone update in place of Algorithm 1.

use std::fmt;
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, Ordering};

use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use snakeswarm_sim::robot::{HormonePerception, Increment, State};

/// What a robot perceives at a hormone update (the paper's Table 2), and its
/// impatience, as a rule written in Python sees them.
#[pyclass(frozen, module = "snakeswarm")]
pub struct Perception {
    /// `lowestPH`: the lowest pheromone concentration sensed.
    #[pyo3(get)]
    lowest_ph: f64,
    /// `requests`: docking requests heard since the robot last changed state.
    #[pyo3(get)]
    requests: f64,
    /// `largestModuleSize`: the largest Snakebot the robot knows of (0 if none).
    #[pyo3(get)]
    largest_module_size: f64,
    /// `moduleImpact`: `largestModuleSize` minus the size of the robot's own Snakebot.
    #[pyo3(get)]
    module_impact: f64,
    /// A fresh uniform number in [0, 1) from the robot's own random stream.
    #[pyo3(get)]
    random: f64,
    /// The robot's impatience, already decayed this step (Algorithm 1's line 3 reads it).
    #[pyo3(get)]
    impatience: f64,
}

#[pymethods]
impl Perception {
    fn __repr__(&self) -> String {
        format!(
            "Perception(lowest_ph={}, requests={}, largest_module_size={}, module_impact={}, random={}, impatience={})",
            self.lowest_ph,
            self.requests,
            self.largest_module_size,
            self.module_impact,
            self.random,
            self.impatience
        )
    }
}

/// A Python callable as the increment rule of every robot of a trial.
///
/// `Increment` cannot fail, so the first exception the callable raises is kept
/// here, every later call adds nothing, and the trial stops at its next check
/// and raises it.
pub struct PythonRule {
    callable: Py<PyAny>,
    failed: AtomicBool,
    error: Mutex<Option<PyErr>>,
}

impl PythonRule {
    /// A rule that calls `callable(p, state)`.
    pub fn new(callable: Py<PyAny>) -> Self {
        Self {
            callable,
            failed: AtomicBool::new(false),
            error: Mutex::new(None),
        }
    }

    /// Whether the callable has raised, so the trial should stop.
    pub fn has_failed(&self) -> bool {
        self.failed.load(Ordering::Relaxed)
    }

    /// The exception the callable raised first, once.
    pub fn take_error(&self) -> Option<PyErr> {
        self.error.lock().ok()?.take()
    }

    fn call(
        &self,
        py: Python<'_>,
        p: &HormonePerception,
        state: State,
        impatience: f64,
    ) -> PyResult<f64> {
        let seen = Perception {
            lowest_ph: p.lowest_ph,
            requests: p.requests,
            largest_module_size: p.largest_module_size,
            module_impact: p.module_impact,
            random: p.random,
            impatience,
        };
        let out = self.callable.call1(py, (seen, state.number()))?;
        let add: f64 = out.extract(py).map_err(|_| {
            let kind = out
                .bind(py)
                .get_type()
                .name()
                .map_or_else(|_| "?".to_owned(), |n| n.to_string());
            PyTypeError::new_err(format!(
                "the increment rule must return a float, returned a {kind} in state {}",
                state.number()
            ))
        })?;
        if !add.is_finite() {
            return Err(PyValueError::new_err(format!(
                "the increment rule returned {add} in state {}; it must return a finite number",
                state.number()
            )));
        }
        Ok(add)
    }
}

impl Increment for PythonRule {
    fn increment(&self, p: &HormonePerception, state: State, impatience: f64) -> f64 {
        if self.has_failed() {
            return 0.0;
        }
        Python::attach(|py| match self.call(py, p, state, impatience) {
            Ok(add) => add,
            Err(e) => {
                if let Ok(mut slot) = self.error.lock() {
                    slot.get_or_insert(e);
                }
                self.failed.store(true, Ordering::Relaxed);
                0.0
            }
        })
    }
}

impl fmt::Debug for PythonRule {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("PythonRule")
    }
}
