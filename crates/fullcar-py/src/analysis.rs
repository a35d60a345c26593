//! Analysis of a car and of a scenario's LQR design: modes, the
//! second-order matrices, and the design with its gain on the plant (what
//! the reproduction report and `fullcar design --json` show).

use crate::convert::{complex_to_py, mat, to_py};
use crate::scenario::{scenario, vehicle};
use crate::{detached, guarded};
use fullcar_core::control::StateFeedback;
use fullcar_core::lti::StateSpace;
use fullcar_core::model::{build_model, modes, Layout, MechanicalMatrices, ModelKind};
use fullcar_core::params::ActuatorSpec;
use fullcar_core::sim::Plant;
use numpy::{PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

fn modes_list<'py>(py: Python<'py>, m: &[fullcar_core::model::Mode]) -> PyResult<Bound<'py, PyList>> {
    let list = PyList::empty(py);
    for mode in m {
        let d = PyDict::new(py);
        d.set_item("pole", (mode.pole.re, mode.pole.im))?;
        d.set_item("natural_frequency_hz", mode.natural_frequency_hz)?;
        d.set_item("damping_ratio", mode.damping_ratio)?;
        d.set_item("damped_frequency_hz", mode.damped_frequency_hz)?;
        d.set_item("dominant_state", &mode.dominant_state)?;
        list.append(d)?;
    }
    Ok(list)
}

/// Modes of a car model (labelled by the coordinate with the largest share
/// of kinetic energy): list of dicts.
#[pyfunction]
#[pyo3(signature = (vehicle_spec="thesis", kind="full", actuator_json="{}"))]
fn model_modes<'py>(py: Python<'py>, vehicle_spec: &str, kind: &str, actuator_json: &str) -> PyResult<Bound<'py, PyList>> {
    let m = guarded(|| {
        let v = vehicle(vehicle_spec)?;
        let k = ModelKind::parse(kind)?;
        let a: ActuatorSpec = serde_json::from_str(actuator_json)
            .map_err(|e| fullcar_core::Error::Toml { source_name: "actuator".into(), message: e.to_string() })?;
        let sys = build_model(&v, k, &a.resolve()?)?;
        modes(&sys, Some(&Layout::new(&v, k).masses()))
    })?;
    modes_list(py, &m)
}

/// Modes of any state matrix (labelled by the largest eigenvector entry of
/// the states `state_names`, default `x0..`).
#[pyfunction]
#[pyo3(signature = (a, state_names=None))]
fn modes_of<'py>(py: Python<'py>, a: PyReadonlyArray2<'py, f64>, state_names: Option<Vec<String>>) -> PyResult<Bound<'py, PyList>> {
    guarded(|| fullcar_core::limits::check_dense_order("modes", &[("A", a.shape()[0]), ("A", a.shape()[1])]))?;
    let a = mat(&a);
    let m = guarded(|| {
        let n = a.nrows();
        let b = fullcar_core::faer::Mat::zeros(n, 0);
        let c = fullcar_core::faer::Mat::zeros(0, n);
        let d = fullcar_core::faer::Mat::zeros(0, 0);
        let mut sys = StateSpace::new(a.clone(), b, c, d)?;
        if let Some(names) = &state_names {
            if names.len() != n {
                return Err(fullcar_core::Error::Dimension(format!("{} state names for {} states", names.len(), n)));
            }
            sys.state_names = names.clone();
        }
        modes(&sys, None)
    })?;
    modes_list(py, &m)
}

/// The second-order matrices `M q'' + C q' + K q = ...` of a car: dict with
/// `m`, `c`, `k` and `coordinates`.
#[pyfunction]
#[pyo3(signature = (vehicle_spec="thesis", kind="full"))]
fn mechanical_matrices<'py>(py: Python<'py>, vehicle_spec: &str, kind: &str) -> PyResult<Bound<'py, PyDict>> {
    let (mm, names) = guarded(|| {
        let v = vehicle(vehicle_spec)?;
        v.validate()?;
        let layout = Layout::new(&v, ModelKind::parse(kind)?);
        Ok((MechanicalMatrices::new(&layout), layout.coordinate_names()))
    })?;
    let d = PyDict::new(py);
    d.set_item("m", to_py(py, &mm.m))?;
    d.set_item("c", to_py(py, &mm.c))?;
    d.set_item("k", to_py(py, &mm.k))?;
    d.set_item("coordinates", names)?;
    Ok(d)
}

