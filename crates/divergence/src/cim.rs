//! Correntropy induced metric on vectors: whole-vector (Eqs. CIM, cim2 in
//! parameter space, O(P) and allocation-free) and elementwise (classical
//! correntropy, the released code's form on policy outputs).
//!
//! **Error policy.** Every function here returns `Result`: the length and
//! emptiness checks are O(1), so the checked form costs nothing measurable
//! even at P = 10⁶. Entries are not checked for finiteness (that would be a
//! second pass over the data); NaN inputs give a NaN result.
//!
//! **Element types.** The slice functions are generic over [`Real`]
//! (`f64` and `f32`): networks store f32 parameters, and the CIM of two f32
//! buffers is accumulated in f64 without copying them.

use crate::error::check_len;
use crate::{Error, Kernel};

mod sealed {
    pub trait Sealed {}
    impl Sealed for f32 {}
    impl Sealed for f64 {}
}

/// Element types accepted by the CIM slice functions: `f64` and `f32`.
/// Arithmetic is always in f64; gradients are rounded to the element type.
/// Sealed: the crate's accumulation guarantees are stated for these two.
///
/// ```
/// use divergence::Real;
/// assert_eq!(0.1f32.to_f64(), f64::from(0.1f32));
/// assert_eq!(f32::from_f64(0.5), 0.5f32);
/// assert_eq!(1.0f32.add_narrowed(0.25), 1.25f32);
/// ```
pub trait Real: Copy + sealed::Sealed {
    /// Widen to f64 (exact).
    fn to_f64(self) -> f64;
    /// Round from f64.
    fn from_f64(value: f64) -> Self;
    /// `self + Self::from_f64(value)` in the element type's own arithmetic: for f32 the addend is rounded to f32
    /// and the f32 sum rounded again (what [`cim_squared_grad_accumulate_parts`] does to a gradient buffer).
    fn add_narrowed(self, value: f64) -> Self;
}

impl Real for f64 {
    #[inline(always)]
    fn to_f64(self) -> f64 {
        self
    }
    #[inline(always)]
    fn from_f64(value: f64) -> Self {
        value
    }
    #[inline(always)]
    fn add_narrowed(self, value: f64) -> Self {
        self + value
    }
}

impl Real for f32 {
    #[inline(always)]
    fn to_f64(self) -> f64 {
        f64::from(self)
    }
    #[inline(always)]
    fn from_f64(value: f64) -> Self {
        value as f32
    }
    #[inline(always)]
    fn add_narrowed(self, value: f64) -> Self {
        self + value as f32
    }
}

/// Checks `y` against `x`: same length, non-empty.
pub(crate) fn check_pair<T>(x: &[T], y: &[T]) -> Result<(), Error> {
    if x.is_empty() {
        return Err(Error::Empty { what: "x" });
    }
    check_len("y", x.len(), y.len())
}

/// [`check_pair`], then `grad_x` as long as `x`: the checks of every function that writes a gradient.
pub(crate) fn check_grad_pair<T>(x: &[T], y: &[T], grad_x: &[T]) -> Result<(), Error> {
    check_pair(x, y)?;
    check_len("grad_x", x.len(), grad_x.len())
}

/// `‖x − y‖²`, accumulated in f64 with eight independent partial sums (which
/// lets the compiler vectorise it).
///
/// # Errors
/// [`Error::Empty`] (`what = "x"`), [`Error::LengthMismatch`] (`what = "y"`).
///
/// ```
/// use divergence::squared_distance;
/// assert_eq!(squared_distance(&[1.0f32, 2.0], &[0.0, 0.0])?, 5.0);
/// # Ok::<(), divergence::Error>(())
/// ```
pub fn squared_distance<T: Real>(x: &[T], y: &[T]) -> Result<f64, Error> {
    check_pair(x, y)?;
    Ok(sum_sq_diff(x, y))
}

#[inline]
fn sum_sq_diff<T: Real>(x: &[T], y: &[T]) -> f64 {
    const LANES: usize = 8;
    let mut acc = [0.0f64; LANES];
    let (xc, yc) = (x.chunks_exact(LANES), y.chunks_exact(LANES));
    let (xr, yr) = (xc.remainder(), yc.remainder());
    for (a, b) in xc.zip(yc) {
        for i in 0..LANES {
            let d = a[i].to_f64() - b[i].to_f64();
            acc[i] += d * d;
        }
    }
    let mut tail = 0.0;
    for (a, b) in xr.iter().zip(yr) {
        let d = a.to_f64() - b.to_f64();
        tail += d * d;
    }
    let pairs = [
        acc[0] + acc[4],
        acc[1] + acc[5],
        acc[2] + acc[6],
        acc[3] + acc[7],
    ];
    (pairs[0] + pairs[2]) + (pairs[1] + pairs[3]) + tail
}

