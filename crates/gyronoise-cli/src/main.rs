//! The `gyronoise` command: arguments -> library calls -> rendered output.

mod args;
mod args_plot;
mod args_shared;
mod axes_cmd;
mod choices;
mod davar_cmd;
mod flags;
mod hiargs;
mod imu_cmd;
mod loss_cmd;
mod output;
mod plan_cmd;
mod plot_cmd;
mod progress;
mod psd_cmd;
mod render;
mod simulate;
mod store_cmd;
mod stream;

use anyhow::{Context, Result};
use args::{Cli, Command, TheoryCommand};
use clap::Parser;
use gyronoise::manifest::{analyze, sweep_runs, Manifest};
use gyronoise::outliers::OutlierReport;
use gyronoise::read::ReadOptions;
use gyronoise::sweep::{fit_sweep, read_sweep_csv};
use gyronoise::theory::{lock_in_arw, quantum_arw};
use output::{check_outputs, emit, results_then_figure, style, FigureAfterResults};
use serde_json::json;
use std::path::Path;
use std::process::ExitCode;

fn main() -> ExitCode {
    gyronoise::output::install_signal_cleanup();
    let cli = Cli::parse();
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        // The reader of our output has gone (`gyronoise ... | head`): nothing is wrong
        // and nobody is left to read a message, so the run ends quietly with 0, as
        // ripgrep does (Rust ignores SIGPIPE, so the write fails with EPIPE instead of
        // the process being killed by the signal as a C program would be).
        Err(e) if closed_pipe(&e) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("gyronoise: error: {}", clean_message(&message(&e)));
            ExitCode::from(exit_code(&e))
        }
    }
}

