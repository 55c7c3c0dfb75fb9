//! The `[[robots]]` axis of a sweep file: per entry a URDF (relative to the
//! sweep file, `$NAME` and `${NAME}` taken from the environment), its base
//! and tip, and any other scenario key the robot needs (`theta0`,
//! `"path.radius"`).

use std::path::Path;

use anyhow::{anyhow, bail, Result};

use super::{flatten, Axis};

/// The robots axis: one value per entry, shown as its `name` (default: the
/// URDF file's stem and the tip); or, for `robots = "folder/"`, every chain
/// of the folder's URDF files.
pub(super) fn axis(value: toml::Value, dir: &Path) -> Result<Axis> {
    let entries = match value {
        toml::Value::String(folder) => folder_entries(&folder, dir)?,
        toml::Value::Array(entries) => entries,
        other => bail!("must be a list of [[robots]] tables or a folder, got {other}"),
    };
    if entries.is_empty() {
        bail!("has no entries");
    }
    let values = entries
        .into_iter()
        .enumerate()
        .map(|(k, e)| entry(e, dir).map_err(|err| anyhow!("entry {}: {err}", k + 1)))
        .collect::<Result<Vec<_>>>()?;
    // A row names its robot: two entries of one name could not be told apart.
    for (k, (name, _)) in values.iter().enumerate() {
        if let Some(first) = values[..k].iter().position(|(n, _)| n == name) {
            bail!(
                "entries {} and {} are both named {name}; give one a name",
                first + 1,
                k + 1
            );
        }
    }
    Ok(Axis {
        column: "robot".into(),
        values,
    })
}

/// One entry: its name and the overrides it sets.
fn entry(value: toml::Value, dir: &Path) -> Result<(toml::Value, toml::Table)> {
    let toml::Value::Table(mut table) = value else {
        bail!("must be a table with urdf, base and tip, got {value}");
    };
    let urdf = match table.remove("urdf") {
        Some(toml::Value::String(s)) => s,
        Some(v) => bail!("urdf: must be a path, got {v}"),
        None => bail!("has no urdf"),
    };
    let urdf = dir.join(expand(&urdf)?);
    if !urdf.is_file() {
        bail!("urdf: no file {}", crate::scenario::shown(&urdf));
    }
    let name = match table.remove("name") {
        Some(toml::Value::String(s)) if s.trim().is_empty() => bail!("name: is empty"),
        Some(toml::Value::String(s)) => s,
        Some(v) => bail!("name: must be a string, got {v}"),
        None => default_name(&urdf, &table),
    };
    let mut overrides = toml::Table::new();
    flatten("", table, &mut overrides);
    let urdf = urdf
        .to_str()
        .ok_or_else(|| anyhow!("urdf: the path is not UTF-8"))?;
    overrides.insert("urdf".into(), toml::Value::String(urdf.to_string()));
    Ok((toml::Value::String(name), overrides))
}

/// `robots = "folder/"`: every chain of every `.urdf` file below the
/// folder (in the order of their paths), from the URDF's root to each leaf
/// that is reached through a movable joint, as `[[robots]]` entries named
/// `relative/path:tip`. A file that is not a URDF tree zd loads is an
/// error naming it; a file whose links have no movable joint holds no chain.
fn folder_entries(folder: &str, dir: &Path) -> Result<Vec<toml::Value>> {
    let root = dir.join(expand(folder)?);
    if !root.is_dir() {
        bail!("no folder {}", crate::scenario::shown(&root));
    }
    let mut files = Vec::new();
    urdf_files(&root, &mut files)?;
    let mut entries = Vec::new();
    for file in files {
        let rel = file.strip_prefix(&root).unwrap_or(&file).with_extension("");
        for tip in chain_tips(&file)? {
            let mut entry = toml::Table::new();
            let path = file
                .to_str()
                .ok_or_else(|| anyhow!("{}: the path is not UTF-8", file.display()))?;
            // `$` of the path's own, as `$$`, so that expansion keeps it.
            entry.insert("urdf".into(), toml::Value::String(path.replace('$', "$$")));
            entry.insert("tip".into(), toml::Value::String(tip.clone()));
            entry.insert(
                "name".into(),
                toml::Value::String(format!("{}:{tip}", rel.display())),
            );
            entries.push(toml::Value::Table(entry));
        }
    }
    if entries.is_empty() {
        bail!("no chain in {}", crate::scenario::shown(&root));
    }
    Ok(entries)
}

