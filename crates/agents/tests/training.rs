//! End-to-end runs on the pure-Rust Pendulum: learning, determinism, resume, and every bad input's error.
//!
//! Release-mode timing on the 2-core VM: the learning test ≈ 5–10 s, the rest a few seconds each.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};

use agents::AgentError;
use agents::config::{Algo, Config};
use agents::run::{self, files};
use envs::{BoxSpace, Env, EnvError, EnvRng, Step, Task};
use rand::{Rng, SeedableRng};

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("agents-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn config(profile: &str, algo: Algo, sets: &[(&str, &str)]) -> Config {
    config_on("pendulum", profile, algo, sets)
}

fn config_on(task: &str, profile: &str, algo: Algo, sets: &[(&str, &str)]) -> Config {
    let sets: Vec<(String, String)> = sets
        .iter()
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect();
    run::resolve_config(profile, task, algo, 0, None, &sets).unwrap()
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap()
}

/// metrics.csv without its last column (wall time).
fn metrics_without_wall_time(dir: &Path) -> Vec<String> {
    read(&dir.join(files::METRICS))
        .lines()
        .map(|l| l.rsplit_once(',').map_or(l, |(head, _)| head).to_owned())
        .collect()
}

/// Mean return of uniformly random actions on Pendulum (200-step episodes), seeded.
fn random_policy_return(episodes: usize) -> f64 {
    let mut env = envs::make(Task::Pendulum).unwrap();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(123);
    env.reset(Some(99));
    let mut total = 0.0;
    for _ in 0..episodes {
        env.reset(None);
        loop {
            let a = [rng.random_range(-2.0..2.0)];
            let s = env.step(&a).unwrap();
            total += s.reward;
            if s.terminated || s.truncated {
                break;
            }
        }
    }
    total / episodes as f64
}

