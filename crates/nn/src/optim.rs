//! Optimisers on flat `f32` slices and global-norm gradient clipping.
//!
//! Nothing here knows about [`crate::Mlp`]: an optimiser updates any `(params, grads)` pair of its fixed length, so
//! a free parameter vector (e.g. a state-independent log-std) is optimised exactly like a network.

use serde::{Deserialize, Serialize};

use crate::NnError;

/// One update rule θ ← update(θ, g) on flat slices of a fixed length.
///
/// ```
/// use nn::{Adam, AdamConfig, Optimizer};
/// let mut adam = Adam::new(2, AdamConfig::default());
/// let mut params = [1.0f32, 2.0];
/// adam.step(&mut params, &[0.5, -1.0], 0.25)?;
/// // The first step moves each parameter by lr·g/(|g| + ε) ≈ ±lr.
/// assert!((params[0] - 0.75).abs() < 1e-6 && (params[1] - 2.25).abs() < 1e-6);
/// # Ok::<(), nn::NnError>(())
/// ```
pub trait Optimizer {
    /// The parameter count this optimiser's state was built for.
    fn n_params(&self) -> usize;

    /// Applies one update with learning rate `lr` (finite, ≥ 0). Fails, leaving everything untouched, if a length
    /// differs from [`Optimizer::n_params`] or a gradient is not finite.
    fn step(&mut self, params: &mut [f32], grads: &[f32], lr: f32) -> Result<(), NnError>;

    /// Short stable name used in checkpoint kind tags (`"adam"`). (`where Self: Sized` keeps the trait
    /// usable as `dyn Optimizer`.)
    fn name() -> &'static str
    where
        Self: Sized;
}

fn check_step_args(n_params: usize, params: &[f32], grads: &[f32], lr: f32) -> Result<(), NnError> {
    if !(lr.is_finite() && lr >= 0.0) {
        return Err(NnError::InvalidHyperparameter {
            name: "lr",
            value: lr as f64,
            domain: "finite and ≥ 0",
        });
    }
    if params.len() != n_params {
        return Err(NnError::LengthMismatch {
            what: "optimiser params".into(),
            expected: n_params,
            found: params.len(),
        });
    }
    if grads.len() != n_params {
        return Err(NnError::LengthMismatch {
            what: "optimiser grads".into(),
            expected: n_params,
            found: grads.len(),
        });
    }
    check_finite("grads", grads)
}

fn check_finite(what: &str, values: &[f32]) -> Result<(), NnError> {
    match values.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(NnError::NonFiniteGradient {
            what: what.to_string(),
            index,
            value: values[index],
        }),
        None => Ok(()),
    }
}

/// Adam's hyperparameters. Defaults are PyTorch's: β₁ = 0.9, β₂ = 0.999, ε = 1e-8.
///
/// Stored in f64, like PyTorch's Python-float hyperparameters: 1 − β is formed in f64 and rounded to f32 once
/// (forming it in f32 would give 1 − 0.999f32 ≈ 0.00099999 instead of 0.001).
///
/// ```
/// let config = nn::AdamConfig::new(0.9, 0.999, 1e-5)?; // SB3's PPO uses ε = 1e-5
/// assert_eq!(config.eps(), 1e-5);
/// assert!(nn::AdamConfig::new(1.0, 0.999, 1e-8).is_err());
/// # Ok::<(), nn::NnError>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "AdamConfigRaw")]
pub struct AdamConfig {
    beta1: f64,
    beta2: f64,
    eps: f64,
}

/// Deserialisation goes through [`AdamConfig::new`], so a config file cannot bypass the checks.
#[derive(Deserialize)]
struct AdamConfigRaw {
    beta1: f64,
    beta2: f64,
    eps: f64,
}

impl TryFrom<AdamConfigRaw> for AdamConfig {
    type Error = NnError;
    fn try_from(raw: AdamConfigRaw) -> Result<Self, NnError> {
        AdamConfig::new(raw.beta1, raw.beta2, raw.eps)
    }
}

impl Default for AdamConfig {
    fn default() -> Self {
        AdamConfig {
            beta1: 0.9,
            beta2: 0.999,
            eps: 1e-8,
        }
    }
}

