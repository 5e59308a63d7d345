//! End to end: synthetic run folders (generated here, in a temporary folder) → every output file,
//! with Table 3's numbers checked against hand-computed ones.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

use report::{Options, generate, load};

/// A fresh, empty temporary folder, removed on drop.
struct TempDir(PathBuf);

impl TempDir {
    fn new(name: &str) -> Self {
        static COUNTER: AtomicUsize = AtomicUsize::new(0);
        let dir = std::env::temp_dir().join(format!(
            "xtask-report-{name}-{}-{}",
            std::process::id(),
            COUNTER.fetch_add(1, Ordering::Relaxed)
        ));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        Self(dir)
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// Writes one run folder; `eval` = (mean, std) or `None` for an unfinished run.
fn write_run(root: &Path, task: &str, algo: &str, seed: u64, eval: Option<(f64, f64)>) -> PathBuf {
    let dir = runs::RunKey::new("paper", task, algo, seed).dir(root);
    std::fs::create_dir_all(&dir).unwrap();
    let finished = eval.is_some();
    std::fs::write(
        dir.join("run.json"),
        format!(
            r#"{{"profile": "paper", "task": "{task}", "algo": "{algo}", "seed": {seed}, "obs_dim": 11,
 "act_dim": 3, "mujoco_version": "2.2.2", "episode_cap": 120, "train_episodes": 6, "wall_time_s": {},
 "env_steps": 720, "updates": 4, "finished": {finished}, "machine": "test-vm"}}"#,
            10.0 + seed as f64
        ),
    )
    .unwrap();
    std::fs::write(
        dir.join("config.toml"),
        format!(
            "profile = \"paper\"\ntask = \"{task}\"\nalgo = \"{algo}\"\nseed = {seed}\n[ppo]\ngamma = 0.99\nsigma = 1.0\n"
        ),
    )
    .unwrap();
    let mut episodes = String::from("episode,env_steps,return,length,terminated\n");
    for e in 0..6u64 {
        let ret = 10.0 * e as f64 + seed as f64;
        episodes.push_str(&format!("{e},{},{ret},120,false\n", 120 * (e + 1)));
    }
    std::fs::write(dir.join("episodes.csv"), episodes).unwrap();
    let mut metrics = String::from(
        "update,episodes,env_steps,mean_train_return,surrogate,kl_old_new,kl_new_old,delta_kl,theorem1_bound,cim2_params,cim2_outputs,beta,alpha,entropy,value_loss,explained_variance,clip_fraction,wall_time_s\n",
    );
    for u in 0..4u64 {
        let beta = if algo == "ppo-kl" { "1.0" } else { "" };
        metrics.push_str(&format!(
            "{u},{},{},,0.1,0.02,0.01,0.9,0.0,0.0,0.0,{beta},,1.0,0.5,0.1,0.0,{u}.0\n",
            u + 1,
            180 * (u + 1)
        ));
    }
    std::fs::write(dir.join("metrics.csv"), metrics).unwrap();
    if let Some((mean, std)) = eval {
        std::fs::write(
            dir.join("eval.json"),
            format!(
                r#"{{"episodes": 2, "deterministic": true, "mean": {mean}, "std": {std}, "returns": [{}, {}]}}"#,
                mean - std,
                mean + std
            ),
        )
        .unwrap();
    }
    dir
}

fn fixture(root: &Path) {
    // (task, algo, seed, mean, std)
    let finished = [
        ("hopper", "ppo-kl", 0, 200.0, 40.0),
        ("hopper", "ppo-kl", 1, 210.0, 44.0),
        ("hopper", "ppo-clip", 0, 250.0, 30.0),
        ("hopper", "ppo-clip", 1, 262.0, 36.0),
        ("swimmer", "ppo-kl", 0, 25.0, 2.0),
        ("swimmer", "ppo-kl", 1, 27.0, 3.0),
        ("swimmer", "ppo-clip", 0, 30.0, 1.0),
        ("swimmer", "ppo-clip", 1, 29.0, 1.5),
    ];
    for (task, algo, seed, mean, std) in finished {
        write_run(root, task, algo, seed, Some((mean, std)));
    }
    write_run(root, "hopper", "ppo-clip", 2, None);
}

