//! The `gyronoise` command: arguments -> library calls -> rendered output.

mod args;
mod args_plot;
mod flags;
mod imu_cmd;
mod plot_cmd;
mod progress;
mod render;
mod simulate;
mod store_cmd;

use anyhow::{Context, Result};
use args::{Cli, Command, OutputArgs, TheoryCommand};
use clap::Parser;
use gyronoise::manifest::{analyze, sweep_runs, AnalysisOptions, Manifest};
use gyronoise::outliers::{OutlierPolicy, OutlierReport};
use gyronoise::sweep::{fit_sweep, read_sweep_csv, SweepOptions};
use gyronoise::theory::{lock_in_arw, quantum_arw, Cavity, Dither, Losses};
use render::Style;
use serde_json::json;
use std::io::Write;
use std::path::Path;
use std::process::ExitCode;

fn main() -> ExitCode {
    gyronoise::output::install_signal_cleanup();
    let cli = Cli::parse();
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("gyronoise: error: {}", clean_message(&message(&e)));
            ExitCode::from(exit_code(&e))
        }
    }
}

/// The error and its causes, each said once: a cause whose text the message already
/// holds (an OS error a library error quotes) is not repeated.
fn message(e: &anyhow::Error) -> String {
    let mut text = String::new();
    for cause in e.chain() {
        let c = cause.to_string();
        if text.contains(&c) {
            continue;
        }
        if !text.is_empty() {
            text.push_str(": ");
        }
        text.push_str(&c);
    }
    // The library names parameters by what they are; the user typed flags.
    flags::respell(&e.chain().fold(text, flags::with_flags))
}

/// An error message with control characters escaped ([`render::clean`]) but its line
/// breaks kept: a path or a cell quoted in it cannot drive the terminal.
fn clean_message(m: &str) -> String {
    m.split('\n')
        .map(|l| render::clean(l).into_owned())
        .collect::<Vec<_>>()
        .join("\n")
}

/// Marks a figure that failed after the results were written: the results are safe,
/// so the run ends with 1 (a failure, not bad input) whatever the figure's error.
#[derive(Debug)]
pub struct FigureAfterResults;

impl std::fmt::Display for FigureAfterResults {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("the results were written, but the figure was not")
    }
}

/// Writes the results, then the figure; a figure's failure is reported after the
/// results are safe (see [`FigureAfterResults`]).
fn results_then_figure(results: Result<()>, figure: impl FnOnce() -> Result<()>) -> Result<()> {
    results?;
    figure().map_err(|e| e.context(FigureAfterResults))
}

/// Checks every output path before the computation starts.
fn check_outputs(
    out: &OutputArgs,
    plot: Option<&args_plot::PlotTarget>,
    inputs: &[&Path],
) -> Result<()> {
    if let Some(o) = &out.output {
        gyronoise::output::check_output(gyronoise::Param::Output, o, inputs)?;
    }
    if let Some(t) = plot {
        gyronoise::output::check_output(gyronoise::Param::Plot, &t.path, inputs)?;
        if let Some(o) = &out.output {
            if same_file(o, &t.path) {
                return Err(gyronoise::Error::invalid(
                    "--plot",
                    t.path.display(),
                    "the figure and --output are the same file",
                )
                .into());
            }
        }
    }
    Ok(())
}

/// True when two output paths name the same file (the same text or, when both exist,
/// the same file through links).
fn same_file(a: &Path, b: &Path) -> bool {
    a == b
        || matches!((std::fs::canonicalize(a), std::fs::canonicalize(b)), (Ok(x), Ok(y)) if x == y)
}

/// 2 for bad input (the user can fix it), 1 for anything else.
fn exit_code(e: &anyhow::Error) -> u8 {
    if e.downcast_ref::<FigureAfterResults>().is_some() {
        return 1;
    }
    if let Some(code) = plot_cmd::exit_code(e) {
        return code;
    }
    if let Some(code) = store_cmd::exit_code(e) {
        return code;
    }
    if let Some(code) = imu_cmd::exit_code(e) {
        return code;
    }
    match e.downcast_ref::<gyronoise::Error>() {
        Some(gyronoise::Error::Numerical(_)) => 1,
        Some(_) => 2,
        None => 1,
    }
}

