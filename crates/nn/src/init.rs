//! Seeded parameter initialisers.

use rand::Rng;
use rand_distr::{Distribution, StandardNormal, Uniform};
use serde::{Deserialize, Serialize};

use crate::NnError;

/// How weight matrices are drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum InitScheme {
    /// A (semi-)orthogonal matrix scaled by the gain, as `torch.nn.init.orthogonal_`: draw an `n_out × n_in`
    /// standard-normal matrix, orthonormalise the columns of it or of its transpose (whichever is tall) by QR with
    /// the signs of R's diagonal made positive, so the result is Haar-distributed. Rows are orthonormal when
    /// n_out ≤ n_in, columns otherwise. The PPO convention (Stable-Baselines3, CleanRL).
    Orthogonal,
    /// Glorot/Xavier uniform, as `torch.nn.init.xavier_uniform_`: U(−b, b) with b = gain·√(6/(fan_in + fan_out)).
    XavierUniform,
}

/// A seeded initialiser: a scheme, a gain per layer (with overrides), zero biases.
///
/// Layers are numbered from the input side: hidden layers `0..n_hidden`, then the output layer `n_hidden`. The
/// output layer's heads are initialised as separate matrices (each with its own fan-out and gain), so a two-head
/// actor gets the same distribution as two separate PyTorch `Linear` heads.
///
/// Gain precedence for a block: head override, then layer override, then `output_gain` (output layer) or
/// `hidden_gain`.
///
/// ```
/// use nn::{Activation, Head, Init, InitScheme, Mlp, MlpConfig};
/// use rand::SeedableRng;
/// // SB3/CleanRL actor: orthogonal, √2 on hidden layers, 0.01 on the policy head.
/// let init = Init::ppo_actor();
/// assert_eq!(init.scheme(), InitScheme::Orthogonal);
/// // Override the gain of the second hidden layer and of head 1 (e.g. a log-std head).
/// let init = init.with_layer_gain(1, 1.0)?.with_head_gain(1, 0.0)?;
/// let head = Head::new(2, Activation::Identity)?;
/// let config = MlpConfig::with_heads(4, &[64, 64], Activation::Tanh, &[head, head])?;
/// let a = Mlp::new(config.clone(), &init, &mut rand_chacha::ChaCha8Rng::seed_from_u64(0))?;
/// let b = Mlp::new(config, &init, &mut rand_chacha::ChaCha8Rng::seed_from_u64(0))?;
/// // Head 1 (rows 2..4 of the output layer) got gain 0.
/// let out = &a.layers()[2];
/// assert!(a.params()[out.weights()][2 * 64..].iter().all(|&w| w == 0.0));
/// assert_eq!(a, b); // same seed, same parameters
/// # Ok::<(), nn::NnError>(())
/// ```
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Init {
    scheme: InitScheme,
    hidden_gain: f32,
    output_gain: f32,
    layer_gains: Vec<(usize, f32)>,
    head_gains: Vec<(usize, f32)>,
}

fn check_gain(name: &'static str, gain: f32) -> Result<f32, NnError> {
    if gain.is_finite() && gain >= 0.0 {
        Ok(gain)
    } else {
        Err(NnError::InvalidHyperparameter {
            name,
            value: gain as f64,
            domain: "finite and ≥ 0",
        })
    }
}

impl Init {
    /// Orthogonal weights with `hidden_gain` on hidden layers and `output_gain` on the output layer; zero biases.
    pub fn orthogonal(hidden_gain: f32, output_gain: f32) -> Result<Self, NnError> {
        Ok(Init {
            scheme: InitScheme::Orthogonal,
            hidden_gain: check_gain("init.hidden_gain", hidden_gain)?,
            output_gain: check_gain("init.output_gain", output_gain)?,
            layer_gains: Vec::new(),
            head_gains: Vec::new(),
        })
    }

    /// Xavier-uniform weights with `gain` on every layer; zero biases.
    pub fn xavier_uniform(gain: f32) -> Result<Self, NnError> {
        let gain = check_gain("init.gain", gain)?;
        Ok(Init {
            scheme: InitScheme::XavierUniform,
            hidden_gain: gain,
            output_gain: gain,
            layer_gains: Vec::new(),
            head_gains: Vec::new(),
        })
    }

