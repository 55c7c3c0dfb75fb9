//! Bundles the replay viewer (viewer/src/main.js with three.js and
//! urdf-loader from npm, versions pinned by viewer/package-lock.json) into
//! one script with esbuild, in OUT_DIR; keeps the libraries' licences and
//! the script's hash for the page's Content-Security-Policy. Without npm
//! (or when it fails) the crate builds without the viewer and
//! `zd_replay::page` says so.

use std::path::{Path, PathBuf};
use std::process::Command;

fn main() {
    for f in [
        "viewer/src/main.js",
        "viewer/package.json",
        "viewer/package-lock.json",
    ] {
        println!("cargo:rerun-if-changed={f}");
    }
    println!("cargo:rerun-if-env-changed=ZD_REPLAY_NO_VIEWER");
    println!("cargo::rustc-check-cfg=cfg(zd_viewer)");
    let out = PathBuf::from(std::env::var("OUT_DIR").expect("OUT_DIR"));
    let result = if std::env::var_os("ZD_REPLAY_NO_VIEWER").is_some() {
        Err("ZD_REPLAY_NO_VIEWER is set".to_string())
    } else {
        bundle(&out)
    };
    match result {
        Ok(()) => println!("cargo:rustc-cfg=zd_viewer"),
        Err(why) => {
            println!("cargo:warning=zd-replay: the replay viewer was not built ({why}); `zd track --html` will say so");
            for f in ["viewer.js", "licenses.txt", "viewer.sha256"] {
                std::fs::write(out.join(f), "").expect("write OUT_DIR");
            }
            std::fs::write(out.join("why.txt"), why).expect("write OUT_DIR");
        }
    }
}

fn bundle(out: &Path) -> Result<(), String> {
    let work = out.join("viewer");
    std::fs::create_dir_all(work.join("src")).map_err(|e| e.to_string())?;
    for f in ["package.json", "package-lock.json", "src/main.js"] {
        std::fs::copy(Path::new("viewer").join(f), work.join(f))
            .map_err(|e| format!("{f}: {e}"))?;
    }
    if !work.join("node_modules/three/package.json").exists() {
        run(
            Command::new("npm")
                .args([
                    "ci",
                    "--no-audit",
                    "--no-fund",
                    "--ignore-scripts",
                    "--loglevel=error",
                ])
                .current_dir(&work),
            "npm ci",
        )?;
    }
    let bundle = out.join("viewer.js");
    run(
        Command::new(work.join("node_modules/.bin/esbuild"))
            .args([
                "src/main.js",
                "--bundle",
                "--minify",
                "--format=iife",
                "--target=es2020",
                "--legal-comments=eof",
                "--log-level=warning",
            ])
            .arg(format!("--outfile={}", bundle.display()))
            .current_dir(&work),
        "esbuild",
    )?;
    let script = std::fs::read_to_string(&bundle).map_err(|e| e.to_string())?;
    if script.to_ascii_lowercase().contains("</script") {
        return Err("the bundle holds \"</script\"".into());
    }
    use base64::Engine as _;
    use sha2::Digest as _;
    let hash =
        base64::engine::general_purpose::STANDARD.encode(sha2::Sha256::digest(script.as_bytes()));
    std::fs::write(out.join("viewer.sha256"), hash).map_err(|e| e.to_string())?;
    std::fs::write(out.join("licenses.txt"), licenses(&work)?).map_err(|e| e.to_string())?;
    std::fs::write(out.join("why.txt"), "").map_err(|e| e.to_string())
}

/// The bundled libraries' names, versions and licences (three.js's text;
/// urdf-loader's package ships none, so its licence by name).
fn licenses(work: &Path) -> Result<String, String> {
    let read = |p: &str| {
        std::fs::read_to_string(work.join("node_modules").join(p)).map_err(|e| format!("{p}: {e}"))
    };
    let version = |pkg: &str| -> Result<String, String> {
        let text = read(&format!("{pkg}/package.json"))?;
        let at = text.find("\"version\"").ok_or("no version")?;
        Ok(text[at..].split('"').nth(3).unwrap_or("?").to_string())
    };
    Ok(format!(
        "three.js {}, MIT License:\n{}\n\nurdf-loader {}, by Garrett Johnson, Apache License 2.0 \
         (https://www.apache.org/licenses/LICENSE-2.0)\n",
        version("three")?,
        read("three/LICENSE")?.trim(),
        version("urdf-loader")?,
    ))
}

fn run(cmd: &mut Command, what: &str) -> Result<(), String> {
    let out = cmd.output().map_err(|e| format!("{what}: {e}"))?;
    if !out.status.success() {
        let err = String::from_utf8_lossy(&out.stderr);
        return Err(format!(
            "{what} failed: {}",
            err.lines().last().unwrap_or("")
        ));
    }
    Ok(())
}
