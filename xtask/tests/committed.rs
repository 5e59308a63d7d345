//! Runs checked against committed records ("N of M runs identical to the committed records"), and `report` writing
//! beside the results it reads.
//!
//! A tiny Pendulum grid is trained twice, the second time against the first's results as the committed tree: every
//! run is identical. A value flipped in one of the first grid's records is then named as that run's difference,
//! and the command still succeeds: a difference is a finding about the machine, not an error.

mod common;

use std::path::{Path, PathBuf};

use common::{run_ok, xtask};

fn scratch(name: &str) -> PathBuf {
    common::scratch("committed", name)
}

/// Two seeds of PPO-Clip on Pendulum, 3 episodes each, and both baselines: 4 runs.
fn grid(results: &Path, committed: &Path) -> Vec<String> {
    [
        "reproduce",
        "--tasks",
        "pendulum",
        "--algos",
        "ppo-clip",
        "--seeds",
        "0,1",
        "--episodes",
        "3",
        "--eval-episodes",
        "2",
        "--jobs",
        "2",
    ]
    .iter()
    .map(|s| (*s).to_owned())
    .chain([
        "--results".to_owned(),
        results.to_string_lossy().into_owned(),
        "--committed".to_owned(),
        committed.to_string_lossy().into_owned(),
    ])
    .collect()
}

#[test]
fn a_second_grid_is_checked_against_the_first_and_a_difference_is_named_not_fatal() {
    let dir = scratch("twice");
    let (first, second, none) = (dir.join("first"), dir.join("second"), dir.join("none"));
    let out = run_ok(xtask().args(grid(&first, &none)));
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("no committed records tree at"), "{stdout}");

    let out = run_ok(xtask().args(grid(&second, &first)));
    let stdout = String::from_utf8_lossy(&out.stdout);
    let summary = format!(
        "reproduce: 4 of 4 runs identical to the committed records ({})",
        first.display()
    );
    assert!(stdout.contains(&summary), "{stdout}");
    // The first line says what the committed records of this grid cost and where.
    let line = stdout.lines().next().unwrap_or_default();
    assert!(
        line.contains("hold 4 of these 4 runs") && line.contains("of training CPU on `"),
        "{line}"
    );
    let report = std::fs::read_to_string(second.join("paper/report/report.md")).expect("report.md");
    assert!(
        report.contains("## Your runs against the committed records")
            && report.contains("4 of 4 runs identical to the committed records"),
        "{report}"
    );

    // A third seed has no record of its own, but its cell's two committed seeds weigh its ETA, and the first line
    // says so rather than claiming the built-in priors.
    let mut args = grid(&dir.join("third"), &first);
    let seeds = args
        .iter()
        .position(|a| a == "0,1")
        .expect("the seeds argument");
    args[seeds] = "2".into();
    args.extend(["--no-baselines".to_owned(), "--no-report".to_owned()]);
    let out = run_ok(xtask().args(args));
    let stdout = String::from_utf8_lossy(&out.stdout);
    let line = stdout
        .lines()
        .find(|l| l.contains("no committed record of these runs"))
        .unwrap_or_default();
    assert!(
        line.contains("weighs 1 of the 1 runs to train by the mean committed cost of other seeds of their cells"),
        "{line}"
    );

    // Flip the first test episode's return of seed 1 in the first grid's record.
    let record = first.join("paper/pendulum/ppo-clip/seed-1/record.json");
    let mut json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&record).expect("record")).expect("json");
    let returns = &mut json["eval"]["returns"][0];
    let flipped = returns.as_f64().expect("a return") + 1.0;
    *returns = serde_json::json!(flipped);
    std::fs::write(&record, json.to_string()).expect("write the flipped record");

    let out = run_ok(xtask().args(grid(&second, &first)));
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("reproduce: 3 of 4 runs identical to the committed records"),
        "{stdout}"
    );
    assert!(
        stdout.contains(
            "reproduce:   paper/pendulum/ppo-clip/seed-1 differs from its committed record: evaluation"
        ) && stdout.contains("episode 0 returned"),
        "{stdout}"
    );
    let report = std::fs::read_to_string(second.join("paper/report/report.md")).expect("report.md");
    assert!(
        report.contains("- `paper/pendulum/ppo-clip/seed-1`: evaluation"),
        "{report}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// `report --results DIR` without `--out` writes under DIR, whatever the current directory; several roots without
/// `--out` are refused with a message that says to pass it.
#[test]
fn report_writes_beside_its_results_never_under_the_current_directory() {
    let dir = scratch("report-out");
    let (results, cwd) = (dir.join("results-elsewhere"), dir.join("cwd"));
    std::fs::create_dir_all(&cwd).expect("cwd");
    let mut args = grid(&results, &dir.join("none"));
    args.push("--no-report".into());
    run_ok(xtask().args(args));
    run_ok(
        xtask()
            .current_dir(&cwd)
            .args([
                "report",
                "--formats",
                "png",
                "--resamples",
                "100",
                "--results",
            ])
            .arg(&results),
    );
    assert!(results.join("paper/report/report.md").is_file());
    assert_eq!(
        std::fs::read_dir(&cwd).expect("cwd").count(),
        0,
        "report wrote under the current directory"
    );
    // A profile's own folder as the root: its report goes to DIR/report.
    run_ok(
        xtask()
            .current_dir(&cwd)
            .args([
                "report",
                "--formats",
                "png",
                "--resamples",
                "100",
                "--results",
            ])
            .arg(results.join("paper")),
    );
    assert!(results.join("paper/report/report.md").is_file());
    let out = xtask()
        .current_dir(&cwd)
        .args(["report", "--results"])
        .arg(&results)
        .arg("--results")
        .arg(&results)
        .output()
        .expect("xtask runs");
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("pass --out DIR"), "{stderr}");
    assert_eq!(std::fs::read_dir(&cwd).expect("cwd").count(), 0);
    let _ = std::fs::remove_dir_all(&dir);
}
