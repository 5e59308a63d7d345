//! Reports from records: the same bytes as from the raw folders they came from; the committed results under
//! `docs/results/<profile>/` are reproduced from their records (CI); a record that disagrees with its raw folder is
//! an error naming both.

use std::path::{Path, PathBuf};

use runs::record::{RECORD_FILE, RunRecord};

use report::{Options, figures, generate};

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("xtask-records-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A raw run folder with `updates` metrics rows and `episodes` episode rows whose numbers vary by run.
fn write_raw(root: &Path, task: &str, algo: &str, seed: u64, returns: &[f64], rows: u64) {
    let dir = runs::RunKey::new("paper", task, algo, seed).dir(root);
    std::fs::create_dir_all(&dir).unwrap();
    let trained = !matches!(algo, "random" | "zero");
    let info = format!(
        r#"{{"profile": "paper", "task": "{task}", "algo": "{algo}", "seed": {seed}, "obs_dim": 11, "act_dim": 3,
 "mujoco_version": "2.2.2", "episode_cap": 120, "train_episodes": {rows}, "wall_time_s": 1.5, "env_steps": 720,
 "updates": {rows}, "finished": true, "machine": "test-vm"}}"#
    );
    std::fs::write(dir.join("run.json"), info).unwrap();
    let n = returns.len() as f64;
    let mean = returns.iter().sum::<f64>() / n;
    let std = (returns.iter().map(|r| (r - mean) * (r - mean)).sum::<f64>() / n).sqrt();
    let stochastic: Vec<f64> = returns.iter().map(|r| r * 0.9 + 1.0).collect();
    let list = |v: &[f64]| {
        v.iter()
            .map(|x| format!("{x:?}"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    std::fs::write(
        dir.join("eval.json"),
        format!(
            r#"{{"episodes": {}, "deterministic": true, "mean": {mean:?}, "std": {std:?}, "returns": [{}],
 "saturated": 0.{seed}5, "other_mode": {{"episodes": {}, "deterministic": false, "mean": {:?}, "std": 1.0,
 "returns": [{}], "saturated": 0.7}}}}"#,
            returns.len(),
            list(returns),
            returns.len(),
            stochastic.iter().sum::<f64>() / n,
            list(&stochastic)
        ),
    )
    .unwrap();
    if !trained {
        return;
    }
    std::fs::write(
        dir.join("config.toml"),
        format!(
            "profile = \"paper\"\ntask = \"{task}\"\nalgo = \"{algo}\"\nseed = {seed}\n[policy]\nstd = \"softplus\"\nsigma_min = 0.001\n\n[facts]\nobs_dim = 11\nact_dim = 3\nmujoco_version = \"2.2.2\"\n"
        ),
    )
    .unwrap();
    let mut episodes = String::from("episode,env_steps,return,length,terminated\n");
    let mut metrics = String::from(
        "update,episodes,env_steps,mean_train_return,surrogate,kl_old_new,kl_new_old,delta_kl,theorem1_bound,cim2_params,cim2_outputs,beta,alpha,entropy,value_loss,explained_variance,clip_fraction,wall_time_s\n",
    );
    for u in 0..rows {
        let x = (u as f64 * 0.37 + seed as f64).sin();
        episodes.push_str(&format!(
            "{u},{},{},120,{}\n",
            120 * (u + 1),
            100.0 + 50.0 * x,
            u % 3 == 0
        ));
        let beta = if algo == "ppo-kl" { "1.5" } else { "" };
        // Entropy −9 over 3 dimensions: σ = exp(−3 − ½ ln 2π − ½) ≈ 0.012, a collapsed σ.
        metrics.push_str(&format!(
            "{u},{},{},{},{},{},{},{},0.9,0.0,0.0,{beta},,-9.0,0.5,0.1,0.0,{u}.5\n",
            u + 1,
            120 * (u + 1),
            if u % 2 == 0 {
                format!("{}", 90.0 + x)
            } else {
                String::new()
            },
            0.1 + 0.05 * x,
            0.02 + 0.01 * x * x + if u == 7 { 2.0 } else { 0.0 },
            0.015,
            0.005 + 0.01 * x * x,
        ));
    }
    std::fs::write(dir.join("episodes.csv"), episodes).unwrap();
    std::fs::write(dir.join("metrics.csv"), metrics).unwrap();
}

