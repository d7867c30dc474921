//! Arguments of `gyronoise plot …` and `gyronoise report`. The flag groups they share
//! with the other commands (and the figure's checks: a figure's path, format and size are
//! checked before any data are read, so a typo costs nothing) are [`crate::args_shared`].

use crate::args_shared::{FigureOut, FitFlags, ReadArgs, SweepFlags, TauArgs};
use crate::choices::OutliersArg;
use clap::{Args, Subcommand};
use std::path::PathBuf;

/// `gyronoise plot …`: write one figure to a file.
#[derive(Debug, Subcommand)]
pub enum PlotCommand {
    /// Allan deviation of one run on log-log axes; with --fit, the fitted model, each
    /// term's asymptote and the fit's tau range.
    Allan(PlotAllanArgs),
    /// Allan deviation of every run of a manifest overlaid (or of one campaign).
    AllanSweep(PlotAllanSweepArgs),
    /// a1 against 1/P per campaign with the fitted line a1 = b0 + b1/P, from a sweep
    /// table (CSV) or a manifest (TOML).
    Sweep(PlotSweepArgs),
}

/// `gyronoise plot allan`.
#[derive(Debug, Args)]
pub struct PlotAllanArgs {
    /// How to read the run.
    #[command(flatten)]
    pub read: ReadArgs,
    /// The tau grid.
    #[command(flatten)]
    pub tau: TauArgs,
    /// Fit the noise model (eq. 1) and draw it.
    #[arg(long)]
    pub fit: bool,
    /// The estimator and, with --fit, the fit.
    #[command(flatten)]
    pub fit_flags: FitFlags,
    /// Outliers: single samples or bursts of up to 4 far off their neighbours, found by
    /// the MAD test on the rate's first differences (as `allan` and `fit` screen them).
    #[arg(long, value_enum, default_value = "flag")]
    pub outliers: OutliersArg,
    /// The figure.
    #[command(flatten)]
    pub fig: FigureOut,
}

/// `gyronoise plot allan-sweep`.
#[derive(Debug, Args)]
pub struct PlotAllanSweepArgs {
    /// The TOML manifest.
    pub manifest: PathBuf,
    /// Only this campaign's runs.
    #[arg(long)]
    pub campaign: Option<String>,
    /// The tau grid.
    #[command(flatten)]
    pub tau: TauArgs,
    /// The estimator (and the per-run fit, which the analysis of a manifest runs).
    #[command(flatten)]
    pub fit: FitFlags,
    /// The figure.
    #[command(flatten)]
    pub fig: FigureOut,
}

/// `gyronoise plot sweep`.
#[derive(Debug, Args)]
pub struct PlotSweepArgs {
    /// A CSV table (campaign,current_ma,intensity,a1) or a TOML manifest (by extension .toml).
    pub input: PathBuf,
    /// The sweep fit and, for a manifest, the per-run analysis.
    #[command(flatten)]
    pub sweep: SweepFlags,
    /// The figure.
    #[command(flatten)]
    pub fig: FigureOut,
}

/// `gyronoise report`.
#[derive(Debug, Args)]
pub struct ReportArgs {
    /// The TOML manifest.
    pub manifest: PathBuf,
    /// Write the HTML to this file (atomically) instead of standard output.
    #[arg(long, short = 'o', value_name = "FILE")]
    pub output: Option<PathBuf>,
    /// The report's title (default: "gyronoise report: " and the manifest's name).
    #[arg(long)]
    pub title: Option<String>,
    /// Leave the generation time out, so the same inputs give the same bytes (the time
    /// shown is otherwise now, or SOURCE_DATE_EPOCH when that is set).
    #[arg(long)]
    pub no_timestamp: bool,
    /// The sweep fit and, for a manifest, the per-run analysis.
    #[command(flatten)]
    pub sweep: SweepFlags,
    /// Add a section with this gyro's trend across the campaigns of the results store.
    #[arg(long, value_name = "SERIAL")]
    pub gyro: Option<String>,
    /// The results store for --gyro (default: as for `gyronoise store`).
    #[arg(long, value_name = "FILE", requires = "gyro")]
    pub store: Option<std::path::PathBuf>,
}
