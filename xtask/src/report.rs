//! `cargo xtask report`: the command line of the `report` crate (argument parsing, then [`::report::generate`] or
//! [`::report::write_figures_only`]); what the report holds and how it is computed is documented there.
//!
//! ```text
//! cargo xtask report --results results [--results more-results ...] [--out DIR] [--profile NAME] [--formats png]
//!                    [--sweep SWEEP-PAGES ...]
//! cargo xtask report --figures-only --out DIR      # Figures 2 and 3 only: no runs needed
//! ```

use std::path::PathBuf;

use ::report::figures::{self, Formats};
use ::report::{Options, Written};

/// Arguments of `cargo xtask report`.
#[derive(Debug, Clone, clap::Args)]
pub struct Args {
    /// A folder to search for run folders (repeatable; default `results`).
    #[arg(long = "results", value_name = "DIR")]
    pub results: Vec<PathBuf>,
    /// Output folder (default: under the one `--results DIR`, `DIR/<profile>/report/` or `DIR/report/`; with
    /// several `--results`, required).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Report only this profile (default: every profile found, each separately).
    #[arg(long)]
    pub profile: Option<String>,
    /// Only draw Figures 2 and 3 (no runs needed) into `--out` (default `results/figures`).
    #[arg(long)]
    pub figures_only: bool,
    /// Points per σ axis of Figures 2 and 3.
    #[arg(long, default_value_t = 200)]
    pub grid: usize,
    /// Moving-mean window of Figure 5, in episodes.
    #[arg(long, default_value_t = 100)]
    pub smooth_episodes: usize,
    /// Moving-mean window of Figure 4, in updates.
    #[arg(long, default_value_t = 50)]
    pub smooth_updates: usize,
    /// Bootstrap resamples of the IQM confidence intervals.
    #[arg(long, default_value_t = 10_000)]
    pub resamples: usize,
    /// Seed of the bootstrap's generator.
    #[arg(long, default_value_t = 0)]
    pub bootstrap_seed: u64,
    /// Figure files: `png-svg` (both) or `png` (what `docs/results/` commits; the reports then link no SVG).
    #[arg(
        long,
        default_value_t = Formats::PngSvg,
        value_parser = clap::builder::TypedValueParser::try_map(
            clap::builder::PossibleValuesParser::new(Formats::NAMES),
            |s| s.parse::<Formats>(),
        ),
    )]
    pub formats: Formats,
    /// A sweep's pages folder (`cargo xtask sweep --out DIR`, holding `sweep.json`; repeatable): the answer page of
    /// the sweep's profile shows its best points' fresh-seed tests. Its runs are read under the folder's parent and
    /// grandparent, where `sweep` puts them.
    #[arg(long = "sweep", value_name = "DIR")]
    pub sweeps: Vec<PathBuf>,
}

impl Args {
    /// The report's options these arguments ask for.
    pub fn options(&self) -> Options {
        Options {
            results: self.results.clone(),
            out: self.out.clone(),
            profile: self.profile.clone(),
            grid: self.grid,
            smooth_episodes: self.smooth_episodes,
            smooth_updates: self.smooth_updates,
            resamples: self.resamples,
            bootstrap_seed: self.bootstrap_seed,
            formats: self.formats,
            committed: None,
            sweeps: self.sweeps.clone(),
        }
    }
}

/// Runs the task from the command line.
pub fn run(args: &Args) -> anyhow::Result<()> {
    if args.figures_only {
        let out = args
            .out
            .clone()
            .unwrap_or_else(|| PathBuf::from("results/figures"));
        let written = ::report::write_figures_only(&out, args.grid, args.formats)?;
        println!(
            "wrote {} figure files and {} into {}",
            written
                .figures
                .files
                .iter()
                .flatten()
                .flat_map(figures::Saved::paths)
                .count(),
            written.summary.display(),
            out.display()
        );
        print!("{}", written.figures.markdown);
        return Ok(());
    }
    for Written {
        profile,
        out,
        files,
    } in ::report::generate(&args.options())?
    {
        println!(
            "profile `{profile}`: {} files in {} (start with report.md)",
            files.len(),
            out.display()
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `--formats` takes each value's spelling and nothing else; the default is both formats.
    #[test]
    fn formats_parse_by_name() {
        use clap::Parser;
        #[derive(Debug, clap::Parser)]
        struct Cli {
            #[command(flatten)]
            args: Args,
        }
        let parse = |argv: &[&str]| Cli::try_parse_from(argv).map(|c| c.args.formats);
        assert_eq!(parse(&["x"]).unwrap(), Formats::PngSvg);
        assert_eq!(parse(&["x", "--formats", "png"]).unwrap(), Formats::Png);
        assert_eq!(
            parse(&["x", "--formats", "png-svg"]).unwrap(),
            Formats::PngSvg
        );
        assert!(parse(&["x", "--formats", "svg"]).is_err());
    }
}