    /// PPO actor convention: orthogonal, gain √2 hidden, 0.01 on the policy head.
    pub fn ppo_actor() -> Self {
        Init {
            scheme: InitScheme::Orthogonal,
            hidden_gain: std::f32::consts::SQRT_2,
            output_gain: 0.01,
            layer_gains: Vec::new(),
            head_gains: Vec::new(),
        }
    }

    /// PPO critic convention: orthogonal, gain √2 hidden, 1 on the value head.
    pub fn ppo_critic() -> Self {
        Init {
            scheme: InitScheme::Orthogonal,
            hidden_gain: std::f32::consts::SQRT_2,
            output_gain: 1.0,
            layer_gains: Vec::new(),
            head_gains: Vec::new(),
        }
    }

    /// The released code's initialiser: Xavier uniform with the tanh gain 5/3 (`torch.nn.init.calculate_gain('tanh')`)
    /// on every layer, zero biases.
    pub fn xavier_tanh() -> Self {
        Init {
            scheme: InitScheme::XavierUniform,
            hidden_gain: 5.0 / 3.0,
            output_gain: 5.0 / 3.0,
            layer_gains: Vec::new(),
            head_gains: Vec::new(),
        }
    }

    /// Overrides the gain of layer `layer` (0-based from the input; the output layer is the last).
    pub fn with_layer_gain(mut self, layer: usize, gain: f32) -> Result<Self, NnError> {
        let gain = check_gain("init.layer_gain", gain)?;
        self.layer_gains.retain(|(l, _)| *l != layer);
        self.layer_gains.push((layer, gain));
        Ok(self)
    }

    /// Overrides the gain of output head `head`.
    pub fn with_head_gain(mut self, head: usize, gain: f32) -> Result<Self, NnError> {
        let gain = check_gain("init.head_gain", gain)?;
        self.head_gains.retain(|(h, _)| *h != head);
        self.head_gains.push((head, gain));
        Ok(self)
    }

    /// The weight scheme.
    pub fn scheme(&self) -> InitScheme {
        self.scheme
    }

    /// Gain used for layer `layer` of a network with `n_layers` layers, head `head` (output layer only).
    pub(crate) fn gain(&self, layer: usize, n_layers: usize, head: Option<usize>) -> f32 {
        if let Some(h) = head
            && let Some(&(_, g)) = self.head_gains.iter().find(|(i, _)| *i == h)
        {
            return g;
        }
        if let Some(&(_, g)) = self.layer_gains.iter().find(|(i, _)| *i == layer) {
            return g;
        }
        if layer + 1 == n_layers {
            self.output_gain
        } else {
            self.hidden_gain
        }
    }

    /// Checks the gains and that every per-layer and per-head gain names a layer or head of a network with
    /// `n_layers` layers and `n_heads` heads: the checks before [`crate::Mlp::initialize`] draws.
    pub(crate) fn check_for(&self, n_layers: usize, n_heads: usize) -> Result<(), NnError> {
        // An `Init` read from a file bypasses the constructors' checks.
        check_gain("init.hidden_gain", self.hidden_gain)?;
        check_gain("init.output_gain", self.output_gain)?;
        for &(_, g) in &self.layer_gains {
            check_gain("init.layer_gain", g)?;
        }
        for &(_, g) in &self.head_gains {
            check_gain("init.head_gain", g)?;
        }
        if let Some(&(l, _)) = self.layer_gains.iter().find(|(l, _)| *l >= n_layers) {
            return Err(NnError::IndexOutOfRange {
                what: "layer",
                index: l,
                count: n_layers,
            });
        }
        if let Some(&(h, _)) = self.head_gains.iter().find(|(h, _)| *h >= n_heads) {
            return Err(NnError::IndexOutOfRange {
                what: "head",
                index: h,
                count: n_heads,
            });
        }
        Ok(())
    }

