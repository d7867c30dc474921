//! Flag groups that several commands share (how to read a run, the output, the tau
//! grid, the fit, the figure), each defined once, with their conversion into the
//! library's options.

use crate::choices::{
    EstimatorArg, FormatArg, InputArg, QuantizationArg, RangeArg, TimeUnitArg, UncertaintyArg,
    WeightingArg,
};
use anyhow::Result;
use clap::Args;
use gyronoise::axes::{AxisSelection, TimeColumn};
use gyronoise::model::{FitOptions, TermSet};
use gyronoise::read::{Column, InputKind, ReadOptions};
use gyronoise::{Estimator, TauGrid};
use gyronoise_plot::{Format as FigureFormat, DEFAULT_SIZE, MAX_SIDE, MIN_SIDE};
use std::path::{Path, PathBuf};

/// How to read a run.
#[derive(Debug, Args, Clone)]
pub struct ReadArgs {
    /// The data file (`-` for standard input; pipes such as /dev/stdin and <(cmd) work too,
    /// text and binary).
    pub file: PathBuf,
    /// File format.
    #[arg(long, value_enum, default_value = "text")]
    pub format: FormatArg,
    /// Sample kind.
    #[arg(long, value_enum, default_value = "rate")]
    pub input: InputArg,
    /// Unit: rate deg/h|deg/s|rad/s|arcsec/s|none (default deg/h); angle deg|rad|arcsec|none
    /// (default deg). A string, not a fixed list: the units depend on --input, and each
    /// has its aliases (dph, deg/sec, ...).
    #[arg(long)]
    pub unit: Option<String>,
    /// Scale factor K in pulses per radian (counts).
    #[arg(long)]
    pub scale_factor: Option<f64>,
    /// Sample interval tau0 in seconds. Without it, --rate-hz or --time-column, 1 s is
    /// assumed and a warning says so.
    #[arg(long, allow_negative_numbers = true, conflicts_with_all = ["rate_hz", "time_column"])]
    pub tau0: Option<f64>,
    /// Sampling rate in Hz (instead of --tau0).
    #[arg(long, allow_negative_numbers = true, conflicts_with = "time_column")]
    pub rate_hz: Option<f64>,
    /// Text column: 1-based index or header name.
    #[arg(long, default_value = "1")]
    pub column: String,
    /// Several axes in one read: a comma list of 1-based indices or header names
    /// (gx,gy,gz), or `all` (every column but the time column). Results come per axis:
    /// blocks in the table, an `axis` column in CSV, an `axes` array in JSON, every axis
    /// in one figure.
    #[arg(long, conflicts_with = "column")]
    pub columns: Option<String>,
    /// Text time column (1-based index or header name): tau0 is the mean regular step,
    /// a step over 1.5 times the median is a gap (skipped by oavar, refused otherwise),
    /// and repeated or backward times are refused with their lines.
    #[arg(long)]
    pub time_column: Option<String>,
    /// Unit of the time column.
    #[arg(long, value_enum, default_value = "s")]
    pub time_unit: TimeUnitArg,
    /// Text cells use a decimal comma (`1,5` = 1.5); the delimiter is then ';', tab or
    /// space. Without it, a decimal comma is refused.
    #[arg(long)]
    pub decimal_comma: bool,
}

/// How a command reads several axes or a clock (`--columns`, `--time-column`).
#[derive(Debug, Clone)]
pub struct AxesRead {
    /// The axes; `None` for the one `--column` (the results then print as for one run).
    pub select: Option<AxisSelection>,
    /// The time column.
    pub time: Option<TimeColumn>,
}

/// The interval a run is read with when nothing gives it.
pub const ASSUMED_TAU0_S: f64 = 1.0;

impl ReadArgs {
    /// The sample interval the flags give (`--tau0` or `--rate-hz`), checked; `None`
    /// when neither is given.
    pub fn tau0_s(&self) -> Result<Option<f64>> {
        match (self.tau0, self.rate_hz) {
            (Some(t), _) => {
                gyronoise::series::check_tau0(t)?;
                Ok(Some(t))
            }
            (None, Some(r)) if r.is_finite() && r > 0.0 => Ok(Some(1.0 / r)),
            (None, Some(r)) => Err(gyronoise::Error::invalid(
                gyronoise::Param::RateHz,
                r,
                "the rate must be a positive number of Hz",
            )
            .into()),
            (None, None) => Ok(None),
        }
    }

    /// True when no flag gives the interval: [`ASSUMED_TAU0_S`] is used.
    pub fn tau0_assumed(&self) -> bool {
        self.tau0.is_none() && self.rate_hz.is_none() && self.time_column.is_none()
    }

    /// The several-axes read, when `--columns` or `--time-column` asks for one.
    pub fn axes(&self) -> Result<Option<AxesRead>> {
        if self.columns.is_none() && self.time_column.is_none() {
            return Ok(None);
        }
        let select = self
            .columns
            .as_deref()
            .map(str::parse::<AxisSelection>)
            .transpose()?;
        let time = self
            .time_column
            .as_deref()
            .map(|c| {
                Ok::<_, gyronoise::Error>(TimeColumn {
                    column: c.parse::<Column>().map_err(|_| {
                        gyronoise::Error::invalid(
                            gyronoise::Param::TimeColumn,
                            c,
                            "give a 1-based index or a header name",
                        )
                    })?,
                    seconds_per_unit: self.time_unit.seconds(),
                })
            })
            .transpose()?;
        Ok(Some(AxesRead { select, time }))
    }

