//! The second argument stage, after ripgrep's high-level arguments: each command's flags
//! ([`crate::args`]) checked against each other and turned into the library's options,
//! before any data are read, so that a bad combination costs nothing. `main`,
//! [`crate::plot_cmd`] and [`crate::store_cmd`] run the commands on what these functions
//! return and validate no flag themselves (what depends on the data, such as a
//! manifest's run files as inputs or a `--campaign` it lacks, is checked once read).

use crate::args::{AllanArgs, FitArgs, LockInArgs, QuantumArgs, SweepArgs};
use crate::args_plot::{PlotAllanArgs, PlotAllanSweepArgs, PlotSweepArgs, ReportArgs};
use crate::args_shared::{AxesRead, FigureOut, PlotTarget, SweepFlags};
use crate::output::check_outputs;
use crate::store_cmd::args::{AddArgs, TrendArgs};
use anyhow::Result;
use gyronoise::analysis::AnalysisRequest;
use gyronoise::manifest::AnalysisOptions;
use gyronoise::output::check_output;
use gyronoise::read::ReadOptions;
use gyronoise::sweep::SweepOptions;
use gyronoise::theory::{Cavity, Dither, Losses};
use gyronoise::{Error, Estimator, Param};
use gyronoise_store::{DateFlag, MetaFlags};
use std::path::{Path, PathBuf};

/// The most worker threads `--threads` accepts.
pub const MAX_THREADS: usize = 1024;

/// The checked `--threads`.
pub fn threads(n: Option<usize>) -> Result<Option<usize>> {
    match n {
        Some(0) => Err(Error::invalid("--threads", 0, "use at least one thread").into()),
        // Each thread has its own stack and the estimators split work per thread:
        // 10 000 threads ran for minutes doing nothing useful on a few cores.
        Some(n) if n > MAX_THREADS => Err(Error::invalid(
            "--threads",
            n,
            &format!(
                "use at most {MAX_THREADS} (this machine has {} cores)",
                std::thread::available_parallelism().map_or(1, |n| n.get())
            ),
        )
        .into()),
        n => Ok(n),
    }
}

/// `gyronoise allan`, checked.
pub struct Allan {
    /// How to read the run.
    pub read: ReadOptions,
    /// What to compute (no fit).
    pub request: AnalysisRequest,
    /// The figure, when asked for.
    pub plot: Option<PlotTarget>,
    /// Several axes or a time column, when asked for.
    pub axes: Option<AxesRead>,
}

/// Checks `allan`'s flags. Gaps (NaN samples) are read as such only for the
/// gap-tolerant OAVAR.
pub fn allan(a: &AllanArgs) -> Result<Allan> {
    let plot = a.plot.target()?;
    let estimator = Estimator::from(a.estimator);
    let grid = a.tau.grid()?;
    gyronoise::confidence::check_confidence(a.confidence)?;
    use Estimator as E;
    if a.bias_correction
        && !matches!(
            estimator,
            E::Totdev | E::Mtotdev | E::Ttotdev | E::Htotdev | E::Theo1
        )
    {
        return Err(Error::invalid(
            "--bias-correction",
            estimator.name(),
            "bias correction applies to totdev, mtotdev, ttotdev, htotdev and theo1",
        )
        .into());
    }
    check_outputs(&a.out, plot.as_ref(), &[&a.read.file])?;
    Ok(Allan {
        axes: a.read.axes()?,
        read: a.read.options(estimator == E::Oavar)?,
        request: AnalysisRequest {
            confidence: a.confidence,
            bias_correction: a.bias_correction,
            outliers: a.outliers.into(),
            ..AnalysisRequest::curve(estimator, grid)
        },
        plot,
    })
}

/// `gyronoise fit`, checked.
pub struct Fit {
    /// How to read the run (no gaps: the fit needs the whole record).
    pub read: ReadOptions,
    /// What to compute: the curve and its fit (the fit's counting is filled once the
    /// run is read).
    pub request: AnalysisRequest,
    /// The figure, when asked for.
    pub plot: Option<PlotTarget>,
    /// Several axes or a time column, when asked for.
    pub axes: Option<AxesRead>,
}

/// Checks `fit`'s flags.
pub fn fit(a: &FitArgs) -> Result<Fit> {
    let plot = a.plot.target()?;
    let estimator = a.fit.estimator()?;
    let grid = a.tau.grid()?;
    let read = a.read.options(false)?;
    check_outputs(&a.out, plot.as_ref(), &[&a.read.file])?;
    Ok(Fit {
        axes: a.read.axes()?,
        read,
        request: AnalysisRequest::fitted(estimator, grid, a.fit.options()?, a.outliers.into()),
        plot,
    })
}

/// `gyronoise plot allan`, checked.
pub struct PlotAllan {
    /// The figure.
    pub target: PlotTarget,
    /// How to read the run.
    pub read: ReadOptions,
    /// What to compute: the curve as `allan` computes it, with `--fit` the fit as `fit`
    /// does (the estimator then one the noise model describes).
    pub request: AnalysisRequest,
    /// Several axes or a time column, when asked for.
    pub axes: Option<AxesRead>,
}

