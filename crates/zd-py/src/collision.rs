//! A serial tracker's collision constraints from Python (docs/collision.md):
//! the `collision=` dict and the `obstacles=` list in the scenario file's
//! written form (`[collision]`, `[[obstacles]]`), read by the same serde
//! types, so that a key means the same in both.

use pyo3::prelude::*;
use pyo3::types::PyDict;
use zd_collision::{CollisionConfig, CollisionModel, MeshFiles, NearPair, ObstacleSpec};

use crate::chain::SerialChain;
use crate::convert::{array1, read, value_error};

/// The obstacle of `spec` checked as the tracker would take it (what
/// `zd.Obstacle` calls on creation).
#[pyfunction]
pub fn _check_obstacle(spec: &Bound<'_, PyAny>) -> PyResult<()> {
    let spec: ObstacleSpec = read(spec, "obstacle")?;
    let obstacle = spec.obstacle(0).map_err(value_error)?;
    obstacle.check(0).map_err(value_error)?;
    if !matches!(obstacle.geometry, zd_collision::Geometry::Mesh { .. }) {
        // A mesh is read when the tracker is built (its file then found).
        let owner = format!("obstacle {:?}", obstacle.name);
        obstacle
            .geometry
            .shape(&owner, &MeshFiles::default())
            .map_err(value_error)?;
    }
    Ok(())
}

/// `obj` as a `T`, else a `TypeError` naming `name` and what it holds.
fn expect<'a, 'py, T: pyo3::type_object::PyTypeInfo>(
    obj: &'a Bound<'py, PyAny>,
    name: &str,
    holds: &str,
) -> PyResult<&'a Bound<'py, PyAny>> {
    if obj.is_instance_of::<T>() {
        Ok(obj)
    } else {
        Err(pyo3::exceptions::PyTypeError::new_err(format!(
            "{name}: expected {holds}, got {}",
            obj.get_type().name()?
        )))
    }
}

/// The collision model of `chain` with the `collision` settings and the
/// `obstacles` (None when neither is given; either alone turns it on).
pub fn model(
    chain: &SerialChain,
    collision: Option<&Bound<'_, PyAny>>,
    obstacles: Option<&Bound<'_, PyAny>>,
) -> PyResult<Option<CollisionModel>> {
    let (collision, obstacles) = (
        collision.filter(|c| !c.is_none()),
        obstacles.filter(|o| !o.is_none()),
    );
    if collision.is_none() && obstacles.is_none() {
        return Ok(None);
    }
    let config: CollisionConfig = match collision {
        Some(c) => read(expect::<PyDict>(c, "collision", "a dict")?, "collision")?,
        None => CollisionConfig::default(),
    };
    let specs: Vec<ObstacleSpec> = match obstacles {
        Some(o)
            if o.cast::<pyo3::types::PyList>().is_ok()
                || o.cast::<pyo3::types::PyTuple>().is_ok() =>
        {
            read(o, "obstacles")?
        }
        Some(o) => {
            return Err(pyo3::exceptions::PyTypeError::new_err(format!(
                "obstacles: expected a list of zd.Obstacle or dicts, got {}",
                o.get_type().name()?
            )))
        }
        None => Vec::new(),
    };
    let obstacles = specs
        .iter()
        .enumerate()
        .map(|(i, s)| s.obstacle(i))
        .collect::<Result<Vec<_>, _>>()
        .map_err(value_error)?;
    let (text, file) = chain.urdf();
    let files = MeshFiles::new(file, &config.package_path);
    CollisionModel::from_urdf_str(&chain.chain, text, &files, &config, &obstacles)
        .map(Some)
        .map_err(value_error)
}

/// A near pair as a dict: `pair` (the two names), `distance` (m),
/// `point_a`, `point_b` (base frame), `normal` (from a toward b) and
/// `drift` (m/s, the obstacles' own motion along the normal).
pub fn near_pair<'py>(
    py: Python<'py>,
    model: &CollisionModel,
    near: &NearPair,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("pair", model.pair_names(near.pair))?;
    d.set_item("distance", near.distance)?;
    d.set_item("point_a", array1(py, &near.point_a))?;
    d.set_item("point_b", array1(py, &near.point_b))?;
    d.set_item("normal", array1(py, &near.normal))?;
    d.set_item("drift", near.drift)?;
    Ok(d)
}
