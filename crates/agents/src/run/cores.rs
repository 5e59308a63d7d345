//! How a grid of runs shares the cores: `jobs` runs at once, each stepping its environments on `threads` worker
//! threads, with jobs × threads never more than the cores this process may use (a Slurm allocation's
//! `SLURM_CPUS_PER_TASK` where set). `cargo xtask reproduce` and `sweep` choose their pool with it and say on their
//! first line what was chosen and why.

use crate::error::AgentError;

/// Most `--jobs` accepted: every worker is a thread with its own environment and networks, and on any machine this
/// project targets far fewer are useful; a larger value is a typo, not a request.
pub const MAX_JOBS: usize = 1024;

/// The cores this process may use, and where the number comes from: the Slurm allocation (`SLURM_CPUS_PER_TASK`,
/// set inside a job that asked for `--cpus-per-task`) where set, else `std::thread::available_parallelism`.
pub fn available_cores() -> (usize, &'static str) {
    cores_from(std::env::var("SLURM_CPUS_PER_TASK").ok().as_deref(), || {
        std::thread::available_parallelism().map_or(1, usize::from)
    })
}

/// [`available_cores`] from the value of `SLURM_CPUS_PER_TASK` (used when it is a positive integer) and the
/// machine's count.
fn cores_from(slurm: Option<&str>, machine: impl FnOnce() -> usize) -> (usize, &'static str) {
    match slurm
        .and_then(|v| v.trim().parse::<usize>().ok())
        .filter(|&n| n > 0)
    {
        Some(n) => (n, "SLURM_CPUS_PER_TASK"),
        None => (machine(), "available parallelism"),
    }
}

/// How an invocation shares the cores: `jobs` runs at once, each on `threads` worker threads, with
/// jobs × threads ≤ cores (one job of one thread at least).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Layout {
    /// Runs at once.
    pub jobs: usize,
    /// Worker threads per run.
    pub threads: usize,
    /// The cores counted.
    pub cores: usize,
    /// Where the count of cores comes from.
    pub source: &'static str,
    /// What was lowered and why, for the first output line.
    pub notes: Vec<String>,
}

impl Layout {
    /// `--jobs` (default: as many as fit) and `--threads` for runs of `num_envs` envs on `cores`: the threads a run
    /// can use are at most its envs and the cores, and the jobs at most `cores / threads`.
    pub fn choose(
        jobs: Option<usize>,
        threads: usize,
        num_envs: usize,
        (cores, source): (usize, &'static str),
    ) -> crate::Result<Self> {
        if let Some(jobs) = jobs
            && !(1..=MAX_JOBS).contains(&jobs)
        {
            return Err(AgentError::ArgumentOutOfRange {
                flag: "--jobs".into(),
                value: jobs.to_string(),
                expected: format!("1 to {MAX_JOBS}"),
            });
        }
        if !(1..=MAX_JOBS).contains(&threads) {
            return Err(AgentError::ArgumentOutOfRange {
                flag: "--threads".into(),
                value: threads.to_string(),
                expected: format!("1 to {MAX_JOBS}"),
            });
        }
        let cores = cores.max(1);
        let mut notes = Vec::new();
        let mut used = threads;
        if used > num_envs {
            used = num_envs.max(1);
            notes.push(format!(
                "--threads {threads} lowered to {used}: a run of {num_envs} env{} uses at most {num_envs}",
                if num_envs == 1 { "" } else { "s" }
            ));
        }
        if used > cores {
            notes.push(format!(
                "--threads {used} lowered to {cores}: only {cores} cores"
            ));
            used = cores;
        }
        let fit = (cores / used).max(1);
        let chosen = match jobs {
            Some(j) if j > fit => {
                notes.push(format!(
                    "--jobs {j} lowered to {fit}: {j} jobs × {used} threads would exceed {cores} cores"
                ));
                fit
            }
            Some(j) => j,
            None => fit,
        };
        Ok(Self {
            jobs: chosen,
            threads: used,
            cores,
            source,
            notes,
        })
    }

    /// `2 jobs × 1 thread on 2 cores (available parallelism)`, then the notes.
    pub fn describe(&self) -> String {
        let mut text = format!(
            "{} job{} × {} thread{} on {} cores ({})",
            self.jobs,
            if self.jobs == 1 { "" } else { "s" },
            self.threads,
            if self.threads == 1 { "" } else { "s" },
            self.cores,
            self.source
        );
        for note in &self.notes {
            text.push_str("; ");
            text.push_str(note);
        }
        text
    }
}

#[cfg(test)]
mod tests {
    use super::Layout;

