//! Collection from several environments at once (`run.num_envs` > 1, only under the `rollout` trigger): an
//! [`EnvPool`] stepped as one batch, one batched policy forward per step (an N-row matrix through the actor), and a
//! rollout of `update.batch_size` steps per env, stored env by env so that advantages are estimated per env.
//!
//! **Order.** Everything that is not the env step itself runs on the training thread in env order: the action noise
//! is drawn row by row (env 0's dimensions first), and after each step the rows are processed in env order (the
//! observation statistics updated, rewards scaled, episodes written to `episodes.csv`, each transition counted as
//! one env step). The pool's own results do not depend on its number of threads, so nothing does.
//!
//! **Normalisation.** One set of observation and reward-scaling statistics for all envs (Stable-Baselines3's
//! `VecNormalize`), each env with its own running discounted return (Gymnasium's `NormalizeReward` per env).
//!
//! **Resume.** A checkpoint stores, per env, the RNG before its running episode's reset and the actions since
//! ([`EnvProgress`]); [`EnvPool::restore`] replays them, as the one-env run replays its episode.

use envs::EnvRng;
use envs::pool::{Batch, EnvPool};
use nn::ForwardCache;

use crate::error::{AgentError, Result};
use crate::trainer::{Rollout, sample_action};
use runs::{EpisodeRow, files};

use super::super::folder::{EnvProgress, EpisodeProgress};
use super::{Runner, clip_to_box};

/// The envs of a run with `run.num_envs` > 1, their progress and the collection's buffers.
pub(in crate::run) struct PoolRun {
    pool: EnvPool,
    batch: Batch,
    /// Each env's running episode and reward-scaling return (what a checkpoint stores).
    pub(in crate::run) envs: Vec<EnvProgress>,
    /// Each env's transitions since the last update.
    segments: Vec<Rollout>,
    /// Which envs' episodes ended in the last step.
    ended: Vec<bool>,
    cache: ForwardCache,
    obs_f32: Vec<f32>,
    next_f32: Vec<f32>,
    mean: Vec<f64>,
    log_std: Vec<f64>,
    action: Vec<f64>,
    env_action: Vec<f64>,
}

impl PoolRun {
    /// `pool` (not yet reset) with every env at the start of an episode from the RNG `rngs[i]`
    /// ([`Runner::start_pool`] resets them), or with the checkpointed `envs` ([`Runner::replay_pool`] replays them).
    pub(in crate::run) fn new(pool: EnvPool, envs: Vec<EnvProgress>) -> Result<Self> {
        let n = pool.num_envs();
        if envs.len() != n {
            return Err(AgentError::Shape {
                what: "env progress entries of a pool".into(),
                expected: n,
                got: envs.len(),
            });
        }
        let (obs_dim, act_dim) = (pool.obs_dim(), pool.act_dim());
        Ok(Self {
            batch: Batch::new(&pool),
            envs,
            segments: (0..n).map(|_| Rollout::new(obs_dim, act_dim)).collect(),
            ended: vec![false; n],
            cache: ForwardCache::new(),
            obs_f32: vec![0.0; n * obs_dim],
            next_f32: vec![0.0; obs_dim],
            mean: vec![0.0; n * act_dim],
            log_std: vec![0.0; n * act_dim],
            action: vec![0.0; n * act_dim],
            env_action: vec![0.0; n * act_dim],
            pool,
        })
    }

    /// Progress entries for `n` envs at the start of their first episode, env i from `EnvRng::new(kind, seeds[i])`.
    pub(in crate::run) fn fresh_progress(
        kind: envs::RngKind,
        seeds: impl Iterator<Item = u64>,
    ) -> Vec<EnvProgress> {
        seeds
            .map(|seed| EnvProgress {
                episode: EpisodeProgress {
                    start_rng: EnvRng::new(kind, seed),
                    actions: Vec::new(),
                    ret: 0.0,
                    len: 0,
                },
                reward_return: 0.0,
            })
            .collect()
    }
}

fn pool_error(e: envs::pool::PoolError) -> AgentError {
    AgentError::Env(e.to_string())
}

impl Runner {
    fn pool_run(&mut self) -> Result<&mut PoolRun> {
        self.state.pool.as_mut().ok_or_else(|| AgentError::Shape {
            what: "environment pool of a run with run.num_envs > 1".into(),
            expected: self.config.run.num_envs as usize,
            got: 1,
        })
    }