    /// Fills a row-major `rows × n_in` block.
    pub(crate) fn fill_block(&self, block: &mut [f32], n_in: usize, gain: f32, rng: &mut impl Rng) {
        let n_out = block.len() / n_in;
        match self.scheme {
            InitScheme::Orthogonal => orthogonal(block, n_out, n_in, gain, rng),
            InitScheme::XavierUniform => {
                let bound = gain * (6.0 / (n_in + n_out) as f32).sqrt();
                // `new_inclusive` accepts bound = 0 (gain 0 gives a zero matrix); it cannot fail for a finite bound.
                match Uniform::new_inclusive(-bound, bound) {
                    Ok(dist) => block.iter_mut().for_each(|w| *w = dist.sample(rng)),
                    Err(_) => block.fill(0.0),
                }
            }
        }
    }
}

/// Writes `gain · Q` into the row-major `rows × cols` block, Q Haar-distributed with orthonormal rows (rows ≤ cols)
/// or columns (rows > cols). Computed in f64.
fn orthogonal(block: &mut [f32], rows: usize, cols: usize, gain: f32, rng: &mut impl Rng) {
    // Work on the tall orientation: `long × short`, long ≥ short, stored as `short` column vectors of length `long`.
    let (long, short) = if rows >= cols {
        (rows, cols)
    } else {
        (cols, rows)
    };
    let mut columns: Vec<Vec<f64>> = Vec::with_capacity(short);
    for _ in 0..short {
        // A Gaussian vector is linearly dependent on the previous ones with probability 0; redraw if rounding makes
        // it so (norm after projection below 1e-10 of its original).
        loop {
            let mut v: Vec<f64> = (0..long).map(|_| StandardNormal.sample(rng)).collect();
            let original = norm(&v);
            // Gram–Schmidt twice ("twice is enough") for orthogonality to machine precision.
            for _ in 0..2 {
                for q in &columns {
                    let proj: f64 = q.iter().zip(&v).map(|(a, b)| a * b).sum();
                    v.iter_mut().zip(q).for_each(|(x, qi)| *x -= proj * qi);
                }
            }
            let n = norm(&v);
            if n > 1e-10 * original {
                v.iter_mut().for_each(|x| *x /= n);
                columns.push(v);
                break;
            }
        }
    }
    // Gram–Schmidt yields R with a positive diagonal, which is the sign convention that makes Q Haar-distributed.
    let gain = gain as f64;
    for r in 0..rows {
        for c in 0..cols {
            let value = if rows >= cols {
                columns[c][r]
            } else {
                columns[r][c]
            };
            block[r * cols + c] = (gain * value) as f32;
        }
    }
}

fn norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    fn gram(block: &[f32], rows: usize, cols: usize, by_rows: bool) -> Vec<f64> {
        let n = if by_rows { rows } else { cols };
        let mut g = vec![0.0; n * n];
        for a in 0..n {
            for b in 0..n {
                g[a * n + b] = if by_rows {
                    (0..cols)
                        .map(|c| block[a * cols + c] as f64 * block[b * cols + c] as f64)
                        .sum()
                } else {
                    (0..rows)
                        .map(|r| block[r * cols + a] as f64 * block[r * cols + b] as f64)
                        .sum()
                };
            }
        }
        g
    }

    #[test]
    fn orthogonal_blocks_are_orthonormal_times_gain() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        for (rows, cols) in [(5, 9), (9, 5), (7, 7), (1, 4), (4, 1)] {
            let mut block = vec![0.0f32; rows * cols];
            let gain = 1.5f32;
            orthogonal(&mut block, rows, cols, gain, &mut rng);
            let g = gram(&block, rows, cols, rows <= cols);
            let n = rows.min(cols);
            for a in 0..n {
                for b in 0..n {
                    let expected = if a == b { (gain * gain) as f64 } else { 0.0 };
                    // f32 storage of entries of size ≤ 1.5 rounds each by ≤ 1e-7 relative; sums of ≤ 9 products.
                    assert!(
                        (g[a * n + b] - expected).abs() < 1e-5,
                        "{rows}x{cols} gram[{a},{b}] = {}",
                        g[a * n + b]
                    );
                }
            }
        }
    }
}
