//! The nonlinear plant's right-hand side, callable from Python so that users
//! can check it against their own models.

use crate::convert::{vec1, vec_to_py};
use crate::guarded;
use crate::scenario::vehicle;
use fullcar_core::model::{build_model, ModelKind, NonlinearModel};
use fullcar_core::params::ActuatorSpec;
use fullcar_core::Error;
use numpy::{PyArray1, PyReadonlyArray1};
use pyo3::prelude::*;

/// The nonlinear plant of a vehicle, model kind and actuator: `rhs(x, w)`
/// is `dx/dt` for state `x` and inputs `w`, laid out as the linear model's
/// (`state_names`, `input_names`).
#[pyclass(module = "fullcar._fullcar", frozen)]
pub struct NonlinearPlant {
    model: NonlinearModel,
    #[pyo3(get)]
    state_names: Vec<String>,
    #[pyo3(get)]
    input_names: Vec<String>,
    #[pyo3(get)]
    static_tyre_load_n: Vec<f64>,
}

#[pymethods]
impl NonlinearPlant {
    #[new]
    #[pyo3(signature = (vehicle_spec="thesis", kind="full", actuator_json="{}"))]
    fn new(vehicle_spec: &str, kind: &str, actuator_json: &str) -> PyResult<Self> {
        guarded(|| {
            let v = vehicle(vehicle_spec)?;
            let k = ModelKind::parse(kind)?;
            let a: ActuatorSpec = serde_json::from_str(actuator_json).map_err(|e| Error::Toml { source_name: "actuator".into(), message: e.to_string() })?;
            let act = a.resolve()?;
            let sys = build_model(&v, k, &act)?;
            let model = NonlinearModel::new(&v, k, &act)?;
            let static_tyre_load_n = (0..model.n_corners()).map(|c| model.static_tyre_load_n(c)).collect();
            Ok(Self { model, state_names: sys.state_names, input_names: sys.input_names, static_tyre_load_n })
        })
    }

    /// `dx/dt` at state `x` (length `len(state_names)`) and inputs `w`
    /// (length `len(input_names)`).
    fn rhs<'py>(&self, py: Python<'py>, x: PyReadonlyArray1<'py, f64>, w: PyReadonlyArray1<'py, f64>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (x, w) = (vec1(&x), vec1(&w));
        let dx = guarded(|| {
            let (nx, nu) = (self.model.nx(), self.model.nu());
            if x.len() != nx {
                return Err(Error::Dimension(format!("x has {} entries, the plant {nx} states", x.len())));
            }
            if w.len() != nu {
                return Err(Error::Dimension(format!("w has {} entries, the plant {nu} inputs", w.len())));
            }
            if let Some(v) = x.iter().chain(&w).find(|v| !v.is_finite()) {
                return Err(Error::invalid("x, w", "must be finite", *v));
            }
            let mut dx = vec![0.0; nx];
            self.model.rhs(&x, &w, &mut dx);
            Ok(dx)
        })?;
        Ok(vec_to_py(py, dx))
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<NonlinearPlant>()
}
