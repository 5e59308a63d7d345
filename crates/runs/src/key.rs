//! Which run a folder holds, and the one spelling of where it lives: `<root>/<profile>/<task>/<algo>/seed-<n>/`.

use std::fmt;
use std::path::{Path, PathBuf};

/// The identity of a run: profile label, task, algorithm and seed, as the run's files spell them.
///
/// The crate knows no registry: any names form a key (the trainers check theirs against `agents`' and `envs`'
/// registries before a folder exists). The profile is the *label*: `<profile>@<variant>` for a run of a profile
/// variant (`reproduce --variant NAME`), so a variant's runs sit in a tree of their own. The same key found twice is
/// the same run.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct RunKey {
    /// Profile label: `paper`, or `paper@batch` for a variant.
    pub profile: String,
    /// Task name (`hopper`, ...).
    pub task: String,
    /// Algorithm name (`ppo-clip`, ..., or a baseline `random` / `zero`).
    pub algo: String,
    /// Seed.
    pub seed: u64,
}

/// The prefix of a seed's folder name, `seed-<n>`.
const SEED_PREFIX: &str = "seed-";

/// A profile's label: the profile, with `@<variant>` when there is one.
pub fn profile_label(profile: &str, variant: Option<&str>) -> String {
    match variant {
        Some(v) => format!("{profile}@{v}"),
        None => profile.to_owned(),
    }
}

/// The seed a folder named `seed-<n>` stands for, or `None` for any other name.
pub fn parse_seed_folder(name: &str) -> Option<u64> {
    name.strip_prefix(SEED_PREFIX)?.parse().ok()
}

/// Whether `dir`'s last component is a seed folder (`seed-<n>`).
pub fn is_seed_folder(dir: &Path) -> bool {
    dir.file_name()
        .and_then(|n| n.to_str())
        .and_then(parse_seed_folder)
        .is_some()
}

impl RunKey {
    /// The key of one run.
    pub fn new(
        profile: impl Into<String>,
        task: impl Into<String>,
        algo: impl Into<String>,
        seed: u64,
    ) -> Self {
        Self {
            profile: profile.into(),
            task: task.into(),
            algo: algo.into(),
            seed,
        }
    }

    /// The run's folder under a results root or a records tree: `<root>/<profile>/<task>/<algo>/seed-<seed>/`.
    pub fn dir(&self, root: &Path) -> PathBuf {
        root.join(&self.profile)
            .join(&self.task)
            .join(&self.algo)
            .join(format!("{SEED_PREFIX}{}", self.seed))
    }

    /// The key a folder's path spells (its last four components, `…/<profile>/<task>/<algo>/seed-<n>`), or `None`
    /// when the path is shorter or its last component is not a seed folder: the inverse of [`RunKey::dir`].
    pub fn from_path(dir: &Path) -> Option<RunKey> {
        let parts: Vec<&str> = dir
            .components()
            .rev()
            .take(4)
            .filter_map(|c| c.as_os_str().to_str())
            .collect();
        let [seed, algo, task, profile] = parts.as_slice() else {
            return None;
        };
        Some(RunKey::new(
            *profile,
            *task,
            *algo,
            parse_seed_folder(seed)?,
        ))
    }

    /// A run is finished when its `eval.json` exists under `root`: it is written last, atomically.
    pub fn is_finished(&self, root: &Path) -> bool {
        self.dir(root).join(crate::files::EVAL).is_file()
    }
}

/// `<profile>/<task>/<algo>/seed-<n>`: the folder relative to its root, as messages name a run.
impl fmt::Display for RunKey {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}/{}/{}/{SEED_PREFIX}{}",
            self.profile, self.task, self.algo, self.seed
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn run_folders_follow_the_contract() {
        let run = RunKey::new("paper", "hopper", "ppo-cim-2", 3);
        assert_eq!(
            run.dir(Path::new("results")),
            Path::new("results/paper/hopper/ppo-cim-2/seed-3")
        );
        assert_eq!(run.to_string(), "paper/hopper/ppo-cim-2/seed-3");
    }

    /// `from_path` reads back what `dir` and `Display` write, variants included; other names are no key.
    #[test]
    fn a_key_parses_back_from_its_folder() {
        let key = RunKey::from_path(Path::new("/r/paper/hopper/ppo-kl/seed-3")).unwrap();
        assert_eq!(key.to_string(), "paper/hopper/ppo-kl/seed-3");
        assert_eq!(RunKey::from_path(Path::new("seed-x")), None);
        assert_eq!(RunKey::from_path(Path::new("a/b/c/seed-x")), None);
        assert_eq!(RunKey::from_path(Path::new("b/c/seed-1")), None);
        let variant = RunKey::new(profile_label("paper", Some("batch")), "ant", "ppo-cim", 7);
        assert_eq!(
            RunKey::from_path(&variant.dir(Path::new("tree"))),
            Some(variant.clone())
        );
        assert_eq!(
            RunKey::from_path(Path::new(&variant.to_string())),
            Some(variant)
        );
        assert!(is_seed_folder(Path::new("x/seed-12")));
        assert!(!is_seed_folder(Path::new("x/seed-")));
    }
}