    /// Resets every env of the pool from its progress entry's RNG and counts the first observations, in env order.
    pub(super) fn start_pool(&mut self) -> Result<()> {
        self.restore_pool()?;
        let obs_dim = self.facts.obs_dim;
        let Some(run) = self.state.pool.as_ref() else {
            return Ok(());
        };
        for row in run.batch.obs().chunks_exact(obs_dim) {
            self.check_obs(row)?;
            self.state.obs_norm.update(row);
        }
        Ok(())
    }

    /// Brings every env of the pool back to its checkpointed point (reset with the saved RNG, replay); the
    /// observation statistics are the checkpoint's, not re-updated.
    pub(super) fn replay_pool(&mut self) -> Result<()> {
        self.restore_pool().map_err(|e| match e {
            AgentError::Env(reason) => AgentError::Checkpoint {
                path: self.out_dir.join(files::CHECKPOINT),
                reason: format!("restoring the environments: {reason}"),
            },
            other => other,
        })
    }

    fn restore_pool(&mut self) -> Result<()> {
        let run = self.pool_run()?;
        let episodes: Vec<(EnvRng, &[f64])> = run
            .envs
            .iter()
            .map(|e| (e.episode.start_rng.clone(), e.episode.actions.as_slice()))
            .collect();
        run.pool
            .restore(&episodes, run.batch.obs_mut())
            .map_err(pool_error)
    }

    /// Collects `update.batch_size` steps of every env (fewer when the budget is spent first) into `rollout`, env
    /// by env. Returns with `finished_returns` holding the returns of the episodes that ended.
    pub(super) fn collect_pool(
        &mut self,
        rollout: &mut Rollout,
        finished_returns: &mut Vec<f64>,
    ) -> Result<()> {
        let Some(mut run) = self.state.pool.take() else {
            return Err(AgentError::Shape {
                what: "environment pool of a run with run.num_envs > 1".into(),
                expected: self.config.run.num_envs as usize,
                got: 1,
            });
        };
        // Put back even when collecting fails, so that the state stays whole.
        let result = self.collect_into(&mut run, rollout, finished_returns);
        self.state.pool = Some(run);
        result
    }

    /// The collection loop: act in every env, step the pool, record every env's transition in env order, until each
    /// env has `update.batch_size` steps or the budget is spent; then close the segments into `rollout`.
    fn collect_into(
        &mut self,
        run: &mut PoolRun,
        rollout: &mut Rollout,
        finished_returns: &mut Vec<f64>,
    ) -> Result<()> {
        for segment in &mut run.segments {
            segment.clear();
        }
        let batch_size = self.config.update.batch_size;
        let mut steps = 0;
        loop {
            self.act(run)?;
            run.pool
                .step(&run.env_action, run.batch.view_mut())
                .map_err(pool_error)?;
            for i in 0..run.pool.num_envs() {
                self.record_transition(run, i, finished_returns)?;
            }
            steps += 1;
            let budget_hit = self.finished();
            // The next episodes' first observations count, as with one env, unless the run ends here.
            if !budget_hit {
                self.count_first_observations(run)?;
            }
            if budget_hit || steps >= batch_size {
                self.close_segments(run, rollout);
                return Ok(());
            }
        }
    }

    /// The actions for the pool's current observations: normalised, one batched actor forward, the noise drawn row
    /// by row in env order, and the env's copy clipped to the box when the configuration asks.
    fn act(&mut self, run: &mut PoolRun) -> Result<()> {
        let (obs_dim, act_dim) = (run.pool.obs_dim(), run.pool.act_dim());
        for (row, out) in run
            .batch
            .obs()
            .chunks_exact(obs_dim)
            .zip(run.obs_f32.chunks_exact_mut(obs_dim))
        {
            self.state.obs_norm.apply(row, out);
        }
        self.state.agent.policy().forward(
            &run.obs_f32,
            run.pool.num_envs(),
            &mut run.cache,
            &mut run.mean,
            &mut run.log_std,
        )?;
        for ((mean, log_std), action) in run
            .mean
            .chunks_exact(act_dim)
            .zip(run.log_std.chunks_exact(act_dim))
            .zip(run.action.chunks_exact_mut(act_dim))
        {
            sample_action(&mut self.state.train_rng, mean, log_std, action)?;
        }
        run.env_action.copy_from_slice(&run.action);
        if self.config.policy.clip_actions {
            for a in run.env_action.chunks_exact_mut(act_dim) {
                clip_to_box(a, &self.low, &self.high);
            }
        }
        Ok(())
    }