fn fixture(root: &Path) {
    for (i, algo) in ["ppo-kl", "ppo-clip", "ppo-cim", "ppo-cim-1", "ppo-cim-2"]
        .iter()
        .enumerate()
    {
        for task in ["hopper", "swimmer"] {
            for seed in 0..3u64 {
                let base = 100.0 + 10.0 * i as f64 + 3.0 * seed as f64;
                write_raw(
                    root,
                    task,
                    algo,
                    seed,
                    &[base, base + 7.25, base - 1.0 / 3.0],
                    450,
                );
            }
        }
    }
    write_raw(root, "hopper", "random", 0, &[17.0, 18.5], 0);
    write_raw(root, "hopper", "zero", 0, &[116.0, 117.0], 0);
    // Swimmer's baselines are indistinguishable: its normaliser is degenerate.
    write_raw(root, "swimmer", "random", 0, &[0.0, 0.0], 0);
    write_raw(root, "swimmer", "zero", 0, &[0.0, 0.0], 0);
}

fn run_dirs(root: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![root.to_path_buf()];
    while let Some(d) = stack.pop() {
        if d.join("run.json").is_file() {
            out.push(d);
            continue;
        }
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            }
        }
    }
    out.sort();
    out
}

/// Converts every raw folder under `raw` into a records tree under `tree`; returns the largest record's size.
fn convert(raw: &Path, tree: &Path) -> usize {
    let mut largest = 0;
    for dir in run_dirs(raw) {
        let record = RunRecord::from_run_dir(&dir, None).unwrap();
        let target = record.tree_dir(tree);
        record.write(&target).unwrap();
        largest = largest.max(std::fs::metadata(target.join(RECORD_FILE)).unwrap().len() as usize);
    }
    largest
}

fn report(results: &Path, out: &Path) {
    generate(&Options {
        results: vec![results.to_path_buf()],
        out: Some(out.to_path_buf()),
        grid: 8,
        resamples: 300,
        ..Options::default()
    })
    .unwrap();
}

const COMPARED: [&str; 7] = [
    "table3.csv",
    "stats.csv",
    "verdicts.md",
    "answer.md",
    "answer.csv",
    "health.md",
    "eval_modes.md",
];

#[test]
fn the_report_from_records_equals_the_report_from_raw_folders() {
    let raw = scratch("raw");
    let tree = scratch("tree");
    let (out_raw, out_rec) = (scratch("out-raw"), scratch("out-rec"));
    fixture(&raw);
    let largest = convert(&raw, &tree);
    assert!(largest < 40_000, "a 450-row record takes {largest} bytes");
    report(&raw, &out_raw);
    report(&tree, &out_rec);
    for name in COMPARED {
        let a = std::fs::read_to_string(out_raw.join(name)).unwrap();
        let b = std::fs::read_to_string(out_rec.join(name)).unwrap();
        assert_eq!(a, b, "{name} differs between raw folders and records");
    }
    // The health flags see the collapsed σ, the KL spike of update 7 and the saturated stochastic mode's numbers.
    let health = std::fs::read_to_string(out_rec.join("health.md")).unwrap();
    assert!(
        health.contains("σ collapsed") && health.contains("KL > 1 (1 updates)"),
        "{health}"
    );
    assert!(health.contains("70.0 %"), "{health}");
    let answer = std::fs::read_to_string(out_rec.join("answer.md")).unwrap();
    assert!(
        answer.contains("left out: the baselines are indistinguishable"),
        "{answer}"
    );
    // PPO-CIM-2's every run beats PPO-KL's on both tasks: P = 1 with the interval [1, 1].
    let csv = std::fs::read_to_string(out_rec.join("answer.csv")).unwrap();
    assert!(
        csv.lines()
            .any(|l| l == "probability_of_improvement,ppo-cim-2,ppo-kl,2,1,1,1"),
        "{csv}"
    );
    assert!(out_rec.join("fig_performance_profiles.svg").is_file());
    let modes = std::fs::read_to_string(out_rec.join("eval_modes.md")).unwrap();
    assert!(modes.contains(" * (n = 3)"), "{modes}");

    // Raw folders and records of the same runs merge; one changed record is an error naming both.
    generate(&Options {
        results: vec![raw.clone(), tree.clone()],
        out: Some(scratch("out-both")),
        grid: 8,
        resamples: 50,
        ..Options::default()
    })
    .unwrap();
    let victim = tree.join("paper/hopper/ppo-clip/seed-1").join(RECORD_FILE);
    let mut record = RunRecord::read(&victim).unwrap();
    record.eval.as_mut().unwrap().returns[0] += 0.5;
    record.write(victim.parent().unwrap()).unwrap();
    let err = generate(&Options {
        results: vec![raw.clone(), tree.clone()],
        out: Some(scratch("out-bad")),
        grid: 8,
        resamples: 50,
        ..Options::default()
    })
    .unwrap_err()
    .to_string();
    assert!(
        err.contains("seed-1/record.json")
            && err.contains("disagree")
            && err.contains("evaluation"),
        "{err}"
    );
    for d in [raw, tree, out_raw, out_rec] {
        let _ = std::fs::remove_dir_all(d);
    }
}

