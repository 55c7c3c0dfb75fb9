#![doc = include_str!("../README.md")]
// The Python layer (docs/python.md): every number comes from the Rust
// crates; this crate only converts arrays and errors.

mod chain;
mod collision;
mod convert;
mod formula;
mod path;
mod runs;
mod stewart;
mod tracker;

use pyo3::prelude::*;

pyo3::create_exception!(
    zd,
    TrackingError,
    pyo3::exceptions::PyRuntimeError,
    "A step or a run that did not track: a limit under the `error` policy, a divergence, a forward kinematics that did not converge, a run whose verdict is `failed`."
);

/// The native module `zd._zd`, re-exported by the package `zd`.
#[pymodule]
fn _zd(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("TrackingError", m.py().get_type::<TrackingError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<formula::Formula>()?;
    m.add_function(wrap_pyfunction!(formula::formulas, m)?)?;
    m.add_class::<chain::SerialChain>()?;
    m.add_class::<tracker::SerialTracker>()?;
    m.add_function(wrap_pyfunction!(collision::_check_obstacle, m)?)?;
    m.add_class::<stewart::StewartPlatform>()?;
    m.add_class::<stewart::StewartTracker>()?;
    m.add_function(wrap_pyfunction!(path::start_ramp, m)?)?;
    m.add_function(wrap_pyfunction!(runs::track, m)?)?;
    m.add_function(wrap_pyfunction!(runs::verify_order, m)?)?;
    m.add_function(wrap_pyfunction!(runs::sweep_points, m)?)?;
    m.add_function(wrap_pyfunction!(runs::sweep_point, m)?)?;
    Ok(())
}