    /// Env `i`'s part of the last step: its observation counted, its reward scaled, the transition stored in its
    /// segment (with a bootstrap observation at a truncation), its episode extended, and ended if it ended.
    fn record_transition(
        &mut self,
        run: &mut PoolRun,
        i: usize,
        finished_returns: &mut Vec<f64>,
    ) -> Result<()> {
        let (obs_dim, act_dim) = (run.pool.obs_dim(), run.pool.act_dim());
        let reward = run.batch.rewards()[i];
        let terminated = run.batch.terminated()[i];
        let truncated = run.batch.truncated()[i];
        let ended = terminated || truncated;
        run.ended[i] = ended;
        // After an autoreset the step's own observation is the final one; the row holds the next episode's.
        let stepped = if ended {
            run.batch.final_obs_row(i)
        } else {
            run.batch.obs_row(i)
        };
        self.check_reward(reward)?;
        self.check_obs(stepped)?;
        self.state.obs_norm.update(stepped);
        let progress = &mut run.envs[i];
        let scaled =
            self.state
                .reward_scaler
                .scale_with_return(&mut progress.reward_return, reward, ended);
        let rows = i * obs_dim..(i + 1) * obs_dim;
        let acts = i * act_dim..(i + 1) * act_dim;
        let segment = &mut run.segments[i];
        segment.push(
            &run.obs_f32[rows],
            &run.action[acts.clone()],
            scaled,
            terminated,
            truncated,
        );
        progress
            .episode
            .actions
            .extend_from_slice(&run.env_action[acts]);
        progress.episode.ret += reward;
        progress.episode.len += 1;
        self.state.env_steps += 1;
        if truncated && !terminated {
            self.state.obs_norm.apply(stepped, &mut run.next_f32);
            segment.push_bootstrap(&run.next_f32);
        }
        if ended {
            self.end_episode(run, i, terminated, finished_returns)?;
        }
        Ok(())
    }

    /// Env `i`'s episode ended in the last step: its `episodes.csv` row and return, and its progress restarted from
    /// the RNG the pool reset it with.
    fn end_episode(
        &mut self,
        run: &mut PoolRun,
        i: usize,
        terminated: bool,
        finished_returns: &mut Vec<f64>,
    ) -> Result<()> {
        let progress = &mut run.envs[i];
        let row = EpisodeRow {
            episode: self.state.episodes,
            env_steps: self.state.env_steps,
            ret: progress.episode.ret,
            length: progress.episode.len,
            terminated,
        };
        self.state.episodes_csv.push(&row)?;
        finished_returns.push(progress.episode.ret);
        self.last_return = Some(progress.episode.ret);
        self.state.episodes += 1;
        // The pool reset the env already; its next episode started from the RNG it had just before.
        let start_rng =
            run.pool
                .episode_start_rng(i)
                .cloned()
                .ok_or_else(|| AgentError::Shape {
                    what: "environment pool's envs".into(),
                    expected: run.pool.num_envs(),
                    got: i,
                })?;
        progress.episode = EpisodeProgress {
            start_rng,
            actions: Vec::new(),
            ret: 0.0,
            len: 0,
        };
        Ok(())
    }

    /// The first observations of the episodes the pool started in the last step, counted in env order.
    fn count_first_observations(&mut self, run: &PoolRun) -> Result<()> {
        for i in (0..run.pool.num_envs()).filter(|&i| run.ended[i]) {
            let first = run.batch.obs_row(i);
            self.check_obs(first)?;
            self.state.obs_norm.update(first);
        }
        Ok(())
    }

    /// Every env's segment, with the bootstrap observation of an env whose episode runs on, appended to `rollout`.
    fn close_segments(&mut self, run: &mut PoolRun, rollout: &mut Rollout) {
        for (i, segment) in run.segments.iter_mut().enumerate() {
            if !run.ended[i] {
                self.state
                    .obs_norm
                    .apply(run.batch.obs_row(i), &mut run.next_f32);
                segment.push_bootstrap(&run.next_f32);
            }
            rollout.append_segment(segment);
        }
    }
}

#[cfg(test)]
mod tests {
    use std::panic::{AssertUnwindSafe, catch_unwind};
    use std::path::Path;

    use crate::config::{Algo, Config};
    use crate::run::folder::{RunState, encode_state, load_state, save_state};
    use crate::run::{files, scratch, test_config, train_with_threads};