#[test]
fn a_png_only_report_writes_and_links_no_svg() {
    let (raw, out) = (scratch("png-raw"), scratch("png-out"));
    fixture(&raw);
    let written = generate(&Options {
        results: vec![raw.clone()],
        out: Some(out.clone()),
        grid: 8,
        resamples: 50,
        formats: figures::Formats::Png,
        ..Options::default()
    })
    .unwrap();
    let files: Vec<_> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    let pngs = files
        .iter()
        .filter(|p| p.extension().is_some_and(|e| e == "png"))
        .count();
    // Figures 2 and 3 (4 panels each), Figure 4 and 5 for the fixture's tasks, and the performance profiles.
    assert!(pngs >= 9, "{files:?}");
    assert!(
        !files
            .iter()
            .any(|p| p.extension().is_some_and(|e| e == "svg")),
        "{files:?}"
    );
    assert_eq!(
        written[0]
            .files
            .iter()
            .filter(|p| p.extension().is_some_and(|e| e == "png"))
            .count(),
        pngs
    );
    for md in files
        .iter()
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
    {
        let text = std::fs::read_to_string(md).unwrap();
        assert!(!text.contains(".svg"), "{} links an SVG", md.display());
    }
    // Every PNG the report links is there.
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    let linked: Vec<&str> = report
        .split("](")
        .skip(1)
        .filter_map(|s| s.split(')').next())
        .filter(|l| l.ends_with(".png"))
        .collect();
    assert!(linked.len() >= 8, "{report}");
    for l in linked {
        assert!(
            out.join(l).is_file(),
            "report.md links {l}, which was not written"
        );
    }
    for d in [raw, out] {
        let _ = std::fs::remove_dir_all(d);
    }
}

/// A report page compared byte for byte: every `.md` and `.csv` at a profile folder's top (Table 3, the statistics,
/// the verdicts, the answer, health, evaluation modes, the report page).
fn is_report_text(name: &str) -> bool {
    name.ends_with(".md") || name.ends_with(".csv")
}

/// The `names` whose bytes in `committed` and in `rebuilt` differ (a file missing on either side differs).
fn differing(committed: &Path, rebuilt: &Path, names: Vec<String>) -> Vec<String> {
    names
        .into_iter()
        .filter(|n| std::fs::read(committed.join(n)).ok() != std::fs::read(rebuilt.join(n)).ok())
        .collect()
}

/// Rebuilds the report of a committed profile folder from its records with the settings the committed files are
/// made with (the defaults, PNG figures only, the committed sweeps' sections on the answer page) into `out`, and
/// returns which of the committed report pages
/// ([`is_report_text`]) differ from the rebuilt ones; `None` when the folder holds no record.
fn check_committed(profile_dir: &Path, out: &Path, sweeps: &[PathBuf]) -> Option<Vec<String>> {
    if !holds_records(profile_dir) {
        return None;
    }
    generate(&Options {
        results: vec![profile_dir.to_path_buf()],
        out: Some(out.to_path_buf()),
        formats: figures::Formats::Png,
        sweeps: sweeps.to_vec(),
        ..Options::default()
    })
    .unwrap();
    let mut committed: Vec<String> = std::fs::read_dir(profile_dir)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| is_report_text(n))
        .collect();
    committed.sort();
    // Table 3, the statistics and the answer are in every profile's report; a folder missing them is not a report.
    for required in ["table3.csv", "stats.csv", "answer.md"] {
        assert!(
            committed.iter().any(|n| n == required),
            "{}: no committed {required}",
            profile_dir.display()
        );
    }
    let mut differ = differing(profile_dir, out, committed);
    // The answer page's filmstrips (report::filmstrips): every committed strip is placed in the rebuilt report,
    // byte for byte.
    let strips = profile_dir.join(report::filmstrips::DIR);
    for task in std::fs::read_dir(&strips).into_iter().flatten().flatten() {
        for strip in std::fs::read_dir(task.path()).unwrap().flatten() {
            let name = strip.path();
            if name.extension().is_some_and(|e| e == "png") {
                let relative = name.strip_prefix(profile_dir).unwrap();
                if std::fs::read(&name).ok() != std::fs::read(out.join(relative)).ok() {
                    differ.push(relative.display().to_string());
                }
            }
        }
    }
    Some(differ)
}

