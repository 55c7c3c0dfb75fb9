//! `zd.SerialChain`: a kinematic chain loaded from URDF, its FK and Jacobian.

use std::path::PathBuf;
use std::sync::Arc;

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::prelude::*;
use zd_kinematics::{ChainData, ChainSpec};

use crate::convert::{array1, array33, read_vector, value_error, PoseArrays};

/// Where a chain came from: the URDF text, the base and the tip asked for,
/// and the file it was read from (its folder resolves relative mesh paths
/// of a collision model).
type Source = (String, Option<String>, Option<String>, Option<PathBuf>);

/// A serial chain from base to tip, loaded from a URDF file: the model
/// shared by every tracker built on it, and a workspace of its own for
/// the forward kinematics and the Jacobian.
#[pyclass(name = "SerialChain", module = "zd")]
pub struct SerialChain {
    pub(crate) chain: Arc<zd_kinematics::SerialChain>,
    data: ChainData,
    q: Vec<f64>,
    /// The URDF text and the base and tip asked for: what a pickle keeps.
    source: Arc<Source>,
}

impl SerialChain {
    /// Around a loaded chain, with where it came from.
    fn made(chain: zd_kinematics::SerialChain, source: Source) -> Self {
        Self {
            data: chain.data(),
            q: vec![0.0; chain.dof()],
            chain: Arc::new(chain),
            source: Arc::new(source),
        }
    }

    /// The URDF text and the file it was read from (None for text).
    pub(crate) fn urdf(&self) -> (&str, Option<&std::path::Path>) {
        (&self.source.0, self.source.3.as_deref())
    }

    /// Reads `q` (the chain's joints) and runs `f` on the chain and its data.
    fn at<T>(
        &mut self,
        q: &Bound<'_, PyAny>,
        f: impl FnOnce(&zd_kinematics::SerialChain, &mut ChainData, &[f64]) -> zd_kinematics::Result<T>,
    ) -> PyResult<T> {
        read_vector(q, "q", &mut self.q)?;
        f(&self.chain, &mut self.data, &self.q).map_err(value_error)
    }
}

#[pymethods]
impl SerialChain {
    /// Loads the chain from `base` (default: the URDF's root link) to `tip`
    /// (default: the one leaf below the base; an error lists the candidates
    /// when there are several). Meshes are not read. `ValueError` names what
    /// is wrong and where (the file, the line, the joint).
    #[staticmethod]
    #[pyo3(signature = (path, base = None, tip = None))]
    fn from_urdf(
        py: Python<'_>,
        path: PathBuf,
        base: Option<&str>,
        tip: Option<&str>,
    ) -> PyResult<Self> {
        let spec = ChainSpec::new(base, tip);
        // Read once, capped (zd_core::FileCap::URDF): the chain and its
        // pickle are the same text (a later change to the file is not this chain).
        let text = zd_core::read_text(&path, zd_core::FileCap::URDF).map_err(value_error)?;
        let chain = py
            .detach(|| zd_kinematics::SerialChain::from_urdf_str(&text, &spec))
            .map_err(value_error)?;
        Ok(Self::made(
            chain,
            (
                text,
                base.map(str::to_string),
                tip.map(str::to_string),
                Some(path),
            ),
        ))
    }

    /// The chain of URDF `text` from `base` to `tip` (what a pickle holds).
    #[staticmethod]
    #[pyo3(signature = (text, base = None, tip = None, file = None))]
    fn _from_urdf_text(
        text: String,
        base: Option<String>,
        tip: Option<String>,
        file: Option<PathBuf>,
    ) -> PyResult<Self> {
        let spec = ChainSpec::new(base.as_deref(), tip.as_deref());
        let chain = zd_kinematics::SerialChain::from_urdf_str(&text, &spec).map_err(value_error)?;
        Ok(Self::made(chain, (text, base, tip, file)))
    }

