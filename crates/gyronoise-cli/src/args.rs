//! Command-line arguments (first stage: what the user typed) and their conversion into
//! library options (second stage), after ripgrep's lowargs -> hiargs.

use anyhow::Result;
use clap::{Args, Parser, Subcommand};
use gyronoise::model::{FitOptions, TermSet, Weighting};
use gyronoise::read::{Column, Format, InputKind, ReadOptions};
use gyronoise::{Estimator, TauGrid};
use std::path::PathBuf;

/// Gyro noise analysis: Allan variance, IEEE noise-model fit, and the quantum /
/// non-quantum split of a ring laser gyro's angle random walk.
#[derive(Debug, Parser)]
#[command(name = "gyronoise", version, about, long_about = None)]
pub struct Cli {
    /// Worker threads for the estimators (default: one per core; at most 1024).
    #[arg(long, global = true)]
    pub threads: Option<usize>,
    /// The command.
    #[command(subcommand)]
    pub command: Command,
}

/// The commands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Allan variance (and family) of one run, on a tau grid.
    Allan(AllanArgs),
    /// Least-squares fit of the noise model (eq. 1) to one run's Allan variance.
    Fit(FitArgs),
    /// Fit a1 = b0 + b1/P per campaign from a sweep table (CSV) or manifest (TOML).
    Sweep(SweepArgs),
    /// Theory calculators: quantum-limited and lock-in ARW.
    #[command(subcommand)]
    Theory(TheoryCommand),
    /// Simulate gyro runs and sweeps (counts from a phase accumulator).
    #[command(subcommand)]
    Simulate(crate::simulate::SimulateCommand),
    /// Figures as SVG or PNG: one run's Allan deviation, a manifest's runs overlaid, a1 versus 1/P.
    #[command(subcommand)]
    Plot(crate::args_plot::PlotCommand),
    /// One self-contained HTML report of a manifest sweep.
    Report(crate::args_plot::ReportArgs),
    /// The results store: every campaign of every gyro in one SQLite file, and trends.
    Store(crate::store_cmd::StoreArgs),
    /// Every axis of an IMU log (ROS 1/ROS 2 bag, or CSV with a time column): Allan
    /// deviation and fit per axis, navigation-filter terms, Kalibr imu.yaml.
    Imu(crate::imu_cmd::ImuArgs),
}

/// How to read a run.
#[derive(Debug, Args, Clone)]
pub struct ReadArgs {
    /// The data file (`-` for standard input; pipes such as /dev/stdin and <(cmd) work too,
    /// text and binary).
    pub file: PathBuf,
    /// File format: text, f64, f32, i32, i64 (binary little-endian, no header).
    #[arg(long, default_value = "text")]
    pub format: String,
    /// Sample kind: counts (needs --scale-factor), rate or angle.
    #[arg(long, default_value = "rate")]
    pub input: String,
    /// Unit: rate deg/h|deg/s|rad/s|arcsec/s|none (default deg/h); angle deg|rad|arcsec|none (default deg).
    #[arg(long)]
    pub unit: Option<String>,
    /// Scale factor K in pulses per radian (counts).
    #[arg(long)]
    pub scale_factor: Option<f64>,
    /// Sample interval tau0 in seconds.
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub tau0: f64,
    /// Text column: 1-based index or header name.
    #[arg(long, default_value = "1")]
    pub column: String,
    /// Text cells use a decimal comma (`1,5` = 1.5); the delimiter is then ';', tab or
    /// space. Without it, a decimal comma is refused.
    #[arg(long)]
    pub decimal_comma: bool,
}

impl ReadArgs {
    /// The library's read options.
    pub fn options(&self, allow_gaps: bool) -> Result<ReadOptions> {
        let o = ReadOptions {
            format: self.format.parse::<Format>()?,
            input: InputKind::from_parts(&self.input, self.unit.as_deref(), self.scale_factor)?,
            tau0_s: self.tau0,
            column: self.column.parse::<Column>()?,
            allow_gaps,
            decimal_comma: self.decimal_comma,
        };
        o.validate()?;
        Ok(o)
    }
}

