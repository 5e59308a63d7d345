//! `stats` stands alone like `divergence` (no workspace crate among its normal dependencies), and `report` reads
//! runs without linking the simulator: MuJoCo must not be in its normal dependency tree, whatever features the rest
//! of the workspace turns on.

use std::process::Command;

use workspace_tests::workspace_root;

fn cargo(args: &[&str]) -> String {
    let output = Command::new(env!("CARGO"))
        .args(args)
        .current_dir(workspace_root())
        .output()
        .expect("cargo runs");
    assert!(
        output.status.success(),
        "cargo {args:?} failed: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    String::from_utf8(output.stdout).expect("cargo prints UTF-8")
}

#[test]
fn report_links_no_mujoco() {
    let tree = cargo(&["tree", "-p", "report", "-e", "normal", "--offline"]);
    assert!(
        tree.contains("report v"),
        "unexpected cargo tree output: {tree}"
    );
    let mujoco: Vec<&str> = tree
        .lines()
        .filter(|l| l.to_lowercase().contains("mujoco"))
        .collect();
    assert!(mujoco.is_empty(), "report pulls in {mujoco:?}");
}

#[test]
fn stats_depends_on_no_workspace_crate() {
    let tree = cargo(&[
        "tree",
        "-p",
        "stats",
        "-e",
        "normal",
        "--offline",
        "--prefix",
        "none",
    ]);
    let root = workspace_root();
    let local: Vec<&str> = tree
        .lines()
        .skip(1)
        .filter(|l| l.contains(&*root.to_string_lossy()))
        .collect();
    assert!(
        local.is_empty(),
        "stats depends on workspace crates {local:?}"
    );
}
