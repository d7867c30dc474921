//! Command-line arguments, the first stage (what the user typed), after ripgrep's
//! low-level arguments: the commands and their flags. The flag groups several commands
//! share are [`crate::args_shared`]; the second stage, which checks them and builds the
//! library's options, is the `hiargs` module.

use crate::args_shared::{FitFlags, OutputArgs, PlotFlags, ReadArgs, SweepFlags, TauArgs};
use crate::choices::{EstimatorArg, OutliersArg};
use clap::{Args, Parser, Subcommand};
use std::path::PathBuf;

/// Gyro noise analysis: Allan variance, IEEE noise-model fit, and the quantum /
/// non-quantum split of a ring laser gyro's angle random walk.
#[derive(Debug, Parser)]
#[command(name = "gyronoise", version, after_help = EXIT_CODES)]
pub struct Cli {
    /// Worker threads for the estimators (default: one per core; at most 1024).
    #[arg(long, global = true)]
    pub threads: Option<usize>,
    /// The command.
    #[command(subcommand)]
    pub command: Command,
}

/// The exit codes, shown at the end of `--help` and in the man page.
pub const EXIT_CODES: &str = "\
Exit codes:
  0  success; also when the reader of the output closes the pipe early (`| head`)
  1  a failure that is not the input's fault (writing a file, SQLite, a numerical failure,
     a figure that failed after the results were written), or `store check` found a problem
  2  bad input or usage: the message names the file, line and column, or the flag and value";

/// The commands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Allan variance (and family) of one run, on a tau grid.
    Allan(AllanArgs),
    /// Least-squares fit of the noise model (eq. 1) to one run's Allan variance.
    Fit(FitArgs),
    /// Fit a1 = b0 + b1/P per campaign from a sweep table (CSV) or manifest (TOML).
    Sweep(SweepArgs),
    /// Theory calculators: quantum-limited and lock-in ARW, the cavity loss from b1.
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
    Store(crate::store_cmd::args::StoreArgs),
    /// Every axis of an IMU log (ROS 1/ROS 2 bag, or CSV with a time column): Allan
    /// deviation and fit per axis, navigation-filter terms, Kalibr imu.yaml.
    Imu(crate::imu_cmd::ImuArgs),
    /// One-sided Welch spectrum of the rate: bands, white level as a noise density, lines.
    Psd(crate::psd_cmd::PsdArgs),
    /// Test planner: the record length and tau range that resolve each noise term to a
    /// relative error at a confidence, from a record, a `fit --json` output or datasheet
    /// values.
    Plan(crate::plan_cmd::PlanArgs),
    /// Dynamic Allan deviation (sliding window), the segments' stationarity test and the
    /// warm-up detector.
    Davar(crate::davar_cmd::DavarArgs),
    /// Shell completions on stdout, e.g. `gyronoise completions bash > ~/.local/share/bash-completion/completions/gyronoise`.
    Completions(CompletionsArgs),
    /// The man page (roff) on stdout, e.g. `gyronoise man | man -l -`; `--dir` writes one
    /// page per command.
    Man(ManArgs),
}

/// `gyronoise completions`.
#[derive(Debug, Args)]
pub struct CompletionsArgs {
    /// The shell.
    #[arg(value_enum)]
    pub shell: clap_complete::Shell,
}

/// `gyronoise man`.
#[derive(Debug, Args)]
pub struct ManArgs {
    /// Write gyronoise.1 and a page for every command (gyronoise-allan.1, ...) into this
    /// folder instead of printing gyronoise.1.
    #[arg(long, value_name = "DIR")]
    pub dir: Option<PathBuf>,
}

/// `gyronoise allan`.
#[derive(Debug, Args)]
pub struct AllanArgs {
    /// How to read the run.
    #[command(flatten)]
    pub read: ReadArgs,
    /// Estimator (oavar accepts NaN samples as gaps).
    #[arg(long, value_enum, ignore_case = true, default_value = "oavar")]
    pub estimator: EstimatorArg,
    /// Apply NIST SP 1065's noise-dependent bias correction (total family and Theo1).
    #[arg(long)]
    pub bias_correction: bool,
    /// The tau grid.
    #[command(flatten)]
    pub tau: TauArgs,
    /// Confidence level of the interval on each point (two-sided).
    #[arg(long, default_value_t = gyronoise::confidence::DEFAULT_CONFIDENCE, allow_negative_numbers = true)]
    pub confidence: f64,
    /// Outliers: single samples or bursts of up to 4 far off their neighbours, found by
    /// the MAD test on the rate's first differences.
    #[arg(long, value_enum, default_value = "flag")]
    pub outliers: OutliersArg,
    /// Output.
    #[command(flatten)]
    pub out: OutputArgs,
    /// The figure (--plot, --size).
    #[command(flatten)]
    pub plot: PlotFlags,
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
    /// Outliers: single samples or bursts of up to 4 far off their neighbours, found by
    /// the MAD test on the rate's first differences.
    #[arg(long, value_enum, default_value = "flag")]
    pub outliers: OutliersArg,
    /// Output.
    #[command(flatten)]
    pub out: OutputArgs,
    /// The figure (--plot, --size).
    #[command(flatten)]
    pub plot: PlotFlags,
}

/// `gyronoise sweep`.
#[derive(Debug, Args)]
pub struct SweepArgs {
    /// A CSV table (campaign,current_ma,intensity,a1) or a TOML manifest (by extension .toml).
    pub input: PathBuf,
    /// The sweep fit and, for a manifest, the per-run analysis.
    #[command(flatten)]
    pub sweep: SweepFlags,
    /// Output.
    #[command(flatten)]
    pub out: OutputArgs,
    /// The figure (--plot, --size).
    #[command(flatten)]
    pub plot: PlotFlags,
}

/// `gyronoise theory …`.
#[derive(Debug, Subcommand)]
pub enum TheoryCommand {
    /// Quantum-limited ARW (eq. 6 for --modes 2, eqs. 8/9 for --modes 4).
    Quantum(QuantumArgs),
    /// Lock-in ARW of a dithered gyro (eq. 3 or 3').
    LockIn(LockInArgs),
    /// Round-trip loss Gamma from the sweep's b1 (eq. 9 turned around), or the loss or
    /// intensity that reaches a target ARW.
    Loss(crate::loss_cmd::LossArgs),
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
