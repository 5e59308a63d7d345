//! The rollout buffer: the transitions collected since the last update, with the rows that need a bootstrap value.

use crate::{AgentError, Result};

/// Transitions collected since the last update, in order. With several environments the buffer holds one
/// contiguous *segment* per environment, env 0's steps first ([`Rollout::append_segment`]); advantages are estimated
/// within each segment, never across two.
#[derive(Clone, Debug, Default)]
pub struct Rollout {
    obs_dim: usize,
    n_actions: usize,
    /// Normalised observations as the actor saw them, T × obs_dim.
    pub obs: Vec<f32>,
    /// Sampled (unclipped) actions, T × n.
    pub actions: Vec<f64>,
    /// Rewards (scaled when reward scaling is on), T.
    pub rewards: Vec<f64>,
    /// Episode terminated at t.
    pub terminated: Vec<bool>,
    /// Episode truncated at t.
    pub truncated: Vec<bool>,
    /// Rows that need V(s_{t+1}): truncations and an unfinished last row.
    pub bootstrap_rows: Vec<usize>,
    /// Their normalised next observations, one row each.
    pub bootstrap_obs: Vec<f32>,
    /// Row index one past the end of each environment's segment, when the buffer was built from segments (empty:
    /// one environment, the whole buffer is one segment).
    segment_ends: Vec<usize>,
}

impl Rollout {
    /// An empty buffer.
    pub fn new(obs_dim: usize, n_actions: usize) -> Self {
        Self {
            obs_dim,
            n_actions,
            ..Self::default()
        }
    }

    /// T.
    pub fn len(&self) -> usize {
        self.rewards.len()
    }

    /// T = 0.
    pub fn is_empty(&self) -> bool {
        self.rewards.is_empty()
    }

    /// Appends one transition.
    pub fn push(
        &mut self,
        obs: &[f32],
        action: &[f64],
        reward: f64,
        terminated: bool,
        truncated: bool,
    ) {
        self.obs.extend_from_slice(obs);
        self.actions.extend_from_slice(action);
        self.rewards.push(reward);
        self.terminated.push(terminated);
        self.truncated.push(truncated);
    }

    /// Records V(next_obs) as the bootstrap of the last pushed row.
    pub fn push_bootstrap(&mut self, next_obs: &[f32]) {
        self.bootstrap_rows.push(self.len() - 1);
        self.bootstrap_obs.extend_from_slice(next_obs);
    }

    /// Empties the buffer, keeping its memory.
    pub fn clear(&mut self) {
        self.obs.clear();
        self.actions.clear();
        self.rewards.clear();
        self.terminated.clear();
        self.truncated.clear();
        self.bootstrap_rows.clear();
        self.bootstrap_obs.clear();
        self.segment_ends.clear();
    }

    /// Appends `other` (one environment's transitions since the last update) as a segment of its own: its rows,
    /// and its bootstrap rows shifted by the rows already held.
    pub fn append_segment(&mut self, other: &Rollout) {
        let offset = self.len();
        self.obs.extend_from_slice(&other.obs);
        self.actions.extend_from_slice(&other.actions);
        self.rewards.extend_from_slice(&other.rewards);
        self.terminated.extend_from_slice(&other.terminated);
        self.truncated.extend_from_slice(&other.truncated);
        self.bootstrap_rows
            .extend(other.bootstrap_rows.iter().map(|&r| r + offset));
        self.bootstrap_obs.extend_from_slice(&other.bootstrap_obs);
        self.segment_ends.push(self.len());
    }

    /// The row ranges advantages are estimated over: one per environment's segment, or the whole buffer.
    pub fn segments(&self) -> Vec<std::ops::Range<usize>> {
        if self.segment_ends.is_empty() {
            return std::iter::once(0..self.len()).collect();
        }
        let mut start = 0;
        self.segment_ends
            .iter()
            .map(|&end| {
                let range = start..end;
                start = end;
                range
            })
            .collect()
    }

    /// Checks that the bootstrap rows are exactly the rows that need V(s_{t+1}), in order: in each segment, every
    /// truncated row and the segment's last row, unless the episode terminated there. A missing bootstrap would
    /// silently count as V = 0, the value of a termination; an extra one is a row the advantage never reads.
    pub fn check_bootstraps(&self) -> Result<()> {
        // The flags are public fields: a hand-built rollout may hold fewer than its rows.
        for (what, got) in [
            ("rollout terminated flags", self.terminated.len()),
            ("rollout truncated flags", self.truncated.len()),
        ] {
            if got != self.len() {
                return Err(AgentError::Shape {
                    what: what.into(),
                    expected: self.len(),
                    got,
                });
            }
        }
        if let Some(pair) = self.bootstrap_rows.windows(2).find(|p| p[1] <= p[0]) {
            return Err(AgentError::RolloutBootstrap {
                row: pair[1],
                reason: "is a bootstrap row out of order or repeated",
            });
        }
        let mut given = self.bootstrap_rows.iter().copied().peekable();
        for segment in self.segments() {
            for t in segment.clone() {
                let needs = !self.terminated[t] && (self.truncated[t] || t + 1 == segment.end);
                let has = given.next_if_eq(&t).is_some();
                if needs != has {
                    let reason = if needs {
                        "is truncated or ends its segment, so it needs a bootstrap value, and has none"
                    } else if self.terminated[t] {
                        "terminated, so it takes no bootstrap value, and has one"
                    } else {
                        "is inside an episode of its segment, so it takes no bootstrap value, and has one"
                    };
                    return Err(AgentError::RolloutBootstrap { row: t, reason });
                }
            }
        }
        match given.next() {
            Some(row) => Err(AgentError::RolloutBootstrap {
                row,
                reason: "is a bootstrap row past the rollout's end",
            }),
            None => Ok(()),
        }
    }

