//! Helpers shared by the xtask end-to-end tests (each test file is its own crate and uses what it needs).

#![allow(dead_code)]

use std::path::PathBuf;
use std::process::{Command, Output};

/// The built xtask binary, with progress bars hidden as on CI.
pub fn xtask() -> Command {
    let mut command = Command::new(env!("CARGO_BIN_EXE_xtask"));
    command.env("CI", "true");
    command
}

/// A fresh, empty scratch folder `xtask-<suite>-<pid>-<name>` under the system temp dir.
pub fn scratch(suite: &str, name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("xtask-{suite}-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch folder");
    dir
}

/// Runs `command`, which must succeed; on failure the message holds both of its streams.
pub fn run_ok(command: &mut Command) -> Output {
    let output = command.output().expect("xtask runs");
    assert!(
        output.status.success(),
        "xtask failed\nstdout:\n{}\nstderr:\n{}",
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    );
    output
}
