//! `cargo xtask sweep`: a grid over configuration keys, each point a named variant of the profile.
//!
//! `--grid KEY=V1,V2,...` (repeatable) gives the axes; the sweep is their product (`agents::config::sweep`). Every
//! point is trained as `reproduce --variant <name>` would train it: into `<results>/<profile>@<name>/`, with the
//! point's keys set after `--set` and listed in the run's `config.toml` (`sweep = [...]`) and so in its record. A point
//! whose configuration is the profile's own for every task and algorithm (e.g. `cim.sigma=1` under `modern`) is not a
//! variant: its runs are the profile's, under `<results>/<profile>/`, so a committed grid counts for it through
//! `--records`. Two points of the same configuration are refused before anything runs, as is a key that does not
//! exist or a value that fails validation.
//!
//! It resumes and skips finished runs exactly as `reproduce` does (the same pool, progress lines and ETA), takes
//! `--shard i/n` (so `cargo xtask slurm --command sweep` shares it out), and then writes the sweep's pages into
//! `--out` (default `<results>/sweep`): a summary row per point × task × algorithm, heat maps over two varying keys,
//! line plots over one (`report::sweep`).
//!
//! **Fresh seeds.** With `--test-seeds`, once every run of the map is finished, the best point of each task and
//! algorithm by IQM over `--seeds` is trained on the test seeds, which played no part in choosing it, and compared
//! by Welch's test with the references' runs and with its own algorithm's runs at the profile's setting
//! (`sweep.md`'s "Fresh seeds", `sweep_test.csv`).

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, bail};

use agents::config::sweep::{Axis, Point};
use runs::RunKey;

use crate::grid::Shard;
use crate::reproduce::{self, Job, Plan, PoolOptions, Prepared};

/// Arguments of `cargo xtask sweep`.
#[derive(Debug, Clone, clap::Args)]
pub struct Args {
    /// One axis of the sweep: a configuration key and its values, `KEY=V1,V2,...` (repeatable: the sweep is the
    /// product of the axes). `V*n_actions` is V times the task's action count, e.g.
    /// `--grid cim.alpha=1*n_actions,5*n_actions`.
    #[arg(long = "grid", value_name = "KEY=V1,V2,...", required = true)]
    pub axes: Vec<String>,
    /// Protocol profile every point starts from (as `reproduce --profile`).
    #[arg(long, default_value = "modern")]
    pub profile: String,
    /// The map's grid: tasks, algorithms, the seeds that choose the best point (`--seeds`), and the rest of
    /// `reproduce`'s flags; `--set` applies to every point, before the point's own keys.
    #[command(flatten)]
    pub grid: reproduce::GridArgs,
    /// Seeds on which the best point of each task and algorithm is trained once the map is finished, disjoint from
    /// `--seeds` (e.g. `10..14`).
    #[arg(long)]
    pub test_seeds: Option<String>,
    /// The algorithms whose runs of the profile (all their finished seeds under `--results` and `--records`) mark
    /// the maps and are compared with the fresh-seed runs.
    #[arg(long, default_value = "ppo-clip,ppo-kl")]
    pub references: String,
    /// Where the pages go (default: `<results>/sweep`).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Do not write the pages (a shard of a cluster job).
    #[arg(long, conflicts_with = "pages_only")]
    pub no_report: bool,
    /// Train nothing: write the pages from the runs and records there are (e.g. the committed map's, or while
    /// another process trains the sweep).
    #[arg(long)]
    pub pages_only: bool,
}

/// A checked sweep: its points, the plan of each (in the points' order), and the grid it spans.
#[derive(Debug)]
pub struct Sweep {
    /// The points, in the product's order.
    pub points: Vec<Point>,
    /// The axes.
    pub axes: Vec<Axis>,
    /// The map's runs; plan `i` is point `i`'s.
    pub map: Prepared,
    /// Tasks, algorithms and map seeds.
    pub spec: reproduce::GridSpec,
    /// `--test-seeds`, parsed.
    pub test_seeds: Vec<u64>,
    /// `--references`, parsed.
    pub references: Vec<String>,
}

