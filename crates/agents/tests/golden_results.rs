//! Golden results: short runs of every algorithm × profile on Pendulum and Hopper, pinned as hashes.
//!
//! The published grids are computed over many sessions while the code keeps changing, so a change that alters any
//! training result silently invalidates committed records. This test pins, for each run, an FNV-1a hash of
//! `metrics.csv` without its wall-time column, of `episodes.csv`, and of the deterministic evaluation returns (their
//! bit patterns). A refactor must leave every hash unchanged. A change that is *meant* to alter results updates the
//! table below in the same commit, says so in the commit message, and reruns the affected published runs.
//!
//! The expected values were produced by this test itself on top of commit 60e75c5, whose training code is that of
//! a10c067, the code the published grids were started with; equality is exact (a hash), so there is no tolerance.

use std::path::{Path, PathBuf};

use agents::config::Algo;
use agents::run::{self, files};

fn fnv1a(hash: &mut u64, bytes: &[u8]) {
    for &b in bytes {
        *hash ^= u64::from(b);
        *hash = hash.wrapping_mul(0x0000_0100_0000_01b3);
    }
}

const FNV_OFFSET: u64 = 0xcbf2_9ce4_8422_2325;

/// The budget overrides that keep each run to a few updates (well under a second in release).
fn short(profile: &str) -> Vec<(String, String)> {
    let sets: &[(&str, &str)] = match profile {
        "modern" => &[("run.budget", "4096"), ("eval.episodes", "3")],
        // ≥ 256 transitions per update: early Hopper episodes last ~20 steps, so these need more episodes.
        "paper-filled" | "released" => &[("run.budget", "60"), ("eval.episodes", "3")],
        _ => &[("run.budget", "12"), ("eval.episodes", "3")],
    };
    sets.iter()
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect()
}

fn run_hash(profile: &str, task: &str, algo: Algo, dir: &Path) -> u64 {
    let config = run::resolve_config(profile, task, algo, 7, None, &short(profile)).unwrap();
    let summary = run::train(&config, dir, |_| {}).unwrap();
    let mut hash = FNV_OFFSET;
    let metrics = std::fs::read_to_string(dir.join(files::METRICS)).unwrap();
    // A run without updates would pin nothing of the objective.
    assert!(
        metrics.lines().count() >= 3,
        "{profile}/{task}/{algo}: fewer than 2 updates"
    );
    for line in metrics.lines() {
        // The last column is the wall time: the only field allowed to differ between identical runs.
        let without_wall = line.rsplit_once(',').map_or(line, |(head, _)| head);
        fnv1a(&mut hash, without_wall.as_bytes());
        fnv1a(&mut hash, b"\n");
    }
    fnv1a(
        &mut hash,
        &std::fs::read(dir.join(files::EPISODES)).unwrap(),
    );
    for r in &summary.eval.returns {
        fnv1a(&mut hash, &r.to_bits().to_le_bytes());
    }
    hash
}

