//! `snakeswarm.Scenario`: an immutable scenario, loaded by name or from a file and
//! changed only into a new one by `with_overrides`, checked as the TOML reader
//! checks a file.

use std::path::PathBuf;
use std::sync::Arc;

use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use snakeswarm_sim::ScenarioError;

/// A scenario: the arena, the robots, the physics, the controller and every
/// parameter of a trial. Load one with `Scenario.load("corridor")` or from a
/// TOML file, and derive others with `with_overrides`.
#[pyclass(frozen, name = "Scenario", module = "snakeswarm")]
pub struct PyScenario {
    /// Shared with every trial that runs it.
    pub inner: Arc<snakeswarm_sim::Scenario>,
}

/// A scenario error as Python's `ValueError`; its message names the file or
/// source, the key and the reason.
pub fn value_error(e: ScenarioError) -> PyErr {
    PyValueError::new_err(e.to_string())
}

#[pymethods]
impl PyScenario {
    /// A built-in scenario by name (`snakeswarm scenario list`) or a TOML file.
    #[staticmethod]
    fn load(name_or_path: PathBuf) -> PyResult<Self> {
        let scenario =
            snakeswarm_sim::Scenario::load(&name_or_path.to_string_lossy()).map_err(value_error)?;
        Ok(Self {
            inner: Arc::new(scenario),
        })
    }

    /// A scenario from TOML text, as a scenario file holds it.
    #[staticmethod]
    fn from_toml(text: &str) -> PyResult<Self> {
        let scenario =
            snakeswarm_sim::Scenario::from_toml_str(text, "<string>").map_err(value_error)?;
        Ok(Self {
            inner: Arc::new(scenario),
        })
    }

    /// The whole scenario as TOML, every value resolved.
    fn to_toml(&self) -> String {
        self.inner.to_toml()
    }

    /// A new scenario with the values at dotted keys replaced, for example
    /// `{"hormone.head_modules": 2, "arena.walls[0].height": 0.03}`. Every key
    /// must exist, and the result is validated as a scenario file is; a bad key
    /// or value raises `ValueError` naming it and the reason.
    fn with_overrides(&self, overrides: &Bound<'_, PyDict>) -> PyResult<Self> {
        let mut pairs = Vec::with_capacity(overrides.len());
        for (key, value) in overrides.iter() {
            let key: String = key
                .extract()
                .map_err(|_| PyTypeError::new_err("with_overrides: every key must be a str"))?;
            let value = toml_value(&value)
                .map_err(|why| PyTypeError::new_err(format!("with_overrides: `{key}`: {why}")))?;
            pairs.push((key, value));
        }
        let scenario = self
            .inner
            .with_overrides(&pairs, "with_overrides")
            .map_err(value_error)?;
        Ok(Self {
            inner: Arc::new(scenario),
        })
    }

    /// The scenario's name.
    #[getter]
    fn name(&self) -> &str {
        &self.inner.name
    }

    /// The seed a trial uses when none is given.
    #[getter]
    fn seed(&self) -> u64 {
        self.inner.seed
    }

    /// The length of a trial, simulated seconds.
    #[getter]
    fn trial_seconds(&self) -> f64 {
        self.inner.trial_seconds
    }

    /// The engine: "3d" or "flat".
    #[getter]
    fn engine(&self) -> &'static str {
        self.inner.engine.name()
    }

    fn __repr__(&self) -> String {
        format!(
            "Scenario(name={:?}, engine={:?}, trial_seconds={})",
            self.inner.name,
            self.inner.engine.name(),
            self.inner.trial_seconds
        )
    }
}

/// A Python value as the TOML value an override puts in place.
fn toml_value(value: &Bound<'_, PyAny>) -> Result<toml::Value, String> {
    // bool before int: Python's True is an int too.
    if value.is_instance_of::<PyBool>() {
        return Ok(toml::Value::Boolean(
            value.extract().map_err(|e| format!("{e}"))?,
        ));
    }
    if value.is_instance_of::<PyInt>() {
        let i: i64 = value
            .extract()
            .map_err(|_| format!("{value} does not fit a 64-bit integer"))?;
        return Ok(toml::Value::Integer(i));
    }
    if value.is_instance_of::<PyFloat>() {
        return Ok(toml::Value::Float(
            value.extract().map_err(|e| format!("{e}"))?,
        ));
    }
    if value.is_instance_of::<PyString>() {
        return Ok(toml::Value::String(
            value.extract().map_err(|e| format!("{e}"))?,
        ));
    }
    if value.is_instance_of::<PyList>() || value.is_instance_of::<PyTuple>() {
        let items: Vec<Bound<'_, PyAny>> = value
            .try_iter()
            .map_err(|e| format!("{e}"))?
            .collect::<PyResult<_>>()
            .map_err(|e| format!("{e}"))?;
        return items
            .iter()
            .map(toml_value)
            .collect::<Result<_, _>>()
            .map(toml::Value::Array);
    }
    if let Ok(dict) = value.cast::<PyDict>() {
        let mut table = toml::Table::new();
        for (k, v) in dict.iter() {
            let k: String = k
                .extract()
                .map_err(|_| "table keys must be str".to_owned())?;
            table.insert(k, toml_value(&v)?);
        }
        return Ok(toml::Value::Table(table));
    }
    let kind = value
        .get_type()
        .name()
        .map(|n| n.to_string())
        .unwrap_or_else(|_| "?".into());
    Err(format!(
        "a {kind} is not a scenario value (use bool, int, float, str, list or dict)"
    ))
}
