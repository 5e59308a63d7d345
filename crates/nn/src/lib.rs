//! Multi-layer perceptrons with hand-written gradients, for the actors and critics of every PPO variant.
//!
//! No autodiff: [`Mlp::backward`] implements the chain rule for affine layers and element-wise [`Activation`]s
//! directly, and the crate's tests check it against central finite differences of an independent f64 forward pass.
//!
//! # What lives where
//! * [`MlpConfig`] / [`Head`]: the shape (input, hidden widths, hidden activation, one or more output heads).
//! * [`Mlp`]: owns **all parameters in one contiguous `Vec<f32>`** ([`Mlp::params`]) and **a gradient buffer of the
//!   same layout** ([`Mlp::grads`]); [`LayerView`]s are offsets into both (weights row-major `n_out × n_in`, then the
//!   bias). Parameter-space penalties (‖θ − θ_old‖²), global-norm clipping, Adam and checkpoints all work on these
//!   flat slices without copying, and extra gradient terms can be added straight into [`Mlp::grads_mut`].
//! * [`ForwardCache`] (caller-owned): one batch's activations between forward and backward. [`Mlp::forward`] takes
//!   `&self`, so one network can serve several batches or threads, each with its own cache.
//! * [`SingleScratch`] (caller-owned): lets [`Mlp::forward_single`] act on one observation without allocating.
//! * [`Init`]: seeded orthogonal (PPO convention) or Xavier-uniform (released code) initialisation, per-layer and
//!   per-head gain overrides, zero biases.
//! * [`Optimizer`] ([`Adam`]): updates any `(&mut [f32], &[f32])` pair of a fixed length, so free parameter vectors
//!   (a state-independent log-std) are optimised like networks. [`clip_grad_norm_many`] clips several slices by their
//!   global norm. The learning rate is the caller's per step (the agents anneal it by the fraction of the budget
//!   spent, so no schedule type lives here).
//! * [`checkpoint`]: a generic atomic, versioned, checksummed container for any serde value (reused by the agents
//!   crate for whole-run checkpoints) and [`checkpoint::save_network`] / [`checkpoint::load_network`]. Its CRC-32
//!   is the `crc32fast` crate's (the IEEE checksum, not hand-written), and files are replaced through the
//!   workspace's one atomic write, `durable::write_atomic`: `durable` is the only workspace crate `nn` depends on,
//!   and it depends on nothing.
//!
//! # Several heads over one trunk
//! An output layer may be split into [`Head`]s (column blocks of the output, each with its own activation and its own
//! initialisation gain). The paper's actor (mean and std from one 128-128 network) and the released code's actor (a
//! 128 → 64 trunk with a mean head and a std head) are both one `Mlp` with two heads; a loss on several heads is
//! backpropagated by writing each head's dL/d(raw output) into its columns ([`Mlp::head_range`]) of one gradient
//! matrix. Because both heads read the same last hidden layer, the backward pass sums their contributions into the
//! trunk automatically. The squashing transforms (max_action·tanh, softplus∘tanh) belong to the caller.
//!
//! # Why f32, and where f64 is used
//! Parameters, activations and gradients are `f32`: these networks are small (≈10⁴–10⁵ parameters) and their speed is
//! bound by GEMM throughput and memory bandwidth, both twice as good in f32 (8 lanes per AVX2 register instead of 4,
//! half the bytes per activation); PPO's stochastic gradients carry noise orders of magnitude above f32 rounding
//! (PyTorch-based PPO implementations train in f32 too). f64 is used where rounding could accumulate or where
//! precision is the point: global gradient norms ([`global_norm`]), Adam's bias corrections, orthogonal
//! initialisation (QR in f64), and the finite-difference gradient checks in the tests. Losses summed over a batch
//! are the caller's; summing them in f64 is recommended.
//!
//! # Speed
//! Batched passes call `matrixmultiply::sgemm` (single-threaded; its default `std` feature selects the AVX2+FMA
//! kernel at run time on CPUs that have it), with transposes expressed as strides, never copies. `tanh` over whole
//! blocks uses a vectorised approximation ([`fast_tanh`], ≤ 1e-7 absolute error, ≤ 2.5 ulp). Figures: docs/PERFORMANCE.md.
//!
//! # Determinism
//! The same seed and config give bit-identical parameters; the same parameters and inputs give bit-identical
//! outputs and gradients on the same machine (no threads, fixed summation orders).
//!
//! # Example: the released code's actor, one gradient step through both heads
//! ```
//! use nn::{Activation, Adam, AdamConfig, ForwardCache, Head, Init, Mlp, MlpConfig, Optimizer};
//! use rand::SeedableRng;
//! let (obs_dim, n_actions, batch) = (5, 2, 3);
//! let head = Head::new(n_actions, Activation::Identity)?;
//! let config = MlpConfig::with_heads(obs_dim, &[128, 64], Activation::Tanh, &[head, head])?;
//! let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0);
//! let mut actor = Mlp::new(config, &Init::xavier_tanh(), &mut rng)?;
//! let mut adam = Adam::new(actor.n_params(), AdamConfig::default());
//!
//! let observations = vec![0.1f32; batch * obs_dim];
//! let mut cache = ForwardCache::new();
//! let raw = actor.forward(&observations, batch, &mut cache)?.to_vec();
//! let (mean_cols, std_cols) = (actor.head_range(0).unwrap(), actor.head_range(1).unwrap());
//! // Any loss: here L = Σ mean + Σ std_raw², so dL/d(mean) = 1 and dL/d(std_raw) = 2·std_raw.
//! let mut d_raw = vec![0.0f32; raw.len()];
//! for (d_row, row) in d_raw.chunks_exact_mut(2 * n_actions).zip(raw.chunks_exact(2 * n_actions)) {
//!     d_row[mean_cols.clone()].fill(1.0);
//!     for c in std_cols.clone() {
//!         d_row[c] = 2.0 * row[c];
//!     }
//! }
//! actor.zero_grads();
//! actor.backward(&mut cache, &d_raw)?;
//! let norm_before = nn::clip_grad_norm(actor.grads_mut(), 0.5)?;
//! actor.step(&mut adam, 1e-4)?;
//! assert!(norm_before > 0.0);
//! # Ok::<(), nn::NnError>(())
//! ```

mod activation;
pub mod checkpoint;
mod config;
mod error;
mod init;
mod kernels;
mod mlp;
mod optim;

pub use activation::{Activation, fast_tanh};
pub use config::{Head, MlpConfig};
pub use error::NnError;
pub use init::{Init, InitScheme};
pub use mlp::{ForwardCache, LayerView, Mlp, SingleScratch};
pub use optim::{Adam, AdamConfig, Optimizer, clip_grad_norm, clip_grad_norm_many, global_norm};