/// A state-space system as a dict: `A`, `B`, `C`, `D` and the state, input and output names.
pub(crate) fn ss_dict<'py>(py: Python<'py>, s: &StateSpace) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("A", to_py(py, &s.a))?;
    d.set_item("B", to_py(py, &s.b))?;
    d.set_item("C", to_py(py, &s.c))?;
    d.set_item("D", to_py(py, &s.d))?;
    d.set_item("state_names", &s.state_names)?;
    d.set_item("input_names", &s.input_names)?;
    d.set_item("output_names", &s.output_names)?;
    Ok(d)
}

/// The LQR design of a scenario's controller (kind lqr, lqg or mpc), as the
/// run builds it: dict with `design_sys`, `lqr_sys`, `plant` (state-space
/// dicts), `q`, `r`, `n`, `p` (Riccati solution), `k` (on `lqr_sys`),
/// `k_plant` (on the plant's states, zero where the design has no state),
/// `command_inputs` (plant input indices), `closed_loop_poles` (of the
/// design model), `residual`, `condition`, and, for a reduced design,
/// `hsv`, `error_bound`, `order`.
#[pyfunction]
fn lqr_design<'py>(py: Python<'py>, scenario_spec: &str) -> PyResult<Bound<'py, PyDict>> {
    let spec = scenario_spec.to_string();
    let (design, plant, k_plant) = detached(py, move || {
        let s = scenario(&spec)?;
        let plant = Plant::new(build_model(&s.vehicle, s.kind, &s.actuator)?)?;
        let design = fullcar_core::control::design_lqr(&s.vehicle, s.kind, &s.actuator, &s.controller.lqr_spec()?)?;
        let sf = StateFeedback::from_design("lqr", &plant, &design.k_named, &design.design_sys.state_names, None)?;
        let k_plant = sf.gain().clone();
        Ok((design, plant, k_plant))
    })?;
    let d = PyDict::new(py);
    d.set_item("design_sys", ss_dict(py, &design.design_sys)?)?;
    d.set_item("lqr_sys", ss_dict(py, &design.lqr_sys)?)?;
    d.set_item("plant", ss_dict(py, &plant.sys)?)?;
    d.set_item("q", to_py(py, &design.weights.q))?;
    d.set_item("r", to_py(py, &design.weights.r))?;
    d.set_item("n", to_py(py, &design.weights.n))?;
    d.set_item("p", to_py(py, &design.solution.x))?;
    d.set_item("k", to_py(py, &design.solution.k))?;
    d.set_item("k_plant", to_py(py, &k_plant))?;
    d.set_item("command_inputs", plant.command_inputs.clone())?;
    d.set_item("closed_loop_poles", complex_to_py(py, &design.solution.closed_loop_poles))?;
    d.set_item("residual", design.solution.residual)?;
    d.set_item("condition", design.solution.condition)?;
    if let Some(red) = &design.reduction {
        d.set_item("hsv", red.hsv.clone())?;
        d.set_item("error_bound", red.error_bound)?;
        d.set_item("order", red.order)?;
    }
    Ok(d)
}

/// The ISO 2631-1 Annex C comfort label of a weighted RMS acceleration
/// (m/s^2); overlapping ranges give both labels (`a little uncomfortable /
/// fairly uncomfortable`).
#[pyfunction]
fn comfort_label(a_w_mps2: f64) -> PyResult<String> {
    guarded(|| fullcar_core::metrics::comfort_label(a_w_mps2))
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(model_modes, m)?)?;
    m.add_function(wrap_pyfunction!(modes_of, m)?)?;
    m.add_function(wrap_pyfunction!(mechanical_matrices, m)?)?;
    m.add_function(wrap_pyfunction!(lqr_design, m)?)?;
    m.add_function(wrap_pyfunction!(comfort_label, m)?)?;
    Ok(())
}
