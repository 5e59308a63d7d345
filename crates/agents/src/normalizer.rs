//! Running statistics for observation normalisation and reward scaling.
//!
//! [`RunningMeanStd`] is the parallel-variance update of Chan et al. (as SB3's `RunningMeanStd`, initial count 1e-4,
//! mean 0, variance 1). [`ObsNormalizer`] maps o ↦ clip((o − μ)/√(σ² + 1e-8), ±c) and is updated with every
//! observation seen during training, frozen during evaluation. [`RewardScaler`] divides rewards by the running std
//! of the discounted return (Gymnasium's `NormalizeReward`), then clips to ±c. All are serialisable so a checkpoint
//! restores them exactly.

use serde::{Deserialize, Serialize};

/// Running mean and variance of a vector quantity, updated one sample at a time.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunningMeanStd {
    mean: Vec<f64>,
    var: Vec<f64>,
    count: f64,
}

impl RunningMeanStd {
    /// Statistics for a quantity of `dim` entries: mean 0, variance 1, count 1e-4 (SB3).
    pub fn new(dim: usize) -> Self {
        Self {
            mean: vec![0.0; dim],
            var: vec![1.0; dim],
            count: 1e-4,
        }
    }

    /// Adds one sample (`x.len()` must equal the dimension; extra entries are ignored).
    pub fn update(&mut self, x: &[f64]) {
        let total = self.count + 1.0;
        for ((m, v), &xi) in self.mean.iter_mut().zip(self.var.iter_mut()).zip(x) {
            let delta = xi - *m;
            let new_mean = *m + delta / total;
            // M2 = var·count + 0 + δ²·count·1/total  (batch of one sample, batch variance 0)
            let m2 = *v * self.count + delta * delta * self.count / total;
            *m = new_mean;
            *v = m2 / total;
        }
        self.count = total;
    }

    /// The running mean.
    pub fn mean(&self) -> &[f64] {
        &self.mean
    }

    /// The running (population) variance.
    pub fn var(&self) -> &[f64] {
        &self.var
    }

    /// The number of samples seen (plus the initial 1e-4).
    pub fn count(&self) -> f64 {
        self.count
    }

    /// Checks restored statistics: `dim` entries, finite means, finite variances ≥ 0, a finite count > 0.
    ///
    /// Long runs reach states this must accept: counts of 10⁹ and more, and a variance of exactly 0 or subnormal for
    /// an observation entry that stays constant (it decays as 1/count). Only what no update can produce is refused.
    pub fn check(&self, dim: usize) -> std::result::Result<(), String> {
        if self.mean.len() != dim || self.var.len() != dim {
            return Err(format!(
                "{} means and {} variances for {dim} entries",
                self.mean.len(),
                self.var.len()
            ));
        }
        if let Some((i, m)) = self.mean.iter().enumerate().find(|(_, m)| !m.is_finite()) {
            return Err(format!("mean[{i}] = {m} is not finite"));
        }
        if let Some((i, v)) = self
            .var
            .iter()
            .enumerate()
            .find(|(_, v)| !(v.is_finite() && **v >= 0.0))
        {
            return Err(format!("variance[{i}] = {v} is not a finite value ≥ 0"));
        }
        if !(self.count.is_finite() && self.count > 0.0) {
            return Err(format!("count = {} is not a finite value > 0", self.count));
        }
        Ok(())
    }
}

/// Observation normaliser; `enabled = false` makes it the identity (still converting to f32).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ObsNormalizer {
    enabled: bool,
    clip: f64,
    stats: RunningMeanStd,
}

impl ObsNormalizer {
    /// A normaliser for `dim`-dimensional observations, clipping to ±`clip`.
    pub fn new(dim: usize, enabled: bool, clip: f64) -> Self {
        Self {
            enabled,
            clip,
            stats: RunningMeanStd::new(dim),
        }
    }

    /// Updates the statistics with `obs` (when enabled).
    pub fn update(&mut self, obs: &[f64]) {
        if self.enabled {
            self.stats.update(obs);
        }
    }

    /// Writes the normalised observation into `out` (f32, the networks' type).
    pub fn apply(&self, obs: &[f64], out: &mut [f32]) {
        if !self.enabled {
            for (o, &x) in out.iter_mut().zip(obs) {
                *o = x as f32;
            }
            return;
        }
        let (mean, var) = (self.stats.mean(), self.stats.var());
        for (i, (o, &x)) in out.iter_mut().zip(obs).enumerate() {
            let z = (x - mean[i]) / (var[i] + 1e-8).sqrt();
            *o = z.clamp(-self.clip, self.clip) as f32;
        }
    }

    /// The underlying statistics.
    pub fn stats(&self) -> &RunningMeanStd {
        &self.stats
    }

    /// Checks restored statistics for `dim`-dimensional observations ([`RunningMeanStd::check`]).
    pub fn check(&self, dim: usize) -> std::result::Result<(), String> {
        self.stats
            .check(dim)
            .map_err(|e| format!("observation statistics: {e}"))
    }
}

/// Reward scaling by the running std of the discounted return.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RewardScaler {
    enabled: bool,
    gamma: f64,
    clip: f64,
    discounted_return: f64,
    stats: RunningMeanStd,
}

impl RewardScaler {
    /// A scaler with discount `gamma`, clipping to ±`clip`.
    pub fn new(enabled: bool, gamma: f64, clip: f64) -> Self {
        Self {
            enabled,
            gamma,
            clip,
            discounted_return: 0.0,
            stats: RunningMeanStd::new(1),
        }
    }

