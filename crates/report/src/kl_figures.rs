//! Figures 2 and 3: KL(π1‖π2) and ΔD_KL = KL(π1‖π2) − KL(π2‖π1) between two 1-D Gaussians
//! π1 = N(μ1, σ1²), π2 = N(μ2, σ2²) over a σ1 × σ2 grid, for the paper's four panels, computed by the
//! `divergence` crate; and the check of the maxima the paper quotes in Section 4.2.
//!
//! The paper draws 3-D surfaces; here they are heat maps (σ1 on x, σ2 on y, the dashed diagonal
//! σ1 = σ2), which show the same function without hiding half of it behind the other half. The grid
//! is `n × n` evenly spaced points including both ends of the σ range, so the corners — where both
//! maxima sit (σ1 at the top of the range, σ2 at the bottom) — are on the grid for every `n`, and the
//! quoted maxima do not depend on the resolution.

use std::fmt::Write as _;
use std::path::Path;

use divergence::{DiagGaussian, try_kl, try_kl_asymmetry};

use crate::error::ReportError;
use crate::figures::{self, ColourScale, HeatMap};
use crate::tabular::Table;

/// One panel of Figures 2 and 3.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Panel {
    /// Letter, `a`–`d`.
    pub letter: char,
    /// Mean of π1.
    pub mu1: f64,
    /// Mean of π2.
    pub mu2: f64,
    /// Range of both σ axes.
    pub sigma: (f64, f64),
}

/// The paper's four panels (Figure 2 and 3 captions).
pub const PANELS: [Panel; 4] = [
    Panel {
        letter: 'a',
        mu1: 1.0,
        mu2: 1.0,
        sigma: (0.01, 0.1),
    },
    Panel {
        letter: 'b',
        mu1: 1.0,
        mu2: 1.1,
        sigma: (0.01, 0.1),
    },
    Panel {
        letter: 'c',
        mu1: 1.0,
        mu2: 1.1,
        sigma: (0.01, 1.0),
    },
    Panel {
        letter: 'd',
        mu1: 1.0,
        mu2: 2.0,
        sigma: (0.01, 1.0),
    },
];

/// KL and ΔD_KL over one panel's grid.
#[derive(Debug, Clone, PartialEq)]
pub struct PanelGrid {
    /// The panel.
    pub panel: Panel,
    /// Points per axis.
    pub n: usize,
    /// Grid values of σ (both axes).
    pub sigmas: Vec<f64>,
    /// `kl[j * n + i] = KL(N(μ1, σ_i²) ‖ N(μ2, σ_j²))`.
    pub kl: Vec<f64>,
    /// `delta[j * n + i] = KL(π1‖π2) − KL(π2‖π1)` at the same point.
    pub delta: Vec<f64>,
}

/// A maximum and where it is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Extremum {
    /// The value.
    pub value: f64,
    /// σ1 there.
    pub sigma1: f64,
    /// σ2 there.
    pub sigma2: f64,
}

impl PanelGrid {
    /// Computes the grid; `n ≥ 2`.
    pub fn compute(panel: Panel, n: usize) -> Result<Self, ReportError> {
        if n < 2 {
            return Err(ReportError::Grid(n));
        }
        let (lo, hi) = panel.sigma;
        let sigmas: Vec<f64> = (0..n)
            // The last point is set exactly: lo + (hi − lo)·1 can round below hi.
            .map(|k| {
                if k + 1 == n {
                    hi
                } else {
                    lo + (hi - lo) * k as f64 / (n - 1) as f64
                }
            })
            .collect();
        let mut kl = Vec::with_capacity(n * n);
        let mut delta = Vec::with_capacity(n * n);
        for &sigma2 in &sigmas {
            let pi2 = DiagGaussian::new(vec![panel.mu2], vec![sigma2]).map_err(|source| {
                ReportError::Gaussian {
                    what: format!("π2 = N({}, {sigma2}²)", panel.mu2),
                    source,
                }
            })?;
            for &sigma1 in &sigmas {
                let pi1 = DiagGaussian::new(vec![panel.mu1], vec![sigma1]).map_err(|source| {
                    ReportError::Gaussian {
                        what: format!("π1 = N({}, {sigma1}²)", panel.mu1),
                        source,
                    }
                })?;
                let pair = |source| ReportError::Gaussian {
                    what: format!(
                        "π1 = N({}, {sigma1}²) against π2 = N({}, {sigma2}²)",
                        panel.mu1, panel.mu2
                    ),
                    source,
                };
                kl.push(try_kl(&pi1, &pi2).map_err(pair)?);
                delta.push(try_kl_asymmetry(&pi1, &pi2).map_err(pair)?);
            }
        }
        Ok(Self {
            panel,
            n,
            sigmas,
            kl,
            delta,
        })
    }