fn style(o: &OutputArgs) -> Style {
    if o.json {
        Style::Json
    } else if o.csv {
        Style::Csv
    } else {
        Style::Table
    }
}

/// Writes to standard output, or to a file through [`gyronoise::output`] (an existing
/// file is never left half-written, a device or a link's target is written in place).
fn emit(o: &OutputArgs, text: &str) -> Result<()> {
    match &o.output {
        None => {
            let mut out = std::io::stdout().lock();
            out.write_all(text.as_bytes())?;
            out.flush()?;
            Ok(())
        }
        Some(path) => write_atomic(path, text.as_bytes()),
    }
}

pub(crate) fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    Ok(gyronoise::output::write_file(path, bytes)?)
}

/// The most worker threads `--threads` accepts.
const MAX_THREADS: usize = 1024;

fn run(cli: Cli) -> Result<()> {
    if let Some(n) = cli.threads {
        if n == 0 {
            return Err(
                gyronoise::Error::invalid("--threads", 0, "use at least one thread").into(),
            );
        }
        if n > MAX_THREADS {
            // Each thread has its own stack and the estimators split work per thread:
            // 10 000 threads ran for minutes doing nothing useful on a few cores.
            return Err(gyronoise::Error::invalid(
                "--threads",
                n,
                &format!(
                    "use at most {MAX_THREADS} (this machine has {} cores)",
                    std::thread::available_parallelism().map_or(1, |n| n.get())
                ),
            )
            .into());
        }
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build_global()
            .context("setting up the thread pool")?;
    }
    match cli.command {
        Command::Imu(a) => imu_cmd::run(&a),
        Command::Allan(a) => {
            let plot = a.plot.target()?;
            let estimator: gyronoise::Estimator = a.estimator.parse()?;
            let grid = a.tau.grid()?;
            gyronoise::confidence::check_confidence(a.confidence)?;
            use gyronoise::Estimator as E;
            if a.bias_correction
                && !matches!(
                    estimator,
                    E::Totdev | E::Mtotdev | E::Ttotdev | E::Htotdev | E::Theo1
                )
            {
                return Err(gyronoise::Error::invalid(
                    "--bias-correction",
                    estimator.name(),
                    "bias correction applies to totdev, mtotdev, ttotdev, htotdev and theo1",
                )
                .into());
            }
            check_outputs(&a.out, plot.as_ref(), &[&a.read.file])?;
            let gaps_ok = estimator == E::Oavar;
            let policy: OutlierPolicy = a.outliers.parse()?;
            let series = read_run(&a.read, gaps_ok, a.out.json)?;
            let (series, outliers) = screen(series, policy)?;
            let mut curve = gyronoise::compute(&series, estimator, &grid)?;
            if series.n_missing() > 0 {
                eprintln!(
                    "gyronoise: note: {} missing sample(s) skipped (gap-tolerant OAVAR: a term is used only when its window has no gap); no confidence intervals for data with gaps",
                    series.n_missing()
                );
            } else {
                annotate(&mut curve, &series, a.confidence)?;
            }
            if a.bias_correction {
                gyronoise::variance::apply_bias_correction(&mut curve);
            }
            let src = a.read.file.display().to_string();
            if let Some(note) = render::allan_outlier_note(Some((&outliers, policy))) {
                eprintln!("gyronoise: warning: {note}");
            }
            results_then_figure(
                emit(
                    &a.out,
                    &render::allan(&curve, Some((&outliers, policy)), &src, style(&a.out)),
                ),
                || plot_cmd::plot_allan(plot.as_ref(), &curve, None, &src),
            )
        }
        Command::Fit(a) => {
            let plot = a.plot.target()?;
            let estimator = a.fit.estimator()?;
            let grid = a.tau.grid()?;
            let ropts = a.read.options(false)?;
            check_outputs(&a.out, plot.as_ref(), &[&a.read.file])?;
            let policy: OutlierPolicy = a.outliers.parse()?;
            let series = read_run(&a.read, false, a.out.json)?;
            let (series, outliers) = screen(series, policy)?;
            let opts = a.fit.options_for(&ropts, &series)?;
            let mut curve = gyronoise::compute(&series, estimator, &grid)?;
            annotate(
                &mut curve,
                &series,
                gyronoise::confidence::DEFAULT_CONFIDENCE,
            )?;
            let mut f = gyronoise::fit::fit(&curve, &opts)?;
            gyronoise::fit::apply_outliers(&mut f, &outliers, policy);
            let src = a.read.file.display().to_string();
            results_then_figure(
                emit(&a.out, &render::fit(&f, &curve, &src, style(&a.out))),
                || plot_cmd::plot_allan(plot.as_ref(), &curve, Some(&f), &src),
            )
        }
        Command::Sweep(a) => {
            let plot = a.plot.target()?;
            let sopts = SweepOptions {
                weight_by_a1_uncertainty: a.weight_by_a1,
            };
            let is_manifest = a.input.extension().is_some_and(|e| e == "toml");
            check_outputs(&a.out, plot.as_ref(), &[&a.input])?;
            if is_manifest {
                let manifest = Manifest::load(&a.input)?;
                let files: Vec<&Path> = manifest.runs.iter().map(|r| r.file.as_path()).collect();
                check_outputs(&a.out, plot.as_ref(), &files)?;
                let aopts = AnalysisOptions {
                    estimator: a.fit.estimator()?,
                    grid: a.tau.grid()?,
                    fit: a.fit.options()?,
                };
                let analyses = analyze(&manifest, &aopts)?;
                let runs = sweep_runs(&analyses);
                let fits = fit_sweep(&runs, sopts)?;
                let details: Vec<render::RunDetail> = order_details(&fits, &analyses);
                results_then_figure(
                    emit(&a.out, &render::sweep(&fits, Some(&details), style(&a.out))),
                    || plot_cmd::plot_sweep(plot.as_ref(), &fits),
                )
            } else {
                let runs = read_sweep_csv(&a.input)?;
                let fits = fit_sweep(&runs, sopts)?;
                results_then_figure(
                    emit(&a.out, &render::sweep(&fits, None, style(&a.out))),
                    || plot_cmd::plot_sweep(plot.as_ref(), &fits),
                )
            }
        }
        Command::Simulate(cmd) => simulate::run(cmd, false),
        Command::Plot(p) => plot_cmd::run_plot(p),
        Command::Report(r) => plot_cmd::run_report(r),
        Command::Store(s) => store_cmd::run(s),
        Command::Theory(TheoryCommand::Quantum(q)) => {
            let losses = match (q.loss, q.q_factor) {
                (Some(l), _) => Losses::Loss(l),
                (None, Some(qf)) => Losses::QFactor(qf),
                (None, None) => unreachable!("clap requires one of --loss, --q-factor"),
            };
            let frequency_hz = match (q.frequency, q.wavelength) {
                (Some(f), _) => f,
                (None, Some(w)) => {
                    if !(w.is_finite() && w > 0.0) {
                        return Err(gyronoise::Error::invalid(
                            "--wavelength",
                            w,
                            "the wavelength must be positive",
                        )
                        .into());
                    }
                    gyronoise::theory::frequency_from_wavelength_nm(w)
                }
                (None, None) => unreachable!("clap requires one of --frequency, --wavelength"),
            };
            let cavity = Cavity {
                modes: q.modes,
                scale_factor_per_rad: q.scale_factor,
                path_length_m: q.path_length,
                losses,
                power_w: q.power,
                frequency_hz,
            };
            let arw = quantum_arw(&cavity)?;
            let what = if q.modes == 2 {
                "quantum-limited ARW, two-mode gyro (eq. 6)"
            } else {
                "quantum-limited ARW, four-mode gyro (eqs. 8, 9)"
            };
            let inputs = json!({"modes": q.modes, "scale_factor_per_rad": q.scale_factor,
                "path_length_m": q.path_length, "loss": q.loss, "q_factor": q.q_factor,
                "power_w": q.power, "frequency_hz": frequency_hz});
            emit(&q.out, &render::theory(what, &arw, inputs, style(&q.out)))
        }
        Command::Theory(TheoryCommand::LockIn(l)) => {
            let (dither, what) = match (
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
            };
            let arw = lock_in_arw(l.lock_in_threshold, l.scale_factor, dither)?;
            let inputs = json!({"lock_in_threshold_deg_per_s": l.lock_in_threshold,
                "scale_factor_per_rad": l.scale_factor, "dither_frequency_hz": l.dither_frequency,
                "crossing_acceleration_deg_per_s2": l.crossing_acceleration,
                "dither_amplitude_deg_per_s": l.dither_amplitude});
            emit(&l.out, &render::theory(what, &arw, inputs, style(&l.out)))
        }
    }
}

