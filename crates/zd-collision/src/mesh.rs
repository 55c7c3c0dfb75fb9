//! Mesh files read as point clouds (STL by stl_io, OBJ by tobj) and made
//! convex hulls (parry3d).

use std::path::Path;

use parry3d_f64::math::Vector as PVec;
use parry3d_f64::shape::SharedShape;

/// The largest mesh file read (bytes): a collision mesh is a few MB at most.
pub const MESH_CAP: u64 = 256 << 20;

/// The convex hull of the mesh at `path`, its vertices scaled by `scale`.
///
/// # Errors
/// Why it cannot be used, in words: unreadable, too large, an unsupported
/// format, no vertices, or a hull that cannot be built (all points on a
/// plane).
pub(crate) fn convex_hull(path: &Path, scale: [f64; 3]) -> Result<SharedShape, String> {
    let size = std::fs::metadata(path).map_err(|e| e.to_string())?.len();
    if size > MESH_CAP {
        return Err(format!(
            "{size} bytes, more than a mesh may be ({MESH_CAP})"
        ));
    }
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    let points = match ext.as_deref() {
        Some("stl") => stl_points(path)?,
        Some("obj") => obj_points(path)?,
        other => {
            return Err(format!(
                "unsupported mesh format {:?} (STL and OBJ are read)",
                other.unwrap_or("")
            ))
        }
    };
    let points: Vec<PVec> = points
        .iter()
        .map(|p| PVec::new(p[0] * scale[0], p[1] * scale[1], p[2] * scale[2]))
        .collect();
    if points.len() < 4 || points.iter().any(|p| !p.is_finite()) {
        return Err(format!(
            "{} vertices, some not finite or fewer than the 4 a solid needs",
            points.len()
        ));
    }
    let extent = crate::geometry::MAX_EXTENT;
    if let Some(p) = points.iter().find(|p| p.abs().max_element() > extent) {
        return Err(format!(
            "a vertex at {:?} (scaled) is beyond {extent} m",
            [p.x, p.y, p.z]
        ));
    }
    let hull = std::panic::catch_unwind(|| SharedShape::convex_hull(&points));
    match hull {
        Ok(Some(h)) => Ok(h),
        _ => Err("its vertices have no convex hull (all on a plane or a line)".into()),
    }
}

fn stl_points(path: &Path) -> Result<Vec<[f64; 3]>, String> {
    let mut file = std::fs::File::open(path).map_err(|e| e.to_string())?;
    let mesh = stl_io::read_stl(&mut file).map_err(|e| format!("not a readable STL: {e}"))?;
    Ok(mesh
        .vertices
        .iter()
        .map(|v| [f64::from(v[0]), f64::from(v[1]), f64::from(v[2])])
        .collect())
}

fn obj_points(path: &Path) -> Result<Vec<[f64; 3]>, String> {
    let options = tobj::LoadOptions::default();
    let (models, _materials) =
        tobj::load_obj(path, &options).map_err(|e| format!("not a readable OBJ: {e}"))?;
    Ok(models
        .iter()
        .flat_map(|m| m.mesh.positions.chunks_exact(3))
        .map(|p| [f64::from(p[0]), f64::from(p[1]), f64::from(p[2])])
        .collect())
}