fn csv_row<'a>(csv: &'a str, task: &str, algo: &str) -> Vec<&'a str> {
    csv.lines()
        .map(|l| l.split(',').collect::<Vec<_>>())
        .find(|f| f[1] == task && f[2] == algo)
        .unwrap_or_else(|| panic!("no row {task}/{algo} in\n{csv}"))
}

#[test]
fn synthetic_runs_give_every_output_and_the_hand_computed_table() {
    let results = TempDir::new("results");
    let copy = TempDir::new("copy");
    let out = TempDir::new("out");
    fixture(&results.0);
    // The same run, byte for byte, under a second root merges silently.
    let twin = write_run(&copy.0, "hopper", "ppo-kl", 0, Some((200.0, 40.0)));
    assert!(twin.exists());

    let args = Options {
        results: vec![results.0.clone(), copy.0.clone()],
        out: Some(out.0.clone()),
        profile: None,
        grid: 16,
        smooth_episodes: 2,
        smooth_updates: 2,
        resamples: 500,
        ..Options::default()
    };
    let written = generate(&args).unwrap();
    assert_eq!(written.len(), 1);
    assert_eq!(written[0].profile, "paper");

    let mut expected: Vec<String> = [
        "table3.md",
        "table3.csv",
        "stats.md",
        "stats.csv",
        "verdicts.md",
        "report.md",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    for ext in ["png", "svg"] {
        for panel in ['a', 'b', 'c', 'd'] {
            expected.push(format!("fig2_kl_{panel}.{ext}"));
            expected.push(format!("fig3_dkl_{panel}.{ext}"));
        }
        for task in ["hopper", "swimmer"] {
            expected.push(format!("fig4_{task}.{ext}"));
            expected.push(format!("fig5_{task}.{ext}"));
        }
    }
    for name in &expected {
        let path = out.0.join(name);
        let size = std::fs::metadata(&path)
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
            .len();
        assert!(size > 0, "{name} is empty");
        assert!(
            written[0].files.contains(&path),
            "{name} not reported as written"
        );
    }

    // Table 3 by hand: mean over seeds of per-seed means, mean over seeds of per-seed stds.
    let csv = std::fs::read_to_string(out.0.join("table3.csv")).unwrap();
    let number = |s: &str| s.parse::<f64>().unwrap();
    let hopper_kl = csv_row(&csv, "hopper", "ppo-kl");
    assert_eq!(hopper_kl[3], "2");
    assert_eq!(number(hopper_kl[5]), 205.0); // (200 + 210) / 2
    assert_eq!(number(hopper_kl[6]), 42.0); // (40 + 44) / 2
    assert_eq!(number(hopper_kl[7]), 206.228); // the paper's Table 3
    assert!((number(hopper_kl[9]) - (205.0 - 206.228)).abs() < 1e-9);
    let hopper_clip = csv_row(&csv, "hopper", "ppo-clip");
    assert_eq!((hopper_clip[3], hopper_clip[4]), ("2", "1")); // seed 2 unfinished, not averaged
    assert_eq!(number(hopper_clip[5]), 256.0);
    assert_eq!(number(hopper_clip[6]), 33.0);
    let swimmer_clip = csv_row(&csv, "swimmer", "ppo-clip");
    assert_eq!(number(swimmer_clip[5]), 29.5);
    assert_eq!(number(swimmer_clip[6]), 1.25);
    // Algorithms without runs are shown with no numbers and a zero seed count.
    let missing = csv_row(&csv, "swimmer", "ppo-cim-2");
    assert_eq!((missing[3], missing[5]), ("0", ""));

    let table = std::fs::read_to_string(out.0.join("table3.md")).unwrap();
    assert!(
        table.contains("| PPO-KL | 2 | 205.000 ± 42.000 | 206.228 ± 40.614 | -1.228 | +1.386 |"),
        "{table}"
    );
    assert!(
        table.contains("| PPO-Clip | 2 (+1 unfinished) | 256.000 ± 33.000 |"),
        "{table}"
    );
    assert!(table.contains("| PPO-CIM | 0 | — |"), "{table}");

    // Welch on the per-seed means, never NaN; missing groups say so.
    let stats_md = std::fs::read_to_string(out.0.join("stats.md")).unwrap();
    assert!(!stats_md.contains("NaN"), "{stats_md}");
    assert!(stats_md.contains("not enough seeds"), "{stats_md}");
    let verdicts = std::fs::read_to_string(out.0.join("verdicts.md")).unwrap();
    assert!(
        verdicts.contains("not testable (missing runs)"),
        "{verdicts}"
    );
    // Fig. 4: |0.9| / (|0.1| + |0.9|) = 90 % in every update, so "over 90 %" is not met.
    let report = std::fs::read_to_string(out.0.join("report.md")).unwrap();
    assert!(
        report.contains("| Hopper | 3 | 2 | 8 | 90.0 % |"),
        "{report}"
    );
    assert!(report.contains("`ppo.sigma` | `1.0` (9)"), "{report}");
    assert!(report.contains("paper/hopper/ppo-clip/seed-2"), "{report}");
    assert!(report.contains("MuJoCo version: `2.2.2` (9)"), "{report}");
    // Raw folders do not name their code; the report says so instead of guessing.
    assert!(
        report.contains("from its record): `not recorded` (9)"),
        "{report}"
    );
}

#[test]
fn conflicting_duplicates_and_malformed_files_are_named() {
    let first = TempDir::new("first");
    let second = TempDir::new("second");
    let a = write_run(&first.0, "hopper", "ppo-kl", 0, Some((200.0, 40.0)));
    let b = write_run(&second.0, "hopper", "ppo-kl", 0, Some((201.0, 40.0)));
    let err = load::load_runs(&[first.0.clone(), second.0.clone()])
        .unwrap_err()
        .to_string();
    assert!(
        err.contains(&a.display().to_string()) && err.contains(&b.display().to_string()),
        "{err}"
    );
    assert!(err.contains("paper/hopper/ppo-kl/seed-0"), "{err}");

    std::fs::write(b.join("eval.json"), "{\"episodes\": 2,\n  \"mean\": oops}").unwrap();
    let err = load::load_runs(std::slice::from_ref(&second.0))
        .unwrap_err()
        .to_string();
    assert!(
        err.contains(&b.join("eval.json").display().to_string()) && err.contains(":2:"),
        "{err}"
    );

    std::fs::write(
        b.join("eval.json"),
        "{\"episodes\": 2, \"mean\": 1.0, \"std\": 0.5}",
    )
    .unwrap();
    std::fs::write(
        b.join("episodes.csv"),
        "episode,env_steps,return,length,terminated\n0,1,x,1,true\n",
    )
    .unwrap();
    let err = load::load_runs(std::slice::from_ref(&second.0))
        .unwrap_err()
        .to_string();
    assert!(err.contains("episodes.csv:2: column 3 (`return`)"), "{err}");
}

/// A run whose CSVs disagree with its run.json is refused, naming the file and both counts. Before this check a run
/// whose metrics.csv a second process had replaced (101 of 1,500 rows) was reported as if whole.
#[test]
fn row_counts_must_match_run_json() {
    let root = TempDir::new("rows");
    let dir = write_run(&root.0, "hopper", "ppo-clip", 0, Some((100.0, 1.0)));
    load::load_runs(std::slice::from_ref(&root.0)).unwrap();
    let metrics = std::fs::read_to_string(dir.join("metrics.csv")).unwrap();
    let cut: String = metrics.split_inclusive('\n').take(3).collect();
    std::fs::write(dir.join("metrics.csv"), cut).unwrap();
    let err = load::load_runs(std::slice::from_ref(&root.0))
        .unwrap_err()
        .to_string();
    assert!(
        err.contains(&dir.join("metrics.csv").display().to_string())
            && err.contains("has 2 rows")
            && err.contains("updates = 4"),
        "{err}"
    );
    std::fs::write(dir.join("metrics.csv"), metrics).unwrap();
    let episodes = std::fs::read_to_string(dir.join("episodes.csv")).unwrap();
    std::fs::write(
        dir.join("episodes.csv"),
        format!("{episodes}6,840,1.0,120,false\n"),
    )
    .unwrap();
    let err = load::load_runs(std::slice::from_ref(&root.0))
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("episodes.csv has 7 rows") && err.contains("train_episodes = 6"),
        "{err}"
    );
}
