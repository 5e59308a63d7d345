//! Bakes the git commit of the checkout being built into the binary (`PPO_CIM_BUILD_COMMIT`), so that a record names
//! the code that trained its run. Asking git at run time instead would name whatever the checkout holds when the run
//! finishes, which after a `git pull` mid-grid is not the code that ran.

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
    let root = manifest.parent().unwrap_or(&manifest).to_path_buf();
    // What can change the commit or the dirty state: a commit, a checkout, staging, or an edit to a workspace source.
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