impl AdamConfig {
    /// β₁ ∈ [0, 1), β₂ ∈ [0, 1), ε > 0 and finite.
    pub fn new(beta1: f64, beta2: f64, eps: f64) -> Result<Self, NnError> {
        let config = AdamConfig { beta1, beta2, eps };
        config.validate()?;
        Ok(config)
    }

    fn validate(&self) -> Result<(), NnError> {
        for (name, value) in [("adam.beta1", self.beta1), ("adam.beta2", self.beta2)] {
            if !(0.0..1.0).contains(&value) {
                return Err(NnError::InvalidHyperparameter {
                    name,
                    value,
                    domain: "in [0, 1)",
                });
            }
        }
        if !(self.eps.is_finite() && self.eps > 0.0) {
            return Err(NnError::InvalidHyperparameter {
                name: "adam.eps",
                value: self.eps,
                domain: "finite and > 0",
            });
        }
        Ok(())
    }

    /// β₁, decay of the first-moment estimate.
    pub fn beta1(&self) -> f64 {
        self.beta1
    }
    /// β₂, decay of the second-moment estimate.
    pub fn beta2(&self) -> f64 {
        self.beta2
    }
    /// ε, added to √v̂ (after the square root, as PyTorch does).
    pub fn eps(&self) -> f64 {
        self.eps
    }
}

/// Adam (Kingma & Ba 2015) with bias correction, exactly as `torch.optim.Adam` (no weight decay, no AMSGrad).
///
/// At step t = 1, 2, …, for every coordinate:
/// m ← m + (1 − β₁)(g − m) (= β₁m + (1 − β₁)g, written as PyTorch's `lerp_`),  v ← β₂v + (1 − β₂)g²,
/// θ ← θ − (lr / (1 − β₁ᵗ)) · m / (√v / √(1 − β₂ᵗ) + ε).
///
/// The bias corrections and 1 − β are computed in f64; the per-coordinate arithmetic is f32 in the order written above.
///
/// ```
/// use nn::{Adam, AdamConfig, Optimizer};
/// let mut adam = Adam::new(1, AdamConfig::default());
/// let mut theta = [1.0f32];
/// adam.step(&mut theta, &[0.5], 0.1)?;
/// // First step: m̂ = g, v̂ = g², so the step is lr·g/(|g| + ε) ≈ lr.
/// assert!((theta[0] - 0.9).abs() < 1e-6);
/// assert_eq!(adam.steps(), 1);
/// # Ok::<(), nn::NnError>(())
/// ```
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Adam {
    config: AdamConfig,
    step: u64,
    m: Vec<f32>,
    v: Vec<f32>,
}

impl Adam {
    /// Fresh state (zero moments, step 0) for `n_params` parameters.
    pub fn new(n_params: usize, config: AdamConfig) -> Self {
        Adam {
            config,
            step: 0,
            m: vec![0.0; n_params],
            v: vec![0.0; n_params],
        }
    }

    /// The hyperparameters.
    pub fn config(&self) -> &AdamConfig {
        &self.config
    }
    /// Number of steps taken.
    pub fn steps(&self) -> u64 {
        self.step
    }
    /// First-moment estimate m.
    pub fn first_moment(&self) -> &[f32] {
        &self.m
    }
    /// Second-moment estimate v.
    pub fn second_moment(&self) -> &[f32] {
        &self.v
    }
    /// Forgets the moments and the step count (as building a new optimiser would).
    pub fn reset(&mut self) {
        self.step = 0;
        self.m.fill(0.0);
        self.v.fill(0.0);
    }
}

impl Optimizer for Adam {
    fn n_params(&self) -> usize {
        self.m.len()
    }

