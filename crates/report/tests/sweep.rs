//! The sweep's pages from a small hand-made tree: the summary rows (seeds, mean, IQM, KL per update, final σ), the
//! best point chosen on the map's seeds alone (a test seed that would change the choice is never read), and the
//! fresh-seed Welch test against a reference, and the answer page's section on the sweep.

use std::path::{Path, PathBuf};

use report::sweep::{
    PointSpec, SweepSpec, answer_section, best_points, delta_spreads, read_pages_spec, summary,
    write_pages,
};

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("report-sweep-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A finished raw run under `<root>/<label>/hopper/<algo>/seed-<seed>`: one evaluation mean, two updates whose
/// KL(old‖new) are `kl` and `3·kl` (mean 2·kl), and an entropy of 3·(½ ln 2π + ½) + 3·ln 0.5 (σ = 0.5 in each of 3
/// dimensions).
fn write_run(root: &Path, label: &str, algo: &str, seed: u64, mean: f64, kl: f64) {
    let dir = root
        .join(label)
        .join("hopper")
        .join(algo)
        .join(format!("seed-{seed}"));
    std::fs::create_dir_all(&dir).unwrap();
    let (profile, variant) = match label.split_once('@') {
        Some((p, v)) => (p, format!(", \"variant\": \"{v}\"")),
        None => (label, String::new()),
    };
    std::fs::write(
        dir.join("run.json"),
        format!(
            r#"{{"profile": "{profile}", "task": "hopper", "algo": "{algo}", "seed": {seed}, "obs_dim": 11,
 "act_dim": 3, "mujoco_version": "2.2.2", "episode_cap": 1000, "train_episodes": 0, "wall_time_s": 1.0,
 "env_steps": 4096, "updates": 2, "finished": true, "machine": "test-vm"{variant}}}"#
        ),
    )
    .unwrap();
    std::fs::write(
        dir.join("eval.json"),
        format!(
            r#"{{"episodes": 1, "deterministic": true, "mean": {mean:?}, "std": 0.0, "returns": [{mean:?}],
 "saturated": 0.0}}"#
        ),
    )
    .unwrap();
    let entropy = 3.0 * (0.5 * (2.0 * std::f64::consts::PI).ln() + 0.5) + 3.0 * 0.5f64.ln();
    let mut metrics = String::from(
        "update,episodes,env_steps,mean_train_return,surrogate,kl_old_new,kl_new_old,delta_kl,theorem1_bound,\
         cim2_params,cim2_outputs,beta,alpha,entropy,value_loss,explained_variance,clip_fraction,wall_time_s\n",
    );
    for (u, k) in [kl, 3.0 * kl].iter().enumerate() {
        metrics.push_str(&format!(
            "{u},0,{},,0.1,{k:?},{k:?},0.0,0.0,0.0,0.0,,15.0,{entropy:?},0.5,0.1,0.0,1.0\n",
            2048 * (u + 1)
        ));
    }
    std::fs::write(dir.join("metrics.csv"), metrics).unwrap();
    std::fs::write(
        dir.join("episodes.csv"),
        "episode,env_steps,return,length,terminated\n",
    )
    .unwrap();
}

fn point(name: &str, label: &str, value: &str) -> PointSpec {
    PointSpec {
        name: name.into(),
        label: label.into(),
        values: vec![value.into()],
    }
}

fn spec(root: &Path) -> SweepSpec {
    SweepSpec {
        profile: "modern".into(),
        keys: vec!["cim.sigma".into()],
        points: vec![
            point("sigma-0.3", "modern@sigma-0.3", "0.3"),
            point("sigma-1", "modern", "1"),
            point("sigma-3", "modern@sigma-3", "3"),
        ],
        tasks: vec!["hopper".into()],
        algos: vec!["ppo-cim".into()],
        seeds: vec![0, 1],
        test_seeds: vec![10, 11],
        references: vec!["ppo-clip".into()],
        roots: vec![root.to_path_buf()],
    }
}

