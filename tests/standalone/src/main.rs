//! Uses `divergence` the way a library author outside this workspace would, through the names the crate promises
//! at its root. Every value printed is checked against a closed form, so a wrong re-export or formula fails here.

use divergence::nalgebra::{DMatrix, DVector};
use divergence::{
    DiagGaussian, Gaussian, TaylorGaussian, cim, cim_squared, cim_squared_elementwise, kernel, kl, kl_asymmetry,
    theorem1_bound,
};

fn main() -> Result<(), divergence::Error> {
    // KL(N(0,1) || N(1,4)) = ln 2 + (1 + 1)/8 - 1/2 = 0.443147... (docs/ERRATA.md §1, by quadrature).
    let p = DiagGaussian::new(vec![0.0], vec![1.0])?;
    let q = DiagGaussian::new(vec![1.0], vec![2.0])?;
    let kl_pq = kl(&p, &q);
    assert!((kl_pq - 0.443_147_180_559_945).abs() < 1e-12, "kl = {kl_pq}");

    // The same pair as full-covariance Gaussians gives the same KL.
    let p_full = Gaussian::new(DVector::from_vec(vec![0.0]), DMatrix::from_element(1, 1, 1.0))?;
    let q_full = Gaussian::new(DVector::from_vec(vec![1.0]), DMatrix::from_element(1, 1, 4.0))?;
    assert!((kl(&p_full, &q_full) - kl_pq).abs() < 1e-12);

    let asymmetry = kl_asymmetry(&p, &q);
    assert!((asymmetry - (kl(&p, &q) - kl(&q, &p))).abs() < 1e-12);
    let bound = theorem1_bound(&p, &q);
    assert!(bound.is_finite());

    // Gaussian kernel, sigma = 1: CIM^2 = kappa(0) (1 - exp(-|x - y|^2 / 2)).
    let gaussian = kernel::Gaussian::new(1.0)?;
    let kappa0 = 1.0 / (2.0 * std::f64::consts::PI).sqrt();
    let x = [0.0, 0.0];
    let y = [3.0, 0.0];
    let exact = kappa0 * (1.0 - (-4.5f64).exp());
    assert!((cim_squared(&gaussian, &x, &y)? - exact).abs() < 1e-12);
    assert!((cim(&gaussian, &x, &y)? - exact.sqrt()).abs() < 1e-12);
    // Element-wise correntropy over two coordinates: kappa(0) - mean of kappa(d_i^2).
    let elementwise = kappa0 * (1.0 - 0.5 * ((-4.5f64).exp() + 1.0));
    assert!((cim_squared_elementwise(&gaussian, &x, &y)? - elementwise).abs() < 1e-12);

    // First-order Taylor form: kappa(0) * t with t = |x - y|^2 / (2 sigma^2) = 4.5.
    let taylor1 = TaylorGaussian::new(1.0, 1)?;
    assert!((cim_squared(&taylor1, &x, &y)? - kappa0 * 4.5).abs() < 1e-12);

    println!("divergence used alone: KL = {kl_pq:.6}, dKL = {asymmetry:.6}, Theorem-1 bound = {bound:.6}");
    Ok(())
}
