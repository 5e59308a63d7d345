//! Network shapes: [`MlpConfig`] and its output [`Head`]s.

use serde::{Deserialize, Serialize};

use crate::{Activation, NnError};

/// One output head: a block of `size` consecutive output columns with its own activation.
///
/// All heads read the last hidden layer; together they form the output layer (one weight matrix whose rows are split
/// between the heads). A network with heads of sizes (n, n) is therefore the same function as one with a single head
/// of size 2n; heads differ only in their output activation and in being initialised as separate layers (each with
/// its own fan-out and gain, see [`crate::Init::with_head_gain`]).
///
/// ```
/// use nn::{Activation, Head};
/// let mean = Head::new(6, Activation::Identity)?;
/// assert_eq!(mean.size(), 6);
/// # Ok::<(), nn::NnError>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct Head {
    size: usize,
    activation: Activation,
}

impl Head {
    /// A head of `size ≥ 1` outputs.
    pub fn new(size: usize, activation: Activation) -> Result<Self, NnError> {
        if size == 0 {
            return Err(NnError::InvalidConfig {
                field: "head.size".into(),
                value: "0".into(),
                reason: "a head needs at least one output",
            });
        }
        Ok(Head { size, activation })
    }

    /// Number of outputs of this head.
    pub fn size(&self) -> usize {
        self.size
    }

    /// Activation applied to this head's outputs.
    pub fn activation(&self) -> Activation {
        self.activation
    }
}

/// The shape of a multi-layer perceptron.
///
/// `input_size → hidden_sizes[0] → … → hidden_sizes[L−1] → (heads…)`, every hidden layer followed by
/// `hidden_activation`, each head by its own activation. With no hidden layers the network is affine.
///
/// The networks the protocols need (see docs/PROTOCOLS.md §1.1, §2.1 and §3.1):
///
/// ```
/// use nn::{Activation, Head, MlpConfig};
/// let (obs, n_actions) = (11, 3);
/// // Paper actor: obs → 128 → 128 (tanh) → 2·n_actions, split into mean and raw-std heads.
/// let paper_actor = MlpConfig::with_heads(
///     obs,
///     &[128, 128],
///     Activation::Tanh,
///     &[Head::new(n_actions, Activation::Identity)?, Head::new(n_actions, Activation::Identity)?],
/// )?;
/// // Released actor: a 128 → 64 tanh trunk with two linear heads (the agents crate applies
/// // max_action·tanh and softplus∘tanh to the raw head outputs).
/// let released_actor = MlpConfig::with_heads(
///     obs,
///     &[128, 64],
///     Activation::Tanh,
///     &[Head::new(n_actions, Activation::Identity)?, Head::new(n_actions, Activation::Identity)?],
/// )?;
/// // Modern actor mean (the log-std is a free vector outside the network) and the critics.
/// let modern_actor = MlpConfig::new(obs, &[64, 64], n_actions)?;
/// let paper_critic = MlpConfig::paper(obs, 1)?;
/// // Released critic: tanh-squashed value output.
/// let released_critic = MlpConfig::paper(obs, 1)?.with_output_activation(Activation::Tanh);
/// assert_eq!(paper_actor.output_size(), 6);
/// assert_eq!(released_actor.hidden_sizes(), &[128, 64]);
/// assert_eq!(modern_actor.n_heads(), 1);
/// assert_eq!(released_critic.heads()[0].activation(), Activation::Tanh);
/// # let _ = paper_critic;
/// # Ok::<(), nn::NnError>(())
/// ```
#[derive(Clone, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct MlpConfig {
    input_size: usize,
    hidden_sizes: Vec<usize>,
    hidden_activation: Activation,
    heads: Vec<Head>,
}

impl MlpConfig {
    /// `input_size → hidden_sizes… → output_size`, tanh hidden layers, linear (identity) output.
    pub fn new(
        input_size: usize,
        hidden_sizes: &[usize],
        output_size: usize,
    ) -> Result<Self, NnError> {
        Self::with_heads(
            input_size,
            hidden_sizes,
            Activation::Tanh,
            &[Head::new(output_size, Activation::Identity)?],
        )
    }