    fn extremum(&self, values: &[f64], key: impl Fn(f64) -> f64) -> Extremum {
        let (index, &value) = values
            .iter()
            .enumerate()
            .max_by(|a, b| key(*a.1).total_cmp(&key(*b.1)))
            .unwrap_or((0, &f64::NAN));
        Extremum {
            value,
            sigma1: self.sigmas[index % self.n],
            sigma2: self.sigmas[index / self.n],
        }
    }

    /// Largest KL(π1‖π2) on the grid.
    pub fn max_kl(&self) -> Extremum {
        self.extremum(&self.kl, |v| v)
    }

    /// Largest ΔD_KL on the grid.
    pub fn max_delta(&self) -> Extremum {
        self.extremum(&self.delta, |v| v)
    }

    /// Most negative ΔD_KL on the grid.
    pub fn min_delta(&self) -> Extremum {
        self.extremum(&self.delta, |v| -v)
    }

    fn kl_scale(&self) -> ColourScale {
        let max = self.max_kl().value;
        let min_positive = self
            .kl
            .iter()
            .copied()
            .filter(|v| *v > 0.0)
            .fold(f64::INFINITY, f64::min);
        let min = self.kl.iter().copied().fold(f64::INFINITY, f64::min);
        if min_positive.is_finite() && max / min_positive > 100.0 {
            // Six decades below the maximum is as far as the eye can tell colours apart; the exact
            // zeros on the diagonal of panel (a) take the bottom colour.
            ColourScale::Log {
                min: min_positive.max(max * 1e-6),
                max,
            }
        } else {
            ColourScale::Linear { min, max }
        }
    }

    fn delta_scale(&self) -> ColourScale {
        let max_abs = self
            .delta
            .iter()
            .fold(0.0f64, |m, v| m.max(v.abs()))
            .max(f64::MIN_POSITIVE);
        ColourScale::SymLog {
            max_abs,
            threshold: max_abs * 1e-4,
        }
    }

    /// Figure 2 panel.
    pub fn kl_figure(&self) -> HeatMap {
        self.figure(
            format!("Fig. 2({}): KL(π1‖π2)", self.panel.letter),
            &self.kl,
            self.kl_scale(),
            "KL(π1‖π2)",
        )
    }

    /// Figure 3 panel.
    pub fn delta_figure(&self) -> HeatMap {
        self.figure(
            format!(
                "Fig. 3({}): ΔD_KL = KL(π1‖π2) − KL(π2‖π1)",
                self.panel.letter
            ),
            &self.delta,
            self.delta_scale(),
            "ΔD_KL",
        )
    }

    /// A heat map of `values` over this panel's (σ1, σ2) grid, its title `what` followed by the panel's means.
    fn figure(
        &self,
        what: String,
        values: &[f64],
        scale: ColourScale,
        colour_label: &str,
    ) -> HeatMap {
        let p = self.panel;
        HeatMap {
            title: format!("{what}, μ1 = {}, μ2 = {}", p.mu1, p.mu2),
            x_label: "σ1".into(),
            y_label: "σ2".into(),
            x_range: p.sigma,
            y_range: p.sigma,
            nx: self.n,
            ny: self.n,
            values: values.to_vec(),
            scale,
            colour_label: colour_label.into(),
            diagonal: true,
        }
    }
}

/// Within a factor √10 (half a decade) of the paper's value: "the same order of magnitude".
fn same_order(ours: f64, paper: f64) -> bool {
    ours > 0.0 && (ours / paper).log10().abs() <= 0.5
}

/// What [`write_kl_figures`] produced.
#[derive(Debug, Clone)]
pub struct KlFigures {
    /// Grids of panels a–d.
    pub grids: Vec<PanelGrid>,
    /// Per grid, the files of its Figure 2 and its Figure 3 panel (in the formats asked for).
    pub files: Vec<[figures::Saved; 2]>,
    /// Markdown section: the maxima table and the verdicts on the paper's quoted maxima.
    pub markdown: String,
}