/// Checks every argument and expands the grid, training nothing (`cargo xtask slurm` calls it too).
pub fn prepare(args: &Args) -> anyhow::Result<Sweep> {
    let spec = args.grid.spec(&args.profile)?;
    reproduce::check_threads(args.grid.threads)?;
    let axes = args
        .axes
        .iter()
        .map(|text| Axis::parse(text))
        .collect::<Result<Vec<_>, _>>()?;
    let points = agents::config::sweep::expand(&axes)?;
    let test_seeds = match &args.test_seeds {
        Some(text) => crate::grid::parse_seeds(text)?,
        None => Vec::new(),
    };
    if let Some(seed) = test_seeds.iter().find(|s| spec.seeds.contains(s)) {
        bail!(
            "--test-seeds includes seed {seed}, which is also a map seed (--seeds): the fresh-seed test must not \
             see the seeds that chose its point"
        );
    }
    if args.grid.shard.is_some() && !test_seeds.is_empty() {
        bail!(
            "--test-seeds needs the whole map to choose its points; run the shards without it, then the sweep once \
             more with --test-seeds and without --shard"
        );
    }
    let references =
        crate::grid::parse_names("--references", &args.references, &crate::grid::ALGOS)?;
    let profile_plan = Plan {
        profile: spec.profile.clone(),
        overrides: spec.overrides.clone(),
        results: args.grid.results.clone(),
        records: args.grid.records.clone(),
        variant: None,
        threads: args.grid.threads,
        point: None,
    };
    let mut plans = Vec::with_capacity(points.len());
    for point in &points {
        let mut plan = Plan {
            variant: Some(point.name()),
            point: Some(point.clone()),
            ..profile_plan.clone()
        };
        reproduce::check_configs(&plan, &spec)?;
        if same_as_profile(&plan, &profile_plan, &spec)? {
            plan.variant = None;
            plan.point = None;
        }
        plans.push(plan);
    }
    refuse_duplicates(&points, &plans, &spec)?;
    let shard = args.grid.shard.unwrap_or(Shard::WHOLE);
    let jobs = shard.select(map_jobs(&plans, &spec, &spec.seeds));
    Ok(Sweep {
        points,
        axes,
        map: Prepared { plans, jobs },
        spec,
        test_seeds,
        references,
    })
}

/// The runs of every plan in the sweep's order: task, then point, then algorithm, then seed (a task's map
/// completes before the next starts, and both seeds of a point run side by side).
fn map_jobs(plans: &[Plan], spec: &reproduce::GridSpec, seeds: &[u64]) -> Vec<Job> {
    let mut jobs = Vec::new();
    for task in &spec.tasks {
        for (index, plan) in plans.iter().enumerate() {
            for algo in &spec.algos {
                for &seed in seeds {
                    jobs.push(Job {
                        plan: index,
                        run: RunKey::new(plan.folder(), task, algo, seed),
                    });
                }
            }
        }
    }
    jobs
}

/// The configuration of a run with the sweep's bookkeeping (variant, recorded keys) taken out: what decides
/// whether two points, or a point and the profile, train the same run.
fn training_config(
    plan: &Plan,
    task: &str,
    algo: &str,
    seed: u64,
) -> anyhow::Result<agents::config::Config> {
    let mut config = reproduce::run_config(plan, &RunKey::new(&plan.profile, task, algo, seed))?;
    config.variant = None;
    config.sweep.clear();
    Ok(config)
}

/// Whether `plan` trains every task and algorithm exactly as the profile does.
fn same_as_profile(
    plan: &Plan,
    profile: &Plan,
    spec: &reproduce::GridSpec,
) -> anyhow::Result<bool> {
    for task in &spec.tasks {
        for algo in &spec.algos {
            let seed = spec.seeds[0];
            if training_config(plan, task, algo, seed)?
                != training_config(profile, task, algo, seed)?
            {
                return Ok(false);
            }
        }
    }
    Ok(true)
}

/// Refuses two points that train the same configuration for some task and algorithm (e.g. `1` and `1.0`).
fn refuse_duplicates(
    points: &[Point],
    plans: &[Plan],
    spec: &reproduce::GridSpec,
) -> anyhow::Result<()> {
    let seed = spec.seeds[0];
    for task in &spec.tasks {
        for algo in &spec.algos {
            let configs = plans
                .iter()
                .map(|plan| training_config(plan, task, algo, seed))
                .collect::<anyhow::Result<Vec<_>>>()?;
            for (i, config) in configs.iter().enumerate() {
                if let Some(j) = configs[..i].iter().position(|c| c == config) {
                    bail!(
                        "--grid: the points `{}` and `{}` give the same configuration for {task}/{algo}; drop one \
                         of their values",
                        points[j].name(),
                        points[i].name()
                    );
                }
            }
        }
    }
    Ok(())
}