/// The tree: `sigma-0.3` scores 10 and 20 on the map's seeds, the profile's own point 30 and 50, `sigma-3` 40 and
/// 45; on the test seeds `sigma-0.3` scores 1,000 (so a selection that read them would choose it) and the chosen
/// `sigma-3` 41 and 43. PPO-Clip, the reference, has four seeds at 100–103.
fn fixture(root: &Path) {
    for (label, seed, mean, kl) in [
        ("modern@sigma-0.3", 0, 10.0, 0.5),
        ("modern@sigma-0.3", 1, 20.0, 1.5),
        ("modern@sigma-0.3", 10, 1000.0, 0.5),
        ("modern@sigma-0.3", 11, 1000.0, 0.5),
        ("modern", 0, 30.0, 0.01),
        ("modern", 1, 50.0, 0.03),
        ("modern@sigma-3", 0, 40.0, 0.001),
        ("modern@sigma-3", 1, 45.0, 0.003),
        ("modern@sigma-3", 10, 41.0, 0.001),
        ("modern@sigma-3", 11, 43.0, 0.001),
    ] {
        write_run(root, label, "ppo-cim", seed, mean, kl);
    }
    for seed in 0..4 {
        write_run(root, "modern", "ppo-clip", seed, 100.0 + seed as f64, 0.01);
    }
}

#[test]
fn summary_rows_give_each_points_seeds_iqm_kl_and_sigma() {
    let root = scratch("summary");
    fixture(&root);
    let rows = summary(&spec(&root)).unwrap();
    assert_eq!(rows.len(), 3, "{rows:?}");
    let expected = [
        ([10.0, 20.0], 15.0, 2.0),
        ([30.0, 50.0], 40.0, 0.04),
        ([40.0, 45.0], 42.5, 0.004),
    ];
    for (row, (returns, mean, kl)) in rows.iter().zip(expected) {
        // The map's seeds only: the test seeds 10 and 11 of the same folders are not in the rows.
        assert_eq!(row.cell.seeds, [0, 1]);
        assert_eq!(row.cell.returns, returns);
        // Exact for sums of two values that are exact in binary; the KL mean is over the two updates then over the
        // two seeds, (kl + 3kl)/2 averaged: 2·kl's mean, to 1e-12 relative.
        assert_eq!(row.cell.mean, Some(mean));
        assert_eq!(
            row.cell.score(),
            Some(mean),
            "IQM of two values is their mean"
        );
        let got = row.cell.kl.unwrap();
        assert!((got - kl).abs() <= 1e-12 * kl, "{got} vs {kl}");
        // σ from the entropy of σ = 0.5 in 3 dimensions, to 1e-12.
        assert!((row.cell.sigma.unwrap() - 0.5).abs() < 1e-12, "{row:?}");
    }
    let _ = std::fs::remove_dir_all(root);
}

