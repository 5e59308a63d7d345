//! What the paper prints, in one place: its six tasks (Table 1's order), its five algorithms (Table 3's row order),
//! Table 3 (mean ± std of the test return over 100 episodes) and the tasks' action counts, both as printed (Table 1,
//! with its swapped columns) and as they truly are. The report's claims (`verdicts`) quote the paper's statements
//! and test them against these numbers and the runs.
//!
//! The names are the run-folder names the workspace's registries give them (`envs::Task::MUJOCO`,
//! `agents::config::Algo::TABLE3_ORDER`); the report does not link those crates for two lists, so xtask, which has
//! both, checks in a test that they agree.

/// The six MuJoCo tasks in the paper's order (its Table 1), as run-folder names.
pub const PAPER_TASKS: [&str; 6] = [
    "swimmer", "reacher", "hopper", "walker2d", "ant", "humanoid",
];

/// The five algorithms in the paper's Table 3 row order, as run-folder names.
pub const PAPER_ALGOS: [&str; 5] = ["ppo-kl", "ppo-clip", "ppo-cim", "ppo-cim-1", "ppo-cim-2"];

/// Baselines that have only `run.json` and `eval.json` (not the paper's; see [`crate::BASELINES`]).
pub use crate::BASELINES as BASELINE_ALGOS;

/// The three proposed variants.
pub const CIM_ALGOS: [&str; 3] = ["ppo-cim", "ppo-cim-1", "ppo-cim-2"];

/// A published mean ± std.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Published {
    /// Mean test return.
    pub mean: f64,
    /// Its standard deviation as printed.
    pub std: f64,
}

/// Table 3 of the paper, rows in [`PAPER_ALGOS`] order, columns in [`PAPER_TASKS`] order.
const TABLE3: [[(f64, f64); 6]; 5] = [
    // PPO-KL
    [
        (27.034, 2.61),
        (-60.207, 14.090),
        (206.228, 40.614),
        (107.219, 49.738),
        (-148.112, 125.83),
        (122.136, 43.206),
    ],
    // PPO-Clip
    [
        (29.025, 1.32),
        (-24.666, 10.393),
        (251.151, 41.175),
        (146.158, 42.481),
        (-58.461, 63.174),
        (286.530, 81.952),
    ],
    // PPO-CIM
    [
        (29.211, 1.481),
        (-25.158, 3.001),
        (247.751, 37.251),
        (153.859, 41.503),
        (-51.209, 62.462),
        (268.835, 88.089),
    ],
    // PPO-CIM-1
    [
        (30.538, 1.608),
        (-22.448, 4.086),
        (259.584, 34.118),
        (153.525, 38.799),
        (-57.490, 54.272),
        (261.760, 89.193),
    ],
    // PPO-CIM-2
    [
        (29.978, 2.031),
        (-21.945, 2.657),
        (266.117, 37.856),
        (159.984, 35.778),
        (-54.596, 36.641),
        (260.723, 81.622),
    ],
];

/// The paper's Table 3 value for `(task, algo)`, if it prints one.
pub fn table3(task: &str, algo: &str) -> Option<Published> {
    let row = PAPER_ALGOS.iter().position(|a| *a == algo)?;
    let column = PAPER_TASKS.iter().position(|t| *t == task)?;
    let (mean, std) = TABLE3[row][column];
    Some(Published { mean, std })
}

/// True action counts of the Gymnasium tasks (errata §6): 2, 2, 3, 6, 8, 17.
pub fn true_action_count(task: &str) -> Option<usize> {
    Some(match task {
        "swimmer" | "reacher" => 2,
        "hopper" => 3,
        "walker2d" => 6,
        "ant" => 8,
        "humanoid" => 17,
        "pendulum" => 1,
        _ => return None,
    })
}

/// "Number of actions" as printed in the paper's Table 1 (for four tasks it is the observation size).
pub fn printed_action_count(task: &str) -> Option<usize> {
    Some(match task {
        "swimmer" | "reacher" => 2,
        "hopper" => 11,
        "walker2d" => 17,
        "ant" => 111,
        "humanoid" => 376,
        _ => return None,
    })
}

/// Display name of a task as the paper writes it.
pub fn task_label(task: &str) -> String {
    match task {
        "swimmer" => "Swimmer".into(),
        "reacher" => "Reacher".into(),
        "hopper" => "Hopper".into(),
        "walker2d" => "Walker2d".into(),
        "ant" => "Ant".into(),
        "humanoid" => "Humanoid".into(),
        "pendulum" => "Pendulum".into(),
        other => other.into(),
    }
}

/// Display name of an algorithm as the paper writes it.
pub fn algo_label(algo: &str) -> String {
    match algo {
        "ppo-kl" => "PPO-KL".into(),
        "ppo-clip" => "PPO-Clip".into(),
        "ppo-cim" => "PPO-CIM".into(),
        "ppo-cim-1" => "PPO-CIM-1".into(),
        "ppo-cim-2" => "PPO-CIM-2".into(),
        "random" => "random (baseline)".into(),
        "zero" => "zero action (baseline)".into(),
        other => other.into(),
    }
}

/// Sort key: the paper's order first, unknown names after, alphabetically.
pub fn task_order(task: &str) -> (usize, String) {
    let rank = PAPER_TASKS
        .iter()
        .position(|t| *t == task)
        .unwrap_or(PAPER_TASKS.len());
    (rank, task.to_string())
}

/// Sort key: the paper's algorithms, then the baselines, then unknown names alphabetically.
pub fn algo_order(algo: &str) -> (usize, String) {
    let rank = PAPER_ALGOS
        .iter()
        .chain(&BASELINE_ALGOS)
        .position(|a| *a == algo)
        .unwrap_or(PAPER_ALGOS.len() + BASELINE_ALGOS.len());
    (rank, algo.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table3_lookup_matches_the_printed_table() {
        // Corners and one inner cell, copied from the paper's Table 3.
        assert_eq!(
            table3("swimmer", "ppo-kl"),
            Some(Published {
                mean: 27.034,
                std: 2.61
            })
        );
        assert_eq!(table3("humanoid", "ppo-cim-2").unwrap().mean, 260.723);
        assert_eq!(table3("ant", "ppo-cim").unwrap().std, 62.462);
        assert_eq!(table3("pendulum", "ppo-kl"), None);
        assert_eq!(table3("hopper", "random"), None);
    }

    #[test]
    fn printed_action_counts_are_observation_sizes_for_four_tasks() {
        // Errata §6: the paper's (act, obs) equals Gym's (obs, act) for these four tasks.
        let obs = [
            ("hopper", 11),
            ("walker2d", 17),
            ("ant", 111),
            ("humanoid", 376),
        ];
        for (task, obs_dim) in obs {
            assert_eq!(printed_action_count(task), Some(obs_dim));
            assert!(true_action_count(task).unwrap() < obs_dim);
        }
        let true_counts: Vec<usize> = PAPER_TASKS
            .iter()
            .map(|t| true_action_count(t).unwrap())
            .collect();
        assert_eq!(true_counts, [2, 2, 3, 6, 8, 17]);
    }
}