/// Checks `plot allan`'s flags.
pub fn plot_allan(a: &PlotAllanArgs) -> Result<PlotAllan> {
    let target = a.fig.target()?;
    gyronoise::output::check_output(gyronoise::Param::Output, &target.path, &[&a.read.file])?;
    let estimator = if a.fit {
        a.fit_flags.estimator()?
    } else {
        Estimator::from(a.fit_flags.estimator)
    };
    Ok(PlotAllan {
        axes: a.read.axes()?,
        request: AnalysisRequest {
            fit: a.fit.then(|| a.fit_flags.options()).transpose()?,
            outliers: a.outliers.into(),
            ..AnalysisRequest::curve(estimator, a.tau.grid()?)
        },
        read: a.read.options(false)?,
        target,
    })
}

/// `gyronoise sweep`, checked.
pub struct Sweep {
    /// The sweep fit.
    pub sweep: SweepOptions,
    /// The per-run analysis, for a manifest (`None` for a sweep table, whose a1 are given).
    pub analysis: Option<AnalysisOptions>,
    /// The figure, when asked for.
    pub plot: Option<PlotTarget>,
}

/// Checks `sweep`'s flags; the per-run flags only for a manifest (by extension `.toml`).
pub fn sweep(a: &SweepArgs) -> Result<Sweep> {
    let plot = a.plot.target()?;
    check_outputs(&a.out, plot.as_ref(), &[&a.input])?;
    Ok(Sweep {
        sweep: a.sweep.options(),
        analysis: manifest_analysis(&a.input, &a.sweep)?,
        plot,
    })
}

/// The per-run analysis of a sweep's input when it is a manifest (by extension
/// `.toml`), `None` for a sweep table, whose a1 are given.
fn manifest_analysis(input: &Path, sweep: &SweepFlags) -> Result<Option<AnalysisOptions>> {
    let is_manifest = input.extension().is_some_and(|e| e == "toml");
    is_manifest.then(|| sweep.analysis()).transpose()
}

/// The checked figure of a `plot` subcommand, which must not be its input (the run
/// files of a manifest are checked once it is read).
fn figure_of(fig: &FigureOut, input: &Path) -> Result<PlotTarget> {
    let target = fig.target()?;
    check_output(Param::Output, &target.path, &[input])?;
    Ok(target)
}

/// `gyronoise plot allan-sweep`, checked.
pub struct PlotAllanSweep {
    /// The figure.
    pub target: PlotTarget,
    /// The per-run analysis of the manifest.
    pub analysis: AnalysisOptions,
}

/// Checks `plot allan-sweep`'s flags.
pub fn plot_allan_sweep(a: &PlotAllanSweepArgs) -> Result<PlotAllanSweep> {
    Ok(PlotAllanSweep {
        target: figure_of(&a.fig, &a.manifest)?,
        analysis: a.fit.analysis(&a.tau)?,
    })
}

/// `gyronoise plot sweep`, checked.
pub struct PlotSweep {
    /// The figure.
    pub target: PlotTarget,
    /// The sweep fit.
    pub sweep: SweepOptions,
    /// The per-run analysis, for a manifest (`None` for a sweep table).
    pub analysis: Option<AnalysisOptions>,
}

/// Checks `plot sweep`'s flags; the per-run flags only for a manifest.
pub fn plot_sweep(a: &PlotSweepArgs) -> Result<PlotSweep> {
    Ok(PlotSweep {
        target: figure_of(&a.fig, &a.input)?,
        sweep: a.sweep.options(),
        analysis: manifest_analysis(&a.input, &a.sweep)?,
    })
}

/// `gyronoise report`, checked.
pub struct Report {
    /// The sweep fit.
    pub sweep: SweepOptions,
    /// The per-run analysis of the manifest.
    pub analysis: AnalysisOptions,
    /// The results store of the `--gyro` trend section.
    pub store: Option<PathBuf>,
}

/// Checks `report`'s flags: the HTML file, the store of `--gyro` (found, not yet
/// opened) and the per-run analysis.
pub fn report(a: &ReportArgs) -> Result<Report> {
    if let Some(p) = &a.output {
        check_output(Param::Output, p, &[&a.manifest])?;
    }
    let store = a
        .gyro
        .is_some()
        .then(|| store_path(a.store.clone()))
        .transpose()?;
    Ok(Report {
        sweep: a.sweep.options(),
        analysis: a.sweep.analysis()?,
        store,
    })
}

/// The environment variable naming the store file (overridden by `--store`).
pub const STORE_ENV: &str = "GYRONOISE_STORE";