/// PPO-Clip under the modern profile, 100 k steps: the deterministic evaluation return must be far above random.
#[test]
fn ppo_clip_modern_learns_pendulum() {
    let dir = tmp("learn-clip");
    let cfg = config(
        "modern",
        Algo::PPO_CLIP,
        &[("run.budget", "100000"), ("eval.episodes", "20")],
    );
    let summary = run::train(&cfg, &dir, |_| {}).unwrap();
    let random = random_policy_return(20);
    // Random ≈ −1200 (Gymnasium's Pendulum); a policy that swings up and balances scores ≈ −150 to −250.
    assert!(random < -900.0, "random policy return {random}");
    assert!(
        summary.eval.mean > random + 600.0 && summary.eval.mean > -500.0,
        "eval {} vs random {random}",
        summary.eval.mean
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

fn episode_returns(dir: &Path) -> Vec<f64> {
    read(&dir.join(files::EPISODES))
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(2).unwrap().parse().unwrap())
        .collect()
}

fn assert_metrics_finite(dir: &Path, label: &str) {
    for line in read(&dir.join(files::METRICS)).lines().skip(1) {
        for (i, cell) in line.split(',').enumerate() {
            if cell.is_empty() {
                continue;
            }
            let v: f64 = cell.parse().unwrap();
            // explained_variance (column 15) is NaN only when the returns have zero variance; not here.
            assert!(v.is_finite(), "{label}: non-finite cell {i} in `{line}`");
        }
    }
}

/// Every other variant trains without NaNs and improves under the modern profile (60 k steps).
#[test]
fn every_variant_trains_and_improves() {
    for algo in [
        Algo::PPO_KL,
        Algo::PPO_CIM,
        Algo::PPO_CIM_1,
        Algo::PPO_CIM_2,
    ] {
        let dir = tmp(&format!("improve-{algo}"));
        let cfg = config(
            "modern",
            algo,
            &[("run.budget", "60000"), ("eval.episodes", "5")],
        );
        run::train(&cfg, &dir, |_| {}).unwrap();
        assert_metrics_finite(&dir, algo.as_str());
        let r = episode_returns(&dir);
        let first = r[..20].iter().sum::<f64>() / 20.0;
        let last = r[r.len() - 20..].iter().sum::<f64>() / 20.0;
        assert!(
            last > first + 200.0,
            "{algo}: first 20 episodes {first}, last 20 {last}"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}

/// The paper and released profiles run every algorithm without NaNs (θ-space and output-space CIM, β adaptation).
#[test]
fn paper_and_released_profiles_run_every_algorithm() {
    for profile in ["paper", "released"] {
        for &algo in Algo::ALL {
            let dir = tmp(&format!("{profile}-{algo}"));
            let cfg = config(
                profile,
                algo,
                &[("run.budget", "12"), ("eval.episodes", "2")],
            );
            let s = run::train(&cfg, &dir, |_| {}).unwrap();
            assert_eq!(s.info.train_episodes, Some(12));
            assert_metrics_finite(&dir, &format!("{profile} {algo}"));
            for f in [
                files::CONFIG,
                files::RUN,
                files::METRICS,
                files::EPISODES,
                files::EVAL,
                files::CHECKPOINT,
            ] {
                assert!(dir.join(f).exists(), "{profile} {algo}: {f} missing");
            }
            std::fs::remove_dir_all(&dir).unwrap();
        }
    }
}

/// Same seed, profile and config ⇒ identical metrics (apart from wall time), episodes and evaluation.
#[test]
fn same_seed_gives_identical_files() {
    let sets = [
        ("run.budget", "3000"),
        ("update.batch_size", "512"),
        ("eval.episodes", "3"),
    ];
    let cfg = config("modern", Algo::PPO_KL, &sets);
    let (a, b) = (tmp("det-a"), tmp("det-b"));
    run::train(&cfg, &a, |_| {}).unwrap();
    run::train(&cfg, &b, |_| {}).unwrap();
    assert_eq!(metrics_without_wall_time(&a), metrics_without_wall_time(&b));
    assert_eq!(
        read(&a.join(files::EPISODES)),
        read(&b.join(files::EPISODES))
    );
    assert_eq!(read(&a.join(files::EVAL)), read(&b.join(files::EVAL)));
    assert_eq!(read(&a.join(files::CONFIG)), read(&b.join(files::CONFIG)));
    // Another seed gives another run.
    let mut other = cfg.clone();
    other.seed = 1;
    let c = tmp("det-c");
    run::train(&other, &c, |_| {}).unwrap();
    assert_ne!(
        read(&a.join(files::EPISODES)),
        read(&c.join(files::EPISODES))
    );
    for d in [a, b, c] {
        std::fs::remove_dir_all(d).unwrap();
    }
}

/// Train N updates straight vs N/2, crash, resume: identical metrics (but wall time) and bit-identical parameters.
fn resume_equals_uninterrupted(profile: &str, algo: Algo, sets: &[(&str, &str)], crash_after: u64) {
    resume_equals_uninterrupted_on("pendulum", profile, algo, sets, crash_after);
}

/// [`resume_equals_uninterrupted`] on `task`; returns the uninterrupted run's metrics.csv lines (wall time cut).
fn resume_equals_uninterrupted_on(
    task: &str,
    profile: &str,
    algo: Algo,
    sets: &[(&str, &str)],
    crash_after: u64,
) -> Vec<String> {
    let cfg = config_on(task, profile, algo, sets);
    // Tests run in parallel: the folder names tell apart every configuration.
    let tag = {
        use std::hash::{Hash, Hasher};
        let mut h = std::collections::hash_map::DefaultHasher::new();
        sets.hash(&mut h);
        format!("{task}-{profile}-{algo}-{:x}", h.finish())
    };
    let straight = tmp(&format!("straight-{tag}"));
    let mut straight_reports = Vec::new();
    run::train(&cfg, &straight, |p| straight_reports.push(p.clone())).unwrap();
    // A fresh run restores nothing.
    assert!(
        straight_reports
            .iter()
            .all(|p| p.restored_episodes == 0 && p.restored_env_steps == 0)
    );
    // The budget's fraction done rises from above 0 to exactly 1 at the last update (cargo-mutants: a constant 0
    // or 1 survived).
    let fractions: Vec<f64> = straight_reports.iter().map(|p| p.fraction).collect();
    assert!(
        fractions.len() >= 2,
        "{task} {profile} {algo}: {fractions:?}"
    );
    assert!(fractions[0] > 0.0 && fractions[0] < 1.0, "{fractions:?}");
    assert!(fractions.windows(2).all(|w| w[0] <= w[1]), "{fractions:?}");
    assert_eq!(fractions.last(), Some(&1.0), "{fractions:?}");

    let resumed = tmp(&format!("resumed-{tag}"));
    // A crash right after update `crash_after` (one row past the checkpoint, so resume must cut it off).
    let crashed = catch_unwind(AssertUnwindSafe(|| {
        run::train(&cfg, &resumed, |p| {
            if p.updates == crash_after {
                panic!("simulated crash");
            }
        })
    }));
    if let Ok(outcome) = &crashed {
        panic!("{task} {profile} {algo}: no crash at update {crash_after}: {outcome:?}");
    }
    assert!(!resumed.join(files::EVAL).exists());
    assert!(!run::checkpoint_finished(&resumed).unwrap());
    let mut first_resumed_report = None;
    let summary = run::train(&cfg, &resumed, |p| {
        first_resumed_report.get_or_insert_with(|| p.clone());
    })
    .unwrap_or_else(|e| panic!("{task} {profile} {algo}: resume failed: {e}"));
    assert!(summary.resumed);

    let label = format!("{task} {profile} {algo}");
    // The resumed process reports what it restored (the counters after the checkpointed update), so that rates and
    // ETAs can count only its own work.
    let first = first_resumed_report.expect("the resumed run reports progress");
    let at_checkpoint = &straight_reports[first.updates as usize - 2];
    assert_eq!(
        (first.restored_episodes, first.restored_env_steps),
        (at_checkpoint.episodes, at_checkpoint.env_steps),
        "{label}: restored counters"
    );
    assert!(first.restored_env_steps > 0, "{label}");
    assert_eq!(
        metrics_without_wall_time(&straight),
        metrics_without_wall_time(&resumed),
        "{label}"
    );
    assert_eq!(
        read(&straight.join(files::EPISODES)),
        read(&resumed.join(files::EPISODES)),
        "{label}"
    );
    assert_eq!(
        read(&straight.join(files::EVAL)),
        read(&resumed.join(files::EVAL)),
        "{label}"
    );
    let (p, q) = (
        run::load_policy(&straight).unwrap(),
        run::load_policy(&resumed).unwrap(),
    );
    let bits = |x: &[f32]| x.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
    assert_eq!(
        bits(p.net().params()),
        bits(q.net().params()),
        "{label}: actor parameters"
    );
    assert_eq!(
        bits(p.log_std_param()),
        bits(q.log_std_param()),
        "{label}: log-std"
    );
    // Running again on a finished folder trains nothing; its checkpoint says it finished (cargo-mutants:
    // `checkpoint_finished` → `Ok(false)` survived, since the tests read it only mid-run).
    assert!(run::checkpoint_finished(&resumed).unwrap(), "{label}");
    assert!(
        run::train(&cfg, &resumed, |_| panic!("no update expected"))
            .unwrap()
            .already_finished
    );
    let metrics = metrics_without_wall_time(&straight);
    std::fs::remove_dir_all(straight).unwrap();
    std::fs::remove_dir_all(resumed).unwrap();
    metrics
}

/// Short-run overrides giving five or six updates per profile, a checkpoint every two; the crash comes after
/// update 3, one row past the checkpoint. Under `modern` (256-step rollouts) the checkpoint after update 2, at step 512, falls
/// inside an episode on Pendulum (200-step episodes), so resume replays the episode's first 112 steps.
fn short_run(profile: &str) -> Vec<(&'static str, &'static str)> {
    let mut sets = vec![("run.checkpoint_every", "2"), ("eval.episodes", "2")];
    match profile {
        // One update per episode.
        "paper" | "quick" => sets.push(("run.budget", "6")),
        // An update at the first episode end once ≥ 256 transitions are stored: episode lengths vary (Hopper's
        // from ≈ 20 to 100 steps), so the budget counts steps, giving five updates whatever they are.
        "released" | "paper-filled" => {
            sets.extend([("run.budget_unit", "env-steps"), ("run.budget", "1280")])
        }
        "modern" => sets.extend([
            ("run.budget", "1536"),
            ("update.batch_size", "256"),
            ("update.minibatch_size", "64"),
        ]),
        other => panic!("no short run for {other}"),
    }
    sets
}

/// Every objective under every profile, on Pendulum and on Hopper (terminations, MuJoCo replay): a crash after a
/// checkpoint and a resume give the uninterrupted run's files. `quick` is left out: with the budget overridden it
/// is the `paper` configuration under another name.
#[test]
fn every_objective_and_profile_resumes_to_the_uninterrupted_files() {
    for task in ["pendulum", "hopper"] {
        for profile in ["paper", "paper-filled", "released", "modern"] {
            for &algo in Algo::ALL {
                resume_equals_uninterrupted_on(task, profile, algo, &short_run(profile), 3);
            }
        }
    }
}

/// The column of `name` in metrics.csv lines (header first).
fn column(lines: &[String], name: &str) -> Vec<String> {
    let index = lines[0].split(',').position(|c| c == name).unwrap();
    lines[1..]
        .iter()
        .map(|l| l.split(',').nth(index).unwrap().to_owned())
        .collect()
}

/// Runs driven to the extreme states training can reach resume exactly: β subnormal from the start and then 0
/// (a target KL no update reaches halves β after every update), and σ pinned at the softplus floor σ_min or at the
/// softplus∘tanh bound (an orthogonal output layer of gain 1000 saturates the std head).
///
/// Before the fix a checkpoint holding β = 0 was refused ("PPO-KL expects one positive β, got [0.0]").
#[test]
fn runs_at_extreme_states_resume_exactly() {
    // The bounds are opt-in: no profile records them, so no existing run's config.toml changed.
    for profile in agents::profile::names() {
        let text = config(profile, Algo::PPO_KL, &[]).to_toml_string();
        assert!(
            !text.contains("beta_min") && !text.contains("beta_max"),
            "{profile}"
        );
    }
    let underflow = [("kl.beta_init", "5e-324"), ("kl.d_targ", "1e6")];
    for task in ["pendulum", "hopper"] {
        for profile in ["paper", "modern"] {
            let mut sets = short_run(profile);
            sets.extend(underflow);
            let metrics = resume_equals_uninterrupted_on(task, profile, Algo::PPO_KL, &sets, 3);
            let beta: Vec<f64> = column(&metrics, "beta")
                .iter()
                .map(|b| b.parse().unwrap())
                .collect();
            assert_eq!(beta[0], 5e-324, "{task} {profile}: β of update 0");
            assert!(
                beta[1..].iter().all(|&b| b == 0.0),
                "{task} {profile}: β after underflow {beta:?}"
            );
        }
        // RLlib-style bounds hold β at its floor instead.
        let mut sets = short_run("paper");
        sets.extend([("kl.beta_min", "0.25"), ("kl.d_targ", "1e6")]);
        let metrics = resume_equals_uninterrupted_on(task, "paper", Algo::PPO_KL, &sets, 3);
        assert_eq!(
            column(&metrics, "beta")[2..],
            ["0.25"; 4],
            "{task}: β at kl.beta_min"
        );
    }
    let saturate = [("policy.init", "orthogonal"), ("policy.head_gain", "1000")];
    for (profile, floor) in [("paper", true), ("released", false)] {
        let mut sets = short_run(profile);
        sets.extend(saturate);
        // Pendulum: saturated actions end Hopper's episodes within a few steps, too soon for six updates.
        for &algo in Algo::ALL {
            resume_equals_uninterrupted_on("pendulum", profile, algo, &sets, 3);
        }
        let cfg = config_on("pendulum", profile, Algo::PPO_CLIP, &sets);
        let dir = tmp(&format!("sigma-{profile}"));
        run::train(&cfg, &dir, |_| {}).unwrap();
        let policy = run::load_policy(&dir).unwrap();
        let n = policy.n_actions();
        // The network is nearly odd (tanh, biases ≈ 0), so o and −o push the std head to opposite ends.
        let mut scratch = nn::SingleScratch::for_network(policy.net());
        let (mut mean, mut log_std) = (vec![0.0; n], vec![0.0; n]);
        let mut sigma = Vec::new();
        for o in [0.5f32, 2.0, 5.0, -0.5, -2.0, -5.0] {
            let obs = vec![o; policy.net().input_size()];
            policy
                .act(&obs, &mut scratch, &mut mean, &mut log_std)
                .unwrap();
            sigma.extend(log_std.iter().map(|l| l.exp()));
        }
        let at_bound = |s: f64| {
            // Within 10⁻⁶ of σ_min = 10⁻³ (softplus reaches its floor only asymptotically), or of softplus(±1), the
            // ends of softplus∘tanh's range (tanh saturates to ±1 in f64 from |x| ≈ 19 on).
            if floor {
                (s - cfg.policy.sigma_min).abs() < 1e-6
            } else {
                (s - divergence::softplus(1.0)).abs() < 1e-6
                    || (s - divergence::softplus(-1.0)).abs() < 1e-6
            }
        };
        assert!(
            sigma.iter().any(|&s| at_bound(s)),
            "{profile}: σ = {sigma:?}"
        );
        std::fs::remove_dir_all(dir).unwrap();
    }
}

#[test]
fn resume_mid_episode_equals_uninterrupted_modern() {
    // 512-step rollouts on 200-step episodes: the checkpoint after update 2 (1024 steps) is mid-episode, so the
    // resume replays 24 steps of the current episode.
    let sets = [
        ("run.budget", "2560"),
        ("update.batch_size", "512"),
        ("run.checkpoint_every", "2"),
        ("eval.episodes", "2"),
    ];
    resume_equals_uninterrupted("modern", Algo::PPO_KL, &sets, 3);
}

#[test]
fn resume_on_numpys_stream_equals_uninterrupted() {
    // The NumPy stream serialises as (seed words, draws) in the checkpoint; a mid-episode resume replays from it,
    // one env and a pool of two.
    let sets = [
        ("env.rng", "numpy"),
        ("run.budget", "2560"),
        ("update.batch_size", "512"),
        ("run.checkpoint_every", "2"),
        ("eval.episodes", "2"),
    ];
    resume_equals_uninterrupted("modern", Algo::PPO_CLIP, &sets, 3);
    let pooled = [
        ("env.rng", "numpy"),
        ("run.num_envs", "2"),
        ("run.budget", "2560"),
        ("update.batch_size", "256"),
        ("run.checkpoint_every", "2"),
        ("eval.episodes", "2"),
    ];
    resume_equals_uninterrupted("modern", Algo::PPO_CLIP, &pooled, 3);
}

#[test]
fn resume_at_episode_boundary_equals_uninterrupted_paper() {
    let sets = [
        ("run.budget", "8"),
        ("run.checkpoint_every", "4"),
        ("eval.episodes", "2"),
    ];
    resume_equals_uninterrupted("paper", Algo::PPO_CIM, &sets, 5);
    resume_equals_uninterrupted("paper", Algo::PPO_KL, &sets, 5);
}

#[test]
fn bad_names_keys_and_values_are_typed_errors() {
    let e = run::resolve_config("paper", "cartpole", Algo::PPO_CLIP, 0, None, &[]).unwrap_err();
    assert!(
        matches!(&e, AgentError::UnknownTask { name, .. } if name == "cartpole"),
        "{e}"
    );
    assert!(
        e.to_string().contains("hopper"),
        "the message lists the valid tasks: {e}"
    );
    let e = "ppo-foo".parse::<Algo>().unwrap_err();
    assert!(
        matches!(&e, AgentError::UnknownAlgo { name, .. } if name == "ppo-foo"),
        "{e}"
    );
    let e = run::resolve_config("fancy", "pendulum", Algo::PPO_CLIP, 0, None, &[]).unwrap_err();
    assert!(
        matches!(&e, AgentError::UnknownProfile { name, .. } if name == "fancy"),
        "{e}"
    );

    let set = |k: &str, v: &str| {
        run::resolve_config(
            "paper",
            "pendulum",
            Algo::PPO_CIM,
            0,
            None,
            &[(k.to_owned(), v.to_owned())],
        )
    };
    for key in ["cim.sigmaa", "nope.sigma", "learning_rate"] {
        let e = set(key, "1").unwrap_err();
        assert!(
            matches!(&e, AgentError::UnknownKey { key: k, .. } if k == key),
            "{key}: {e}"
        );
    }
    let e = set("cim.sigma", "abc").unwrap_err();
    assert!(
        matches!(&e, AgentError::BadValue { key, .. } if key == "cim.sigma"),
        "{e}"
    );
    for (key, value) in [
        ("cim.sigma", "0"),
        ("cim.sigma", "-1"),
        ("clip.epsilon", "0"),
        ("clip.epsilon", "1"),
        ("clip.epsilon", "1.5"),
        ("optim.actor_lr", "0"),
        ("optim.critic_lr", "-0.001"),
        ("advantage.gamma", "1.5"),
        ("cim.alpha", "nan"),
        // `paper`'s σ head is softplus, which needs a floor above 0 (softplus-tanh's profiles set 0: unused).
        ("policy.sigma_min", "0"),
    ] {
        let e = set(key, value).unwrap_err();
        assert!(
            matches!(&e, AgentError::OutOfRange { key: k, .. } if k == key),
            "{key}={value}: {e}"
        );
        assert!(e.to_string().contains(key), "{e}");
    }
    // A TOML file with an unknown key names the key and the file.
    let dir = tmp("bad-toml");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("over.toml");
    std::fs::write(&path, "[cim]\nsigma = 0.5\nwidth = 2\n").unwrap();
    let e =
        run::resolve_config("paper", "pendulum", Algo::PPO_CIM, 0, Some(&path), &[]).unwrap_err();
    assert!(matches!(&e, AgentError::UnknownKey { .. }), "{e}");
    assert!(
        e.to_string().contains("over.toml") && e.to_string().contains("width"),
        "{e}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_folder_of_another_config_is_refused() {
    let base = config(
        "paper",
        Algo::PPO_CLIP,
        &[("run.budget", "2"), ("eval.episodes", "1")],
    );
    let dir = tmp("mismatch");
    run::train(&base, &dir, |_| {}).unwrap();
    let mut other = base.clone();
    other.cim.sigma = 0.5;
    let e = run::train(&other, &dir, |_| {}).unwrap_err();
    assert!(
        matches!(&e, AgentError::ConfigMismatch { key, .. } if key == "cim.sigma"),
        "{e}"
    );

    // A checkpoint copied from another configuration into a fresh folder.
    let foreign = tmp("foreign");
    std::fs::create_dir_all(&foreign).unwrap();
    std::fs::copy(dir.join(files::CHECKPOINT), foreign.join(files::CHECKPOINT)).unwrap();
    let e = run::train(&other, &foreign, |_| {}).unwrap_err();
    assert!(matches!(&e, AgentError::Checkpoint { .. }), "{e}");
    assert!(e.to_string().contains("another configuration"), "{e}");
    std::fs::remove_dir_all(dir).unwrap();
    std::fs::remove_dir_all(foreign).unwrap();
}

/// Pendulum with a reward replaced from step `from` on.
struct Faulty {
    inner: Box<dyn Env + Send>,
    steps: u64,
    from: u64,
    reward: f64,
    nan_obs: bool,
    obs: Vec<f64>,
}

impl Env for Faulty {
    fn observation_space(&self) -> &BoxSpace {
        self.inner.observation_space()
    }
    fn action_space(&self) -> &BoxSpace {
        self.inner.action_space()
    }
    fn reset(&mut self, seed: Option<u64>) -> &[f64] {
        self.inner.reset(seed)
    }
    fn step(&mut self, action: &[f64]) -> Result<Step<'_>, EnvError> {
        self.steps += 1;
        let s = self.inner.step(action)?;
        let (mut reward, terminated, truncated, info) =
            (s.reward, s.terminated, s.truncated, s.info);
        self.obs.clear();
        self.obs.extend_from_slice(s.obs);
        if self.steps >= self.from {
            reward = self.reward;
            if self.nan_obs {
                self.obs[1] = f64::NAN;
            }
        }
        Ok(Step {
            obs: &self.obs,
            reward,
            terminated,
            truncated,
            info,
        })
    }
    fn obs(&self) -> &[f64] {
        &self.obs
    }
    fn rng(&self) -> &EnvRng {
        self.inner.rng()
    }
    fn set_rng(&mut self, rng: EnvRng) {
        self.inner.set_rng(rng)
    }
}

fn faulty(
    from: u64,
    reward: f64,
    nan_obs: bool,
) -> impl Fn() -> agents::Result<Box<dyn Env + Send>> {
    move || {
        Ok(Box::new(Faulty {
            inner: envs::make_with_limit(Task::Pendulum, 120).unwrap(),
            steps: 0,
            from,
            reward,
            nan_obs,
            obs: Vec::new(),
        }) as Box<dyn Env + Send>)
    }
}

#[test]
fn nan_reward_or_observation_is_an_error_naming_the_step() {
    let cfg = config(
        "paper",
        Algo::PPO_CLIP,
        &[("run.budget", "5"), ("eval.episodes", "1")],
    );
    let dir = tmp("nan-reward");
    let e = run::train_with_env(&cfg, &dir, &faulty(150, f64::NAN, false), |_| {}).unwrap_err();
    assert!(
        matches!(&e, AgentError::NonFiniteEnv { what, env_step: 149, episode: 1, .. } if what == "reward"),
        "{e}"
    );
    let dir2 = tmp("nan-obs");
    let e = run::train_with_env(&cfg, &dir2, &faulty(10, -1.0, true), |_| {}).unwrap_err();
    assert!(
        matches!(&e, AgentError::NonFiniteEnv { what, .. } if what == "observation[1]"),
        "{e}"
    );
    std::fs::remove_dir_all(dir).unwrap();
    std::fs::remove_dir_all(dir2).unwrap();
}

/// A progress callback that breaks stops the run after that update with [`AgentError::Interrupted`], its checkpoint
/// written first (unfinished); a break at the last update finishes the run instead (cargo-mutants: interrupting
/// only a finished run, a deleted `!`, survived `agents`' tests).
#[test]
fn a_break_interrupts_after_a_checkpoint_and_a_break_at_the_end_finishes() {
    let cfg = config(
        "paper",
        Algo::PPO_CLIP,
        &[("run.budget", "4"), ("eval.episodes", "1")],
    );
    let dir = tmp("break");
    // Stops the run when the update count reaches `n`.
    let break_at = |n: u64| {
        move |p: &run::Progress| {
            if p.updates == n {
                std::ops::ControlFlow::Break(())
            } else {
                std::ops::ControlFlow::Continue(())
            }
        }
    };
    let e = run::train_interruptible(&cfg, &dir, 1, break_at(2)).unwrap_err();
    assert!(
        matches!(&e, AgentError::Interrupted { updates: 2, dir: d } if *d == dir),
        "{e}"
    );
    assert!(!run::checkpoint_finished(&dir).unwrap());
    assert_eq!(read(&dir.join(files::METRICS)).lines().count(), 1 + 2);
    let finished = run::train_interruptible(&cfg, &dir, 1, break_at(4)).unwrap();
    assert!(finished.resumed);
    assert_eq!(finished.info.updates, Some(4));
    assert!(run::checkpoint_finished(&dir).unwrap());
    std::fs::remove_dir_all(dir).unwrap();
}

/// A resume replays the checkpointed episode's actions; an env that ends the episode during the replay is not the
/// one that was checkpointed (here a time limit of 100 steps where the run had 200), and the resume is refused
/// naming the step, instead of training on from a state the run never reached.
#[test]
fn a_resume_on_an_env_that_ends_the_replayed_episode_is_refused_naming_the_step() {
    let cfg = config(
        "modern",
        Algo::PPO_CLIP,
        &[
            ("run.budget", "256"),
            ("update.batch_size", "64"),
            ("update.minibatch_size", "64"),
            ("run.checkpoint_every", "1"),
            ("eval.episodes", "1"),
        ],
    );
    let pendulum_capped_at = |cap| move || Ok(envs::make_with_limit(Task::Pendulum, cap).unwrap());
    let dir = tmp("replay-ends-early");
    let crashed = catch_unwind(AssertUnwindSafe(|| {
        run::train_with_env(&cfg, &dir, &pendulum_capped_at(200), |p| {
            assert!(p.updates != 2, "simulated crash")
        })
    }));
    assert!(crashed.is_err());
    // The checkpoint after update 2 is 128 steps into the first 200-step episode.
    let e = run::train_with_env(&cfg, &dir, &pendulum_capped_at(100), |_| {}).unwrap_err();
    assert!(
        matches!(&e, AgentError::Checkpoint { reason, .. } if reason.contains("ended it at step 99")),
        "{e}"
    );
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn a_nan_loss_stops_the_run_and_keeps_the_last_good_checkpoint() {
    // Rewards of 1e300 from the 5th episode on overflow the losses and gradients.
    let cfg = config(
        "paper",
        Algo::PPO_CLIP,
        &[
            ("run.budget", "10"),
            ("run.checkpoint_every", "2"),
            ("eval.episodes", "1"),
        ],
    );
    let dir = tmp("nan-loss");
    let e =
        run::train_with_env(&cfg, &dir, &faulty(4 * 120 + 1, 1e300, false), |_| {}).unwrap_err();
    match &e {
        AgentError::NonFiniteLoss {
            update, last_row, ..
        } => {
            assert_eq!(*update, 4, "{e}");
            assert!(last_row.starts_with("3,4,480,"), "{e}");
        }
        other => panic!("expected NonFiniteLoss, got {other}"),
    }
    // The checkpoint after update 4 (index 3) is intact and unfinished; no eval.json was written.
    assert!(!run::checkpoint_finished(&dir).unwrap());
    assert!(!dir.join(files::EVAL).exists());
    std::fs::remove_dir_all(dir).unwrap();
}

/// A second trainer or evaluator of a folder that is being trained is refused at once, naming the holder; before the
/// lock, a second `train` replaced the first one's CSVs and the first "finished" with a fraction of its rows.
#[test]
fn a_folder_being_trained_has_one_owner() {
    let cfg = config(
        "paper",
        Algo::PPO_CLIP,
        &[
            ("run.budget", "4"),
            ("run.checkpoint_every", "1"),
            ("eval.episodes", "1"),
        ],
    );
    let dir = tmp("one-owner");
    let mut refusals = Vec::new();
    run::train(&cfg, &dir, |p| {
        if p.updates == 2 {
            refusals.push(run::train(&cfg, &dir, |_| {}).unwrap_err());
            refusals.push(run::evaluate_run(&dir, 1, true).unwrap_err());
            refusals.push(run::evaluate_run_both(&dir, Some(1)).unwrap_err());
        }
    })
    .unwrap();
    assert_eq!(refusals.len(), 3);
    let pid = format!("pid {}", std::process::id());
    for e in &refusals {
        assert!(
            matches!(e, AgentError::RunLocked { dir: d, holder } if d == &dir && holder.contains(&pid)),
            "{e}"
        );
    }
    // The first owner's files are whole, and the folder is free again once it returned.
    assert_eq!(read(&dir.join(files::METRICS)).lines().count(), 1 + 4);
    assert!(run::train(&cfg, &dir, |_| {}).unwrap().already_finished);
    run::evaluate_run(&dir, 1, true).unwrap();
    run::evaluate_run_both(&dir, Some(1)).unwrap();
    std::fs::remove_dir_all(dir).unwrap();
}

/// Overrides of what the flags name are refused (before, `--set task=hopper` with `--task pendulum` trained Hopper),
/// and sizes that used to abort on allocation (rc 134) are typed errors naming the key.
#[test]
fn contradicting_overrides_and_huge_sizes_are_errors() {
    let resolve = |file: Option<&Path>, sets: &[(&str, &str)]| {
        let sets: Vec<(String, String)> = sets
            .iter()
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect();
        run::resolve_config("paper", "pendulum", Algo::PPO_KL, 0, file, &sets)
    };
    for (key, value, flag) in [
        ("task", "hopper", "--task"),
        ("algo", "ppo-clip", "--algo"),
        ("seed", "1", "--seed"),
        ("profile", "modern", "--profile"),
    ] {
        let e = resolve(None, &[(key, value)]).unwrap_err();
        assert!(
            matches!(&e, AgentError::Contradiction { key: k, flag: f, source_name, .. }
                if k == key && f == flag && source_name == "--set"),
            "{key}={value}: {e}"
        );
    }
    // Restating a flag's own value is not a contradiction.
    resolve(None, &[("task", "pendulum"), ("seed", "0")]).unwrap();
    let dir = tmp("contradiction");
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("over.toml");
    std::fs::write(&file, "algo = \"ppo-cim\"\n").unwrap();
    let e = resolve(Some(&file), &[]).unwrap_err();
    assert!(
        matches!(&e, AgentError::Contradiction { key, source_name, .. }
            if key == "algo" && source_name.ends_with("over.toml")),
        "{e}"
    );
    std::fs::remove_dir_all(&dir).unwrap();

    for (key, value) in [
        ("policy.hidden", "[100000, 100000]"),
        ("critic.hidden", "[5000, 5000, 5000]"),
        ("update.batch_size", "10000000000"),
    ] {
        let e = resolve(None, &[(key, value)]).unwrap_err();
        assert!(
            matches!(&e, AgentError::OutOfRange { key: k, .. } if k == key),
            "{key}={value}: {e}"
        );
    }
    // The largest accepted networks are far above every profile's.
    resolve(None, &[("policy.hidden", "[2048, 2048]")]).unwrap();
}

/// KL early stopping (`optim.kl_early_stop`, SB3's `target_kl`): with a target no update reaches, a run equals the
/// one without early stopping; with a target every update passes after its first epoch, it differs. No profile
/// turns it on, so nothing else runs this branch (cargo-mutants: inverting its comparison survived).
#[test]
fn kl_early_stop_cuts_epochs_only_past_the_target() {
    let base = short_run("modern");
    let run_with = |name: &str, extra: &[(&str, &str)]| {
        let sets: Vec<(&str, &str)> = base.iter().chain(extra).copied().collect();
        let dir = tmp(name);
        run::train(&config("modern", Algo::PPO_CLIP, &sets), &dir, |_| {}).unwrap();
        let metrics = metrics_without_wall_time(&dir);
        std::fs::remove_dir_all(&dir).unwrap();
        metrics
    };
    let plain = run_with("kl-stop-off", &[]);
    let never = run_with(
        "kl-stop-never",
        &[("optim.kl_early_stop", "true"), ("optim.target_kl", "1e9")],
    );
    let always = run_with(
        "kl-stop-always",
        &[
            ("optim.kl_early_stop", "true"),
            ("optim.target_kl", "1e-12"),
        ],
    );
    assert_eq!(never, plain);
    assert_ne!(always, plain);
}

/// The entropy bonus (`optim.entropy_coef`, CleanRL's `ent_coef`) pushes σ up: the same short run with a large
/// coefficient ends with a higher policy entropy than without. No profile turns it on (all use 0, as CleanRL's MuJoCo
/// PPO does), so nothing else runs this branch (cargo-mutants: inverting `c > 0` survived).
#[test]
fn an_entropy_bonus_raises_the_policy_entropy() {
    let base = short_run("modern");
    let final_entropy = |name: &str, coef: &str| {
        let mut sets: Vec<(&str, &str)> = base.clone();
        sets.push(("optim.entropy_coef", coef));
        let dir = tmp(name);
        run::train(&config("modern", Algo::PPO_CLIP, &sets), &dir, |_| {}).unwrap();
        let lines: Vec<String> = read(&dir.join(files::METRICS))
            .lines()
            .map(str::to_owned)
            .collect();
        std::fs::remove_dir_all(&dir).unwrap();
        let entropy = column(&lines, "entropy");
        entropy
            .last()
            .expect("at least one update")
            .parse::<f64>()
            .unwrap()
    };
    let without = final_entropy("entropy-off", "0");
    let with = final_entropy("entropy-on", "1.0");
    // Measured: 1.426 without, 1.462 with (Adam's steps are about lr = 3e-4 each, and the bonus's gradient on log σ
    // never changes sign); the margin asked, 0.01, is under a third of that.
    assert!(
        with > without + 0.01,
        "entropy {with} with the bonus, {without} without"
    );
}