/// The fitted terms the data do not resolve, with whether each is at the bound.
fn unresolved_terms(f: &gyronoise::model::ModelFit) -> Vec<(gyronoise::model::Term, bool)> {
    gyronoise::model::Term::ALL
        .into_iter()
        .filter(|t| {
            let c = f.coefficients[t.index()];
            c.value.is_some() && !c.resolved && !c.fixed
        })
        .map(|t| (t, f.coefficients[t.index()].at_bound))
        .collect()
}

/// Screens `series` for outliers; with `--outliers remove` returns the cleaned series.
fn screen(
    series: gyronoise::Series,
    policy: OutlierPolicy,
) -> Result<(gyronoise::Series, OutlierReport)> {
    let report = gyronoise::outliers::detect(&series);
    if policy == OutlierPolicy::Remove && report.any() {
        let clean = gyronoise::outliers::remove(&series, &report)?;
        return Ok((clean, report));
    }
    Ok((series, report))
}

/// Reads one run, with a progress bar on a terminal (never with `--json`).
fn read_run(read: &args::ReadArgs, allow_gaps: bool, quiet: bool) -> Result<gyronoise::Series> {
    let opts = read.options(allow_gaps)?;
    let bar = progress::Bar::new(0, "reading", quiet);
    let mut cb = |done: u64, total: u64| bar.update(done, total);
    let mut v = gyronoise::read::read_columns(
        &read.file,
        &opts,
        std::slice::from_ref(&opts.column),
        Some(&mut cb),
    )?;
    bar.finish();
    Ok(v.pop().expect("one column"))
}

/// Fills edf, noise type and confidence interval of every point, for the estimators
/// that have an edf model (the classical variance has none: its points keep n_terms).
fn annotate(
    curve: &mut gyronoise::Curve,
    series: &gyronoise::Series,
    confidence: f64,
) -> Result<()> {
    if let Some(kind) = curve.estimator.edf_kind() {
        gyronoise::confidence::annotate(curve, series, kind, confidence)?;
    }
    Ok(())
}

/// Run details in the campaign order of the sweep output.
fn order_details(
    fits: &[gyronoise::sweep::CampaignFit],
    analyses: &[gyronoise::manifest::RunAnalysis],
) -> Vec<render::RunDetail> {
    let mut out = Vec::new();
    for c in fits {
        for a in analyses.iter().filter(|a| a.run.campaign == c.name) {
            out.push(render::RunDetail {
                file: a.run.file_as_written.display().to_string(),
                n_samples: a.n_samples,
                a1_resolved: a.fit.coefficients[1].resolved,
                unresolved: unresolved_terms(&a.fit),
                warnings: a
                    .fit
                    .warnings
                    .iter()
                    .map(|w| flags::respell(&w.to_string()))
                    .collect(),
            });
        }
    }
    out
}
