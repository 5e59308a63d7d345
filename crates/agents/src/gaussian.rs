//! The diagonal Gaussian's log-density and entropy in (μ, log σ), as the policy, the objectives' ratios and the
//! diagnostics all evaluate them. A leaf module (re-exported by [`crate::policy`]), so that the objectives need not
//! import the policy, which imports the configuration, which holds the objectives' sections.

/// ½·ln(2π).
pub const HALF_LN_2PI: f64 = 0.918_938_533_204_672_8;

/// ln N(a; μ, diag σ²) = Σ_k [−½((a_k − μ_k)/σ_k)² − ln σ_k − ½ ln 2π].
pub fn log_prob(action: &[f64], mean: &[f64], log_std: &[f64]) -> f64 {
    let mut lp = 0.0;
    for ((&a, &m), &ls) in action.iter().zip(mean).zip(log_std) {
        let z = (a - m) * (-ls).exp();
        lp += -0.5 * z * z - ls - HALF_LN_2PI;
    }
    lp
}

/// Entropy of N(μ, diag σ²): Σ_k (ln σ_k + ½ ln(2πe)).
pub fn entropy(log_std: &[f64]) -> f64 {
    log_std.iter().map(|ls| ls + HALF_LN_2PI + 0.5).sum()
}
