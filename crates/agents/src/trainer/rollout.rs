//! The rollout buffer: the transitions collected since the last update, with the rows that need a bootstrap value.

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

    /// Whether the last row still needs a bootstrap entry.
    pub fn last_has_bootstrap(&self) -> bool {
        self.bootstrap_rows.last() == Some(&(self.len().wrapping_sub(1)))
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
