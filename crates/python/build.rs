//! Bakes the git commit of the checkout being built into the extension (`PPO_CIM_BUILD_COMMIT`), as xtask's
//! build script does, so that a record written by `ppo_cim.train` names the code that trained its run, and equals
//! the record `cargo xtask train` writes from the same checkout.

use std::path::{Path, PathBuf};
use std::process::Command;

fn git(root: &Path, args: &[&str]) -> Option<String> {
    let out = Command::new("git")
        .args(args)
        .current_dir(root)
        .output()
        .ok()?;
    out.status
        .success()
        .then(|| String::from_utf8_lossy(&out.stdout).trim().to_owned())
}

fn main() {
    let manifest = PathBuf::from(std::env::var_os("CARGO_MANIFEST_DIR").expect("set by cargo"));
    // crates/python → the workspace root.
    let root = manifest
        .parent()
        .and_then(Path::parent)
        .unwrap_or(&manifest)
        .to_path_buf();
    for watched in ["crates", "xtask/src", "Cargo.toml", "Cargo.lock"] {
        println!("cargo:rerun-if-changed={}", root.join(watched).display());
    }
    for git_path in ["HEAD", "index", "refs/heads", "packed-refs"] {
        if let Some(p) = git(&root, &["rev-parse", "--git-path", git_path]) {
            let p = PathBuf::from(p);
            let p = if p.is_absolute() { p } else { root.join(p) };
            println!("cargo:rerun-if-changed={}", p.display());
        }
    }
    let version = match git(&root, &["rev-parse", "HEAD"]) {
        Some(commit) if !commit.is_empty() => {
            let dirty = git(&root, &["status", "--porcelain", "--untracked-files=no"])
                .is_some_and(|s| !s.is_empty());
            if dirty {
                format!("{commit}-dirty")
            } else {
                commit
            }
        }
        _ => "unknown".to_owned(),
    };
    println!("cargo:rustc-env=PPO_CIM_BUILD_COMMIT={version}");
}
