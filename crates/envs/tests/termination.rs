//! Every termination and truncation branch of every task, each decided by a constructed state.
//!
//! The golden traces end Hopper and Walker2d only by their angle and never bring Ant below z = 0.2,
//! Humanoid above z = 2 or Hopper's state outside ±100, so deleting any of those conditions would pass
//! them. Here each case sets a state with `set_state`, steps once with a zero action, and compares
//! `terminated` with Gymnasium 0.29.1's formula (docs/GYMNASIUM-V4.md §3, "Healthy",
//! tested after the step) evaluated on the state after the step. Each case also names the one
//! condition it means to decide, and asserts that this condition — and only it — fails (or that none
//! does, for the healthy cases), so a case cannot pass by tripping a different branch.
#![cfg(feature = "mujoco")]

use envs::mujoco::MujocoEnv;
use envs::{Env, Task, TimeLimit};

/// A condition of a task's "healthy" test, as the spec states it, on the post-step (qpos, qvel).
type Condition = (&'static str, fn(&[f64], &[f64]) -> bool);

fn in_open(lo: f64, x: f64, hi: f64) -> bool {
    lo < x && x < hi
}

/// Hopper-v4: all strict; (qpos[2:6], qvel) in (−100, 100) raw; 0.7 < qpos[1]; −0.2 < qpos[2] < 0.2.
const HOPPER: &[Condition] = &[
    ("state", |q, v| {
        q[2..].iter().chain(v).all(|&x| in_open(-100.0, x, 100.0))
    }),
    ("z", |q, _| 0.7 < q[1]),
    ("angle", |q, _| in_open(-0.2, q[2], 0.2)),
];

/// Walker2d-v4: strict; 0.8 < qpos[1] < 2.0 and −1 < qpos[2] < 1; no state-range test.
const WALKER2D: &[Condition] = &[
    ("z", |q, _| in_open(0.8, q[1], 2.0)),
    ("angle", |q, _| in_open(-1.0, q[2], 1.0)),
];

/// Ant-v4: every entry finite and 0.2 ≤ qpos[2] ≤ 1.0 (inclusive).
const ANT: &[Condition] = &[
    ("finite", |q, v| q.iter().chain(v).all(|x| x.is_finite())),
    ("z low", |q, _| 0.2 <= q[2]),
    ("z high", |q, _| q[2] <= 1.0),
];

/// Humanoid-v4: strict; 1.0 < qpos[2] < 2.0.
const HUMANOID: &[Condition] = &[("z low", |q, _| 1.0 < q[2]), ("z high", |q, _| q[2] < 2.0)];

/// InvertedPendulum-v4: every observation entry (qpos ‖ qvel) finite and |qpos[1]| ≤ 0.2 (terminated when > 0.2).
const INVERTED_PENDULUM: &[Condition] = &[
    ("finite", |q, v| q.iter().chain(v).all(|x| x.is_finite())),
    ("angle", |q, _| q[1].abs() <= 0.2),
];

/// InvertedDoublePendulum-v4: the tip's height y > 1 (terminated when y ≤ 1). Gymnasium reads y from `site_xpos`,
/// the last substep's kinematics; the cases stay far enough from 1 that the tip height of the post-step qpos
/// (cart on the rail at z = 0, two 0.6 m poles) decides the same way.
const INVERTED_DOUBLE_PENDULUM: &[Condition] = &[("tip above 1", |q, _| {
    0.6 * q[1].cos() + 0.6 * (q[1] + q[2]).cos() > 1.0
})];

/// Sets (qpos, qvel), steps once with a zero action, and checks `terminated` against the formula;
/// `failing` is the condition the case must decide (`None`: healthy).
fn check(task: Task, conditions: &[Condition], qpos: &[f64], qvel: &[f64], failing: Option<&str>) {
    let mut env = MujocoEnv::new(task).unwrap();
    env.set_state(qpos, qvel).unwrap();
    let zeros = vec![0.0; env.action_space().dim()];
    let terminated = env.step(&zeros).unwrap().terminated;
    let after = env.get_state();
    let failed: Vec<&str> = conditions
        .iter()
        .filter(|(_, holds)| !holds(&after.qpos, &after.qvel))
        .map(|(name, _)| *name)
        .collect();
    assert_eq!(
        failed,
        failing.into_iter().collect::<Vec<_>>(),
        "{task}: the case must decide exactly its condition; after the step qpos = {:?}, qvel = {:?}",
        after.qpos,
        after.qvel
    );
    assert_eq!(
        terminated,
        !failed.is_empty(),
        "{task}: terminated vs Gymnasium's formula (failing: {failed:?})"
    );
}

/// qpos0 with some entries replaced.
fn with(base: &[f64], changes: &[(usize, f64)]) -> Vec<f64> {
    let mut v = base.to_vec();
    for &(i, x) in changes {
        v[i] = x;
    }
    v
}

const HOPPER_QPOS0: [f64; 6] = [0.0, 1.25, 0.0, 0.0, 0.0, 0.0];

#[test]
fn hopper_each_condition() {
    let q0 = HOPPER_QPOS0;
    let v0 = [0.0; 6];
    let t = Task::Hopper;
    check(t, HOPPER, &q0, &v0, None);
    // z: below 0.7 (the foot sinks into the floor, which pushes back, but not by 0.05 in one step).
    check(t, HOPPER, &with(&q0, &[(1, 0.65)]), &v0, Some("z"));
    check(t, HOPPER, &with(&q0, &[(1, 0.75)]), &v0, None);
    // Hopper's z has no upper bound, and qpos[0:2] are outside the state-range test.
    check(t, HOPPER, &with(&q0, &[(1, 150.0), (0, 500.0)]), &v0, None);
    // angle, both sides.
    check(t, HOPPER, &with(&q0, &[(2, 0.25)]), &v0, Some("angle"));
    check(t, HOPPER, &with(&q0, &[(2, -0.25)]), &v0, Some("angle"));
    check(t, HOPPER, &with(&q0, &[(2, 0.15)]), &v0, None);
    // |state| < 100 on raw qvel (the observation clips it at ±10), both signs.
    check(t, HOPPER, &q0, &with(&v0, &[(0, 150.0)]), Some("state"));
    check(t, HOPPER, &q0, &with(&v0, &[(0, -150.0)]), Some("state"));
    check(t, HOPPER, &q0, &with(&v0, &[(0, 90.0)]), None);
}

#[test]
fn walker2d_each_condition() {
    let q0 = [0.0, 1.25, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
    let v0 = [0.0; 9];
    let t = Task::Walker2d;
    check(t, WALKER2D, &q0, &v0, None);
    check(t, WALKER2D, &with(&q0, &[(1, 0.75)]), &v0, Some("z"));
    check(t, WALKER2D, &with(&q0, &[(1, 2.1)]), &v0, Some("z"));
    check(t, WALKER2D, &with(&q0, &[(1, 1.9)]), &v0, None);
    check(t, WALKER2D, &with(&q0, &[(2, 1.1)]), &v0, Some("angle"));
    check(t, WALKER2D, &with(&q0, &[(2, -1.1)]), &v0, Some("angle"));
    check(t, WALKER2D, &with(&q0, &[(2, 0.9)]), &v0, None);
    // No state-range test: a velocity of 500 is healthy.
    check(t, WALKER2D, &q0, &with(&v0, &[(0, 500.0)]), None);
}

const ANT_QPOS0: [f64; 15] = [
    0.0, 0.0, 0.75, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, -1.0, 0.0, -1.0, 0.0, 1.0,
];

#[test]
fn ant_each_condition() {
    let q0 = ANT_QPOS0;
    let v0 = [0.0; 14];
    let t = Task::Ant;
    check(t, ANT, &q0, &v0, None);
    check(t, ANT, &with(&q0, &[(2, 1.05)]), &v0, Some("z high"));
    check(t, ANT, &with(&q0, &[(2, 0.95)]), &v0, None);
    // The legs and the torso's 0.25 m sphere lift the body above 0.2 within one 0.05 s step from any
    // pose near the floor (z = 0 ends at 0.45); only a state deep below it stays low: z = −5 ends at
    // −0.45 with no instability warning.
    check(t, ANT, &with(&q0, &[(2, -5.0)]), &v0, Some("z low"));
    check(t, ANT, &with(&q0, &[(2, 0.25)]), &v0, None);
}

#[test]
fn humanoid_each_condition() {
    let mut q0 = vec![0.0; 24];
    q0[2] = 1.4;
    q0[3] = 1.0;
    let v0 = vec![0.0; 23];
    let t = Task::Humanoid;
    check(t, HUMANOID, &q0, &v0, None);
    check(t, HUMANOID, &with(&q0, &[(2, 2.1)]), &v0, Some("z high"));
    check(t, HUMANOID, &with(&q0, &[(2, 1.9)]), &v0, None);
    // Lying on its back (90° about y) the body is ~0.2 thick, so z = 0.95 clears the floor.
    let half = std::f64::consts::FRAC_1_SQRT_2;
    let lying = with(&q0, &[(2, 0.95), (3, half), (5, half)]);
    check(t, HUMANOID, &lying, &v0, Some("z low"));
}

#[test]
fn invertedpendulum_each_condition() {
    let q0 = [0.0, 0.0];
    let v0 = [0.0, 0.0];
    let t = Task::InvertedPendulum;
    check(t, INVERTED_PENDULUM, &q0, &v0, None);
    // The pole falls further in one 0.04 s step, by about 3e-3 rad from 0.15 at rest.
    check(t, INVERTED_PENDULUM, &[0.0, 0.25], &v0, Some("angle"));
    check(t, INVERTED_PENDULUM, &[0.0, -0.25], &v0, Some("angle"));
    check(t, INVERTED_PENDULUM, &[0.0, 0.15], &v0, None);
    check(t, INVERTED_PENDULUM, &[0.0, -0.15], &v0, None);
    // The cart's position and speed play no part.
    check(t, INVERTED_PENDULUM, &[0.9, 0.0], &[2.0, 0.0], None);
}

#[test]
fn inverteddoublependulum_each_condition() {
    let q0 = [0.0, 0.0, 0.0];
    let v0 = [0.0, 0.0, 0.0];
    let t = Task::InvertedDoublePendulum;
    let c = INVERTED_DOUBLE_PENDULUM;
    check(t, c, &q0, &v0, None);
    // First pole tilted 0.8 rad either way: tip at 1.2·cos 0.8 ≈ 0.84; 0.5 rad: ≈ 1.05.
    check(t, c, &[0.0, 0.8, 0.0], &v0, Some("tip above 1"));
    check(t, c, &[0.0, -0.8, 0.0], &v0, Some("tip above 1"));
    check(t, c, &[0.0, 0.5, 0.0], &v0, None);
    // Second pole folded 1.2 rad on an upright first: tip at 0.6 + 0.6·cos 1.2 ≈ 0.82.
    check(t, c, &[0.0, 0.0, 1.2], &v0, Some("tip above 1"));
    // Far along the rail and fast, upright: healthy.
    check(t, c, &[0.8, 0.0, 0.0], &[3.0, 0.0, 0.0], None);
}

/// Gymnasium's `np.isfinite(ob)` branch of InvertedPendulum (and the finite-state requirement every task has) is
/// decided by the env's instability check before the task's formula runs: a velocity beyond MuJoCo's 1e10 makes it
/// warn and reset its data, and the step ends the episode, flagged, with the last finite observation.
#[test]
fn a_non_finite_state_ends_the_pendulums_episodes() {
    for (task, qvel) in [
        (Task::InvertedPendulum, vec![0.0, 1e12]),
        (Task::InvertedDoublePendulum, vec![0.0, 0.0, 1e12]),
    ] {
        let mut env = MujocoEnv::new(task).unwrap();
        let qpos = vec![0.0; qvel.len()];
        let before = env.set_state(&qpos, &qvel).unwrap().to_vec();
        let step = env.step(&[0.0]).unwrap();
        assert!(step.terminated, "{task}");
        assert_eq!(
            step.info.unstable,
            Some(envs::Instability::BadQvel),
            "{task}"
        );
        assert_eq!(step.obs, before.as_slice(), "{task}");
        assert!(step.obs.iter().all(|v| v.is_finite()), "{task}");
    }
}

#[test]
fn halfcheetah_pusher_and_humanoidstandup_never_terminate() {
    // None has a health test. HalfCheetah flipped onto its back (rooty = π) and thrown upwards, Pusher's object far
    // from its goal, HumanoidStandup standing at Humanoid's 1.4 m (where Humanoid would be healthy) and lying at its
    // own 0.105 m: 200 steps at the upper action bound each, none terminated.
    let mut standing = vec![0.0; 24];
    (standing[2], standing[3]) = (1.4, 1.0);
    let mut lying = standing.clone();
    lying[2] = 0.105;
    let mut pusher = vec![0.0; 11];
    (pusher[7], pusher[8]) = (-0.3, 0.2);
    let cases = [
        (
            Task::HalfCheetah,
            vec![0.0, 0.5, std::f64::consts::PI, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            vec![2.0, 3.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        ),
        (Task::Pusher, pusher, vec![0.0; 11]),
        (Task::HumanoidStandup, standing, vec![0.0; 23]),
        (Task::HumanoidStandup, lying, vec![0.0; 23]),
    ];
    for (task, qpos, qvel) in cases {
        let mut env = MujocoEnv::new(task).unwrap();
        env.set_state(&qpos, &qvel).unwrap();
        let high = env.action_space().high().to_vec();
        for t in 0..200 {
            let step = env.step(&high).unwrap();
            assert!(step.info.unstable.is_none(), "{task}: step {t} unstable");
            assert!(!step.terminated && !step.truncated, "{task}: step {t}");
        }
    }
}

#[test]
fn swimmer_and_reacher_never_terminate() {
    // Neither has a healthy test: far-off positions and fast joints run on. (Joints beyond their
    // limits or velocities of 80 make MuJoCo warn, which ends any task through the instability path:
    // a different branch, so the states stay short of that.)
    // Swimmer: far along x and y, rotated, joints inside their ±100° limits. Reacher: joint0 (free)
    // many turns round, joint1 inside its ±3 rad limit.
    for (task, qpos) in [
        (Task::Swimmer, vec![50.0, -30.0, 3.0, 1.5, -1.5]),
        (Task::Reacher, vec![20.0, 2.5, 0.1, -0.1]),
    ] {
        let mut env = MujocoEnv::new(task).unwrap();
        let qvel: Vec<f64> = (0..qpos.len())
            .map(|i| if i % 2 == 0 { 5.0 } else { -5.0 })
            .collect();
        env.set_state(&qpos, &qvel).unwrap();
        let high = env.action_space().high().to_vec();
        for t in 0..200 {
            let step = env.step(&high).unwrap();
            assert!(step.info.unstable.is_none(), "{task}: step {t} unstable");
            assert!(!step.terminated && !step.truncated, "{task}: step {t}");
        }
    }
}

#[test]
fn time_limit_truncates_at_the_cap_and_keeps_terminated_separate() {
    // Gymnasium's TimeLimit: truncated = elapsed ≥ max_episode_steps, whatever `terminated` says.
    for task in Task::SUITE {
        let mut env = TimeLimit::new(MujocoEnv::new(task).unwrap(), 3).unwrap();
        env.reset(Some(1));
        let zeros = vec![0.0; env.action_space().dim()];
        let truncated: Vec<bool> = (0..5)
            .map(|_| env.step(&zeros).unwrap().truncated)
            .collect();
        assert_eq!(truncated, [false, false, true, true, true], "{task}");
        env.reset(Some(1));
        assert!(
            !env.step(&zeros).unwrap().truncated,
            "{task}: reset restarts the count"
        );
    }
    // A step that both ends the episode and reaches the cap reports both.
    let mut env = TimeLimit::new(MujocoEnv::new(Task::Hopper).unwrap(), 1).unwrap();
    env.reset(Some(0));
    env.inner_mut()
        .set_state(&with(&HOPPER_QPOS0, &[(2, 0.25)]), &[0.0; 6])
        .unwrap();
    let step = env.step(&[0.0; 3]).unwrap();
    assert!(step.terminated && step.truncated);
}

#[test]
fn gymnasium_registered_horizons() {
    // gymnasium/envs/__init__.py (0.29.1): max_episode_steps 1000 for Swimmer-, Hopper-, Walker2d-,
    // Ant-, Humanoid-, HalfCheetah-, InvertedPendulum-, InvertedDoublePendulum- and HumanoidStandup-v4,
    // 50 for Reacher-v4, 100 for Pusher-v4, 200 for Pendulum-v1.
    for (task, steps) in [
        (Task::Swimmer, 1000),
        (Task::Reacher, 50),
        (Task::Hopper, 1000),
        (Task::Walker2d, 1000),
        (Task::Ant, 1000),
        (Task::Humanoid, 1000),
        (Task::Pendulum, 200),
        (Task::HalfCheetah, 1000),
        (Task::InvertedPendulum, 1000),
        (Task::InvertedDoublePendulum, 1000),
        (Task::Pusher, 100),
        (Task::HumanoidStandup, 1000),
    ] {
        assert_eq!(task.spec().max_episode_steps, steps, "{task}");
    }
    // make() applies it: Swimmer (cheap to step) truncates on step 1000, not before.
    let mut env = envs::make(Task::Swimmer).unwrap();
    env.reset(Some(0));
    let first = (1..=1001).find(|_| env.step(&[0.0, 0.0]).unwrap().truncated);
    assert_eq!(first, Some(1000));
    // Pusher truncates on step 100.
    let mut env = envs::make(Task::Pusher).unwrap();
    env.reset(Some(0));
    let first = (1..=101).find(|_| env.step(&[0.0; 7]).unwrap().truncated);
    assert_eq!(first, Some(100));
}