    /// Jobs × threads never exceed the cores: the default fills them, a larger `--jobs` or `--threads` is lowered
    /// with a note saying why, and threads beyond a run's envs are not counted.
    #[test]
    fn jobs_times_threads_fit_the_cores() {
        let cores = (8, "test");
        let fill = Layout::choose(None, 2, 4, cores).unwrap();
        assert_eq!((fill.jobs, fill.threads), (4, 2));
        assert!(fill.notes.is_empty());
        assert_eq!(fill.describe(), "4 jobs × 2 threads on 8 cores (test)");
        let lowered = Layout::choose(Some(6), 2, 4, cores).unwrap();
        assert_eq!((lowered.jobs, lowered.threads), (4, 2));
        assert!(
            lowered.describe().contains("--jobs 6 lowered to 4"),
            "{lowered:?}"
        );
        let one_env = Layout::choose(None, 4, 1, cores).unwrap();
        assert_eq!((one_env.jobs, one_env.threads), (8, 1));
        assert!(one_env.describe().contains("a run of 1 env uses at most 1"));
        let wide = Layout::choose(Some(3), 16, 32, cores).unwrap();
        assert_eq!((wide.jobs, wide.threads), (1, 8));
        assert!(wide.describe().contains("--threads 16 lowered to 8"));
        assert!(Layout::choose(Some(2), 3, 4, (2, "slurm")).unwrap().jobs == 1);
        for (jobs, threads) in [(Some(0), 1), (None, 0), (Some(100_000), 1), (None, 100_000)] {
            assert!(
                Layout::choose(jobs, threads, 4, cores).is_err(),
                "{jobs:?} {threads}"
            );
        }
    }

    /// A `--jobs` that fits is kept as asked, up to exactly the cores, without a note (cargo-mutants: lowering every
    /// `--jobs`, and lowering one equal to the fit, survived).
    #[test]
    fn a_jobs_count_that_fits_is_kept() {
        let cores = (8, "test");
        for jobs in [1, 3, 8] {
            let layout = Layout::choose(Some(jobs), 1, 1, cores).unwrap();
            assert_eq!((layout.jobs, layout.threads), (jobs, 1));
            assert!(layout.notes.is_empty(), "{layout:?}");
        }
        let exact = Layout::choose(Some(4), 2, 2, cores).unwrap();
        assert_eq!((exact.jobs, exact.threads), (4, 2));
        assert!(exact.notes.is_empty(), "{exact:?}");
        // Threads equal to the envs and to the cores are kept without a note (cargo-mutants: `used > cores` →
        // `>=` noted "--threads 8 lowered to 8").
        let whole = Layout::choose(None, 8, 8, cores).unwrap();
        assert_eq!((whole.jobs, whole.threads), (1, 8));
        assert!(whole.notes.is_empty(), "{whole:?}");
    }

    /// The count is Slurm's allocation where `SLURM_CPUS_PER_TASK` is a positive integer, else the machine's, and
    /// names its source (cargo-mutants: a constant `(1, _)`, and accepting an allocation of 0, survived).
    #[test]
    fn cores_come_from_slurm_where_it_allocates_some() {
        use super::cores_from;
        let machine = || 8;
        assert_eq!(cores_from(Some("4"), machine), (4, "SLURM_CPUS_PER_TASK"));
        assert_eq!(
            cores_from(Some(" 3\n"), machine),
            (3, "SLURM_CPUS_PER_TASK")
        );
        for unusable in [None, Some("0"), Some(""), Some("two"), Some("-1")] {
            assert_eq!(
                cores_from(unusable, machine),
                (8, "available parallelism"),
                "{unusable:?}"
            );
        }
        // The process's own count reads the same way.
        let (cores, source) = super::available_cores();
        assert!(cores >= 1, "{source}");
        let slurm = std::env::var("SLURM_CPUS_PER_TASK").ok();
        let machine = std::thread::available_parallelism().map_or(1, usize::from);
        assert_eq!((cores, source), cores_from(slurm.as_deref(), || machine));
    }
}