/// Computes the four panels on an `n × n` grid and writes `fig2_kl_<panel>` and `fig3_dkl_<panel>`
/// (in `formats`) into `out`.
pub fn write_kl_figures(
    out: &Path,
    n: usize,
    formats: figures::Formats,
) -> Result<KlFigures, ReportError> {
    std::fs::create_dir_all(out).map_err(|source| ReportError::Io {
        action: "creating",
        path: out.to_path_buf(),
        source,
    })?;
    let mut grids = Vec::new();
    let mut files = Vec::new();
    for panel in PANELS {
        let grid = PanelGrid::compute(panel, n)?;
        files.push([
            figures::save(
                &grid.kl_figure(),
                &out.join(format!("fig2_kl_{}", panel.letter)),
                formats,
            )?,
            figures::save(
                &grid.delta_figure(),
                &out.join(format!("fig3_dkl_{}", panel.letter)),
                formats,
            )?,
        ]);
        grids.push(grid);
    }
    let markdown = maxima_markdown(&grids);
    Ok(KlFigures {
        grids,
        files,
        markdown,
    })
}

/// The maxima table and the checks of the paper's "from 80 to 10^4" (Fig. 2 b → d) and "ΔD_KL even
/// increased till 10^4" (Fig. 3 c, d).
pub fn maxima_markdown(grids: &[PanelGrid]) -> String {
    let mut md = String::new();
    let n = grids.first().map_or(0, |g| g.n);
    let _ = writeln!(
        md,
        "Grid: {n} × {n} evenly spaced σ values per panel, both ends included (the maxima sit at the \
         corners σ1 = top, σ2 = bottom of the range, so they do not depend on the resolution). \
         Computed with `divergence::{{kl, kl_asymmetry}}`.\n"
    );
    let mut table = Table::new([
        "Panel",
        "μ1",
        "μ2",
        "σ range",
        "max KL(π1‖π2) (at σ1, σ2)",
        "max ΔD_KL (at σ1, σ2)",
        "min ΔD_KL",
    ]);
    for g in grids {
        let p = g.panel;
        let (k, d, m) = (g.max_kl(), g.max_delta(), g.min_delta());
        table.push([
            format!("({})", p.letter),
            p.mu1.to_string(),
            p.mu2.to_string(),
            format!("[{}, {}]", p.sigma.0, p.sigma.1),
            format!("{:.4} ({:.3}, {:.3})", k.value, k.sigma1, k.sigma2),
            format!("{:.4} ({:.3}, {:.3})", d.value, d.sigma1, d.sigma2),
            format!("{:.4}", m.value),
        ]);
    }
    md.push_str(&table.markdown());
    md.push('\n');
    let find = |letter: char| grids.iter().find(|g| g.panel.letter == letter);
    let _ = writeln!(
        md,
        "Criterion: a quoted value \"holds\" when ours is within a factor √10 (half a decade) of it, \
         i.e. the same order of magnitude, which is all a number read off a 3-D surface can claim.\n"
    );
    if let (Some(b), Some(d)) = (find('b'), find('d')) {
        let (kb, kd) = (b.max_kl().value, d.max_kl().value);
        let holds = same_order(kb, 80.0) && same_order(kd, 1e4);
        let _ = writeln!(
            md,
            "- **Fig. 2, \"the maximum of KL-divergence increases from 80 to 10^4\" ((b) → (d))**: ours \
             {kb:.2} → {kd:.1}, a factor {:.0} ({:.2} decades; the paper says two). {}. Note that (b) → \
             (d) changes both the σ range and μ2 (1.1 → 2), so the increase is not due to the σ range \
             alone: (c), with the wider range but μ2 = 1.1, reaches {:.1}.",
            kd / kb,
            (kd / kb).log10(),
            if holds {
                "**Holds** (same order of magnitude at both ends)"
            } else {
                "**Does not hold** (not within half a decade)"
            },
            find('c').map_or(f64::NAN, |c| c.max_kl().value)
        );
    }
    if let (Some(c), Some(d)) = (find('c'), find('d')) {
        let (dc, dd) = (c.max_delta().value, d.max_delta().value);
        let verdict = |v: f64| {
            if same_order(v, 1e4) {
                "same order as 10^4"
            } else {
                "not within half a decade of 10^4"
            }
        };
        let _ = writeln!(
            md,
            "- **Fig. 3, \"ΔD_KL even increased till 10^4\" in (c) and (d)**: ours max ΔD_KL = {dc:.1} \
             in (c) ({}) and {dd:.1} in (d) ({}). {}.",
            verdict(dc),
            verdict(dd),
            if same_order(dc, 1e4) && same_order(dd, 1e4) {
                "**Holds** for both panels"
            } else {
                "**Holds only in part**"
            }
        );
    }
    md
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn same_order_means_within_half_a_decade() {
        // √10 ≈ 3.162: 97.2 is 1.2 × 80, 800 is 10 × 80.
        assert!(
            same_order(97.2, 80.0) && same_order(80.0 * 3.1, 80.0) && same_order(80.0 / 3.1, 80.0)
        );
        assert!(!same_order(800.0, 80.0) && !same_order(80.0 / 3.2, 80.0));
    }
}
