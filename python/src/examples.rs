//! `_example(name, controller, plant, ...)`: the TOML text of one of the paper's closed loops
//! (`closed_loop::compliance`, `tracking`, `stability`), for `fsic_cosim.examples`, which
//! writes it beside nothing (its FMU paths are absolute) and loads it. The loop is defined in
//! the crate `closed_loop` alone; this only chooses its fields.

use std::path::PathBuf;

use cosim::system::Algorithm;
use param_table::vocabulary::{PlantModel, QMode};
use pyo3::prelude::*;

use crate::UsageError;

/// The system file of the example `name` over the FMUs `controller` and `plant`.
#[pyfunction]
#[pyo3(signature = (name, controller, plant, q_mode, model, stop, algorithm, frequency, amplitude, theta0))]
#[allow(clippy::too_many_arguments)]
fn _example(
    name: &str,
    controller: PathBuf,
    plant: PathBuf,
    q_mode: i32,
    model: i32,
    stop: f64,
    algorithm: &str,
    frequency: f64,
    amplitude: f64,
    theta0: f64,
) -> PyResult<String> {
    let usage = |m: String| UsageError::new_err(m);
    let mut l = match name {
        "compliance" => closed_loop::compliance(controller, plant, frequency, amplitude),
        "tracking" => closed_loop::tracking(controller, plant, frequency, amplitude),
        "stability" => closed_loop::stability(controller, plant, theta0),
        other => {
            return Err(usage(format!(
                "{other:?} is not an example (compliance, tracking, stability)"
            )))
        }
    };
    l.q_mode = QMode::try_from(q_mode).map_err(|e| usage(e.to_string()))?;
    l.model = PlantModel::try_from(model).map_err(|e| usage(e.to_string()))?;
    l.algorithm = algorithm
        .parse::<Algorithm>()
        .map_err(|e| usage(format!("algorithm: {e}")))?;
    if !(stop.is_finite() && stop > 0.0) {
        return Err(usage(format!(
            "stop = {stop} must be a positive number of seconds"
        )));
    }
    l.stop = stop;
    Ok(l.to_toml())
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(_example, m)?)
}
