//! Pendulum-v1 and the crate's MuJoCo-free parts (registry, TimeLimit, spaces,
//! RNG). Runs with and without the `mujoco` feature.

use envs::{BoxSpace, Env, EnvError, EnvRng, Pendulum, Task, TimeLimit};

/// Expected values printed by Gymnasium 0.29.1's Pendulum-v1 (float64 actions,
/// state set to (3.0, 0.1), actions 1.0, −3.0, 0.3, 2.5): reward, θ, θ̇ after
/// each step. Tolerance 1e-12 absolute (same formula, same operation order).
const GYM_TRACE: [(f64, f64, f64, f64); 4] = [
    (
        1.0,
        -9.001999999999999,
        3.017792000302245,
        0.3558400060449004,
    ),
    (
        -3.0,
        -9.123730768078431,
        3.025214675166695,
        0.1484534972890014,
    ),
    (
        0.3,
        -9.154217674929667,
        3.039241679616031,
        0.28054008898672245,
    ),
    (
        2.5,
        -9.248860261268144,
        3.0721001478464256,
        0.657169364607888,
    ),
];

#[test]
fn pendulum_matches_gymnasium_dynamics_and_reward() {
    let mut env = Pendulum::new();
    env.set_state(3.0, 0.1).unwrap();
    for (t, (action, reward, theta, theta_dot)) in GYM_TRACE.into_iter().enumerate() {
        let step = env.step(&[action]).unwrap();
        assert!(
            (step.reward - reward).abs() < 1e-12,
            "step {t}: reward {}",
            step.reward
        );
        assert!(!step.terminated && !step.truncated);
        let (th, thd) = env.state();
        assert!((th - theta).abs() < 1e-12, "step {t}: theta {th}");
        assert!((thd - theta_dot).abs() < 1e-12, "step {t}: theta_dot {thd}");
        assert_eq!(env.obs(), &[th.cos(), th.sin(), thd]);
    }
}

#[test]
fn pendulum_reward_terms_sum_to_reward() {
    let mut env = Pendulum::new();
    env.reset(Some(3));
    let step = env.step(&[1.7]).unwrap();
    let terms = step.info.terms;
    assert!((terms.other - terms.ctrl_cost - step.reward).abs() < 1e-12);
    assert!((terms.ctrl_cost - 0.001 * 1.7 * 1.7).abs() < 1e-15);
}

#[test]
fn pendulum_reset_distribution_and_seeding() {
    let mut env = Pendulum::new();
    let first = env.reset(Some(42)).to_vec();
    let again = env.reset(Some(42)).to_vec();
    assert_eq!(first, again, "same seed, same initial observation");
    let next = env.reset(None).to_vec();
    assert_ne!(first, next, "reset(None) continues the stream");
    for _ in 0..500 {
        env.reset(None);
        let (th, thd) = env.state();
        assert!((-std::f64::consts::PI..std::f64::consts::PI).contains(&th));
        assert!((-1.0..1.0).contains(&thd));
    }
}

#[test]
fn rng_state_round_trips_through_serde() {
    let mut env = Pendulum::new();
    env.reset(Some(9));
    env.reset(None);
    let saved = serde_json::to_string(env.rng()).unwrap();
    let expected = env.reset(None).to_vec();
    let restored: EnvRng = serde_json::from_str(&saved).unwrap();
    let mut other = Pendulum::new();
    other.set_rng(restored);
    assert_eq!(other.reset(None), expected.as_slice());
}

#[test]
fn bad_actions_are_errors_naming_index_and_value() {
    let mut env = Pendulum::new();
    env.reset(Some(0));
    assert_eq!(
        env.step(&[0.0, 1.0]).unwrap_err(),
        EnvError::ActionLength {
            expected: 1,
            got: 2
        }
    );
    let err = env.step(&[f64::NAN]).unwrap_err();
    assert!(matches!(err, EnvError::NonFiniteAction { index: 0, value } if value.is_nan()));
    let err = env.step(&[f64::INFINITY]).unwrap_err();
    assert_eq!(err.to_string(), "action[0] = inf is not finite");
}

#[test]
fn stepping_before_reset_is_an_error() {
    let mut env = Pendulum::new();
    assert!(matches!(env.step(&[0.0]), Err(EnvError::NeedsReset { .. })));
}