    /// Observation size.
    pub fn obs_dim(&self) -> usize {
        self.obs_dim
    }

    /// Action size.
    pub fn n_actions(&self) -> usize {
        self.n_actions
    }
}

#[cfg(test)]
mod tests {
    use super::Rollout;
    use crate::AgentError;

    /// A rollout of one-dimensional rows with the given (terminated, truncated) flags and bootstraps at `boot`.
    fn rollout(flags: &[(bool, bool)], boot: &[usize]) -> Rollout {
        let mut r = Rollout::new(1, 1);
        for (t, &(terminated, truncated)) in flags.iter().enumerate() {
            r.push(&[t as f32], &[0.0], 1.0, terminated, truncated);
            if boot.contains(&t) {
                r.push_bootstrap(&[0.5]);
            }
        }
        r
    }

    fn refused_row(r: &Rollout) -> usize {
        match r.check_bootstraps() {
            Err(AgentError::RolloutBootstrap { row, .. }) => row,
            other => panic!("expected a bootstrap error, got {other:?}"),
        }
    }

    const GO: (bool, bool) = (false, false);
    const TRUNC: (bool, bool) = (false, true);
    const TERM: (bool, bool) = (true, false);

    #[test]
    fn truncations_and_an_open_last_row_take_bootstraps_and_terminations_do_not() {
        assert!(
            rollout(&[GO, TRUNC, GO, GO], &[1, 3])
                .check_bootstraps()
                .is_ok()
        );
        assert!(
            rollout(&[GO, TERM, GO, TERM], &[])
                .check_bootstraps()
                .is_ok()
        );
        // Terminated and truncated at once (Gymnasium's TimeLimit on a terminal step) is a termination.
        assert!(rollout(&[GO, (true, true)], &[]).check_bootstraps().is_ok());
        assert_eq!(refused_row(&rollout(&[GO, TRUNC, GO, GO], &[3])), 1);
        assert_eq!(refused_row(&rollout(&[GO, TRUNC, GO, GO], &[1])), 3);
        assert_eq!(refused_row(&rollout(&[GO, TERM], &[1])), 1);
        assert_eq!(refused_row(&rollout(&[GO, GO, GO], &[0, 2])), 0);
        assert_eq!(refused_row(&rollout(&[GO, (true, true)], &[1])), 1);
    }

    #[test]
    fn each_segment_bootstraps_its_own_open_end() {
        // Env 0 runs on past its segment's end (row 1); env 1's episode ended at its segment's end (row 3).
        let segments = |boot0: &[usize], boot1: &[usize]| {
            let mut whole = Rollout::new(1, 1);
            whole.append_segment(&rollout(&[GO, GO], boot0));
            whole.append_segment(&rollout(&[GO, TRUNC], boot1));
            whole
        };
        assert!(segments(&[1], &[1]).check_bootstraps().is_ok());
        assert_eq!(refused_row(&segments(&[], &[1])), 1);
        assert_eq!(refused_row(&segments(&[1], &[])), 3);
        let mut ended = Rollout::new(1, 1);
        ended.append_segment(&rollout(&[GO, TERM], &[1]));
        ended.append_segment(&rollout(&[GO, GO], &[]));
        assert_eq!(refused_row(&ended), 1);
    }

    #[test]
    fn flags_of_another_length_than_the_rows_are_a_shape_error() {
        let mut r = rollout(&[GO, TRUNC, GO], &[1, 2]);
        r.truncated.pop();
        assert!(matches!(
            r.check_bootstraps(),
            Err(AgentError::Shape {
                expected: 3,
                got: 2,
                ..
            })
        ));
        let mut r = rollout(&[GO, TRUNC, GO], &[1, 2]);
        r.terminated.push(false);
        let e = r.check_bootstraps().unwrap_err();
        assert_eq!(
            e.to_string(),
            "shape mismatch in rollout terminated flags: expected 3, got 4"
        );
    }

    #[test]
    fn out_of_order_repeated_and_past_the_end_rows_are_refused() {
        let mut r = rollout(&[TRUNC, GO, TRUNC], &[0, 2]);
        r.bootstrap_rows = vec![2, 0];
        assert_eq!(refused_row(&r), 0);
        r.bootstrap_rows = vec![0, 0, 2];
        assert_eq!(refused_row(&r), 0);
        let e = r.check_bootstraps().unwrap_err();
        assert_eq!(
            e.to_string(),
            "rollout row 0 is a bootstrap row out of order or repeated"
        );
        r.bootstrap_rows = vec![0, 2, 7];
        let e = r.check_bootstraps().unwrap_err();
        assert_eq!(
            e.to_string(),
            "rollout row 7 is a bootstrap row past the rollout's end"
        );
    }
}