    /// The paper's default (Table 2): two hidden layers of 128 units, tanh, linear output.
    pub fn paper(input_size: usize, output_size: usize) -> Result<Self, NnError> {
        Self::new(input_size, &[128, 128], output_size)
    }

    /// The general form: any hidden activation and several output heads (see [`Head`]).
    pub fn with_heads(
        input_size: usize,
        hidden_sizes: &[usize],
        hidden_activation: Activation,
        heads: &[Head],
    ) -> Result<Self, NnError> {
        let config = MlpConfig {
            input_size,
            hidden_sizes: hidden_sizes.to_vec(),
            hidden_activation,
            heads: heads.to_vec(),
        };
        config.validate()?;
        Ok(config)
    }

    /// The same shape with another hidden activation.
    pub fn with_hidden_activation(mut self, activation: Activation) -> Self {
        self.hidden_activation = activation;
        self
    }

    /// The same shape with `activation` on every head.
    pub fn with_output_activation(mut self, activation: Activation) -> Self {
        for head in &mut self.heads {
            head.activation = activation;
        }
        self
    }

    /// Checks every field (a config read from a file bypasses the constructors).
    pub fn validate(&self) -> Result<(), NnError> {
        if self.input_size == 0 {
            return Err(NnError::InvalidConfig {
                field: "input_size".into(),
                value: "0".into(),
                reason: "must be at least 1",
            });
        }
        for (i, &h) in self.hidden_sizes.iter().enumerate() {
            if h == 0 {
                return Err(NnError::InvalidConfig {
                    field: format!("hidden_sizes[{i}]"),
                    value: "0".into(),
                    reason: "a hidden layer needs at least one unit",
                });
            }
        }
        if self.heads.is_empty() {
            return Err(NnError::InvalidConfig {
                field: "heads".into(),
                value: "[]".into(),
                reason: "a network needs at least one output head",
            });
        }
        for (i, head) in self.heads.iter().enumerate() {
            if head.size == 0 {
                return Err(NnError::InvalidConfig {
                    field: format!("heads[{i}].size"),
                    value: "0".into(),
                    reason: "a head needs at least one output",
                });
            }
        }
        // Every buffer length must fit in usize (and the gemm strides in isize).
        let mut total: usize = 0;
        let sizes = self.layer_sizes();
        for (l, pair) in sizes.windows(2).enumerate() {
            let layer = pair[0]
                .checked_mul(pair[1])
                .and_then(|w| w.checked_add(pair[1]))
                .and_then(|p| total.checked_add(p))
                .filter(|&t| t <= isize::MAX as usize / 4);
            match layer {
                Some(t) => total = t,
                None => {
                    return Err(NnError::InvalidConfig {
                        field: format!("layer {l}"),
                        value: format!("{} x {}", pair[0], pair[1]),
                        reason: "the parameter count overflows memory",
                    });
                }
            }
        }
        Ok(())
    }

    /// Number of inputs.
    pub fn input_size(&self) -> usize {
        self.input_size
    }

    /// Widths of the hidden layers.
    pub fn hidden_sizes(&self) -> &[usize] {
        &self.hidden_sizes
    }

    /// Activation of every hidden layer.
    pub fn hidden_activation(&self) -> Activation {
        self.hidden_activation
    }

    /// The output heads, in column order.
    pub fn heads(&self) -> &[Head] {
        &self.heads
    }

    /// Number of output heads.
    pub fn n_heads(&self) -> usize {
        self.heads.len()
    }

    /// Total number of outputs (sum of the head sizes).
    pub fn output_size(&self) -> usize {
        self.heads.iter().map(|h| h.size).sum()
    }

    /// `[input_size, hidden_sizes…, output_size]`.
    pub fn layer_sizes(&self) -> Vec<usize> {
        let mut sizes = Vec::with_capacity(self.hidden_sizes.len() + 2);
        sizes.push(self.input_size);
        sizes.extend_from_slice(&self.hidden_sizes);
        sizes.push(self.output_size());
        sizes
    }

    /// Total number of parameters: Σ over layers of (n_in·n_out + n_out).
    pub fn n_params(&self) -> usize {
        self.layer_sizes()
            .windows(2)
            .map(|p| p[0] * p[1] + p[1])
            .sum()
    }
}