#[test]
fn the_best_point_is_chosen_on_the_map_seeds_and_tested_on_fresh_ones() {
    let root = scratch("best");
    fixture(&root);
    let spec = spec(&root);
    let best = best_points(&spec).unwrap();
    assert_eq!(best.len(), 1);
    // sigma-3 (IQM 42.5) beats the profile's point (40) and sigma-0.3 (15), whose test seeds score 1,000.
    assert_eq!((best[0].point.as_str(), best[0].iqm), ("sigma-3", 42.5));
    let out = root.join("pages");
    let pages = write_pages(&spec, &out).unwrap();
    // Against PPO-Clip, and against PPO-CIM at the profile's own setting.
    assert_eq!(pages.tests, 2);
    let md = std::fs::read_to_string(out.join("sweep.md")).unwrap();
    // Fresh seeds 41 and 43 against PPO-Clip's 100–103: significantly worse (Welch t ≈ −40, p < 10⁻³).
    assert!(
        md.contains("| hopper | ppo-cim | sigma-3 | 42.5 | 42.0 ± 1.4 (2 seeds) | ppo-clip | 101.5 ± 1.3 (4 seeds) |"),
        "{md}"
    );
    assert!(md.contains("significantly worse"), "{md}");
    // Against the profile's own point (30 and 50): t = 2/√101 ≈ 0.2 on ≈ 1 degree of freedom, p ≈ 0.87.
    let own = md
        .lines()
        .find(|l| l.contains("| ppo-cim at the profile's setting | 40.0 ± 14.1 (2 seeds) |"))
        .unwrap_or_else(|| panic!("no row against the profile's own setting: {md}"));
    assert!(own.ends_with("| not significantly different |"), "{own}");
    let csv = std::fs::read_to_string(out.join("sweep.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 3, "{csv}");
    assert!(
        csv.lines()
            .nth(2)
            .unwrap()
            .starts_with("hopper,ppo-cim,sigma-1,cim.sigma=1,0 1,40.0,40.0,"),
        "{csv}"
    );
    for name in [
        "sweep_hopper_ppo-cim_return.png",
        "sweep_hopper_ppo-cim_kl.png",
    ] {
        assert!(out.join(name).is_file(), "{name}");
    }
    // An unfinished map chooses nothing: without sigma-3's seed 1 no best point and no fresh-seed test.
    std::fs::remove_dir_all(root.join("modern@sigma-3/hopper/ppo-cim/seed-1")).unwrap();
    assert!(best_points(&spec).unwrap().is_empty());
    let _ = std::fs::remove_dir_all(root);
}

/// A best point that is the profile's own configuration is tested on the profile's label at the test seeds, read from
/// the sweep's records tree, which comes before the profile's grid among the roots (the committed layout: its fresh
/// seeds under `docs/results/sweep/<profile>/`, apart from `docs/results/<profile>/`, whose pages they must not
/// change). There is no row against "the profile's setting": that is the point itself.
#[test]
fn a_best_point_at_the_profiles_own_setting_is_tested_on_fresh_seeds_from_the_sweeps_tree() {
    let sweep_root = scratch("own-best-sweep");
    let grid_root = scratch("own-best-grid");
    for (label, seed, mean) in [
        ("modern@sigma-0.3", 0, 10.0),
        ("modern@sigma-0.3", 1, 20.0),
        ("modern@sigma-3", 0, 40.0),
        ("modern@sigma-3", 1, 45.0),
        ("modern", 10, 60.0),
        ("modern", 11, 64.0),
    ] {
        write_run(&sweep_root, label, "ppo-cim", seed, mean, 0.01);
    }
    for (seed, mean) in [(0, 50.0), (1, 70.0)] {
        write_run(&grid_root, "modern", "ppo-cim", seed, mean, 0.01);
    }
    for seed in 0..4 {
        write_run(
            &grid_root,
            "modern",
            "ppo-clip",
            seed,
            100.0 + seed as f64,
            0.01,
        );
    }
    let spec = SweepSpec {
        roots: vec![sweep_root.clone(), grid_root.clone()],
        ..spec(&sweep_root)
    };
    let best = best_points(&spec).unwrap();
    // The profile's point: 50 and 70 on the map's seeds (IQM of two values: their mean), above sigma-3's 42.5.
    assert_eq!(best.len(), 1);
    assert_eq!((best[0].point.as_str(), best[0].iqm), ("sigma-1", 60.0));
    let rows = summary(&spec).unwrap();
    assert_eq!(
        rows[1].cell.seeds,
        [0, 1],
        "the map row reads the map's seeds only"
    );
    let out = sweep_root.join("pages");
    let pages = write_pages(&spec, &out).unwrap();
    assert_eq!(pages.tests, 1, "against PPO-Clip alone");
    let md = std::fs::read_to_string(out.join("sweep.md")).unwrap();
    // Fresh seeds 60 and 64 (sd √8 ≈ 2.8) against PPO-Clip's four grid seeds 100–103.
    assert!(
        md.contains("| hopper | ppo-cim | sigma-1 | 60.0 | 62.0 ± 2.8 (2 seeds) | ppo-clip | 101.5 ± 1.3 (4 seeds) |"),
        "{md}"
    );
    assert!(!md.contains("at the profile's setting |"), "{md}");
    let _ = std::fs::remove_dir_all(sweep_root);
    let _ = std::fs::remove_dir_all(grid_root);
}

/// The answer page's section reads the pages' spec back (runs under the pages folder's parent, `cargo xtask sweep`'s
/// default layout `<results>/sweep`) and shows the same fresh-seed row as the pages; a best point missing a fresh seed
/// is listed as waiting, and an unfinished map is counted.
#[test]
fn the_answer_section_shows_the_fresh_seed_tests_of_the_pages() {
    let root = scratch("answer");
    fixture(&root);
    let pages = root.join("sweep");
    write_pages(&spec(&root), &pages).unwrap();
    let spec = read_pages_spec(&pages).unwrap();
    assert_eq!(spec.roots.first(), Some(&root), "{:?}", spec.roots);
    let md = answer_section(&spec, "sweep").unwrap();
    assert!(md.starts_with("\n## Tuned: the sweep `sweep`\n"), "{md}");
    assert!(md.contains("over `cim.sigma` (3 points)"), "{md}");
    assert!(
        md.contains("| hopper | ppo-cim | sigma-3 | 42.5 | 42.0 ± 1.4 (2 seeds) | ppo-clip | 101.5 ± 1.3 (4 seeds) |"),
        "{md}"
    );
    assert!(!md.contains("not all trained yet"), "{md}");
    assert!(!md.contains("not finished"), "{md}");
    let untested = SweepSpec {
        test_seeds: Vec::new(),
        ..spec.clone()
    };
    let md = answer_section(&untested, "sweep").unwrap();
    assert!(md.contains("has no test seeds"), "{md}");
    assert!(!md.contains("| hopper |"), "{md}");

    // Without sigma-3's fresh seed 11 the test waits; without its map seed 1 no point is chosen at all.
    std::fs::remove_dir_all(root.join("modern@sigma-3/hopper/ppo-cim/seed-11")).unwrap();
    let md = answer_section(&spec, "sweep").unwrap();
    assert!(
        md.contains("No best point has all its fresh seeds yet."),
        "{md}"
    );
    assert!(
        md.contains("fresh seeds are not all trained yet: hopper/ppo-cim (`sigma-3`, IQM 42.5)."),
        "{md}"
    );
    std::fs::remove_dir_all(root.join("modern@sigma-3/hopper/ppo-cim/seed-1")).unwrap();
    let md = answer_section(&spec, "sweep").unwrap();
    assert!(
        md.contains("1 of the 1 task × algorithm maps are not finished"),
        "{md}"
    );
    assert!(!md.contains("not all trained yet"), "{md}");
    // A folder without sweep.json is an error naming the file, not an empty section.
    let err = read_pages_spec(&root.join("modern"))
        .unwrap_err()
        .to_string();
    assert!(err.contains("sweep.json"), "{err}");
    let _ = std::fs::remove_dir_all(root);
}

/// The penalty figure's rows of effective δ/σ run in the numbers' order of σ (0.3, 3, 10), not the text order that
/// puts 10 before 3; each row pools its run's bins (two updates, CIM² = 0 in the fixture: δ/σ = 0, none saturated).
#[test]
fn the_delta_rows_are_in_the_order_of_sigma() {
    let root = scratch("spreads");
    let mut runs = Vec::new();
    for sigma in ["10", "3", "0.3"] {
        let label = format!("modern@sigma-{sigma}");
        write_run(&root, &label, "ppo-cim", 0, 1.0, 0.1);
        let dir = root.join(&label).join("hopper/ppo-cim/seed-0");
        std::fs::write(
            dir.join("config.toml"),
            format!("[cim]\nkernel = \"gaussian\"\nsigma = {sigma}\n"),
        )
        .unwrap();
        runs.push(report::load::load_run(&dir).unwrap());
    }
    let refs: Vec<&report::load::Run> = runs.iter().collect();
    let rows = delta_spreads(&spec(&root), &refs);
    let labels: Vec<&str> = rows.iter().map(|r| r.label.as_str()).collect();
    assert_eq!(
        labels,
        ["ppo-cim σ = 0.3", "ppo-cim σ = 3", "ppo-cim σ = 10"]
    );
    for row in &rows {
        assert_eq!(row.quantiles, Some([0.0, 0.0, 0.0]), "{row:?}");
        assert_eq!(row.saturated, (0, 2), "{row:?}");
    }
    let _ = std::fs::remove_dir_all(root);
}