/// The `.urdf` files below `dir` (hidden folders left out), sorted.
fn urdf_files(dir: &Path, into: &mut Vec<std::path::PathBuf>) -> Result<()> {
    let mut here: Vec<_> = std::fs::read_dir(dir)
        .map_err(|e| anyhow!("{}: {e}", crate::scenario::shown(dir)))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .collect();
    here.sort();
    for path in here {
        let hidden = path
            .file_name()
            .and_then(|n| n.to_str())
            .is_some_and(|n| n.starts_with('.'));
        if path.is_dir() && !hidden {
            urdf_files(&path, into)?;
        } else if path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("urdf"))
        {
            into.push(path);
        }
    }
    Ok(())
}

/// The tips of a URDF's chains with a movable joint: its one leaf, or each
/// of its leaves when the tree branches.
fn chain_tips(file: &Path) -> Result<Vec<String>> {
    use zd_kinematics::{ChainSpec, KinematicsError, SerialChain};
    let shown = crate::scenario::shown(file);
    let tips = match SerialChain::from_urdf_file(file, &ChainSpec::default()) {
        Ok(chain) => vec![chain.tip_link().to_string()],
        Err(KinematicsError::AmbiguousTip { candidates, .. }) => candidates,
        Err(e) => bail!("{shown}: {e}"),
    };
    let mut kept = Vec::new();
    for tip in tips {
        let chain = SerialChain::from_urdf_file(file, &ChainSpec::new(None, Some(&tip)))
            .map_err(|e| anyhow!("{shown}: {e}"))?;
        if chain.dof() > 0 {
            kept.push(tip);
        }
    }
    Ok(kept)
}

/// The URDF's stem, and `:tip` when the entry names one.
fn default_name(urdf: &Path, table: &toml::Table) -> String {
    let stem = urdf
        .file_stem()
        .map_or_else(String::new, |s| s.to_string_lossy().into_owned());
    match table.get("tip").and_then(toml::Value::as_str) {
        Some(tip) => format!("{stem}:{tip}"),
        None => stem,
    }
}

/// `text` with each `$NAME` and `${NAME}` replaced by the environment's
/// value; an unset name is an error naming it.
fn expand(text: &str) -> Result<String> {
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    while let Some(at) = rest.find('$') {
        out.push_str(&rest[..at]);
        let after = &rest[at + 1..];
        // `$$` is a `$` of the path's own.
        if let Some(tail) = after.strip_prefix('$') {
            out.push('$');
            rest = tail;
            continue;
        }
        let (name, tail) = match after.strip_prefix('{') {
            Some(inner) => {
                let end = inner
                    .find('}')
                    .ok_or_else(|| anyhow!("{text:?}: an unclosed ${{"))?;
                (&inner[..end], &inner[end + 1..])
            }
            None => {
                let end = after
                    .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
                    .unwrap_or(after.len());
                (&after[..end], &after[end..])
            }
        };
        if name.is_empty() {
            bail!("{text:?}: a $ without a variable's name");
        }
        let value = std::env::var(name)
            .map_err(|_| anyhow!("{text:?}: the environment variable {name} is not set"))?;
        out.push_str(&value);
        rest = tail;
    }
    out.push_str(rest);
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn variables_are_expanded_and_an_unset_one_is_named() {
        // PATH is set wherever tests run.
        let path = std::env::var("PATH").unwrap();
        assert_eq!(expand("a/${PATH}/b").unwrap(), format!("a/{path}/b"));
        assert_eq!(expand("$PATH/x").unwrap(), format!("{path}/x"));
        assert_eq!(expand("plain/path.urdf").unwrap(), "plain/path.urdf");
        let err = expand("${ZD_SURELY_UNSET_VARIABLE}/a.urdf")
            .unwrap_err()
            .to_string();
        assert!(err.contains("ZD_SURELY_UNSET_VARIABLE is not set"), "{err}");
        assert!(expand("${PATH")
            .unwrap_err()
            .to_string()
            .contains("unclosed"));
        assert!(expand("a$/b")
            .unwrap_err()
            .to_string()
            .contains("without a variable"));
    }
}
