//! Keyword arguments read into coati's option structs.
//!
//! The keywords are the options' own keys (`line_noise` is `--line-noise` on the command line
//! and `line_noise` in a suite file), and they are read the way a suite entry's `options` are
//! ([`RunOptions::from_table`]): by serde from the structs that define them, with their
//! defaults and their `validate`. Nothing here lists an option.

use crate::errors;
use coati_model::options::keys_of;
use coati_model::{NoiseOptions, PlanOptions, SimOptions};
use coati_validate::suite::RunOptions;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyString};

/// Which option structs a function takes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Takes {
    /// `plan`: the planners' options.
    Plan,
    /// `sim` and `robust`: the simulator's and the noise's.
    Execution,
}

impl Takes {
    fn keys(self) -> Vec<String> {
        let mut keys = match self {
            Takes::Plan => keys_of::<PlanOptions>(),
            Takes::Execution => [keys_of::<SimOptions>(), keys_of::<NoiseOptions>()].concat(),
        };
        keys.sort();
        keys
    }
}

/// Reads `kwargs` (a value of `None` leaves the option at its default) plus `extra`
/// (arguments a function names itself, such as `robust`'s `policy`) into checked options.
/// `function` names the caller in the message of an unknown keyword.
pub fn read(
    function: &str,
    takes: Takes,
    kwargs: Option<&Bound<'_, PyDict>>,
    extra: &[(&str, Option<toml::Value>)],
) -> PyResult<RunOptions> {
    let keys = takes.keys();
    let mut table = toml::Table::new();
    for (k, v) in extra {
        if let Some(v) = v {
            table.insert(k.to_string(), v.clone());
        }
    }
    if let Some(kwargs) = kwargs {
        for (k, v) in kwargs.iter() {
            let key: String = k.extract()?;
            if !keys.contains(&key) {
                return Err(errors::input(format!(
                    "{key}: {function}() takes no option {key:?}; its options are {}",
                    keys.join(", ")
                )));
            }
            if let Some(value) = value(&key, &v)? {
                table.insert(key, value);
            }
        }
    }
    RunOptions::from_table(&table).map_err(errors::option)
}

/// A Python value as the TOML value serde reads the option from; `None` for `None`.
pub fn value(key: &str, v: &Bound<'_, PyAny>) -> PyResult<Option<toml::Value>> {
    if v.is_none() {
        return Ok(None);
    }
    // bool before int: True is an int in Python.
    if v.is_instance_of::<PyBool>() {
        return Ok(Some(toml::Value::Boolean(v.extract()?)));
    }
    if v.is_instance_of::<PyInt>() {
        let n: i64 = v.extract().map_err(|_| errors::input(format!("{key}: {v} is out of range")))?;
        return Ok(Some(toml::Value::Integer(n)));
    }
    if v.is_instance_of::<PyFloat>() {
        return Ok(Some(toml::Value::Float(v.extract()?)));
    }
    if v.is_instance_of::<PyString>() {
        return Ok(Some(toml::Value::String(v.extract()?)));
    }
    let type_name = v.get_type().name().map(|n| n.to_string()).unwrap_or_default();
    Err(errors::input(format!("{key}: takes a number, a string or a bool, got a {type_name}")))
}

/// `coati.defaults(what)`: the default of every option of the planners (`"plan"`), the
/// simulator (`"sim"`) or the noise (`"noise"`), as a dict; unset options are `None`.
#[pyfunction]
pub fn defaults(py: Python<'_>, what: &str) -> PyResult<Py<PyAny>> {
    let value = match what {
        "plan" => serde_json::to_string(&PlanOptions::default()),
        "sim" => serde_json::to_string(&SimOptions::default()),
        "noise" => serde_json::to_string(&NoiseOptions::default()),
        other => return Err(errors::input(format!("what: is {other:?}; give \"plan\", \"sim\" or \"noise\""))),
    }
    .map_err(|e| errors::input(e.to_string()))?;
    Ok(py.import("json")?.call_method1("loads", (value,))?.unbind())
}

/// The whole-number arguments (`seed`, `trials`, `trial`, `agents`): a value that is not a
/// whole number of 0 or more (`-1`, `2.5`, `True`) is bad input named by its keyword, as the
/// command line says it of its flag, not an `OverflowError` or a `TypeError`.
pub mod whole {
    use crate::errors;
    use pyo3::prelude::*;
    use pyo3::types::{PyBool, PyInt};

    fn read(key: &str, v: &Bound<'_, PyAny>) -> PyResult<u64> {
        if v.is_instance_of::<PyInt>()
            && !v.is_instance_of::<PyBool>()
            && let Ok(n) = v.extract::<u64>()
        {
            return Ok(n);
        }
        Err(errors::input(format!("{key}: must be a whole number of 0 or more, got {v}")))
    }

    pub fn seed(v: &Bound<'_, PyAny>) -> PyResult<u64> {
        read("seed", v)
    }

    pub fn trials(v: &Bound<'_, PyAny>) -> PyResult<u64> {
        read("trials", v)
    }

    pub fn trial(v: &Bound<'_, PyAny>) -> PyResult<Option<u64>> {
        if v.is_none() { Ok(None) } else { read("trial", v).map(Some) }
    }

    pub fn agents(v: &Bound<'_, PyAny>) -> PyResult<Option<usize>> {
        if v.is_none() { Ok(None) } else { read("agents", v).map(|n| Some(n as usize)) }
    }
}