    /// A pickle: the URDF text and the base and tip, loaded again.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Source)> {
        let load = slf.get_type().getattr("_from_urdf_text")?;
        let s = &slf.borrow().source;
        Ok((load, (s.0.clone(), s.1.clone(), s.2.clone(), s.3.clone())))
    }

    /// The same chain (shared, as trackers share it), with a workspace of its own.
    fn __copy__(&self) -> Self {
        Self {
            chain: Arc::clone(&self.chain),
            data: self.chain.data(),
            q: self.q.clone(),
            source: Arc::clone(&self.source),
        }
    }

    /// As [`SerialChain::__copy__`]: the chain is immutable.
    fn __deepcopy__(&self, _memo: &Bound<'_, PyAny>) -> Self {
        self.__copy__()
    }

    /// The actuated joints' names, base to tip.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.chain
            .joint_names()
            .into_iter()
            .map(str::to_string)
            .collect()
    }

    /// Number of actuated joints n.
    #[getter]
    fn dof(&self) -> usize {
        self.chain.dof()
    }

    /// `(lower, upper)`: two (n,) arrays of the joints' limits (±inf for a
    /// continuous joint).
    #[getter]
    fn limits<'py>(
        &self,
        py: Python<'py>,
    ) -> (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>) {
        let (lo, hi): (Vec<f64>, Vec<f64>) =
            self.chain.joint_limits().iter().map(|l| l.bounds()).unzip();
        (array1(py, &lo), array1(py, &hi))
    }

    /// The base and tip links.
    #[getter]
    fn base_link(&self) -> String {
        self.chain.base_link().to_string()
    }

    /// The tip link.
    #[getter]
    fn tip_link(&self) -> String {
        self.chain.tip_link().to_string()
    }

    /// `(p, R)`: the tip's position, shape (3,), and rotation, shape (3, 3),
    /// in the base frame at joints `q`.
    fn forward_kinematics<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<PoseArrays<'py>> {
        self.at(q, |c, d, q| c.forward_kinematics(d, q))?;
        let p = self.data.tip_position();
        Ok((
            array1(py, p.as_slice()),
            array33(py, self.data.tip_rotation()),
        ))
    }

    /// The (6, n) geometric Jacobian at `q`, in the base frame at the tip:
    /// the three linear rows first, then the three angular ones.
    fn jacobian<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        self.at(q, |c, d, q| c.compute_jacobian(d, q))?;
        let n = self.chain.dof();
        let j =
            Array2::from_shape_vec((6, n), self.data.jacobian().to_vec()).map_err(value_error)?;
        Ok(j.into_pyarray(py))
    }

    /// The (n, n) joint-space mass matrix `M(q)` from the URDF's
    /// inertials (composite-rigid-body algorithm; links off the chain, a
    /// gripper's fingers, ride along with their joints at 0).
    fn mass_matrix<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let n = self.chain.dof();
        let mut out = vec![0.0; n * n];
        self.at(q, |c, d, q| c.mass_matrix(d, q, &mut out))?;
        let m = Array2::from_shape_vec((n, n), out).map_err(value_error)?;
        Ok(m.into_pyarray(py))
    }

    /// The (n,) bias forces `b(q, v) = C(q, v) v + g(q)` (recursive
    /// Newton–Euler) under `gravity` in the base frame (default
    /// `[0, 0, -9.80665]`; `[0, 0, 0]` for none).
    #[pyo3(signature = (q, v, gravity = None))]
    fn bias_forces<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
        gravity: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let n = self.chain.dof();
        let mut rates = vec![0.0; n];
        read_vector(v, "v", &mut rates)?;
        let g = match gravity {
            Some(g) => crate::convert::vector3(g, "gravity")?,
            None => zd_kinematics::serial::STANDARD_GRAVITY,
        };
        let mut out = vec![0.0; n];
        self.at(q, |c, d, q| c.bias_forces(d, q, &rates, &g, &mut out))?;
        Ok(array1(py, &out))
    }

    fn __repr__(&self) -> String {
        format!(
            "zd.SerialChain({:?} -> {:?}, {} joints)",
            self.chain.base_link(),
            self.chain.tip_link(),
            self.chain.dof()
        )
    }
}