    /// `modern` on `task` with 4 envs, 64 steps per env per update (batches of 256), 5 updates, a checkpoint every 2.
    fn four_envs(task: &str, algo: Algo) -> Config {
        test_config(
            "modern",
            task,
            algo,
            0,
            &[
                ("run.num_envs", "4"),
                ("run.budget", "1280"),
                ("update.batch_size", "64"),
                ("update.minibatch_size", "64"),
                ("run.checkpoint_every", "2"),
                ("eval.episodes", "2"),
            ],
        )
    }

    fn read(path: &Path) -> Vec<u8> {
        std::fs::read(path).unwrap()
    }

    /// metrics.csv without its last column (wall time).
    fn metrics_without_wall_time(dir: &Path) -> Vec<String> {
        String::from_utf8(read(&dir.join(files::METRICS)))
            .unwrap()
            .lines()
            .map(|l| l.rsplit_once(',').map_or(l, |(head, _)| head).to_owned())
            .collect()
    }

    /// The checkpoint's bytes with its two clock readings (wall and CPU time) zeroed: everything else must match.
    fn checkpoint_without_times(dir: &Path) -> Vec<u8> {
        let mut state = load_state(&dir.join(files::CHECKPOINT)).unwrap();
        assert!(state.pool_envs.as_ref().is_some_and(|e| e.len() == 4));
        assert!(
            encode_state(&state).unwrap() == read(&dir.join(files::CHECKPOINT)),
            "encode_state gives the bytes save_state wrote (a pool)"
        );
        state.wall_time_s = 0.0;
        state.cpu_time_s = None;
        encode_state(&state).unwrap()
    }

    /// The mean, standard deviation and number of the env actions of the episodes in progress in a pool run's
    /// checkpointed state, over every env and step.
    fn in_progress_action_moments(state: &RunState) -> (f64, f64, usize) {
        let actions: Vec<f64> = state
            .pool_envs
            .as_ref()
            .unwrap()
            .iter()
            .flat_map(|e| e.episode.actions.iter().copied())
            .collect();
        let n = actions.len() as f64;
        let mean = actions.iter().sum::<f64>() / n;
        let var = actions.iter().map(|a| (a - mean).powi(2)).sum::<f64>() / (n - 1.0);
        (mean, var.sqrt(), actions.len())
    }

    fn assert_same_files(a: &Path, b: &Path, label: &str) {
        assert_eq!(
            metrics_without_wall_time(a),
            metrics_without_wall_time(b),
            "{label}: metrics.csv"
        );
        for file in [files::EPISODES, files::EVAL, files::CONFIG] {
            assert!(
                read(&a.join(file)) == read(&b.join(file)),
                "{label}: {file}"
            );
        }
        assert!(
            checkpoint_without_times(a) == checkpoint_without_times(b),
            "{label}: checkpoint.bin"
        );
    }

