//! Cross-crate and end-to-end tests of the workspace; the tests live in `tests/tests/`.
//!
//! The library part only holds helpers shared by those tests.

pub mod module_graph;

use std::path::{Path, PathBuf};

/// The workspace root (the folder holding the root `Cargo.toml`).
pub fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .map(Path::to_path_buf)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")))
}

/// The workspace crates among `package`'s normal dependencies (by name or by path), from `cargo metadata`: what a
/// crate meant to stand below the others must not have. Panics (a test helper) when cargo metadata fails.
pub fn workspace_dependencies(package: &str) -> Vec<String> {
    let output = std::process::Command::new(env!("CARGO"))
        .args([
            "metadata",
            "--format-version",
            "1",
            "--no-deps",
            "--offline",
        ])
        .current_dir(workspace_root())
        .output()
        .expect("cargo metadata runs");
    assert!(
        output.status.success(),
        "cargo metadata failed: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    let metadata: serde_json::Value =
        serde_json::from_slice(&output.stdout).expect("cargo metadata prints JSON");
    let packages = metadata["packages"].as_array().expect("packages array");
    let workspace_names: Vec<&str> = packages.iter().filter_map(|p| p["name"].as_str()).collect();
    let crate_ = packages
        .iter()
        .find(|p| p["name"] == package)
        .unwrap_or_else(|| panic!("{package} is a workspace member"));
    crate_["dependencies"]
        .as_array()
        .expect("dependencies")
        .iter()
        // kind is null for normal dependencies, "dev" or "build" otherwise.
        .filter(|dep| dep["kind"].is_null())
        .filter_map(|dep| {
            let name = dep["name"].as_str().unwrap_or_default();
            (workspace_names.contains(&name) || !dep["path"].is_null()).then(|| name.to_owned())
        })
        .collect()
}

// The README's `divergence` example is compiled and run as a doctest of this crate, so the README cannot drift from
// the library's API.
#[cfg(doctest)]
#[doc = include_str!("../../README.md")]
struct ReadmeDoctests;
