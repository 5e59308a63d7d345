//! `cargo xtask reproduce` end to end on a tiny grid (Pendulum and Hopper, two algorithms, two seeds, a few
//! episodes): every report file appears, a second invocation trains nothing, a killed run resumes to the same
//! result as an uninterrupted one, and two shards together equal the unsharded grid.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

fn xtask() -> Command {
    let mut command = Command::new(env!("CARGO_BIN_EXE_xtask"));
    // Hidden progress bars, as on CI.
    command.env("CI", "true");
    command
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("xtask-reproduce-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch folder");
    dir
}

fn run_ok(command: &mut Command) -> Output {
    let output = command.output().expect("xtask runs");
    assert!(
        output.status.success(),
        "xtask failed\nstdout:\n{}\nstderr:\n{}",
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    );
    output
}

/// The tiny grid's arguments, writing into `results`.
fn tiny_grid(results: &Path) -> Vec<String> {
    [
        "reproduce",
        "--tasks",
        "pendulum,hopper",
        "--algos",
        "ppo-clip,ppo-cim",
        "--seeds",
        "0,1",
        "--episodes",
        "3",
        "--eval-episodes",
        "2",
        "--jobs",
        "2",
        "--results",
    ]
    .iter()
    .map(|s| (*s).to_owned())
    .chain([results.to_string_lossy().into_owned()])
    .collect()
}

/// Every `eval.json` below `root`, keyed by its path relative to `root`, with its content.
fn evals(root: &Path) -> Vec<(PathBuf, String)> {
    let mut found = Vec::new();
    let mut stack = vec![root.to_path_buf()];
    while let Some(dir) = stack.pop() {
        for entry in std::fs::read_dir(&dir).expect("readable folder") {
            let path = entry.expect("entry").path();
            if path.is_dir() {
                if path.file_name().is_some_and(|n| n == "report") {
                    continue;
                }
                stack.push(path);
            } else if path.file_name().is_some_and(|n| n == "eval.json") {
                let text = std::fs::read_to_string(&path).expect("eval.json");
                found.push((
                    path.strip_prefix(root).expect("below root").to_path_buf(),
                    text,
                ));
            }
        }
    }
    found.sort();
    found
}

/// metrics.csv without its last column (wall time), which is the only column allowed to differ between runs.
fn metrics_without_wall_time(path: &Path) -> Vec<String> {
    std::fs::read_to_string(path)
        .expect("metrics.csv")
        .lines()
        .map(|line| {
            line.rsplit_once(',')
                .map_or(line, |(rest, _)| rest)
                .to_owned()
        })
        .collect()
}

#[test]
fn tiny_grid_reports_skips_and_shards() {
    let results = scratch("grid");
    let first = run_ok(xtask().args(tiny_grid(&results)));
    let stdout = String::from_utf8_lossy(&first.stdout);
    // 2 tasks × 2 algorithms × 2 seeds, plus 2 baselines per task (first seed only).
    assert!(
        stdout.contains("12 runs, 0 finished, 12 to run"),
        "{stdout}"
    );
    // Without a terminal the progress goes to stderr as lines; the last one is written as the pool ends.
    let stderr = String::from_utf8_lossy(&first.stderr);
    assert!(
        stderr.contains("progress: runs 12/12 done | this process: 24 episodes,"),
        "{stderr}"
    );

    let report = results.join("paper/report");
    for file in [
        "report.md",
        "table3.md",
        "table3.csv",
        "stats.md",
        "stats.csv",
        "verdicts.md",
    ] {
        assert!(report.join(file).is_file(), "missing report file {file}");
    }
    for task in ["pendulum", "hopper"] {
        for ext in ["png", "svg"] {
            assert!(
                report.join(format!("fig5_{task}.{ext}")).is_file(),
                "missing fig5_{task}.{ext}"
            );
        }
    }
    let table = std::fs::read_to_string(report.join("table3.md")).expect("table3.md");
    assert!(
        table.contains("zero") && table.contains("random"),
        "baseline rows in Table 3:\n{table}"
    );
    let before = evals(&results);
    assert_eq!(before.len(), 12);

    // A second invocation finds everything finished and rewrites no result.
    let second = run_ok(xtask().args(tiny_grid(&results)));
    let stdout = String::from_utf8_lossy(&second.stdout);
    assert!(
        stdout.contains("12 runs, 12 finished, 0 to run"),
        "{stdout}"
    );
    assert_eq!(evals(&results), before, "a finished run was rewritten");

    // Two shards into another folder give the same runs with the same evaluations.
    let sharded = scratch("shards");
    for shard in ["1/2", "2/2"] {
        let mut args = tiny_grid(&sharded);
        args.extend([
            "--shard".to_owned(),
            shard.to_owned(),
            "--no-report".to_owned(),
        ]);
        let output = run_ok(xtask().args(args));
        let stdout = String::from_utf8_lossy(&output.stdout);
        assert!(
            stdout.contains("6 runs, 0 finished, 6 to run"),
            "shard {shard}: {stdout}"
        );
    }
    assert_eq!(
        evals(&sharded),
        before,
        "shards 1/2 + 2/2 differ from the unsharded grid"
    );

    let _ = std::fs::remove_dir_all(&results);
    let _ = std::fs::remove_dir_all(&sharded);
}