/// Runs the sweep.
pub fn run(args: &Args) -> anyhow::Result<()> {
    let started = Instant::now();
    let sweep = prepare(args)?;
    let committed = args
        .grid
        .committed
        .clone()
        .unwrap_or_else(crate::committed::default_root);
    let committed_root = |plan: &Plan| {
        if plan.variant.is_some() {
            committed.join(SWEEP_FOLDER)
        } else {
            committed.clone()
        }
    };
    let options = args.grid.pool("sweep");
    println!(
        "sweep: {} points of {} ({})",
        sweep.points.len(),
        sweep
            .axes
            .iter()
            .map(|a| format!("{} × {}", a.values().len(), a.key()))
            .collect::<Vec<_>>()
            .join(", "),
        describe_defaults(&sweep)
    );
    if !args.pages_only {
        let trained = reproduce::train_jobs(&sweep.map, &options, committed_root)?;
        for (plan, comparison) in trained.plans.iter().zip(&trained.comparisons) {
            if let Some(comparison) = comparison
                && !comparison.differing.is_empty()
            {
                reproduce::print_comparison("sweep", Some(comparison), &committed_root(plan));
            }
        }
        trained.failed("sweep")?;
        if !sweep.test_seeds.is_empty() {
            train_test_seeds(args, &sweep, &options, &committed_root)?;
        }
    }
    if !args.no_report {
        let out = args
            .out
            .clone()
            .unwrap_or_else(|| args.grid.results.join(SWEEP_FOLDER));
        let pages = ::report::sweep::write_pages(&report_spec(args, &sweep)?, &out)
            .with_context(|| format!("writing the sweep's pages in {}", out.display()))?;
        for line in pages.lines() {
            println!("sweep: {line}");
        }
    }
    println!("sweep: done in {:.1} s", started.elapsed().as_secs_f64());
    Ok(())
}

/// The folder of a results or records root that holds a sweep's variants and its pages: `<root>/sweep`.
pub const SWEEP_FOLDER: &str = "sweep";

/// Which points are the profile's own configuration, for the first line.
fn describe_defaults(sweep: &Sweep) -> String {
    let defaults: Vec<String> = sweep
        .points
        .iter()
        .zip(&sweep.map.plans)
        .filter(|(_, plan)| plan.variant.is_none())
        .map(|(point, _)| format!("`{}`", point.name()))
        .collect();
    match defaults.len() {
        0 => "no point is the profile's own configuration".to_owned(),
        _ => format!(
            "{} is the profile's own configuration: its runs are the profile's",
            defaults.join(", ")
        ),
    }
}

/// After the map: the best point of each task and algorithm by IQM over the map's seeds, trained on the test seeds.
fn train_test_seeds(
    args: &Args,
    sweep: &Sweep,
    options: &PoolOptions,
    committed_root: &dyn Fn(&Plan) -> PathBuf,
) -> anyhow::Result<()> {
    let spec = report_spec(args, sweep)?;
    let best = ::report::sweep::best_points(&spec).context("choosing the best points")?;
    let mut jobs = Vec::new();
    for choice in &best {
        let Some(index) = sweep.points.iter().position(|p| p.name() == choice.point) else {
            continue;
        };
        let plan = &sweep.map.plans[index];
        for &seed in &sweep.test_seeds {
            jobs.push(Job {
                plan: index,
                run: RunKey::new(plan.folder(), &choice.task, &choice.algo, seed),
            });
        }
    }
    if jobs.len() < sweep.spec.tasks.len() * sweep.spec.algos.len() * sweep.test_seeds.len() {
        println!(
            "sweep: the map is not finished for every task and algorithm; the fresh-seed runs of {} of them wait for it",
            sweep.spec.tasks.len() * sweep.spec.algos.len() - best.len()
        );
    }
    for choice in &best {
        println!(
            "sweep: best point of {}/{} over seeds {:?}: `{}` (IQM {:.1})",
            choice.task, choice.algo, sweep.spec.seeds, choice.point, choice.iqm
        );
    }
    let prepared = Prepared {
        plans: sweep.map.plans.clone(),
        jobs,
    };
    let trained = reproduce::train_jobs(
        &prepared,
        &PoolOptions {
            command: "sweep (fresh seeds)",
            ..options.clone()
        },
        committed_root,
    )?;
    trained.failed("sweep")
}

/// What the report needs of the sweep: the points by name and folder with their values, the seeds, the roots.
fn report_spec(args: &Args, sweep: &Sweep) -> anyhow::Result<::report::sweep::SweepSpec> {
    let roots: Vec<PathBuf> = std::iter::once(args.grid.results.clone())
        .chain(args.grid.records.iter().cloned())
        .filter(|r| r.is_dir())
        .collect();
    let points = sweep
        .points
        .iter()
        .zip(&sweep.map.plans)
        .map(|(point, plan)| ::report::sweep::PointSpec {
            name: point.name(),
            label: plan.folder(),
            values: point.assignments().map(|(_, v)| v.to_string()).collect(),
        })
        .collect();
    Ok(::report::sweep::SweepSpec {
        profile: sweep.spec.profile.clone(),
        keys: sweep.axes.iter().map(|a| a.key().to_owned()).collect(),
        points,
        tasks: sweep.spec.tasks.clone(),
        algos: sweep.spec.algos.clone(),
        seeds: sweep.spec.seeds.clone(),
        test_seeds: sweep.test_seeds.clone(),
        references: sweep.references.clone(),
        roots,
    })
}
