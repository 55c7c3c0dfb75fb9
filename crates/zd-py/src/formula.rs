//! `zd.Formula` and `zd.formulas()`: `zd formula analyze` / `list` as dicts.

use pyo3::prelude::*;
use zd_scenario::report::formula::{catalogue_entries, lookup, FormulaReport};

use crate::convert::{json_to_python, value_error};

/// A one-step-ahead discretization formula: exact rational coefficients
/// `a_0..a_{N-1}` of `ẋ_k ≈ (a_0 x_{k+1} + … + a_{N-1} x_{k-N+2}) / τ`
/// (docs/formulas.md).
#[pyclass(name = "Formula", module = "zd", frozen)]
#[derive(Clone)]
pub struct Formula {
    pub(crate) inner: zd_core::Formula,
}

#[pymethods]
impl Formula {
    /// A catalogue formula by its name (`lzlm-2018`) or its tracker's
    /// (`ZD-III`); `ValueError` listing the names otherwise.
    #[staticmethod]
    fn named(name: &str) -> PyResult<Self> {
        lookup(name)
            .map(|inner| Self { inner })
            .map_err(value_error)
    }

    /// A formula from its coefficients, `"8/18, 1/18, -6/18, -5/18, 2/18"`.
    #[staticmethod]
    fn parse(coefficients: &str) -> PyResult<Self> {
        zd_core::Formula::parse(coefficients)
            .map(|inner| Self { inner })
            .map_err(value_error)
    }

    /// The analysis `zd formula analyze --json` prints: order, error
    /// constant, roots, 0-stability, stable gain range, best gain; with `h`
    /// also the spectral radius and the noise gains at that gain.
    #[pyo3(signature = (h = None))]
    fn analyze<'py>(&self, py: Python<'py>, h: Option<f64>) -> PyResult<Bound<'py, PyAny>> {
        let formula = &self.inner;
        let report = py.detach(|| -> anyhow::Result<serde_json::Value> {
            let mut report = FormulaReport::new(formula)?;
            if let Some(h) = h {
                report.at_gain(formula, h)?;
            }
            Ok(serde_json::to_value(&report)?)
        });
        json_to_python(py, &report.map_err(|e| value_error(format!("{e:#}")))?)
    }

    /// Its name (`lzlm-2018`, or `user` for a parsed formula).
    #[getter]
    fn name(&self) -> String {
        self.inner.name().to_string()
    }

    /// The coefficients as exact fractions (`"4/9"`).
    #[getter]
    fn coefficients(&self) -> Vec<String> {
        self.inner
            .coefficients()
            .iter()
            .map(ToString::to_string)
            .collect()
    }

    /// Derivative precision p: the error of the derivative is `O(τ^p)`.
    #[getter]
    fn order(&self) -> usize {
        self.inner.order()
    }

    /// Number of instants N.
    #[getter]
    fn instants(&self) -> usize {
        self.inner.instants()
    }

    /// A pickle: the coefficients, parsed again (a catalogue formula's name
    /// comes back with them).
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, (String,))> {
        let parse = slf.get_type().getattr("parse")?;
        Ok((parse, (slf.borrow().coefficients().join(", "),)))
    }

    /// The same formula (it is immutable).
    fn __copy__(&self) -> Self {
        Self { inner: self.inner }
    }

    /// As `__copy__`.
    fn __deepcopy__(&self, _memo: &Bound<'_, PyAny>) -> Self {
        Self { inner: self.inner }
    }

    /// Equal when the coefficients (and the name) are.
    fn __eq__(&self, other: &Self) -> bool {
        self.inner == other.inner
    }

    fn __repr__(&self) -> String {
        format!(
            "zd.Formula({:?}, [{}])",
            self.inner.name(),
            self.coefficients().join(", ")
        )
    }
}

/// The catalogue, as `zd formula list --json` prints it: a list of dicts
/// with `name`, `algorithm`, `instants`, `order`, `reference`.
#[pyfunction]
pub fn formulas(py: Python<'_>) -> PyResult<Bound<'_, PyAny>> {
    let v = serde_json::to_value(catalogue_entries()).map_err(value_error)?;
    json_to_python(py, &v)
}