    /// Updates the statistics with `reward` and returns the scaled reward (the reward itself when disabled).
    /// `episode_end` resets the running return after this step.
    pub fn scale(&mut self, reward: f64, episode_end: bool) -> f64 {
        let mut discounted_return = self.discounted_return;
        let scaled = self.scale_with_return(&mut discounted_return, reward, episode_end);
        self.discounted_return = discounted_return;
        scaled
    }

    /// [`RewardScaler::scale`] for one of several environments: `discounted_return` is that env's running return
    /// (Gymnasium's `NormalizeReward` keeps one per env), the statistics are shared by all. The scaler's own running
    /// return is left alone.
    pub fn scale_with_return(
        &mut self,
        discounted_return: &mut f64,
        reward: f64,
        episode_end: bool,
    ) -> f64 {
        if !self.enabled {
            return reward;
        }
        *discounted_return = *discounted_return * self.gamma + reward;
        self.stats.update(&[*discounted_return]);
        if episode_end {
            *discounted_return = 0.0;
        }
        (reward / (self.stats.var()[0] + 1e-8).sqrt()).clamp(-self.clip, self.clip)
    }

    /// Checks restored state: the statistics ([`RunningMeanStd::check`]) and a finite running return.
    pub fn check(&self) -> std::result::Result<(), String> {
        self.stats
            .check(1)
            .map_err(|e| format!("reward statistics: {e}"))?;
        if !self.discounted_return.is_finite() {
            return Err(format!(
                "reward statistics: running return {} is not finite",
                self.discounted_return
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn running_stats_match_batch_stats() {
        // Expected values: the two-pass mean and population variance of the samples, weighted with the prior
        // (count 1e-4 at mean 0, var 1), which shifts them by O(1e-4); tolerance 1e-3.
        let xs = [1.0, 4.0, -2.0, 7.5, 3.25];
        let mut rms = RunningMeanStd::new(1);
        for x in xs {
            rms.update(&[x]);
        }
        let mean = xs.iter().sum::<f64>() / 5.0;
        let var = xs.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / 5.0;
        assert!((rms.mean()[0] - mean).abs() < 1e-3);
        assert!((rms.var()[0] - var).abs() < 1e-3);
    }

    #[test]
    fn long_run_statistics_pass_the_restore_check_and_corrupt_ones_do_not() {
        // A constant entry's variance decays to 0; a long run's count is large. Both are valid states.
        let mut rms = RunningMeanStd::new(2);
        for _ in 0..2000 {
            rms.update(&[3.0, 1e-3]);
        }
        rms.var[1] = 5e-324;
        rms.count = 1e15;
        rms.check(2).unwrap();
        rms.var[0] = 0.0;
        rms.check(2).unwrap();
        assert!(rms.check(3).unwrap_err().contains("3 entries"));
        // Either length alone is refused: a checkpoint whose means are right but whose variances are not.
        let mut short_var = rms.clone();
        short_var.var.pop();
        assert_eq!(
            short_var.check(2).unwrap_err(),
            "2 means and 1 variances for 2 entries"
        );
        let mut short_mean = rms.clone();
        short_mean.mean.pop();
        assert_eq!(
            short_mean.check(2).unwrap_err(),
            "1 means and 2 variances for 2 entries"
        );
        for (field, value) in [
            ("mean", f64::NAN),
            ("var", -1e-9),
            ("var", f64::INFINITY),
            ("count", 0.0),
        ] {
            let mut bad = rms.clone();
            match field {
                "mean" => bad.mean[0] = value,
                "var" => bad.var[0] = value,
                _ => bad.count = value,
            }
            assert!(bad.check(2).is_err(), "{field} = {value} accepted");
        }
    }

    // A checkpoint's observation statistics are checked against the task's observation size on restore: statistics
    // of another size would be zipped short against each observation, silently.
    #[test]
    fn observation_statistics_of_another_size_fail_the_restore_check() {
        let n = ObsNormalizer::new(3, true, 10.0);
        n.check(3).unwrap();
        let e = n.check(4).unwrap_err();
        assert_eq!(
            e,
            "observation statistics: 3 means and 3 variances for 4 entries"
        );
    }

    // A checkpoint's reward scaler is checked on restore: its one-entry statistics and its running return, which
    // would otherwise carry a NaN into every scaled reward after the resume.
    #[test]
    fn reward_scaler_state_fails_the_restore_check_when_corrupt() {
        let mut scaler = RewardScaler::new(true, 0.99, 10.0);
        for r in [1.0, -0.5, 2.0] {
            scaler.scale(r, false);
        }
        scaler.check().unwrap();
        let mut bad_return = scaler.clone();
        bad_return.discounted_return = f64::NAN;
        assert_eq!(
            bad_return.check().unwrap_err(),
            "reward statistics: running return NaN is not finite"
        );
        let mut bad_stats = scaler.clone();
        bad_stats.stats.count = 0.0;
        assert_eq!(
            bad_stats.check().unwrap_err(),
            "reward statistics: count = 0 is not a finite value > 0"
        );
        let mut wide_stats = scaler;
        wide_stats.stats = RunningMeanStd::new(2);
        assert_eq!(
            wide_stats.check().unwrap_err(),
            "reward statistics: 2 means and 2 variances for 1 entries"
        );
    }

    #[test]
    fn normalizer_clips() {
        let mut n = ObsNormalizer::new(1, true, 1.0);
        for x in [0.0, 1.0, 0.0, 1.0] {
            n.update(&[x]);
        }
        let mut out = [0.0f32];
        n.apply(&[100.0], &mut out);
        assert_eq!(out[0], 1.0);
    }
}