/// Whole-vector CIM²: `κ(0) − κ(‖x − y‖²)` (Eq. CIM squared, applied to whole
/// vectors as in Eq. cim2 / CIMe: PPO-CIM's penalty between θ_old and θ).
///
/// For the Gaussian kernel this is `κ(0)(1 − e^{−‖x−y‖²/(2σ²)})`. O(P), no
/// allocation. Symmetric in `x`, `y`; for positive-definite kernels
/// `0 ≤ CIM² ≤ κ(0)`.
///
/// # Errors
/// [`Error::Empty`] (`what = "x"`), [`Error::LengthMismatch`] (`what = "y"`).
///
/// ```
/// use divergence::{cim_squared, kernel::Gaussian};
/// let k = Gaussian::new(1.0)?;
/// // Errata §4: N(0,1) vs N(10,1) on (μ, σ) outputs: CIM² = 0.399 while KL = 50.
/// let c = cim_squared(&k, &[0.0, 1.0], &[10.0, 1.0])?;
/// assert!((c - 0.398_942_280_401_432_7).abs() < 1e-15);
/// # Ok::<(), divergence::Error>(())
/// ```
pub fn cim_squared<K: Kernel + ?Sized, T: Real>(
    kernel: &K,
    x: &[T],
    y: &[T],
) -> Result<f64, Error> {
    check_pair(x, y)?;
    Ok(kernel.cim_squared_at(sum_sq_diff(x, y)))
}

/// Whole-vector CIM: `√(κ(0) − κ(‖x − y‖²))` (Eq. CIM).
///
/// # Errors
/// As [`cim_squared`], plus [`Error::NegativeCimSquared`] when CIM² < 0,
/// which only a non-positive-definite "kernel" such as an even-order
/// [`TaylorGaussian`](crate::TaylorGaussian) far from its centre can produce.
///
/// ```
/// use divergence::{cim, cim_squared, kernel::Laplacian};
/// let k = Laplacian::new(1.0)?;
/// let (x, y) = ([0.0, 3.0], [4.0, 0.0]);
/// assert_eq!(cim(&k, &x, &y)?, cim_squared(&k, &x, &y)?.sqrt());
/// # Ok::<(), divergence::Error>(())
/// ```
pub fn cim<K: Kernel + ?Sized, T: Real>(kernel: &K, x: &[T], y: &[T]) -> Result<f64, Error> {
    let c2 = cim_squared(kernel, x, y)?;
    if c2 < 0.0 {
        return Err(Error::NegativeCimSquared { value: c2 });
    }
    Ok(c2.sqrt())
}

/// Whole-vector CIM² and its gradient with respect to `x`, written into
/// `grad_x`:
///
/// `∂CIM²/∂x = −2 κ'(‖x − y‖²) (x − y)`
///
/// (κ' is [`Kernel::derivative`]; for the Gaussian this is
/// `κ(‖x−y‖²)/σ² · (x − y)`). The gradient with respect to `y` is its
/// negative. At `x = y` the gradient is 0. Two passes over the data, no
/// allocation.
///
/// # Errors
/// As [`cim_squared`], plus [`Error::LengthMismatch`] (`what = "grad_x"`).
///
/// ```
/// use divergence::{cim_squared_grad, kernel::Gaussian};
/// let k = Gaussian::new(1.0)?;
/// let mut g = [0.0f32; 2];
/// let c = cim_squared_grad(&k, &[1.0f32, 0.0], &[0.0, 0.0], &mut g)?;
/// assert!(c > 0.0 && g[0] > 0.0 && g[1] == 0.0);
/// # Ok::<(), divergence::Error>(())
/// ```
pub fn cim_squared_grad<K: Kernel + ?Sized, T: Real>(
    kernel: &K,
    x: &[T],
    y: &[T],
    grad_x: &mut [T],
) -> Result<f64, Error> {
    check_grad_pair(x, y, grad_x)?;
    let d = sum_sq_diff(x, y);
    let scale = grad_scale(kernel, d);
    for ((g, a), b) in grad_x.iter_mut().zip(x).zip(y) {
        *g = T::from_f64(scale * (a.to_f64() - b.to_f64()));
    }
    Ok(kernel.cim_squared_at(d))
}

