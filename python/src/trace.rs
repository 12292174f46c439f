//! `coati.Trace`: every step of a run as NumPy arrays, filled by an observer of the
//! simulator as the steps come ([`Arrays`]), never through the JSON of `--trace`.
//!
//! Arrays are steps x robots (x 2 for vectors), robots in scenario order, step 0 the initial
//! state: the rows of the `--trace` file's `steps`, with a clearance to nothing of a kind
//! (`null` in the file) as `inf`.

use coati_model::trace::ObserverError;
use coati_model::{Kind, Observer, StepRecord, Summary, Vec2};
use pyo3::prelude::*;
use pyo3::types::{PyByteArray, PyDict};

/// The run's steps, flat, in the layout of the arrays.
#[derive(Default)]
pub struct Arrays {
    robots: usize,
    dynamic: usize,
    steps: Vec<u64>,
    positions: Vec<f64>,
    velocities: Vec<f64>,
    references: Vec<f64>,
    dynamic_positions: Vec<f64>,
    arrived: Vec<u8>,
    /// One per [`Kind::ALL`].
    clearances: [Vec<f64>; 4],
}

fn push(v: &mut Vec<f64>, p: Vec2) {
    v.push(p.x);
    v.push(p.y);
}

impl Observer for Arrays {
    fn step(&mut self, record: &StepRecord) -> Result<(), ObserverError> {
        self.robots = record.robots.len();
        self.dynamic = record.dynamic.len();
        self.steps.push(record.step);
        for r in &record.robots {
            push(&mut self.positions, r.position);
            push(&mut self.velocities, r.velocity);
            push(&mut self.references, r.reference);
            self.arrived.push(u8::from(r.arrived));
            for k in Kind::ALL {
                self.clearances[k.index()].push(r.clearance[k]);
            }
        }
        for &d in &record.dynamic {
            push(&mut self.dynamic_positions, d);
        }
        Ok(())
    }

    fn finish(&mut self, _: &Summary) -> Result<(), ObserverError> {
        Ok(())
    }
}

/// A NumPy array of `shape` over a copy of `bytes` (native byte order), writable.
fn array(py: Python<'_>, bytes: &[u8], dtype: &str, shape: Vec<usize>) -> PyResult<Py<PyAny>> {
    let numpy = py.import("numpy")?;
    let buffer = PyByteArray::new(py, bytes);
    let flat = numpy.call_method1("frombuffer", (buffer, dtype))?;
    Ok(flat.call_method1("reshape", (shape,))?.unbind())
}

fn floats(py: Python<'_>, v: &[f64], shape: Vec<usize>) -> PyResult<Py<PyAny>> {
    let bytes: Vec<u8> = v.iter().flat_map(|x| x.to_ne_bytes()).collect();
    array(py, &bytes, "float64", shape)
}

/// Every step of a run: `step` (steps), `positions`, `velocities`, `references` (steps x
/// robots x 2, map units and map units per step), `arrived` (steps x robots, bool),
/// `clearances[kind]` (steps x robots, map units; `inf` where there is nothing of the kind)
/// for `robot_robot`, `robot_static`, `robot_dynamic`, `robot_wall`, and `dynamic` (steps x
/// dynamic obstacles x 2).
#[pyclass(name = "Trace", module = "coati", frozen)]
pub struct PyTrace {
    #[pyo3(get)]
    robots: Vec<String>,
    #[pyo3(get)]
    step: Py<PyAny>,
    #[pyo3(get)]
    positions: Py<PyAny>,
    #[pyo3(get)]
    velocities: Py<PyAny>,
    #[pyo3(get)]
    references: Py<PyAny>,
    #[pyo3(get)]
    arrived: Py<PyAny>,
    #[pyo3(get)]
    clearances: Py<PyDict>,
    #[pyo3(get)]
    dynamic: Py<PyAny>,
}

impl PyTrace {
    /// The arrays of a finished run of the robots `robots`.
    pub fn new(py: Python<'_>, robots: Vec<String>, a: Arrays) -> PyResult<PyTrace> {
        let (n, r, d) = (a.steps.len(), a.robots, a.dynamic);
        let steps: Vec<u8> = a.steps.iter().flat_map(|x| x.to_ne_bytes()).collect();
        let clearances = PyDict::new(py);
        for k in Kind::ALL {
            clearances.set_item(k.name(), floats(py, &a.clearances[k.index()], vec![n, r])?)?;
        }
        Ok(PyTrace {
            robots,
            step: array(py, &steps, "uint64", vec![n])?,
            positions: floats(py, &a.positions, vec![n, r, 2])?,
            velocities: floats(py, &a.velocities, vec![n, r, 2])?,
            references: floats(py, &a.references, vec![n, r, 2])?,
            arrived: array(py, &a.arrived, "bool", vec![n, r])?,
            clearances: clearances.unbind(),
            dynamic: floats(py, &a.dynamic_positions, vec![n, d, 2])?,
        })
    }
}

#[pymethods]
impl PyTrace {
    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        let shape = self.positions.bind(py).getattr("shape")?.to_string();
        Ok(format!("<coati.Trace positions {shape}>"))
    }
}