/// The store file: `--store`, else `$GYRONOISE_STORE`, else the per-user data folder.
pub fn store_path(flag: Option<PathBuf>) -> Result<PathBuf> {
    if let Some(p) = flag {
        return Ok(p);
    }
    if let Some(p) = std::env::var_os(STORE_ENV).filter(|v| !v.is_empty()) {
        return Ok(PathBuf::from(p));
    }
    let data = std::env::var_os("XDG_DATA_HOME")
        .filter(|v| !v.is_empty())
        .map(PathBuf::from)
        .or_else(|| {
            std::env::var_os("HOME")
                .filter(|v| !v.is_empty())
                .map(|h| PathBuf::from(h).join(".local/share"))
        });
    match data {
        Some(d) => Ok(d.join("gyronoise").join("store.sqlite")),
        None => Err(gyronoise_store::Error::Invalid {
            name: "--store".into(),
            value: String::new(),
            reason: format!(
                "neither HOME nor XDG_DATA_HOME is set: give --store FILE or {STORE_ENV}"
            ),
        }
        .into()),
    }
}

/// `gyronoise store add`, checked.
pub struct StoreAdd {
    /// The gyro, dates and note for campaigns whose input lacks them.
    pub meta: MetaFlags,
    /// The sweep fit.
    pub sweep: SweepOptions,
    /// The per-run analysis, for a manifest (`None` for a sweep table).
    pub analysis: Option<AnalysisOptions>,
}

/// Checks `store add`'s flags; the per-run flags only for a manifest.
pub fn store_add(a: &AddArgs) -> Result<StoreAdd> {
    let meta = MetaFlags {
        gyro: a.gyro.clone(),
        dates: a
            .date
            .iter()
            .map(|d| d.parse::<DateFlag>())
            .collect::<gyronoise_store::Result<_>>()?,
        note: a.note.clone(),
    };
    Ok(StoreAdd {
        meta,
        sweep: a.sweep.options(),
        analysis: manifest_analysis(&a.input, &a.sweep)?,
    })
}

/// Checks `store trend`'s flags: the figure, when asked for, and the outputs, neither
/// of which may be the store file `store`.
pub fn store_trend(a: &TrendArgs, store: &Path) -> Result<Option<PlotTarget>> {
    let plot = a.plot.target()?;
    check_outputs(&a.out, plot.as_ref(), &[store])?;
    not_store_file(Param::Output, a.out.output.as_deref(), store)?;
    not_store_file(Param::Plot, plot.as_ref().map(|t| t.path.as_path()), store)?;
    Ok(plot)
}

/// Checks the output file of `store list`, `show` and `export`: it may not be the
/// store file `store` (the database would be replaced by the text) nor one of its side
/// files.
pub fn store_output(output: Option<&Path>, store: &Path) -> Result<()> {
    if let Some(o) = output {
        check_output(Param::Output, o, &[store])?;
    }
    not_store_file(Param::Output, output, store)
}

/// Refuses an output that is one of the store's files (`-wal`, `-shm`, `-journal`):
/// SQLite removes them when the store closes, or a writer's log would be overwritten.
fn not_store_file(param: Param, output: Option<&Path>, store: &Path) -> Result<()> {
    match output {
        Some(o) if gyronoise_store::is_store_file(store, o) => Err(Error::invalid(
            param,
            o.display(),
            "that is one of the store's own files (the store, its -wal, -shm or -journal \
             file): SQLite removes or rewrites them; write the output elsewhere",
        )
        .into()),
        _ => Ok(()),
    }
}

/// The cavity of `theory quantum` (clap requires one of --loss, --q-factor and one of
/// --frequency, --wavelength).
pub fn quantum(q: &QuantumArgs) -> Result<Cavity> {
    let losses = match (q.loss, q.q_factor) {
        (Some(l), _) => Losses::Loss(l),
        (None, Some(qf)) => Losses::QFactor(qf),
        (None, None) => unreachable!("clap requires one of --loss, --q-factor"),
    };
    let frequency_hz = match (q.frequency, q.wavelength) {
        (Some(f), _) => f,
        (None, Some(w)) => {
            if !(w.is_finite() && w > 0.0) {
                return Err(
                    Error::invalid("--wavelength", w, "the wavelength must be positive").into(),
                );
            }
            gyronoise::theory::frequency_from_wavelength_nm(w)
        }
        (None, None) => unreachable!("clap requires one of --frequency, --wavelength"),
    };
    Ok(Cavity {
        modes: q.modes,
        scale_factor_per_rad: q.scale_factor,
        path_length_m: q.path_length,
        losses,
        power_w: q.power,
        frequency_hz,
    })
}

/// The dither of `theory lock-in` and the equation it uses (clap requires a dither
/// description).
pub fn lock_in(l: &LockInArgs) -> (Dither, &'static str) {
    match (
        l.dither_frequency,
        l.crossing_acceleration,
        l.dither_amplitude,
    ) {
        (Some(f), Some(w), _) => (
            Dither::Crossing {
                frequency_hz: f,
                crossing_acceleration_deg_per_s2: w,
            },
            "lock-in ARW (eq. 3)",
        ),
        (_, _, Some(a)) => (
            Dither::Sinusoidal {
                amplitude_deg_per_s: a,
            },
            "lock-in ARW, sinusoidal dither (eq. 3')",
        ),
        _ => unreachable!("clap requires a dither description"),
    }
}