/// Output format flags.
#[derive(Debug, Args, Clone, Default)]
pub struct OutputArgs {
    /// Print JSON.
    #[arg(long, conflicts_with = "csv")]
    pub json: bool,
    /// Print CSV.
    #[arg(long)]
    pub csv: bool,
    /// Write to this file instead of standard output (atomically: temporary file, then rename).
    #[arg(long, short = 'o')]
    pub output: Option<PathBuf>,
}

/// The tau grid flag.
#[derive(Debug, Args, Clone)]
pub struct TauArgs {
    /// Tau grid: octave, decade, per-decade:N, all, or a comma list of tau in seconds.
    #[arg(long, default_value = "octave")]
    pub taus: String,
}

impl TauArgs {
    /// The grid.
    pub fn grid(&self) -> Result<TauGrid> {
        Ok(self.taus.parse()?)
    }
}

/// `gyronoise allan`.
#[derive(Debug, Args)]
pub struct AllanArgs {
    /// How to read the run.
    #[command(flatten)]
    pub read: ReadArgs,
    /// Estimator: oavar (default), avar, classical, mdev, tdev, hdev, ohdev, totdev,
    /// mtotdev, ttotdev, htotdev, theo1, mtie, tierms. oavar accepts NaN samples as gaps.
    #[arg(long, default_value = "oavar")]
    pub estimator: String,
    /// Apply NIST SP 1065's noise-dependent bias correction (total family and Theo1).
    #[arg(long)]
    pub bias_correction: bool,
    /// The tau grid.
    #[command(flatten)]
    pub tau: TauArgs,
    /// Confidence level of the interval on each point (two-sided).
    #[arg(long, default_value_t = gyronoise::confidence::DEFAULT_CONFIDENCE, allow_negative_numbers = true)]
    pub confidence: f64,
    /// Outliers (single samples or bursts of up to 4 far off their neighbours, found by
    /// the MAD test on the rate's first differences): flag (default; report them, and a
    /// fit resolves no coefficient), remove (replace them by the line between their
    /// neighbours, then analyse) or keep (report them, analyse the record as it is).
    #[arg(long, default_value = "flag")]
    pub outliers: String,
    /// Output.
    #[command(flatten)]
    pub out: OutputArgs,
    /// The figure (--plot, --size).
    #[command(flatten)]
    pub plot: crate::args_plot::PlotFlags,
}

/// Model-fit flags.
#[derive(Debug, Args, Clone)]
pub struct FitFlags {
    /// Weighting: gls (default; generalized least squares with the covariance of the
    /// overlapping Allan variance points), uncertainty (each point's own variance, the
    /// points taken as independent) or none.
    #[arg(long, default_value = "gls")]
    pub weighting: String,
    /// Quantization a2 of a counts input: counting (default; held at the counting error
    /// q^2/4 of one count, the fit starting where that error is white) or fit.
    #[arg(long, default_value = "counting")]
    pub quantization: String,
    /// Constrain coefficients to be non-negative: true or false.
    #[arg(long, default_value = "true")]
    pub nonneg: String,
    /// Terms to fit: auto (default: a0..a4, with a Gauss-Markov and/or sinusoidal term
    /// added when the adequacy test rejects eq. 1 without them), or a comma list of
    /// a0..a4, markov (one exponentially correlated term) and sine (one sinusoid).
    #[arg(long, default_value = "auto")]
    pub terms: String,
    /// Smallest tau used by the fit, s.
    #[arg(long, allow_negative_numbers = true)]
    pub tau_min: Option<f64>,
    /// Largest tau used by the fit, s (default: m <= N/8).
    #[arg(long, allow_negative_numbers = true)]
    pub tau_max: Option<f64>,
    /// Fit range: auto (default; when the model is rejected over the whole range, the
    /// shortest-tau points a sensor filter or readout shapes are left out until it is
    /// adequate) or full (every point of the range). --tau-min sets the start.
    #[arg(long, default_value = "auto")]
    pub range: String,
    /// Variance fitted: oavar (default), avar or classical.
    #[arg(long, default_value = "oavar")]
    pub estimator: String,
    /// Standard errors: bootstrap (default; a seeded parametric bootstrap of the whole
    /// fit, calibrated; above --bootstrap-max-work the analytic errors), analytic (from
    /// the covariance of the Allan points at the fitted model, every term included: fast
    /// at any length) or independent (the fit's least-squares covariance; with
    /// --weighting gls it includes only the white-noise covariance of the Allan points,
    /// with uncertainty it takes them as independent and understates the error).
    #[arg(long, default_value = "bootstrap")]
    pub uncertainty: String,
    /// Bootstrap replicates (at least 30: fewer give a standard error more than 13 %
    /// off).
    #[arg(long, default_value_t = gyronoise::uncertainty::DEFAULT_REPLICATES)]
    pub bootstrap_replicates: usize,
    /// Bootstrap seed.
    #[arg(long, default_value_t = gyronoise::uncertainty::DEFAULT_SEED)]
    pub bootstrap_seed: u64,
    /// Bootstrap work limit, replicates x samples x (points + 2); above it the
    /// replicates are reduced (to 30 at least), then the analytic errors are used.
    #[arg(long, default_value_t = gyronoise::uncertainty::DEFAULT_MAX_WORK)]
    pub bootstrap_max_work: u64,
}