    /// N = 4 envs on T = 1 and T = 2 threads give the same metrics.csv (wall time aside), episodes.csv, eval.json
    /// and checkpoint (clock readings aside), on Pendulum and on Hopper (terminations end the envs' episodes at
    /// different steps). And N = 4 is not N = 1 under another name: the episodes differ, so the comparison can fail.
    #[test]
    fn threads_change_no_file() {
        for task in ["pendulum", "hopper"] {
            let config = four_envs(task, Algo::PPO_CLIP);
            let (one, two) = (
                scratch(&format!("batched-t1-{task}")),
                scratch(&format!("batched-t2-{task}")),
            );
            train_with_threads(&config, &one, 1, |_| {}).unwrap();
            let summary = train_with_threads(&config, &two, 2, |_| {}).unwrap();
            assert_eq!(summary.info.updates, Some(5), "{task}");
            assert_eq!(summary.info.env_steps, Some(1280), "{task}");
            assert_same_files(&one, &two, task);
            // A pool checkpoint's bytes in memory read as its file does: finished (before, they were read from a
            // file named "<memory>").
            assert!(
                crate::run::checkpoint_bytes_finished(&read(&one.join(files::CHECKPOINT))).unwrap()
            );
            if task == "pendulum" {
                // The actions are the policy's draws: N(μ ≈ 0, σ ≈ 1) clipped to Pendulum's [-2, 2]. σ starts at 1
                // (log σ = 0) and 200 Adam steps of 3e-4 move log σ by at most 0.06; clipping at 2σ lowers the sd by
                // under 4 %; the sample sd of 480 draws has a standard error of 0.032 and its mean 0.046. Measured:
                // mean 0.0086, sd 0.995. All-zero actions (the pool acting without the policy) fail it.
                let state = load_state(&one.join(files::CHECKPOINT)).unwrap();
                let (mean, sd, n) = in_progress_action_moments(&state);
                assert_eq!(n, 4 * 120, "each env 120 steps into its second episode");
                assert!(
                    mean.abs() < 0.25 && (0.8..1.2).contains(&sd),
                    "mean {mean}, sd {sd}"
                );
                // Every env finished one 200-step episode. A Pendulum reward is −(θ² + 0.1·θ̇² + 0.001·u²) with
                // |θ| ≤ π, |θ̇| ≤ 8 and |u| ≤ 2, so in [−16.2736, 0]: a return lies in [−3254.7, 0].
                let episodes = runs::read_episodes(&one.join(files::EPISODES)).unwrap();
                assert_eq!(episodes.len(), 4);
                for (k, e) in episodes.iter().enumerate() {
                    // Numbered in the order they ended: env order within the pool's 200th step, whose env k is the
                    // run's env step 199 × 4 + k + 1.
                    let k = k as u64;
                    assert_eq!((e.episode, e.env_steps), (k, 797 + k), "{e:?}");
                    assert_eq!(e.length, 200);
                    assert!((-3254.7..0.0).contains(&e.ret), "{e:?}");
                }
                // The observation statistics count every step's observation and every episode's first: 1280 steps,
                // 4 first resets and 4 at step 200, on the initial count of 10⁻⁴ (summed in f64: 10⁻⁹ is loose).
                let count = state.obs_norm.stats().count();
                assert!((count - (1e-4 + 1288.0)).abs() < 1e-9, "count {count}");
            }
            let config_text = String::from_utf8(read(&one.join(files::CONFIG))).unwrap();
            assert!(config_text.contains("num_envs = 4"), "{config_text}");

            let mut single = config.clone();
            single.run.num_envs = 1;
            single.update.batch_size = 256;
            let alone = scratch(&format!("batched-n1-{task}"));
            train_with_threads(&single, &alone, 2, |_| {}).unwrap();
            assert!(read(&alone.join(files::EPISODES)) != read(&one.join(files::EPISODES)));
            let alone_text = String::from_utf8(read(&alone.join(files::CONFIG))).unwrap();
            assert!(!alone_text.contains("num_envs"), "{alone_text}");
            for dir in [one, two, alone] {
                std::fs::remove_dir_all(dir).unwrap();
            }
        }
    }

    /// A 4-env run that crashes after update 3 (one row past the checkpoint after update 2, which falls inside every
    /// env's episode on Pendulum: 128 steps per env of 200-step episodes; on Hopper terminations end the envs'
    /// episodes at different steps) and is resumed, on 2 threads, gives the uninterrupted run's files.
    #[test]
    fn resume_mid_rollout_equals_uninterrupted() {
        for (task, algo) in [("pendulum", Algo::PPO_KL), ("hopper", Algo::PPO_CIM)] {
            let config = four_envs(task, algo);
            let straight = scratch(&format!("batched-straight-{task}"));
            train_with_threads(&config, &straight, 1, |_| {}).unwrap();
            let resumed = scratch(&format!("batched-resumed-{task}"));
            let crashed = catch_unwind(AssertUnwindSafe(|| {
                train_with_threads(&config, &resumed, 2, |p| {
                    assert!(p.updates != 3, "simulated crash")
                })
            }));
            assert!(crashed.is_err(), "{task}: the run crashed after update 3");
            let state = load_state(&resumed.join(files::CHECKPOINT)).unwrap();
            assert_eq!(state.updates, 2);
            let envs = state.pool_envs.expect("a 4-env checkpoint holds every env");
            assert!(
                envs.iter().any(|e| e.episode.len > 0),
                "{task}: mid-episode"
            );
            // A checkpoint that holds another number of envs' progress than the run has is refused naming both
            // (cargo-mutants: restoring it anyway, the guard → true, survived); the intact one then resumes.
            let path = resumed.join(files::CHECKPOINT);
            let intact = read(&path);
            let mut short = load_state(&path).unwrap();
            short.pool_envs.as_mut().unwrap().pop();
            save_state(&path, &short).unwrap();
            let e = train_with_threads(&config, &resumed, 2, |_| {}).unwrap_err();
            assert!(
                e.to_string()
                    .contains("it holds 3 environments' progress, the run has 4"),
                "{e}"
            );
            std::fs::write(&path, intact).unwrap();
            let again = train_with_threads(&config, &resumed, 2, |_| {}).unwrap();
            assert!(again.resumed);
            assert_same_files(&straight, &resumed, task);
            std::fs::remove_dir_all(straight).unwrap();
            std::fs::remove_dir_all(resumed).unwrap();
        }
    }
}
