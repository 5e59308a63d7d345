//! Env steps per second of `envs::pool::EnvPool` for Hopper, Ant and Humanoid at N = 8 and 32 envs, with one
//! worker thread and with one per core, and the pool's per-batch overhead against a plain loop over single envs.
//!
//! Every configuration steps the same batch of pseudo-random actions (fixed, inside the action space) with
//! Gymnasium's time limits and autoreset, so the pool's own work (checks, chunking, fork-join, autoreset copies) is
//! included. Criterion reports each group's throughput in env steps (elements) per second; after the groups, a table
//! prints steps/s per configuration from its own timing, and a second table compares the pool at one thread with a
//! plain loop of `Env::step` + reset over the same envs (same actions), on Pendulum (where stepping is so cheap that
//! the pool's per-batch cost shows) and on Hopper, as microseconds per batch, with the pool on every core beside it.
//!
//! `cargo bench -p envs --bench pool` (add `-- --measurement-time 1 --warm-up-time 0.5` for a quick run). Figures are
//! only meaningful on an otherwise idle machine.

use std::hint::black_box;
use std::time::{Duration, Instant};

use criterion::{Criterion, Throughput, criterion_group};
use envs::pool::{Batch, EnvPool};
use envs::{Env, Task};

/// Distinct batches of actions cycled through.
const ACTION_BATCHES: usize = 64;

fn actions(pool: &EnvPool, batches: usize) -> Vec<Vec<f64>> {
    let space = pool.action_space();
    let (low, high) = (space.low(), space.high());
    (0..batches)
        .map(|t| {
            (0..pool.num_envs() * pool.act_dim())
                .map(|k| {
                    let i = k % pool.act_dim();
                    let u = 0.5 + 0.5 * ((t * 131 + k * 71) as f64 * 0.37).sin();
                    low[i] + (high[i] - low[i]) * u
                })
                .collect()
        })
        .collect()
}

struct Run {
    pool: EnvPool,
    batch: Batch,
    actions: Vec<Vec<f64>>,
}

impl Run {
    fn new(task: Task, num_envs: usize, threads: usize) -> Self {
        let mut pool = EnvPool::new(task, num_envs, threads).expect("pool");
        let mut batch = Batch::new(&pool);
        pool.reset(Some(0), batch.obs_mut()).expect("reset");
        let actions = actions(&pool, ACTION_BATCHES);
        Run {
            pool,
            batch,
            actions,
        }
    }

    /// Steps `batches` batches.
    fn run(&mut self, batches: u64) -> Duration {
        let begin = Instant::now();
        for t in 0..batches as usize {
            self.pool
                .step(&self.actions[t % ACTION_BATCHES], self.batch.view_mut())
                .expect("step");
            black_box(self.batch.rewards()[0]);
        }
        begin.elapsed()
    }
}

/// The same envs (built as the pool builds them, seeded as it seeds them) stepped in a plain loop.
struct PlainLoop {
    envs: Vec<Box<dyn Env + Send>>,
    obs: Vec<f64>,
    actions: Vec<Vec<f64>>,
}

impl PlainLoop {
    fn new(task: Task, num_envs: usize, actions: Vec<Vec<f64>>) -> Self {
        let mut envs: Vec<_> = (0..num_envs)
            .map(|_| envs::make(task).expect("env"))
            .collect();
        for (i, env) in envs.iter_mut().enumerate() {
            env.reset(Some(envs::pool::env_seed(0, i)));
        }
        let obs = vec![0.0; num_envs * task.spec().obs_dim];
        PlainLoop { envs, obs, actions }
    }

    fn run(&mut self, batches: u64) -> Duration {
        let obs_dim = self.obs.len() / self.envs.len();
        let act_dim = self.actions[0].len() / self.envs.len();
        let begin = Instant::now();
        for t in 0..batches as usize {
            let actions = &self.actions[t % ACTION_BATCHES];
            for ((env, action), row) in self
                .envs
                .iter_mut()
                .zip(actions.chunks_exact(act_dim))
                .zip(self.obs.chunks_exact_mut(obs_dim))
            {
                let step = env.step(action).expect("step");
                let done = step.terminated || step.truncated;
                black_box(step.reward);
                row.copy_from_slice(step.obs);
                if done {
                    row.copy_from_slice(env.reset(None));
                }
            }
        }
        begin.elapsed()
    }
}