fn holds_records(root: &Path) -> bool {
    let mut stack = vec![root.to_path_buf()];
    while let Some(d) = stack.pop() {
        if d.join(RECORD_FILE).is_file() {
            return true;
        }
        if let Ok(entries) = std::fs::read_dir(&d) {
            stack.extend(entries.flatten().map(|e| e.path()).filter(|p| p.is_dir()));
        }
    }
    false
}

/// CI: every committed profile under `docs/results/` that holds records reproduces its report's pages (tables,
/// statistics, verdicts, answer, report page) byte for byte (a profile without records is skipped; the check itself
/// is exercised on a fixture below).
#[test]
fn committed_results_are_reproduced_from_their_records() {
    let docs = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/results");
    // The folder is part of the repository: a wrong path must fail, not pass with nothing checked.
    let entries = std::fs::read_dir(&docs).unwrap_or_else(|e| panic!("{}: {e}", docs.display()));
    let sweeps = committed_sweeps(&docs);
    let mut checked = 0;
    for entry in entries.flatten() {
        let dir = entry.path();
        // `sweep/` is a records tree of many variants with the sweeps' pages, checked below.
        if !dir.is_dir() || entry.file_name() == SWEEP_FOLDER {
            continue;
        }
        let out = scratch(&format!(
            "committed-{}",
            entry.file_name().to_string_lossy()
        ));
        if let Some(differ) = check_committed(&dir, &out, &sweeps) {
            assert!(
                differ.is_empty(),
                "{}: {differ:?} not reproduced from the records",
                dir.display()
            );
            checked += 1;
        }
        let _ = std::fs::remove_dir_all(out);
    }
    // The repository commits the records of several profiles: finding none means the walk is broken.
    assert!(
        checked > 0,
        "{}: no profile with records found",
        docs.display()
    );
}

/// Where the committed sweeps live under `docs/results/`: their variants' records, and one folder of pages per sweep.
const SWEEP_FOLDER: &str = "sweep";

/// The committed sweeps' pages folders (`docs/results/sweep/<name>/` holding `sweep.json`), in name order.
fn committed_sweeps(docs: &Path) -> Vec<PathBuf> {
    let mut dirs: Vec<PathBuf> = std::fs::read_dir(docs.join(SWEEP_FOLDER))
        .into_iter()
        .flatten()
        .flatten()
        .map(|e| e.path())
        .filter(|d| d.join(report::sweep::SPEC_FILE).is_file())
        .collect();
    dirs.sort();
    dirs
}

/// CI: every committed sweep's pages (a folder under `docs/results/sweep/` holding `sweep.json`) are rebuilt from the
/// committed records alone (the sweep's own records and `docs/results`, where the profile's runs and the references
/// are) and equal the committed ones byte for byte: the summary, the best points, the fresh-seed tests.
#[test]
fn committed_sweeps_are_reproduced_from_their_records() {
    let docs = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/results");
    let sweeps = docs.join(SWEEP_FOLDER);
    let Ok(entries) = std::fs::read_dir(&sweeps) else {
        // No sweep committed (yet): nothing to check.
        return;
    };
    let mut checked = 0;
    for entry in entries.flatten() {
        let dir = entry.path();
        if !dir.join(report::sweep::SPEC_FILE).is_file() {
            continue;
        }
        let spec =
            report::sweep::SweepSpec::read(&dir, vec![sweeps.clone(), docs.clone()]).unwrap();
        let out = scratch(&format!("sweep-{}", entry.file_name().to_string_lossy()));
        report::sweep::write_pages(&spec, &out).unwrap();
        let mut pages: Vec<String> = std::fs::read_dir(&dir)
            .unwrap()
            .flatten()
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .filter(|n| is_report_text(n) || n.ends_with(".json"))
            .collect();
        pages.sort();
        assert!(
            pages.iter().any(|n| n == "sweep.csv"),
            "{}: no sweep.csv",
            dir.display()
        );
        let differ = differing(&dir, &out, pages);
        assert!(
            differ.is_empty(),
            "{}: {differ:?} not reproduced from the records",
            dir.display()
        );
        checked += 1;
        let _ = std::fs::remove_dir_all(out);
    }
    assert!(
        checked > 0,
        "{}: a sweep folder without any sweep.json",
        sweeps.display()
    );
}