impl FitFlags {
    /// The library's fit options.
    pub fn options(&self) -> Result<FitOptions> {
        let nonneg = match self.nonneg.as_str() {
            "true" => true,
            "false" => false,
            v => return Err(gyronoise::Error::invalid("--nonneg", v, "use true or false").into()),
        };
        gyronoise::uncertainty::BootstrapOptions::check_replicates(
            "--bootstrap-replicates",
            self.bootstrap_replicates,
        )?;
        Ok(FitOptions {
            weighting: self.weighting.parse::<Weighting>()?,
            nonneg,
            terms: self.terms.parse::<TermSet>()?,
            tau_min_s: self.tau_min,
            tau_max_s: self.tau_max,
            uncertainty: self.uncertainty.parse()?,
            bootstrap: gyronoise::uncertainty::BootstrapOptions {
                replicates: self.bootstrap_replicates,
                seed: self.bootstrap_seed,
                max_work: self.bootstrap_max_work,
            },
            counting: None,
            quantization: self.quantization.parse()?,
            range: self.range.parse()?,
        })
    }

    /// The fit options for a run read with `read` into `series`: with counts input, the
    /// bootstrap simulates the counting readout at the reader's scale factor.
    pub fn options_for(
        &self,
        read: &ReadOptions,
        series: &gyronoise::Series,
    ) -> Result<FitOptions> {
        let mut o = self.options()?;
        o.counting = gyronoise::uncertainty::Counting::of_input(read.input, series);
        Ok(o)
    }

    /// The estimator, which must be one the model describes.
    pub fn estimator(&self) -> Result<Estimator> {
        let e: Estimator = self.estimator.parse()?;
        match e {
            Estimator::Oavar | Estimator::Avar | Estimator::Classical => Ok(e),
            _ => Err(gyronoise::Error::invalid(
                "--estimator",
                &self.estimator,
                "the noise model (eq. 1) describes the Allan variance (oavar, avar) or the classical variance",
            )
            .into()),
        }
    }
}

/// `gyronoise fit`.
#[derive(Debug, Args)]
pub struct FitArgs {
    /// How to read the run.
    #[command(flatten)]
    pub read: ReadArgs,
    /// The tau grid.
    #[command(flatten)]
    pub tau: TauArgs,
    /// The fit.
    #[command(flatten)]
    pub fit: FitFlags,
    /// Outliers (single samples or bursts of up to 4 far off their neighbours, found by
    /// the MAD test on the rate's first differences): flag (default; report them, and a
    /// fit resolves no coefficient), remove (replace them by the line between their
    /// neighbours, then analyse) or keep (report them, analyse the record as it is).
    #[arg(long, default_value = "flag")]
    pub outliers: String,
    /// Output.
    #[command(flatten)]
    pub out: OutputArgs,
    /// The figure (--plot, --size).
    #[command(flatten)]
    pub plot: crate::args_plot::PlotFlags,
}