    fn step(&mut self, params: &mut [f32], grads: &[f32], lr: f32) -> Result<(), NnError> {
        check_step_args(self.m.len(), params, grads, lr)?;
        self.step += 1;
        let AdamConfig { beta1, beta2, eps } = self.config;
        let t = self.step.min(i32::MAX as u64) as i32;
        let step_size = (lr as f64 / (1.0 - beta1.powi(t))) as f32;
        let bias_correction2_sqrt = (1.0 - beta2.powi(t)).sqrt() as f32;
        let (one_minus_beta1, beta2_f32, one_minus_beta2, eps) = (
            (1.0 - beta1) as f32,
            beta2 as f32,
            (1.0 - beta2) as f32,
            eps as f32,
        );
        for (((p, &g), m), v) in params
            .iter_mut()
            .zip(grads)
            .zip(&mut self.m)
            .zip(&mut self.v)
        {
            *m += one_minus_beta1 * (g - *m);
            *v = beta2_f32 * *v + one_minus_beta2 * g * g;
            let denom = v.sqrt() / bias_correction2_sqrt + eps;
            *p -= step_size * (*m / denom);
        }
        Ok(())
    }

    fn name() -> &'static str {
        "adam"
    }
}

#[derive(Deserialize)]
struct AdamState {
    config: AdamConfig,
    step: u64,
    m: Vec<f32>,
    v: Vec<f32>,
}

impl<'de> Deserialize<'de> for Adam {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        use serde::de::Error;
        let s = AdamState::deserialize(deserializer)?;
        if s.m.len() != s.v.len() {
            return Err(D::Error::custom(format!(
                "Adam state: first moment has {} entries, second moment {}",
                s.m.len(),
                s.v.len()
            )));
        }
        Ok(Adam {
            config: s.config,
            step: s.step,
            m: s.m,
            v: s.v,
        })
    }
}

/// The global L2 norm √(Σᵢ Σⱼ sᵢⱼ²) over several slices, accumulated in f64.
///
/// ```
/// assert_eq!(nn::global_norm(&[&[3.0f32], &[4.0]]), 5.0);
/// ```
pub fn global_norm(slices: &[&[f32]]) -> f64 {
    slices
        .iter()
        .flat_map(|s| s.iter())
        .map(|&v| (v as f64) * (v as f64))
        .sum::<f64>()
        .sqrt()
}

/// Global-norm gradient clipping over one slice; see [`clip_grad_norm_many`].
///
/// ```
/// let mut g = [3.0f32, 4.0];
/// let before = nn::clip_grad_norm(&mut g, 1.0)?;
/// assert_eq!(before, 5.0);
/// assert!((nn::global_norm(&[&g]) - 1.0).abs() < 1e-6);
/// # Ok::<(), nn::NnError>(())
/// ```
pub fn clip_grad_norm(grads: &mut [f32], max_norm: f32) -> Result<f64, NnError> {
    clip_grad_norm_many(&mut [grads], max_norm)
}

/// Global-norm gradient clipping over several slices treated as one vector (e.g. an actor's weights and its free
/// log-std), as `torch.nn.utils.clip_grad_norm_`: with N the global norm, if N > max_norm every element is scaled
/// by max_norm / (N + 1e-6). Returns the norm before clipping (f64).
///
/// `max_norm` must be finite and > 0. A NaN or infinite gradient is an error and nothing is scaled.
pub fn clip_grad_norm_many(slices: &mut [&mut [f32]], max_norm: f32) -> Result<f64, NnError> {
    if !(max_norm.is_finite() && max_norm > 0.0) {
        return Err(NnError::InvalidHyperparameter {
            name: "max_grad_norm",
            value: max_norm as f64,
            domain: "finite and > 0",
        });
    }
    for (i, s) in slices.iter().enumerate() {
        check_finite(&format!("gradient slice {i}"), s)?;
    }
    let views: Vec<&[f32]> = slices.iter().map(|s| &**s).collect();
    let norm = global_norm(&views);
    if !norm.is_finite() {
        // Every element is finite but the sum of squares overflowed f64: impossible for f32 inputs (≤ 3.4e38² ·
        // 2⁶⁴ < 1.8e308 fails only beyond 10¹⁵ elements), kept as a guard.
        return Err(NnError::NonFiniteGradient {
            what: "global gradient norm".into(),
            index: 0,
            value: f32::INFINITY,
        });
    }
    let coef = max_norm as f64 / (norm + 1e-6);
    if coef < 1.0 {
        let coef = coef as f32;
        for s in slices.iter_mut() {
            s.iter_mut().for_each(|v| *v *= coef);
        }
    }
    Ok(norm)
}