    /// The library's read options.
    pub fn options(&self, allow_gaps: bool) -> Result<ReadOptions> {
        if let Some(u) = self.unit.as_deref() {
            // The run commands read gyro rates (series in deg/h); an accelerometer's axes
            // have their own terms and units, which `gyronoise imu` reports.
            if u.parse::<gyronoise::units::AccelUnit>().is_ok() {
                return Err(gyronoise::Error::invalid(
                    gyronoise::Param::Unit,
                    u,
                    "that is an accelerometer unit: allan, fit and plot read gyro rates; \
                     analyse accelerometer axes with `gyronoise imu FILE --accel ax,ay,az \
                     --accel-unit UNIT` (velocity random walk, bias instability, acceleration \
                     random walk, Kalibr's terms)",
                )
                .into());
            }
        }
        let o = ReadOptions {
            format: self.format.into(),
            input: InputKind::from_kind(
                self.input.into(),
                self.unit.as_deref(),
                self.scale_factor,
            )?,
            // With a time column the clock gives the interval; the reader's is unused.
            tau0_s: self.tau0_s()?.unwrap_or(ASSUMED_TAU0_S),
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
    ///
    /// `allan --taus all` writes its points as they are computed (memory about twice the
    /// record's; the text table is laid out from a temporary file in TMPDIR about its own
    /// size, --csv and --json need none; the figure keeps 500 points per decade).
    #[arg(long, default_value = "octave")]
    pub taus: String,
}

impl TauArgs {
    /// The grid.
    pub fn grid(&self) -> Result<TauGrid> {
        Ok(self.taus.parse()?)
    }
}

/// Model-fit flags.
#[derive(Debug, Args, Clone)]
pub struct FitFlags {
    /// Weighting of the fit.
    #[arg(long, value_enum, default_value = "gls")]
    pub weighting: WeightingArg,
    /// Quantization a2 of a counts input.
    #[arg(long, value_enum, default_value = "counting")]
    pub quantization: QuantizationArg,
    /// Constrain coefficients to be non-negative.
    #[arg(long, default_value_t = true, action = clap::ArgAction::Set)]
    pub nonneg: bool,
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
    /// Fit range (--tau-min sets the start).
    #[arg(long, value_enum, default_value = "auto")]
    pub range: RangeArg,
    /// Variance fitted: oavar, avar or classical (the ones the noise model describes;
    /// `plot allan` without --fit draws any).
    #[arg(long, value_enum, ignore_case = true, default_value = "oavar")]
    pub estimator: EstimatorArg,
    /// Standard errors.
    #[arg(long, value_enum, default_value = "bootstrap")]
    pub uncertainty: UncertaintyArg,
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
        gyronoise::uncertainty::BootstrapOptions::check_replicates(self.bootstrap_replicates)?;
        Ok(FitOptions {
            weighting: self.weighting.into(),
            nonneg: self.nonneg,
            terms: self.terms.parse::<TermSet>()?,
            tau_min_s: self.tau_min,
            tau_max_s: self.tau_max,
            uncertainty: self.uncertainty.into(),
            bootstrap: gyronoise::uncertainty::BootstrapOptions {
                replicates: self.bootstrap_replicates,
                seed: self.bootstrap_seed,
                max_work: self.bootstrap_max_work,
            },
            counting: None,
            quantization: self.quantization.into(),
            range: self.range.into(),
            // Found in the record by the analysis (gyronoise::analysis::run).
            spectral_lines: None,
        })
    }

    /// The options of a manifest's per-run analysis on the tau grid `tau`.
    pub fn analysis(&self, tau: &TauArgs) -> Result<gyronoise::manifest::AnalysisOptions> {
        Ok(gyronoise::manifest::AnalysisOptions {
            estimator: self.estimator()?,
            grid: tau.grid()?,
            fit: self.options()?,
        })
    }

    /// The estimator, which must be one the model describes.
    pub fn estimator(&self) -> Result<Estimator> {
        let e = Estimator::from(self.estimator);
        match e {
            Estimator::Oavar | Estimator::Avar | Estimator::Classical => Ok(e),
            _ => Err(gyronoise::Error::invalid(
                gyronoise::Param::Estimator,
                e.name(),
                "the noise model (eq. 1) describes the Allan variance (oavar, avar) or the classical variance",
            )
            .into()),
        }
    }
}

/// The flags of a sweep: the sweep fit's weighting and, for a manifest, the tau grid and
/// the fit of each run (`sweep`, `plot sweep`, `report`, `store add`).
#[derive(Debug, Args, Clone)]
pub struct SweepFlags {
    /// Weight each run by 1/stderr(a1)^2 in the sweep fit (a manifest's runs, or a
    /// table with an a1_stderr column).
    #[arg(long)]
    pub weight_by_a1: bool,
    /// The tau grid (manifests).
    #[command(flatten)]
    pub tau: TauArgs,
    /// The per-run fit (manifests).
    #[command(flatten)]
    pub fit: FitFlags,
}

impl SweepFlags {
    /// The sweep fit's options.
    pub fn options(&self) -> gyronoise::sweep::SweepOptions {
        gyronoise::sweep::SweepOptions {
            weight_by_a1_uncertainty: self.weight_by_a1,
        }
    }