#[test]
fn the_report_names_the_code_that_trained_each_run() {
    let raw = scratch("code-raw");
    let tree = scratch("code-tree");
    fixture(&raw);
    convert(&raw, &tree);
    let profile_dir = tree.join("paper");
    let paths: Vec<PathBuf> = run_dirs(&raw)
        .iter()
        .map(|dir| {
            RunRecord::from_run_dir(dir, None)
                .unwrap()
                .tree_dir(&tree)
                .join(RECORD_FILE)
        })
        .collect();
    assert!(paths.len() > 1 && paths.iter().all(|p| p.is_file()));
    // One run from another commit: the report must count the two apart.
    let mut other = RunRecord::read(&paths[0]).unwrap();
    other.code_version = "abc1234".into();
    other.write(paths[0].parent().unwrap()).unwrap();
    let out = scratch("code-out");
    report(&profile_dir, &out);
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    let expected = format!(
        "- Code (the commit that trained each run, from its record): `abc1234` (1), `{}` ({})",
        runs::record::code_version(),
        paths.len() - 1
    );
    assert!(md.contains(&expected), "{expected}\n{md}");
    for d in [raw, tree, out] {
        let _ = std::fs::remove_dir_all(d);
    }
}

#[test]
fn the_committed_results_check_works_on_a_fixture() {
    let raw = scratch("fixture-raw");
    let committed = scratch("fixture-docs");
    fixture(&raw);
    let profile_dir = committed.join("paper");
    convert(&raw, &committed);
    // What the lead commits: the report's files beside the records.
    let first = scratch("fixture-first");
    generate(&Options {
        results: vec![profile_dir.clone()],
        out: Some(first.clone()),
        formats: figures::Formats::Png,
        ..Options::default()
    })
    .unwrap();
    let mut copied = 0;
    for entry in std::fs::read_dir(&first).unwrap().flatten() {
        let name = entry.file_name().to_string_lossy().into_owned();
        if is_report_text(&name) {
            std::fs::copy(entry.path(), profile_dir.join(&name)).unwrap();
            copied += 1;
        }
    }
    // Table 3 (md, csv), stats (md, csv), verdicts, answer (md, csv), health, evaluation modes, report page.
    assert!(copied >= 10, "the report wrote {copied} text files");
    assert_eq!(
        check_committed(&profile_dir, &scratch("fixture-a"), &[]),
        Some(Vec::new())
    );
    // An edited committed table is caught; a folder without records is not checked.
    let table = profile_dir.join("table3.csv");
    let text = std::fs::read_to_string(&table).unwrap();
    std::fs::write(&table, text.replacen("paper", "papr", 1)).unwrap();
    assert_eq!(
        check_committed(&profile_dir, &scratch("fixture-b"), &[]),
        Some(vec!["table3.csv".to_string()])
    );
    // So is an edited page that no CSV mirrors.
    let stats = profile_dir.join("stats.md");
    let text = std::fs::read_to_string(&stats).unwrap();
    std::fs::write(&stats, text.replacen("95 % CI", "95 % interval", 1)).unwrap();
    assert_eq!(
        check_committed(&profile_dir, &scratch("fixture-d"), &[]),
        Some(vec!["stats.md".to_string(), "table3.csv".to_string()])
    );
    assert_eq!(
        check_committed(&scratch("fixture-empty"), &scratch("fixture-c"), &[]),
        None
    );
    for d in [raw, committed, first] {
        let _ = std::fs::remove_dir_all(d);
    }
}