/// Whole-vector CIM² and `grad_x += weight · ∂CIM²/∂x`: the form an
/// optimiser wants when adding the penalty `weight · CIM²(θ, θ_old)` (e.g.
/// `weight = α` of Eq. CIMe) to a gradient it already holds. Same cost as
/// [`cim_squared_grad`].
///
/// # Errors
/// As [`cim_squared_grad`].
///
/// ```
/// use divergence::{cim_squared_grad_accumulate, kernel::Gaussian};
/// let k = Gaussian::new(1.0)?;
/// let mut g = [1.0, 1.0];
/// cim_squared_grad_accumulate(&k, &[0.0, 0.0], &[0.0, 0.0], 2.0, &mut g)?;
/// assert_eq!(g, [1.0, 1.0]); // zero penalty gradient at θ = θ_old
/// # Ok::<(), divergence::Error>(())
/// ```
pub fn cim_squared_grad_accumulate<K: Kernel + ?Sized, T: Real>(
    kernel: &K,
    x: &[T],
    y: &[T],
    weight: f64,
    grad_x: &mut [T],
) -> Result<f64, Error> {
    check_grad_pair(x, y, grad_x)?;
    let d = sum_sq_diff(x, y);
    let scale = weight * grad_scale(kernel, d);
    for ((g, a), b) in grad_x.iter_mut().zip(x).zip(y) {
        *g = T::from_f64(g.to_f64() + scale * (a.to_f64() - b.to_f64()));
    }
    Ok(kernel.cim_squared_at(d))
}

/// `‖x − y‖²` of two vectors each stored as consecutive slices ("parts", e.g. a network's weights and a separate
/// log-std vector), without concatenating them: the parts' [`squared_distance`]s summed in part order. Empty parts
/// are allowed (they add nothing) as long as the whole vector is not empty.
///
/// # Errors
/// [`Error::LengthMismatch`] when `y` has another number of parts (`what = "y (number of parts)"`) or a part of
/// another length (`what = "y (a part)"`); [`Error::Empty`] (`what = "x"`) when every part is empty.
///
/// ```
/// use divergence::{squared_distance, squared_distance_parts};
/// let (x, y) = ([1.0f32, 2.0, 3.0], [0.0f32, 0.0, 1.0]);
/// let parts = squared_distance_parts(&[&x[..2], &x[2..]], &[&y[..2], &y[2..]])?;
/// assert_eq!(parts, squared_distance(&x, &y)?);
/// # Ok::<(), divergence::Error>(())
/// ```
pub fn squared_distance_parts<T: Real>(x: &[&[T]], y: &[&[T]]) -> Result<f64, Error> {
    check_parts(x, y)?;
    Ok(sum_sq_diff_parts(x, y))
}

/// Whole-vector CIM² of two vectors stored as parts (see [`squared_distance_parts`]), and
/// `grad_x += weight · ∂CIM²/∂x` part by part, with `∂CIM²/∂x = −2 κ'(‖x − y‖²) (x − y)` as in
/// [`cim_squared_grad`]. Returns the unweighted CIM².
///
/// Unlike [`cim_squared_grad_accumulate`], which adds in f64 and rounds once, each gradient entry here becomes
/// [`Real::add_narrowed`]`(g, weight · ∂_i)`: for f32 the penalty's gradient is rounded to f32 before the f32
/// addition. That is the arithmetic the agents' PPO-CIM parameter-space penalty has always used, kept so that its
/// results stay the same to the bit whatever the buffer holds. Where `x = y` (`‖x − y‖² = 0`; also for a NaN
/// distance, whose CIM² is NaN) `grad_x` is left untouched.
///
/// # Errors
/// As [`squared_distance_parts`], plus [`Error::LengthMismatch`] when `grad_x` has another number of parts
/// (`what = "grad_x (number of parts)"`) or a part of another length (`what = "grad_x (a part)"`).
///
/// ```
/// use divergence::{cim_squared_grad, cim_squared_grad_accumulate_parts, kernel::Gaussian};
/// let k = Gaussian::new(1.0)?;
/// let (x, y) = ([1.0f32, 0.5, -1.0], [0.0f32, 0.0, 0.0]);
/// let (mut g0, mut g1) = ([0.0f32; 2], [0.0f32; 1]);
/// let c = cim_squared_grad_accumulate_parts(&k, &[&x[..2], &x[2..]], &[&y[..2], &y[2..]], 1.0, &mut [&mut g0, &mut g1])?;
/// let mut whole = [0.0f32; 3];
/// assert_eq!(c, cim_squared_grad(&k, &x, &y, &mut whole)?);
/// assert_eq!([g0[0], g0[1], g1[0]], whole);
/// # Ok::<(), divergence::Error>(())
/// ```
pub fn cim_squared_grad_accumulate_parts<K: Kernel + ?Sized, T: Real>(
    kernel: &K,
    x: &[&[T]],
    y: &[&[T]],
    weight: f64,
    grad_x: &mut [&mut [T]],
) -> Result<f64, Error> {
    check_parts(x, y)?;
    check_len("grad_x (number of parts)", x.len(), grad_x.len())?;
    for (part, grad) in x.iter().zip(grad_x.iter()) {
        check_len("grad_x (a part)", part.len(), grad.len())?;
    }
    let d = sum_sq_diff_parts(x, y);
    if d > 0.0 {
        let scale = weight * grad_scale(kernel, d);
        for ((grad, xp), yp) in grad_x.iter_mut().zip(x).zip(y) {
            for ((g, a), b) in grad.iter_mut().zip(xp.iter()).zip(yp.iter()) {
                *g = g.add_narrowed(scale * (a.to_f64() - b.to_f64()));
            }
        }
    }
    Ok(kernel.cim_squared_at(d))
}

