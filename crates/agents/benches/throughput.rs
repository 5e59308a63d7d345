//! Training throughput (env steps/s, updates included) beside the raw physics rate, one thread, measured in one run.
//!
//! ```sh
//! cargo bench -p agents --bench throughput            # Hopper and Humanoid, paper + modern profiles
//! cargo bench -p agents --bench throughput -- hopper  # one task
//! ```
//!
//! For each task it measures, back to back on the same thread:
//! - **physics**: `env.step` with uniformly random actions in the box (resetting at episode end), the rate a
//!   learner can never exceed;
//! - **paper**: `agents::run::train` under the `paper` profile for a fixed number of episodes (collection with
//!   single-observation forwards, 10 + 10 full-batch steps per episode, CSV rows; evaluation excluded);
//! - **modern**: the same under `modern` for a fixed number of env steps (2048-step rollouts, 10 epochs of
//!   minibatches of 64).
//!
//! Rates are given both per wall second and per CPU second of this thread (from /proc/thread-self/stat): the
//! machine is shared, and CPU time is what the goals mean ("on one core"). Ratios training/physics are printed.

use std::time::Instant;

use agents::config::Algo;
use envs::{Env, Task};
use rand::{Rng, SeedableRng};

/// CPU seconds (user + system) of the calling thread, from /proc (Linux); NaN elsewhere.
fn thread_cpu_s() -> f64 {
    let Ok(stat) = std::fs::read_to_string("/proc/thread-self/stat") else {
        return f64::NAN;
    };
    // Fields after the parenthesised command name; utime and stime are fields 14 and 15 (1-based), in ticks.
    let Some(rest) = stat.rsplit_once(')').map(|(_, r)| r) else {
        return f64::NAN;
    };
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks = |i: usize| {
        f.get(i)
            .and_then(|v| v.parse::<f64>().ok())
            .unwrap_or(f64::NAN)
    };
    // `rest` starts at field 3 (state), so field k is at index k − 3. USER_HZ is 100 on Linux.
    (ticks(14 - 3) + ticks(15 - 3)) / 100.0
}

struct Rate {
    steps: u64,
    wall_s: f64,
    cpu_s: f64,
}

impl Rate {
    fn per_wall(&self) -> f64 {
        self.steps as f64 / self.wall_s
    }
    fn per_cpu(&self) -> f64 {
        self.steps as f64 / self.cpu_s
    }
}

fn measure(f: impl FnOnce() -> u64) -> Rate {
    let (w, c) = (Instant::now(), thread_cpu_s());
    let steps = f();
    Rate {
        steps,
        wall_s: w.elapsed().as_secs_f64(),
        cpu_s: thread_cpu_s() - c,
    }
}

fn physics(task: Task, steps: u64, cap: usize) -> Rate {
    let mut env = envs::make_with_limit(task, cap).expect("env");
    let n = env.action_space().dim();
    let (low, high) = (
        env.action_space().low().to_vec(),
        env.action_space().high().to_vec(),
    );
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0);
    let mut a = vec![0.0; n];
    env.reset(Some(0));
    measure(|| {
        for _ in 0..steps {
            for k in 0..n {
                a[k] = rng.random_range(low[k]..high[k]);
            }
            let s = env.step(&a).expect("step");
            if s.terminated || s.truncated {
                env.reset(None);
            }
        }
        steps
    })
}

fn train(task: Task, profile: &str, sets: &[(&str, &str)]) -> Rate {
    let sets: Vec<(String, String)> = sets
        .iter()
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect();
    let config = agents::run::resolve_config(profile, task.name(), Algo::PPO_CLIP, 0, None, &sets)
        .expect("config");
    let dir = std::env::temp_dir().join(format!(
        "agents-bench-{}-{profile}-{task}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    let mut steps = 0;
    let (w, c) = (Instant::now(), thread_cpu_s());
    let mut wall_s = 0.0;
    let mut cpu_s = 0.0;
    // The progress callback after the last update marks the end of training (evaluation excluded).
    agents::run::train(&config, &dir, |p| {
        steps = p.env_steps;
        wall_s = w.elapsed().as_secs_f64();
        cpu_s = thread_cpu_s() - c;
    })
    .expect("train");
    let _ = std::fs::remove_dir_all(&dir);
    Rate {
        steps,
        wall_s,
        cpu_s,
    }
}

fn main() {
    let filter: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with('-'))
        .collect();
    let tasks = [
        (Task::Hopper, 300u64, 40_960u64),
        (Task::Humanoid, 100, 8_192),
    ];
    println!(
        "{}",
        std::fs::read_to_string("/proc/loadavg")
            .map(|l| format!("loadavg: {l}"))
            .unwrap_or_default()
    );
    for (task, paper_episodes, modern_steps) in tasks {
        if !filter.is_empty() && !filter.iter().any(|f| f == task.name()) {
            continue;
        }
        let raw = physics(task, 20_000, 120);
        let paper = train(
            task,
            "paper",
            &[
                ("run.budget", &paper_episodes.to_string()),
                ("eval.episodes", "1"),
            ],
        );
        let modern = train(
            task,
            "modern",
            &[
                ("run.budget", &modern_steps.to_string()),
                ("eval.episodes", "1"),
            ],
        );
        println!("{task}:");
        for (name, r) in [
            ("physics (random actions)", &raw),
            ("paper train", &paper),
            ("modern train", &modern),
        ] {
            println!(
                "  {name:<26} {:>8} steps  {:>8.1} s wall {:>8.1} s cpu  {:>9.0} steps/s wall  {:>9.0} steps/s cpu",
                r.steps,
                r.wall_s,
                r.cpu_s,
                r.per_wall(),
                r.per_cpu()
            );
        }
        println!(
            "  ratio train/physics (cpu): paper {:.3}, modern {:.3}",
            paper.per_cpu() / raw.per_cpu(),
            modern.per_cpu() / raw.per_cpu()
        );
    }
}