fn all_cores() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

fn configurations() -> Vec<(Task, usize, usize)> {
    let mut configs = Vec::new();
    for task in [Task::Hopper, Task::Ant, Task::Humanoid] {
        for num_envs in [8, 32] {
            configs.push((task, num_envs, 1));
            if all_cores() > 1 {
                configs.push((task, num_envs, all_cores()));
            }
        }
    }
    configs
}

fn bench_pool(c: &mut Criterion) {
    for (task, num_envs, threads) in configurations() {
        let mut group = c.benchmark_group(format!("pool/{task}"));
        group.throughput(Throughput::Elements(num_envs as u64));
        let mut run = Run::new(task, num_envs, threads);
        group.bench_function(format!("n{num_envs}_t{threads}"), |b| {
            b.iter_custom(|batches| run.run(batches))
        });
        group.finish();
    }
}

/// Batches per measurement of the printed tables: enough for many episode ends at the time limits in use.
fn table_batches(task: Task) -> u64 {
    match task {
        Task::Pendulum => 20_000,
        Task::Humanoid => 100,
        _ => 400,
    }
}

fn print_tables() {
    println!();
    println!("| task | N | threads | env steps/s |");
    println!("|---|---|---|---|");
    for (task, num_envs, threads) in configurations() {
        let mut run = Run::new(task, num_envs, threads);
        let batches = table_batches(task);
        run.run(batches / 4);
        let elapsed = run.run(batches);
        println!(
            "| {task} | {num_envs} | {threads} | {:.0} |",
            (batches * num_envs as u64) as f64 / elapsed.as_secs_f64()
        );
    }

    // Pairs of pool (one thread) and plain loop, alternating, so both see the same load; the median difference
    // per batch is the pool's overhead. The last column, the pool on every core, shows on Pendulum (sub-microsecond
    // steps) what one fork-join of the worker threads costs per batch.
    const PAIRS: usize = 21;
    println!();
    println!(
        "| task | N | plain loop µs/batch | pool (1 thread) µs/batch | overhead µs/batch (median of {PAIRS} pairs) | pool ({} threads) µs/batch |",
        all_cores()
    );
    println!("|---|---|---|---|---|---|");
    for (task, num_envs) in [(Task::Pendulum, 8), (Task::Hopper, 8)] {
        let mut run = Run::new(task, num_envs, 1);
        let mut plain = PlainLoop::new(task, num_envs, run.actions.clone());
        let mut multi = Run::new(task, num_envs, all_cores());
        let batches = table_batches(task) / 4;
        run.run(batches);
        plain.run(batches);
        multi.run(batches);
        let (mut total_pool, mut total_plain, mut total_multi) =
            (Duration::ZERO, Duration::ZERO, Duration::ZERO);
        let mut diffs = Vec::with_capacity(PAIRS);
        for pair in 0..PAIRS {
            let (p, l) = if pair % 2 == 0 {
                let p = run.run(batches);
                (p, plain.run(batches))
            } else {
                let l = plain.run(batches);
                (run.run(batches), l)
            };
            total_pool += p;
            total_plain += l;
            total_multi += multi.run(batches);
            diffs.push((p.as_secs_f64() - l.as_secs_f64()) / batches as f64);
        }
        diffs.sort_by(f64::total_cmp);
        let per_batch = |d: Duration| 1e6 * d.as_secs_f64() / (PAIRS as u64 * batches) as f64;
        println!(
            "| {task} | {num_envs} | {:.2} | {:.2} | {:.3} | {:.2} |",
            per_batch(total_plain),
            per_batch(total_pool),
            1e6 * diffs[PAIRS / 2],
            per_batch(total_multi)
        );
    }
}

criterion_group!(benches, bench_pool);

fn main() {
    benches();
    print_tables();
    Criterion::default().configure_from_args().final_summary();
}