#[test]
fn time_limit_truncates_at_the_last_step() {
    let mut env = TimeLimit::new(Pendulum::new(), 3).unwrap();
    env.reset(Some(1));
    let flags: Vec<bool> = (0..4)
        .map(|_| env.step(&[0.0]).unwrap().truncated)
        .collect();
    assert_eq!(flags, [false, false, true, true]);
    env.reset(None);
    assert_eq!(env.elapsed_steps(), 0);
    assert!(!env.step(&[0.0]).unwrap().truncated);
    assert_eq!(
        TimeLimit::new(Pendulum::new(), 0).unwrap_err(),
        EnvError::InvalidTimeLimit { got: 0 }
    );
}

#[test]
fn make_pendulum_has_gymnasiums_200_step_limit() {
    let mut env: Box<dyn Env + Send> = envs::make(Task::Pendulum).unwrap();
    env.reset(Some(0));
    let truncated_at = (1..=250).find(|_| env.step(&[0.0]).unwrap().truncated);
    assert_eq!(truncated_at, Some(200));
    assert_eq!(env.observation_space().high(), &[1.0, 1.0, 8.0]);
    assert_eq!(env.action_space().low(), &[-2.0]);
}

#[test]
fn task_names_round_trip_and_unknown_names_list_the_valid_ones() {
    for task in Task::ALL {
        assert_eq!(task.to_string().parse::<Task>().unwrap(), task);
        assert_eq!(task.to_string(), task.spec().name);
    }
    let err = "Hopper".parse::<Task>().unwrap_err();
    assert_eq!(
        err.to_string(),
        "unknown task \"Hopper\"; valid tasks: swimmer, reacher, hopper, walker2d, ant, humanoid, pendulum, \
         halfcheetah, invertedpendulum, inverteddoublependulum, pusher, humanoidstandup"
    );
}

#[test]
fn task_facts_match_the_gymnasium_table() {
    // From docs/GYMNASIUM-V4.md §2 (the tasks at a glance).
    let table = [
        (Task::Swimmer, 8, 2, 1000, 4),
        (Task::Reacher, 11, 2, 50, 2),
        (Task::Hopper, 11, 3, 1000, 4),
        (Task::Walker2d, 17, 6, 1000, 4),
        (Task::Ant, 111, 8, 1000, 5),
        (Task::Humanoid, 376, 17, 1000, 5),
        (Task::Pendulum, 3, 1, 200, 1),
        (Task::HalfCheetah, 17, 6, 1000, 5),
        (Task::InvertedPendulum, 4, 1, 1000, 2),
        (Task::InvertedDoublePendulum, 11, 1, 1000, 5),
        (Task::Pusher, 23, 7, 100, 5),
        (Task::HumanoidStandup, 376, 17, 1000, 5),
    ];
    assert_eq!(
        table.len(),
        Task::ALL.len(),
        "every registered task is in the table"
    );
    for (task, obs, act, max_steps, frame_skip) in table {
        let spec = task.spec();
        assert_eq!(
            (
                spec.obs_dim,
                spec.act_dim,
                spec.max_episode_steps,
                spec.frame_skip
            ),
            (obs, act, max_steps, frame_skip),
            "{task}"
        );
    }
}

#[cfg(not(feature = "mujoco"))]
#[test]
fn mujoco_tasks_need_the_feature() {
    let err = envs::make(Task::Hopper)
        .err()
        .expect("no MuJoCo in this build");
    assert_eq!(
        err,
        EnvError::MujocoDisabled {
            task: "hopper".into()
        }
    );
}

#[test]
fn box_space_checks_its_bounds() {
    assert!(BoxSpace::new(vec![0.0], vec![1.0, 2.0]).is_err());
    let err = BoxSpace::new(vec![0.0, 3.0], vec![1.0, 2.0]).unwrap_err();
    assert_eq!(
        err.to_string(),
        "invalid box space: bounds [3, 2] at index 1"
    );
    assert!(BoxSpace::new(vec![f64::NAN], vec![1.0]).is_err());
    let space = BoxSpace::uniform(2, -1.0, 1.0).unwrap();
    assert!(space.contains(&[0.5, -1.0]));
    assert!(!space.contains(&[1.5, 0.0]));
    let mut x = [1.5, -2.0];
    space.clip(&mut x);
    assert_eq!(x, [1.0, -1.0]);
}