#[test]
fn killed_run_resumes_to_the_uninterrupted_result() {
    let args = |results: &Path| -> Vec<String> {
        [
            "reproduce",
            "--tasks",
            "pendulum",
            "--algos",
            "ppo-kl",
            "--seeds",
            "3",
            "--episodes",
            "300",
            "--eval-episodes",
            "2",
            "--set",
            "run.checkpoint_every=5",
            "--no-baselines",
            "--no-report",
            "--results",
        ]
        .iter()
        .map(|s| (*s).to_owned())
        .chain([results.to_string_lossy().into_owned()])
        .collect()
    };
    let straight = scratch("straight");
    run_ok(xtask().args(args(&straight)));

    let killed = scratch("killed");
    let run_dir = killed.join("paper/pendulum/ppo-kl/seed-3");
    let mut child = xtask()
        .args(args(&killed))
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .expect("xtask starts");
    // Kill it once a checkpoint exists and some rows beyond it may have been written.
    let deadline = Instant::now() + Duration::from_secs(120);
    while !run_dir.join("checkpoint.bin").is_file() {
        assert!(
            Instant::now() < deadline,
            "no checkpoint within two minutes"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    std::thread::sleep(Duration::from_millis(150));
    child.kill().expect("kill");
    let _ = child.wait();
    // The straight run takes seconds; 150 ms after the first checkpoint it is far from done.
    assert!(
        !run_dir.join("eval.json").is_file(),
        "the run finished before it was killed"
    );
    assert!(run_dir.join("metrics.csv").is_file());

    let output = run_ok(xtask().args(args(&killed)));
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(stdout.contains("1 runs, 0 finished, 1 to run"), "{stdout}");
    let straight_dir = straight.join("paper/pendulum/ppo-kl/seed-3");
    assert_eq!(
        metrics_without_wall_time(&run_dir.join("metrics.csv")),
        metrics_without_wall_time(&straight_dir.join("metrics.csv")),
        "resumed metrics differ from the uninterrupted run's"
    );
    assert_eq!(
        std::fs::read_to_string(run_dir.join("episodes.csv")).expect("episodes.csv"),
        std::fs::read_to_string(straight_dir.join("episodes.csv")).expect("episodes.csv"),
    );
    assert_eq!(
        std::fs::read_to_string(run_dir.join("eval.json")).expect("eval.json"),
        std::fs::read_to_string(straight_dir.join("eval.json")).expect("eval.json"),
    );
    let _ = std::fs::remove_dir_all(&straight);
    let _ = std::fs::remove_dir_all(&killed);
}

#[test]
fn bad_arguments_name_the_value() {
    let results = scratch("bad");
    for (flag, value, expected) in [
        ("--tasks", "hoper", "hoper"),
        ("--algos", "ppo-foo", "ppo-foo"),
        ("--seeds", "1..1", "1..1"),
        ("--shard", "3/2", "3/2"),
        ("--profile", "papr", "papr"),
        // These three aborted on allocation (rc 134) or started 100,000 threads before they were bounded.
        ("--seeds", "0..100000000000", "at most 10000"),
        ("--jobs", "100000", "--jobs 100000"),
        ("--jobs", "0", "--jobs 0"),
        // An override of a grid dimension filed Hopper runs under the folder names of the requested task.
        ("--set", "task=hopper", "contradicts --task swimmer"),
        ("--set", "policy.hidden=[100000,100000]", "policy.hidden"),
    ] {
        let output = xtask()
            .args(["reproduce", flag, value, "--results"])
            .arg(&results)
            .output()
            .expect("xtask runs");
        assert!(!output.status.success(), "{flag} {value} was accepted");
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert!(stderr.contains(expected), "{flag} {value}: {stderr}");
    }
    let _ = std::fs::remove_dir_all(&results);
}

/// A finished run is never reused under another configuration: the same grid with another `--set` is an error naming
/// the first differing key and both values (before, it printed "1 finished, 0 to run" and reported the old run), and
/// `--variant NAME` trains the changed grid into `<profile>+<NAME>/` instead, recorded in the run.
#[test]
fn finished_runs_are_not_reused_under_another_config() {
    let results = scratch("variant");
    let grid = |extra: &[&str]| -> Vec<String> {
        [
            "reproduce",
            "--tasks",
            "pendulum",
            "--algos",
            "ppo-clip",
            "--seeds",
            "0",
            "--episodes",
            "2",
            "--eval-episodes",
            "1",
            "--no-baselines",
            "--results",
        ]
        .iter()
        .map(|s| (*s).to_owned())
        .chain([results.to_string_lossy().into_owned()])
        .chain(extra.iter().map(|s| (*s).to_owned()))
        .collect()
    };
    run_ok(xtask().args(grid(&["--no-report"])));
    let base_eval = results.join("paper/pendulum/ppo-clip/seed-0/eval.json");
    let before = std::fs::read_to_string(&base_eval).expect("eval.json");

    let output = xtask()
        .args(grid(&["--no-report", "--set", "advantage.normalize=true"]))
        .output()
        .expect("xtask runs");
    assert!(
        !output.status.success(),
        "a changed config reused a finished run"
    );
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        stderr.contains("`advantage.normalize`: stored false, requested true")
            && stderr.contains("paper/pendulum/ppo-clip/seed-0"),
        "{stderr}"
    );
    assert_eq!(
        std::fs::read_to_string(&base_eval).expect("eval.json"),
        before
    );

    let output = run_ok(xtask().args(grid(&[
        "--variant",
        "adv-norm",
        "--set",
        "advantage.normalize=true",
    ])));
    let stdout = String::from_utf8_lossy(&output.stdout);
    assert!(stdout.contains("1 runs, 0 finished, 1 to run"), "{stdout}");
    let variant = results.join("paper+adv-norm");
    let run = variant.join("pendulum/ppo-clip/seed-0");
    let config = std::fs::read_to_string(run.join("config.toml")).expect("config.toml");
    assert!(
        config.contains("variant = \"adv-norm\"") && config.contains("normalize = true"),
        "{config}"
    );
    let info = std::fs::read_to_string(run.join("run.json")).expect("run.json");
    assert!(info.contains("\"variant\": \"adv-norm\""), "{info}");
    let table = std::fs::read_to_string(variant.join("report/table3.md")).expect("variant report");
    assert!(table.contains("paper+adv-norm"), "{table}");
    // The base run is untouched, and a bad variant name is refused.
    assert_eq!(
        std::fs::read_to_string(&base_eval).expect("eval.json"),
        before
    );
    let output = xtask()
        .args(grid(&["--variant", "../escape"]))
        .output()
        .expect("xtask runs");
    assert!(!output.status.success());
    assert!(String::from_utf8_lossy(&output.stderr).contains("--variant `../escape`"));
    let _ = std::fs::remove_dir_all(&results);
}
