//! Grids that outlive a session: `cargo xtask record` turns finished run folders into a records tree, and
//! `cargo xtask reproduce --records TREE` counts those runs as finished on a fresh results root, refuses a record
//! made with another configuration, and names both paths when a record and a raw folder of the same run disagree.

mod common;
use common::xtask;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn scratch(name: &str) -> PathBuf {
    common::scratch("records", name)
}

fn output_text(output: &Output) -> String {
    format!(
        "stdout:\n{}\nstderr:\n{}",
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    )
}

fn run_ok(command: &mut Command) -> String {
    let output = command.output().expect("xtask runs");
    assert!(
        output.status.success(),
        "xtask failed\n{}",
        output_text(&output)
    );
    output_text(&output)
}

fn run_err(command: &mut Command) -> String {
    let output = command.output().expect("xtask runs");
    assert!(
        !output.status.success(),
        "xtask succeeded\n{}",
        output_text(&output)
    );
    String::from_utf8_lossy(&output.stderr).into_owned()
}

/// `git rev-parse HEAD` of this checkout, or none outside git (then the binary records `unknown`).
fn git_head() -> Option<String> {
    let out = Command::new("git")
        .args(["rev-parse", "HEAD"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .ok()?;
    out.status
        .success()
        .then(|| String::from_utf8_lossy(&out.stdout).trim().to_owned())
}

/// One Pendulum PPO-Clip run of 3 episodes plus the two baselines, into `results`, reading `records`.
fn grid(results: &Path, records: Option<&Path>, episodes: &str) -> Vec<String> {
    let mut args: Vec<String> = [
        "reproduce",
        "--tasks",
        "pendulum",
        "--algos",
        "ppo-clip",
        "--seeds",
        "0",
        "--episodes",
        episodes,
        "--eval-episodes",
        "2",
        "--jobs",
        "1",
        "--results",
    ]
    .iter()
    .map(|s| (*s).to_owned())
    .collect();
    args.push(results.to_string_lossy().into_owned());
    if let Some(r) = records {
        args.extend(["--records".to_owned(), r.to_string_lossy().into_owned()]);
    }
    args
}

#[test]
fn reproduce_continues_from_records_and_refuses_disagreements() {
    let first = scratch("first");
    run_ok(xtask().args(grid(&first, None, "3")));
    let read =
        |p: PathBuf| std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    let table = read(first.join("paper/report/table3.csv"));
    let stats = read(first.join("paper/report/stats.csv"));

    // Every finished folder has its record; `record --into` copies them into a tree.
    let tree = scratch("tree");
    let runs: Vec<PathBuf> = ["ppo-clip", "random", "zero"]
        .iter()
        .map(|a| first.join("paper/pendulum").join(a).join("seed-0"))
        .collect();
    for run in &runs {
        assert!(run.join("record.json").is_file(), "{}", run.display());
    }
    let mut record = xtask();
    record.arg("record").arg("--into").arg(&tree);
    for run in &runs {
        record.arg("--run").arg(run);
    }
    run_ok(&mut record);
    let recorded = tree.join("paper/pendulum/ppo-clip/seed-0/record.json");
    let json = |p: &Path| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(p).expect("record")).expect("json")
    };
    let (mut in_tree, own) = (json(&recorded), json(&runs[0].join("record.json")));
    // The trainer names the commit it was built from; the converter keeps that and adds its own as `recorded_by`.
    if let Some(head) = git_head() {
        let trained_by = own["code_version"].as_str().expect("a code version");
        assert!(trained_by.starts_with(&head), "{trained_by} vs HEAD {head}");
    }
    assert!(own.get("recorded_by").is_none(), "the trainer wrote it");
    assert_eq!(in_tree["code_version"], own["code_version"]);
    assert_eq!(
        in_tree["recorded_by"], own["code_version"],
        "converted by the same build"
    );
    in_tree
        .as_object_mut()
        .expect("an object")
        .remove("recorded_by");
    assert_eq!(in_tree, own, "otherwise the tree's record is the run's own");

    // A fresh results root with the records: nothing to train, and the report is rebuilt from the records.
    let fresh = scratch("fresh");
    let stdout = run_ok(xtask().args(grid(&fresh, Some(&tree), "3")));
    assert!(stdout.contains("3 runs, 3 finished, 0 to run"), "{stdout}");
    assert!(
        !fresh.join("paper/pendulum").exists(),
        "nothing was trained"
    );
    assert_eq!(read(fresh.join("paper/report/table3.csv")), table);
    assert_eq!(read(fresh.join("paper/report/stats.csv")), stats);

    // Records copied into a results root count there too.
    let copied = scratch("copied");
    let target = copied.join("paper/pendulum/ppo-clip/seed-0");
    std::fs::create_dir_all(&target).expect("folder");
    std::fs::copy(&recorded, target.join("record.json")).expect("copy");
    let stdout = run_ok(xtask().args(grid(&copied, None, "3")).arg("--no-baselines"));
    assert!(stdout.contains("1 runs, 1 finished, 0 to run"), "{stdout}");

    // A grid with other settings refuses the records by key.
    let err = run_err(xtask().args(grid(&fresh, Some(&tree), "4")));
    assert!(
        err.contains(&recorded.display().to_string()) && err.contains("run.budget"),
        "{err}"
    );

    // A record that disagrees with the raw folder of the same run: both paths named.
    let text = std::fs::read_to_string(&recorded).expect("record");
    let mut value: serde_json::Value = serde_json::from_str(&text).expect("json");
    let r = &mut value["eval"]["returns"][0];
    *r = serde_json::json!(r.as_f64().expect("a return") + 1.0);
    std::fs::write(&recorded, value.to_string()).expect("write");
    let err = run_err(xtask().args(grid(&first, Some(&tree), "3")));
    assert!(
        err.contains(&recorded.display().to_string())
            && err.contains(&runs[0].display().to_string())
            && err.contains("disagree"),
        "{err}"
    );

    // A bad variant label is refused by name.
    let err = run_err(
        xtask()
            .args(["record", "--variant", "a/b", "--run"])
            .arg(&runs[0]),
    );
    assert!(err.contains("a/b"), "{err}");
    for d in [first, tree, fresh, copied] {
        let _ = std::fs::remove_dir_all(d);
    }
}