    /// The per-run analysis of a manifest.
    pub fn analysis(&self) -> Result<gyronoise::manifest::AnalysisOptions> {
        self.fit.analysis(&self.tau)
    }
}

/// `--plot FILE [--size WxH]` on `allan`, `fit` and `sweep`.
#[derive(Debug, Args, Clone, Default)]
pub struct PlotFlags {
    /// Also draw the figure to FILE (.svg or .png, by extension; written atomically).
    #[arg(long, value_name = "FILE")]
    pub plot: Option<PathBuf>,
    /// Figure size in pixels, WIDTHxHEIGHT (default 1200x800).
    #[arg(long, value_name = "WxH", requires = "plot")]
    pub size: Option<String>,
}

impl PlotFlags {
    /// The checked figure target, when `--plot` was given.
    pub fn target(&self) -> Result<Option<PlotTarget>> {
        self.plot
            .as_deref()
            .map(|p| PlotTarget::new(p, "--plot", self.size.as_deref()))
            .transpose()
    }
}

/// Where and how a figure is written.
#[derive(Debug, Clone, PartialEq)]
pub struct PlotTarget {
    /// The output file.
    pub path: PathBuf,
    /// SVG or PNG, from the file's extension.
    pub format: FigureFormat,
    /// Width and height in pixels.
    pub size: (u32, u32),
}

impl PlotTarget {
    /// Checks the path's extension (naming `flag` on error) and parses the size.
    pub fn new(path: &Path, flag: &'static str, size: Option<&str>) -> Result<Self> {
        let format = FigureFormat::from_path(path).map_err(|_| {
            gyronoise::Error::invalid(
                flag,
                path.display(),
                "the figure file name must end in .svg or .png",
            )
        })?;
        let size = match size {
            Some(s) => parse_size(s)?,
            None => DEFAULT_SIZE,
        };
        Ok(PlotTarget {
            path: path.to_path_buf(),
            format,
            size,
        })
    }
}

/// Parses `WIDTHxHEIGHT` (`x` or `X`), each side in [`MIN_SIDE`]..=[`MAX_SIDE`] pixels.
pub fn parse_size(s: &str) -> Result<(u32, u32)> {
    let bad = |why: &str| gyronoise::Error::invalid("--size", s, why);
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or_else(|| bad("give the size as WIDTHxHEIGHT in pixels, e.g. 1200x800"))?;
    let side = |t: &str| -> Result<u32> {
        let v: u32 = t
            .trim()
            .parse()
            .map_err(|_| bad("give the size as WIDTHxHEIGHT in pixels, e.g. 1200x800"))?;
        if !(MIN_SIDE..=MAX_SIDE).contains(&v) {
            return Err(bad(&format!(
                "each side must be {MIN_SIDE} to {MAX_SIDE} pixels"
            ))
            .into());
        }
        Ok(v)
    };
    Ok((side(w)?, side(h)?))
}

/// Where a `plot` subcommand writes its figure.
#[derive(Debug, Args, Clone)]
pub struct FigureOut {
    /// The figure file: .svg or .png (by extension), written atomically.
    #[arg(long, short = 'o', value_name = "FILE")]
    pub output: PathBuf,
    /// Figure size in pixels, WIDTHxHEIGHT (default 1200x800).
    #[arg(long, value_name = "WxH")]
    pub size: Option<String>,
    /// Title above the figure (default: none).
    #[arg(long)]
    pub title: Option<String>,
}

impl FigureOut {
    /// The checked target.
    pub fn target(&self) -> Result<PlotTarget> {
        PlotTarget::new(&self.output, "--output", self.size.as_deref())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes() {
        assert_eq!(parse_size("800x600").unwrap(), (800, 600));
        assert_eq!(parse_size("1200X800").unwrap(), (1200, 800));
        for bad in [
            "10x",
            "x10",
            "800",
            "800x600x2",
            "-800x600",
            "100x100",
            "9000x800",
        ] {
            let e = parse_size(bad).unwrap_err().to_string();
            assert!(e.contains("--size") && e.contains(bad), "{bad}: {e}");
        }
    }

    #[test]
    fn extensions() {
        let t = PlotTarget::new(Path::new("a/b.PNG"), "--plot", None).unwrap();
        assert_eq!((t.format, t.size), (FigureFormat::Png, DEFAULT_SIZE));
        let e = PlotTarget::new(Path::new("b.pdf"), "--plot", None)
            .unwrap_err()
            .to_string();
        assert!(e.contains("--plot") && e.contains("b.pdf"), "{e}");
    }
}