/// `gyronoise sweep`.
#[derive(Debug, Args)]
pub struct SweepArgs {
    /// A CSV table (campaign,current_ma,intensity,a1) or a TOML manifest (by extension .toml).
    pub input: PathBuf,
    /// Weight each run by 1/stderr(a1)^2 (manifests, or a table with an a1_stderr column).
    #[arg(long)]
    pub weight_by_a1: bool,
    /// The tau grid (manifests).
    #[command(flatten)]
    pub tau: TauArgs,
    /// The per-run fit (manifests).
    #[command(flatten)]
    pub fit: FitFlags,
    /// Output.
    #[command(flatten)]
    pub out: OutputArgs,
    /// The figure (--plot, --size).
    #[command(flatten)]
    pub plot: crate::args_plot::PlotFlags,
}

/// `gyronoise theory …`.
#[derive(Debug, Subcommand)]
pub enum TheoryCommand {
    /// Quantum-limited ARW (eq. 6 for --modes 2, eqs. 8/9 for --modes 4).
    Quantum(QuantumArgs),
    /// Lock-in ARW of a dithered gyro (eq. 3 or 3').
    LockIn(LockInArgs),
}

/// `gyronoise theory quantum`.
#[derive(Debug, Args)]
pub struct QuantumArgs {
    /// Number of modes: 2 or 4.
    #[arg(long, default_value_t = 4)]
    pub modes: u32,
    /// Scale factor K, pulses per radian.
    #[arg(long, allow_negative_numbers = true)]
    pub scale_factor: f64,
    /// Round-trip optical path length L, m.
    #[arg(long, allow_negative_numbers = true)]
    pub path_length: f64,
    /// Round-trip loss Gamma (fraction).
    #[arg(
        long,
        allow_negative_numbers = true,
        required_unless_present = "q_factor",
        conflicts_with = "q_factor"
    )]
    pub loss: Option<f64>,
    /// Cavity quality factor Q.
    #[arg(long, allow_negative_numbers = true)]
    pub q_factor: Option<f64>,
    /// Power per mode P0, W.
    #[arg(long, allow_negative_numbers = true)]
    pub power: f64,
    /// Laser frequency nu, Hz.
    #[arg(
        long,
        allow_negative_numbers = true,
        required_unless_present = "wavelength",
        conflicts_with = "wavelength"
    )]
    pub frequency: Option<f64>,
    /// Laser vacuum wavelength, nm.
    #[arg(long, allow_negative_numbers = true)]
    pub wavelength: Option<f64>,
    /// Output.
    #[command(flatten)]
    pub out: OutputArgs,
}

/// `gyronoise theory lock-in`.
#[derive(Debug, Args)]
pub struct LockInArgs {
    /// Lock-in threshold Omega_L, deg/s.
    #[arg(long, allow_negative_numbers = true)]
    pub lock_in_threshold: f64,
    /// Scale factor K, pulses per radian.
    #[arg(long, allow_negative_numbers = true)]
    pub scale_factor: f64,
    /// Dither frequency, Hz (eq. 3, with --crossing-acceleration).
    #[arg(
        long,
        allow_negative_numbers = true,
        requires = "crossing_acceleration",
        conflicts_with = "dither_amplitude"
    )]
    pub dither_frequency: Option<f64>,
    /// Angular acceleration through the lock-in zone |w|, deg/s^2 (eq. 3).
    #[arg(long, allow_negative_numbers = true, requires = "dither_frequency")]
    pub crossing_acceleration: Option<f64>,
    /// Sinusoidal dither rate amplitude Omega_D, deg/s (eq. 3').
    #[arg(
        long,
        allow_negative_numbers = true,
        required_unless_present = "dither_frequency"
    )]
    pub dither_amplitude: Option<f64>,
    /// Output.
    #[command(flatten)]
    pub out: OutputArgs,
}