#[test]
fn record_adds_the_missing_mode_of_an_old_eval_json_and_refuses_one_it_cannot_reproduce() {
    let results = scratch("old-eval");
    let mut args = grid(&results, None, "3");
    args.extend(["--no-baselines".to_owned(), "--no-report".to_owned()]);
    run_ok(xtask().args(args));
    let run = results.join("paper/pendulum/ppo-clip/seed-0");
    let eval_path = run.join("eval.json");
    let full: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&eval_path).expect("eval.json"))
            .expect("json");
    // eval.json as the code before both modes wrote it: no `saturated`, no `other_mode`.
    let mut old = full.clone();
    let object = old.as_object_mut().expect("an object");
    object.remove("saturated");
    object.remove("other_mode");
    std::fs::write(
        &eval_path,
        serde_json::to_string_pretty(&old).expect("json"),
    )
    .expect("write");
    std::fs::remove_file(run.join("record.json")).expect("remove the record");

    run_ok(xtask().arg("record").arg("--run").arg(&run));
    let record: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("record.json")).expect("record"))
            .expect("json");
    assert_eq!(
        record["eval"], full,
        "the record's evaluation is what training in both modes writes"
    );
    let after: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&eval_path).expect("eval.json"))
            .expect("json");
    assert_eq!(after, old, "eval.json is not rewritten");
    // Without the trainer's record nothing says which code trained the run: not the converter's commit.
    assert_eq!(record["code_version"], "unknown");
    assert!(
        record["recorded_by"].is_string(),
        "{}",
        record["recorded_by"]
    );

    // An eval.json that the final checkpoint does not reproduce cannot get a second mode.
    std::fs::remove_file(run.join("record.json")).expect("remove the record");
    let mut tampered = old.clone();
    tampered["returns"][0] = serde_json::json!(1.0);
    std::fs::write(&eval_path, tampered.to_string()).expect("write");
    let err = run_err(xtask().arg("record").arg("--run").arg(&run));
    assert!(err.contains("does not reproduce"), "{err}");
    let _ = std::fs::remove_dir_all(results);
}
