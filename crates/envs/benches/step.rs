//! Environment steps per second for each MuJoCo task (the whole v4 suite, `Task::SUITE`) next to the raw
//! `mj_step` rate on the same model (÷ frame_skip), measured in the same run.
//!
//! Both loops replay the same 200-step episode from the same initial state
//! (seeded reset, fixed pseudo-random actions), restarting the episode after
//! 200 steps, so they simulate the same trajectories with the same contacts.
//! The raw loop is `ctrl = a; mj_step × frame_skip` only; the env loop is
//! `Env::step` (validation, the same physics, `mj_rnePostConstraint`,
//! observation, reward, instability checks). Ratio = env rate ÷ raw rate;
//! the goal is ≥ 95 %.
//!
//! `cargo bench -p envs --bench step` (criterion groups, then the ratio table).

use std::hint::black_box;
use std::sync::Arc;
use std::time::{Duration, Instant};

use criterion::{Criterion, criterion_group};
use envs::mujoco::{Data, Model, MujocoEnv, State, shared_model};
use envs::{Env, Task};

const EPISODE: usize = 200;

struct Fixture {
    model: Arc<Model>,
    start: State,
    actions: Vec<Vec<f64>>,
    frame_skip: usize,
}

fn fixture(task: Task) -> Fixture {
    let model = shared_model(task).expect("model");
    let mut env = MujocoEnv::with_model(task, Arc::clone(&model)).expect("env");
    env.reset(Some(0));
    let start = env.get_state();
    let low = env.action_space().low().to_vec();
    let high = env.action_space().high().to_vec();
    let actions = (0..EPISODE)
        .map(|t| {
            (0..low.len())
                .map(|i| {
                    let u = 0.5 + 0.5 * ((t * 131 + i * 71) as f64 * 0.37).sin();
                    low[i] + (high[i] - low[i]) * u
                })
                .collect()
        })
        .collect();
    Fixture {
        model,
        start,
        actions,
        frame_skip: task.spec().frame_skip,
    }
}

/// One environment with its episode loop.
struct EnvLoop {
    env: MujocoEnv,
}

impl EnvLoop {
    fn new(task: Task, fx: &Fixture) -> Self {
        EnvLoop {
            env: MujocoEnv::with_model(task, Arc::clone(&fx.model)).expect("env"),
        }
    }

    /// Runs `steps` steps in episodes of at most `EPISODE` steps.
    fn run(&mut self, fx: &Fixture, steps: usize) -> Duration {
        let begin = Instant::now();
        let mut t = 0;
        while t < steps {
            self.env
                .set_state(&fx.start.qpos, &fx.start.qvel)
                .expect("state");
            for action in fx.actions.iter().take(steps - t) {
                let step = self.env.step(action).expect("step");
                black_box(step.reward);
                t += 1;
            }
        }
        begin.elapsed()
    }
}

/// Bare `mjData` with the same episode loop.
struct RawLoop {
    data: Data,
    frame_skip: usize,
}

impl RawLoop {
    fn new(fx: &Fixture) -> Self {
        RawLoop {
            data: Data::new(Arc::clone(&fx.model)).expect("data"),
            frame_skip: fx.frame_skip,
        }
    }

    fn run(&mut self, fx: &Fixture, steps: usize) -> Duration {
        let begin = Instant::now();
        let mut t = 0;
        while t < steps {
            self.data.reset();
            self.data.qpos_mut().copy_from_slice(&fx.start.qpos);
            self.data.qvel_mut().copy_from_slice(&fx.start.qvel);
            self.data.forward();
            for action in fx.actions.iter().take(steps - t) {
                self.data.ctrl_mut().copy_from_slice(action);
                self.data.step(self.frame_skip);
                black_box(self.data.qpos()[0]);
                t += 1;
            }
        }
        begin.elapsed()
    }
}

fn bench_steps(c: &mut Criterion) {
    for task in Task::SUITE {
        let fx = fixture(task);
        let mut group = c.benchmark_group(task.name());
        let mut env = EnvLoop::new(task, &fx);
        group.bench_function("env_step", |b| {
            b.iter_custom(|iters| env.run(&fx, iters as usize))
        });
        let mut raw = RawLoop::new(&fx);
        group.bench_function("raw_mj_step_x_frame_skip", |b| {
            b.iter_custom(|iters| raw.run(&fx, iters as usize))
        });
        group.finish();
    }
}

/// Paired measurement: one episode of each loop back to back, many times, so
/// that both see the same machine load; the median of the per-pair rate
/// ratios is reported (robust to load spikes on a shared machine), with the
/// total rates beside it.
fn print_ratios() {
    const PAIRS: usize = 60;
    println!();
    println!(
        "| task | env steps/s | raw mj_step/s ÷ frame_skip | ratio (median of {PAIRS} pairs) |"
    );
    println!("|---|---|---|---|");
    for task in Task::SUITE {
        let fx = fixture(task);
        let mut env = EnvLoop::new(task, &fx);
        let mut raw = RawLoop::new(&fx);
        env.run(&fx, 2 * EPISODE);
        raw.run(&fx, 2 * EPISODE);
        let (mut total_env, mut total_raw) = (Duration::ZERO, Duration::ZERO);
        let mut ratios = Vec::with_capacity(PAIRS);
        for pair in 0..PAIRS {
            // Alternate which loop goes first.
            let (e, r) = if pair % 2 == 0 {
                let e = env.run(&fx, EPISODE);
                (e, raw.run(&fx, EPISODE))
            } else {
                let r = raw.run(&fx, EPISODE);
                (env.run(&fx, EPISODE), r)
            };
            total_env += e;
            total_raw += r;
            ratios.push(r.as_secs_f64() / e.as_secs_f64());
        }
        ratios.sort_by(f64::total_cmp);
        let median = ratios[PAIRS / 2];
        let steps = (PAIRS * EPISODE) as f64;
        println!(
            "| {task} | {:.0} | {:.0} | {:.1} % |",
            steps / total_env.as_secs_f64(),
            steps / total_raw.as_secs_f64(),
            100.0 * median
        );
    }
}

criterion_group!(benches, bench_steps);

fn main() {
    benches();
    print_ratios();
    Criterion::default().configure_from_args().final_summary();
}