fn check_parts<T>(x: &[&[T]], y: &[&[T]]) -> Result<(), Error> {
    check_len("y (number of parts)", x.len(), y.len())?;
    for (a, b) in x.iter().zip(y) {
        check_len("y (a part)", a.len(), b.len())?;
    }
    if x.iter().all(|part| part.is_empty()) {
        return Err(Error::Empty { what: "x" });
    }
    Ok(())
}

fn sum_sq_diff_parts<T: Real>(x: &[&[T]], y: &[&[T]]) -> f64 {
    let mut d = 0.0;
    for (a, b) in x.iter().zip(y) {
        d += sum_sq_diff(a, b);
    }
    d
}

/// `−2κ'(d)`, with the `d = 0` case (where `x − y = 0` and a Laplacian's κ'
/// is infinite) mapped to 0.
#[inline]
fn grad_scale<K: Kernel + ?Sized>(kernel: &K, d: f64) -> f64 {
    if d == 0.0 {
        0.0
    } else {
        -2.0 * kernel.derivative(d)
    }
}

/// Elementwise CIM² (classical correntropy of Liu, Pokharel and Príncipe,
/// 2007): `κ(0) − (1/N) Σ_i κ((x_i − y_i)²)`, `N = x.len()`.
///
/// This is the sample estimator of Eq. CIM with `V_σ(p,q) = E[κ(p − q)]`
/// (Eq. eq:cor) over the N coordinate pairs, and the form the released code
/// applies to concatenated (μ(s), σ(s)) outputs. It is a metric for
/// positive-definite kernels (`‖Φ⃗(x) − Φ⃗(y)‖²/(2N)` for the stacked feature
/// map). For N = 1 it equals [`cim_squared`].
///
/// # Errors
/// [`Error::Empty`] (`what = "x"`), [`Error::LengthMismatch`] (`what = "y"`).
///
/// ```
/// use divergence::{cim_squared_elementwise, kernel::Gaussian, Kernel};
/// let k = Gaussian::new(1.0)?;
/// let c = cim_squared_elementwise(&k, &[0.0, 1.0], &[10.0, 1.0])?;
/// assert!((c - 0.5 * k.cim_squared_at(100.0)).abs() < 1e-16);
/// # Ok::<(), divergence::Error>(())
/// ```
pub fn cim_squared_elementwise<K: Kernel + ?Sized, T: Real>(
    kernel: &K,
    x: &[T],
    y: &[T],
) -> Result<f64, Error> {
    check_pair(x, y)?;
    let mut acc = 0.0;
    for (a, b) in x.iter().zip(y) {
        let d = a.to_f64() - b.to_f64();
        acc += kernel.cim_squared_at(d * d);
    }
    Ok(acc / x.len() as f64)
}

/// Elementwise CIM² and its gradient with respect to `x`:
/// `∂/∂x_i = −(2/N) κ'((x_i − y_i)²) (x_i − y_i)` (0 where `x_i = y_i`).
/// For per-row values over a batch see
/// [`batch::cim_elementwise_batch`](crate::batch::cim_elementwise_batch).
///
/// # Errors
/// As [`cim_squared_elementwise`], plus [`Error::LengthMismatch`]
/// (`what = "grad_x"`).
///
/// ```
/// use divergence::{cim_squared_elementwise_grad, kernel::Cauchy};
/// let k = Cauchy::new(1.0)?;
/// let mut g = [0.0; 2];
/// let c = cim_squared_elementwise_grad(&k, &[1.0, 0.0], &[0.0, 0.0], &mut g)?;
/// assert_eq!(c, 0.25); // ½(½ + 0)
/// assert_eq!(g, [0.25, 0.0]); // −(2/2)·(−¼)·1
/// # Ok::<(), divergence::Error>(())
/// ```
pub fn cim_squared_elementwise_grad<K: Kernel + ?Sized, T: Real>(
    kernel: &K,
    x: &[T],
    y: &[T],
    grad_x: &mut [T],
) -> Result<f64, Error> {
    check_grad_pair(x, y, grad_x)?;
    let inv_n = 1.0 / x.len() as f64;
    let mut acc = 0.0;
    for ((g, a), b) in grad_x.iter_mut().zip(x).zip(y) {
        let d = a.to_f64() - b.to_f64();
        let d2 = d * d;
        acc += kernel.cim_squared_at(d2);
        *g = T::from_f64(inv_n * grad_scale(kernel, d2) * d);
    }
    Ok(acc * inv_n)
}