/// (profile, task, algo, hash).
const GOLDEN: &[(&str, &str, &str, u64)] = &[
    ("paper", "pendulum", "ppo-clip", 0x332a7c3c64973720),
    ("paper", "pendulum", "ppo-kl", 0x1e52b2afc8446e1d),
    ("paper", "pendulum", "ppo-cim", 0x6b44a970bd10af97),
    ("paper", "pendulum", "ppo-cim-1", 0x37890e13759c8402),
    ("paper", "pendulum", "ppo-cim-2", 0x23928f59375a5e62),
    ("paper", "hopper", "ppo-clip", 0x4a03a02ee637cb54),
    ("paper", "hopper", "ppo-kl", 0xebf7728ef2151290),
    ("paper", "hopper", "ppo-cim", 0x4370b179c55d4182),
    ("paper", "hopper", "ppo-cim-1", 0x8a5420fe872a2f34),
    ("paper", "hopper", "ppo-cim-2", 0x7699d8fa1c587c2e),
    ("paper-filled", "pendulum", "ppo-clip", 0x8f5f1e17ce86dadd),
    ("paper-filled", "pendulum", "ppo-kl", 0xcc431b420d609b01),
    ("paper-filled", "pendulum", "ppo-cim", 0xfbb05a7ad6bb5928),
    ("paper-filled", "pendulum", "ppo-cim-1", 0x91bc618bd6cc0045),
    ("paper-filled", "pendulum", "ppo-cim-2", 0x3a0bb71d5ef14551),
    ("paper-filled", "hopper", "ppo-clip", 0x4ce136bbf6495648),
    ("paper-filled", "hopper", "ppo-kl", 0x024a085fced771bf),
    ("paper-filled", "hopper", "ppo-cim", 0xd42d4e5f3c546b59),
    ("paper-filled", "hopper", "ppo-cim-1", 0x88a17da6b06d85f6),
    ("paper-filled", "hopper", "ppo-cim-2", 0xdc4a4145bc3c64f5),
    ("released", "pendulum", "ppo-clip", 0xd0199787dbfd6d22),
    ("released", "pendulum", "ppo-kl", 0xfae31f049488e66b),
    ("released", "pendulum", "ppo-cim", 0xf51230b96b57e51f),
    ("released", "pendulum", "ppo-cim-1", 0x7da171c80b47ece1),
    ("released", "pendulum", "ppo-cim-2", 0xff1c0263787ac92d),
    ("released", "hopper", "ppo-clip", 0xaf79e385e3a273e7),
    ("released", "hopper", "ppo-kl", 0xce60a9bbd777dfcf),
    ("released", "hopper", "ppo-cim", 0xc4dd1be0461e2166),
    ("released", "hopper", "ppo-cim-1", 0x5b4939c46e60e5ba),
    ("released", "hopper", "ppo-cim-2", 0x48f16650bbc2b840),
    ("modern", "pendulum", "ppo-clip", 0xfd23ff34c72b3e2a),
    ("modern", "pendulum", "ppo-kl", 0x8e434dc338f082cd),
    ("modern", "pendulum", "ppo-cim", 0x9c897b845391508c),
    ("modern", "pendulum", "ppo-cim-1", 0xffa96cddf841d7c7),
    ("modern", "pendulum", "ppo-cim-2", 0x967db4e8888fd63a),
    ("modern", "hopper", "ppo-clip", 0x856ba0d6c5bb2d4d),
    ("modern", "hopper", "ppo-kl", 0xf792c424dc196a08),
    ("modern", "hopper", "ppo-cim", 0x58a0bdb6e54f70d6),
    ("modern", "hopper", "ppo-cim-1", 0x1b9a11ab84de82d5),
    ("modern", "hopper", "ppo-cim-2", 0x11e57ec201c3c6ae),
];

#[test]
fn short_runs_of_every_algorithm_and_profile_are_unchanged() {
    let root: PathBuf = std::env::temp_dir().join(format!("agents-golden-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    let mut actual = Vec::new();
    for profile in ["paper", "paper-filled", "released", "modern"] {
        for task in ["pendulum", "hopper"] {
            for &algo in Algo::ALL {
                let dir = root.join(profile).join(task).join(algo.as_str());
                actual.push((
                    profile,
                    task,
                    algo.as_str(),
                    run_hash(profile, task, algo, &dir),
                ));
            }
        }
    }
    let _ = std::fs::remove_dir_all(&root);
    let table: String = actual
        .iter()
        .map(|(p, t, a, h)| format!("    (\"{p}\", \"{t}\", \"{a}\", 0x{h:016x}),\n"))
        .collect();
    let expected: Vec<(&str, &str, &str, u64)> = GOLDEN.to_vec();
    assert_eq!(
        actual, expected,
        "a training result changed; if that is intended, the new table is:\n{table}"
    );
}
