//! Every registered name has all of its parts: a new algorithm, profile or task that lacks one fails here, not
//! silently in a grid. The registries are `agents::config::Algo::ALL` (with `Algo::TABLE3_ORDER`),
//! `agents::profile::PROFILES` and `envs::Task::ALL`; xtask, the CLI help and the error messages read them.
//! Resolving every profile × task × algorithm takes well under a second in release mode.

use agents::config::Algo;
use envs::Task;

#[test]
fn every_algorithm_has_a_name_a_table_row_and_an_objective_under_every_profile_and_task() {
    for &algo in Algo::ALL {
        assert_eq!(algo.as_str().parse::<Algo>().unwrap(), algo);
        assert_eq!(
            Algo::TABLE3_ORDER.iter().filter(|&&a| a == algo).count(),
            1,
            "{algo} must have exactly one row in Algo::TABLE3_ORDER"
        );
    }
    assert_eq!(Algo::TABLE3_ORDER.len(), Algo::ALL.len());
    assert_eq!(
        Algo::TABLE3_ORDER[0],
        Algo::PpoKl,
        "the paper's Table 3 starts with PPO-KL"
    );
    for profile in agents::profile::PROFILES {
        for task in Task::ALL {
            for &algo in Algo::ALL {
                let config = agents::run::resolve_config(profile, task.name(), algo, 0, None, &[])
                    .unwrap_or_else(|e| panic!("{profile}/{}/{algo}: {e}", task.name()));
                assert_eq!((config.task.as_str(), config.algo), (task.name(), algo));
                agents::objective::build(config.algo, &config.clip, &config.kl, &config.cim)
                    .unwrap_or_else(|e| {
                        panic!("{profile}/{}/{algo}: no objective: {e}", task.name())
                    });
            }
        }
    }
}

#[test]
fn every_task_has_a_spec_under_its_own_name() {
    for task in Task::ALL {
        let spec = task.spec();
        assert_eq!(spec.name, task.name());
        assert_eq!(task.name().parse::<Task>().unwrap(), task);
        assert!(spec.obs_dim > 0 && spec.act_dim > 0, "{}", task.name());
    }
    assert!(Task::MUJOCO.iter().all(|t| t.spec().needs_mujoco));
}

/// The error messages list the registries. Before they were read from them, the unknown-profile message lacked
/// `paper-filled` (this test failed).
#[test]
fn unknown_names_are_answered_with_every_registered_name() {
    let profile = agents::run::resolve_config("papr", "pendulum", Algo::PpoClip, 0, None, &[])
        .unwrap_err()
        .to_string();
    for name in agents::profile::PROFILES {
        assert!(profile.contains(name), "{profile} lacks {name}");
    }
    let algo = "ppo-foo".parse::<Algo>().unwrap_err().to_string();
    for a in Algo::ALL {
        assert!(algo.contains(a.as_str()), "{algo} lacks {a}");
    }
}