/// Whether the error is a write to a pipe whose reader has closed it.
fn closed_pipe(e: &anyhow::Error) -> bool {
    e.chain().any(|c| {
        c.downcast_ref::<std::io::Error>()
            .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
    })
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

/// The command line's definition, for completions and the man page.
fn cli_command() -> clap::Command {
    <Cli as clap::CommandFactory>::command()
}

fn run(cli: Cli) -> Result<()> {
    if let Some(n) = hiargs::threads(cli.threads)? {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build_global()
            .context("setting up the thread pool")?;
    }
    match cli.command {
        Command::Imu(a) => imu_cmd::run(&a),
        Command::Psd(a) => psd_cmd::run(&a),
        Command::Plan(a) => plan_cmd::run(&a),
        Command::Davar(a) => davar_cmd::run(&a),
        Command::Completions(a) => {
            let mut buf = Vec::new();
            clap_complete::generate(a.shell, &mut cli_command(), "gyronoise", &mut buf);
            emit(
                &args_shared::OutputArgs::default(),
                &String::from_utf8(buf)?,
            )
        }
        Command::Man(a) => match &a.dir {
            Some(dir) => {
                std::fs::create_dir_all(dir)
                    .with_context(|| format!("creating {}", dir.display()))?;
                clap_mangen::generate_to(cli_command(), dir)
                    .with_context(|| format!("writing the man pages into {}", dir.display()))
            }
            None => {
                let mut buf = Vec::new();
                clap_mangen::Man::new(cli_command()).render(&mut buf)?;
                emit(
                    &args_shared::OutputArgs::default(),
                    &String::from_utf8(buf)?,
                )
            }
        },
        Command::Allan(a) => {
            let o = hiargs::allan(&a)?;
            axes_cmd::warn_assumed_tau0(&a.read);
            let src = a.read.file.display().to_string();
            let Some(ax) = &o.axes else {
                let series = read_run(&a.read.file, &o.read, a.out.json)?;
                if o.request.grid == gyronoise::TauGrid::All {
                    // Every tau: written as computed, in memory about twice the angle array.
                    return stream::allan_streamed(series, &o, &a.out, &a.read.file);
                }
                let (curve, outliers) = allan_curve(series, &o, None)?;
                let screened = Some((&outliers, o.request.outliers));
                return results_then_figure(
                    emit(
                        &a.out,
                        &render::allan(&curve, screened, &src, style(&a.out)),
                    ),
                    || plot_cmd::plot_allan(o.plot.as_ref(), &curve, None, &src),
                );
            };
            let axes = axes_cmd::read(
                &a.read.file,
                &o.read,
                ax,
                &a.read.column,
                o.request.estimator.name(),
                a.out.json,
            )?;
            let mut per = axes_cmd::each(
                axes.axes,
                ax,
                &src,
                |series, named| allan_curve(series, &o, named),
                |curve, outliers, source| {
                    render::allan(
                        curve,
                        Some((outliers, o.request.outliers)),
                        source,
                        style(&a.out),
                    )
                },
            )?;
            let blocks = std::mem::take(&mut per.blocks);
            let curves = per.curves();
            emit_axes(
                &a.out,
                ax,
                &src,
                axes.clock.as_ref(),
                &curves,
                blocks,
                || axes_cmd::plot(o.plot.as_ref(), &src, &curves, None, None),
            )
        }
        Command::Fit(a) => {
            let o = hiargs::fit(&a)?;
            axes_cmd::warn_assumed_tau0(&a.read);
            let src = a.read.file.display().to_string();
            let Some(ax) = &o.axes else {
                let series = read_run(&a.read.file, &o.read, a.out.json)?;
                let (curve, f) = fit_run(series, &o)?;
                return results_then_figure(
                    emit(&a.out, &render::fit(&f, &curve, &src, style(&a.out))),
                    || plot_cmd::plot_allan(o.plot.as_ref(), &curve, Some(&f), &src),
                );
            };
            let axes = axes_cmd::read(
                &a.read.file,
                &o.read,
                ax,
                &a.read.column,
                "The noise-model fit",
                a.out.json,
            )?;
            let mut per = axes_cmd::each(
                axes.axes,
                ax,
                &src,
                |series, _| fit_run(series, &o),
                |curve, f, source| render::fit(f, curve, source, style(&a.out)),
            )?;
            let blocks = std::mem::take(&mut per.blocks);
            let curves = per.curves();
            let fits: Vec<gyronoise::model::ModelFit> =
                per.results.iter().map(|(_, _, f)| f.clone()).collect();
            emit_axes(
                &a.out,
                ax,
                &src,
                axes.clock.as_ref(),
                &curves,
                blocks,
                || axes_cmd::plot(o.plot.as_ref(), &src, &curves, Some(&fits), None),
            )
        }
        Command::Sweep(a) => {
            let o = hiargs::sweep(&a)?;
            let plot = o.plot.as_ref();
            if let Some(aopts) = &o.analysis {
                let manifest = Manifest::load(&a.input)?;
                let files: Vec<&Path> = manifest.runs.iter().map(|r| r.file.as_path()).collect();
                check_outputs(&a.out, plot, &files)?;
                let analyses = analyze(&manifest, aopts)?;
                let runs = sweep_runs(&analyses);
                let fits = fit_sweep(&runs, o.sweep)?;
                let details: Vec<render::RunDetail> = order_details(&fits, &analyses);
                results_then_figure(
                    emit(&a.out, &render::sweep(&fits, Some(&details), style(&a.out))),
                    || plot_cmd::plot_sweep(plot, &fits),
                )
            } else {
                let runs = read_sweep_csv(&a.input)?;
                let fits = fit_sweep(&runs, o.sweep)?;
                results_then_figure(
                    emit(&a.out, &render::sweep(&fits, None, style(&a.out))),
                    || plot_cmd::plot_sweep(plot, &fits),
                )
            }
        }
        Command::Simulate(cmd) => simulate::run(cmd, false),
        Command::Plot(p) => plot_cmd::run_plot(p),
        Command::Report(r) => plot_cmd::run_report(r),
        Command::Store(s) => store_cmd::run(s),
        Command::Theory(TheoryCommand::Quantum(q)) => {
            let cavity = hiargs::quantum(&q)?;
            let arw = quantum_arw(&cavity)?;
            let what = if q.modes == 2 {
                "quantum-limited ARW, two-mode gyro (eq. 6)"
            } else {
                "quantum-limited ARW, four-mode gyro (eqs. 8, 9)"
            };
            let inputs = json!({"modes": q.modes, "scale_factor_per_rad": q.scale_factor,
                "path_length_m": q.path_length, "loss": q.loss, "q_factor": q.q_factor,
                "power_w": q.power, "frequency_hz": cavity.frequency_hz});
            emit(&q.out, &render::theory(what, &arw, inputs, style(&q.out)))
        }
        Command::Theory(TheoryCommand::Loss(l)) => loss_cmd::run(&l),
        Command::Theory(TheoryCommand::LockIn(l)) => {
            let (dither, what) = hiargs::lock_in(&l);
            let arw = lock_in_arw(l.lock_in_threshold, l.scale_factor, dither)?;
            let inputs = json!({"lock_in_threshold_deg_per_s": l.lock_in_threshold,
                "scale_factor_per_rad": l.scale_factor, "dither_frequency_hz": l.dither_frequency,
                "crossing_acceleration_deg_per_s2": l.crossing_acceleration,
                "dither_amplitude_deg_per_s": l.dither_amplitude});
            emit(&l.out, &render::theory(what, &arw, inputs, style(&l.out)))
        }
    }
}

/// One run's Allan curve as `allan` computes it ([`analyse`] of the request).
fn allan_curve(
    series: gyronoise::Series,
    o: &hiargs::Allan,
    axis: Option<&str>,
) -> Result<(gyronoise::Curve, OutlierReport)> {
    let a = analyse(series, o.read.input, &o.request, axis)?;
    Ok((a.curve, a.outliers))
}

/// One run's noise-model fit as `fit` computes it ([`analyse`] of the request).
fn fit_run(
    series: gyronoise::Series,
    o: &hiargs::Fit,
) -> Result<(gyronoise::Curve, gyronoise::model::ModelFit)> {
    let a = analyse(series, o.read.input, &o.request, None)?;
    let f = a
        .fit
        .context("the analysis of a fit request returned no fit")?;
    Ok((a.curve, f))
}

/// The library's one analysis ([`gyronoise::analysis::run`]), its warnings said on
/// stderr (prefixed by the axis's name for one of several axes). A fit's outlier
/// verdict is among the fit's own warnings, which the results print.
pub(crate) fn analyse(
    series: gyronoise::Series,
    input: gyronoise::InputKind,
    req: &gyronoise::analysis::AnalysisRequest,
    axis: Option<&str>,
) -> Result<gyronoise::analysis::Analysis> {
    let a = gyronoise::analysis::run(series, input, req)?;
    say_warnings(&a.warnings, &a.outliers, a.fit.is_some(), axis);
    Ok(a)
}

/// An analysis's warnings said on stderr (prefixed by the axis's name for one of several
/// axes); with a fit, the outlier verdict is among the fit's own warnings instead.
pub(crate) fn say_warnings(
    warnings: &[gyronoise::analysis::AnalysisWarning],
    outliers: &OutlierReport,
    fitted: bool,
    axis: Option<&str>,
) {
    let who = axis.map_or(String::new(), |n| format!("axis {}: ", render::clean(n)));
    for w in warnings {
        match w {
            gyronoise::analysis::AnalysisWarning::Gaps { n_missing } => {
                eprintln!("gyronoise: note: {who}{}", render::gaps_note(*n_missing))
            }
            gyronoise::analysis::AnalysisWarning::Outliers { policy, .. } if !fitted => {
                if let Some(note) = render::allan_outlier_note(Some((outliers, *policy))) {
                    eprintln!("gyronoise: warning: {who}{note}");
                }
            }
            gyronoise::analysis::AnalysisWarning::Outliers { .. } => {}
        }
    }
}

/// The results of a several-axes read: per axis (`--columns`), or as for one run when
/// only `--time-column` was given; then the figure.
fn emit_axes(
    out: &args_shared::OutputArgs,
    ax: &args_shared::AxesRead,
    src: &str,
    clock: Option<&gyronoise::timebase::TimeBase>,
    curves: &[(&str, &gyronoise::Curve)],
    mut blocks: Vec<String>,
    figure: impl FnOnce() -> Result<()>,
) -> Result<()> {
    let text = if ax.select.is_some() {
        let names: Vec<&str> = curves.iter().map(|(n, _)| *n).collect();
        axes_cmd::join(src, clock, &names, blocks, style(out))?
    } else {
        blocks.swap_remove(0)
    };
    results_then_figure(emit(out, &text), figure)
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

/// Reads one run, with a progress bar on a terminal (never with `--json`).
fn read_run(file: &Path, opts: &ReadOptions, quiet: bool) -> Result<gyronoise::Series> {
    let bar = progress::Bar::new(0, "reading", quiet);
    let mut cb = |done: u64, total: u64| bar.update(done, total);
    let mut v = gyronoise::read::read_columns(
        file,
        opts,
        std::slice::from_ref(&opts.column),
        Some(&mut cb),
    )?;
    bar.finish();
    Ok(v.pop().expect("one column"))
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
