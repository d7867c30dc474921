//! `gyronoise plot …`, `gyronoise report` and the `--plot` flags: library results ->
//! the report crate's figure conversions -> SVG/PNG/HTML bytes -> a file, atomically.

use crate::args_plot::{PlotCommand, ReportArgs};
use crate::args_shared::PlotTarget;
use crate::output::write_atomic;
use anyhow::{Context, Result};
use gyronoise::manifest::{analyze, sweep_runs, AnalysisOptions, Manifest, RunAnalysis};
use gyronoise::model::ModelFit;
use gyronoise::read::read_series;
use gyronoise::sweep::{fit_sweep, read_sweep_csv, CampaignFit};
use gyronoise::Curve;
use gyronoise_plot::{render_allan, render_sweep, AllanFigure, PlotError};
use gyronoise_report::figures::{allan_figure, allan_sweep_figure, sweep_figure, Prepared};
use gyronoise_report::{render_html, Provenance, ReportData};
use std::path::Path;

/// The exit code of errors this module raises: 2 for what the user can fix (a figure
/// file name, a size, data a figure cannot show), 1 for drawing failures; `None` for
/// errors that are not the figures'.
pub fn exit_code(e: &anyhow::Error) -> Option<u8> {
    for cause in e.chain() {
        if let Some(p) = cause.downcast_ref::<PlotError>() {
            return Some(match p {
                PlotError::UnknownFormat { .. }
                | PlotError::InvalidSize { .. }
                | PlotError::NoData { .. }
                | PlotError::InvalidValue { .. }
                | PlotError::UnitMismatch { .. } => 2,
                _ => 1,
            });
        }
        if let Some(r) = cause.downcast_ref::<gyronoise_report::Error>() {
            return Some(match r {
                gyronoise_report::Error::Io { .. } | gyronoise_report::Error::MixedUnits { .. } => {
                    2
                }
                _ => 1,
            });
        }
    }
    None
}

fn notes<F>(p: &Prepared<F>) {
    for n in &p.notes {
        eprintln!("gyronoise: note: {n}");
    }
}

/// Writes a rendered figure to its target, or says which file could not be drawn.
pub(crate) fn write_figure(t: &PlotTarget, bytes: Result<Vec<u8>, PlotError>) -> Result<()> {
    let bytes = bytes.with_context(|| format!("drawing {}", t.path.display()))?;
    write_atomic(&t.path, &bytes)
}

/// `--plot` of `allan` and `fit`: the run's curve, with the model when `fit` is given.
pub fn plot_allan(
    target: Option<&PlotTarget>,
    curve: &Curve,
    fit: Option<&ModelFit>,
    source: &str,
) -> Result<()> {
    plot_allan_titled(target, curve, fit, source, None)
}

/// [`plot_allan`] with a title.
pub fn plot_allan_titled(
    target: Option<&PlotTarget>,
    curve: &Curve,
    fit: Option<&ModelFit>,
    source: &str,
    title: Option<String>,
) -> Result<()> {
    let Some(t) = target else { return Ok(()) };
    write_prepared(t, &allan_figure(&file_label(source), curve, fit, title))
}

/// Says a prepared Allan figure's notes and writes it.
pub fn write_prepared(t: &PlotTarget, fig: &Prepared<AllanFigure>) -> Result<()> {
    notes(fig);
    write_figure(t, render_allan(&fig.figure, t.format, t.size))
}

/// `--plot` of `sweep`: a1 against 1/P per campaign.
pub fn plot_sweep(target: Option<&PlotTarget>, fits: &[CampaignFit]) -> Result<()> {
    let Some(t) = target else { return Ok(()) };
    let fig = sweep_figure(fits, None);
    notes(&fig);
    write_figure(t, render_sweep(&fig.figure, t.format, t.size))
}

/// A legend label for a file: its name without the folders.
pub fn file_label(source: &str) -> String {
    Path::new(source)
        .file_name()
        .map_or_else(|| source.to_string(), |n| n.to_string_lossy().into_owned())
}

/// Loads the manifest at `path` and analyses its runs with `opts`; the run files are
/// inputs too, so none of them may be `output`.
fn analyse_manifest(
    path: &Path,
    opts: &AnalysisOptions,
    output: Option<&Path>,
) -> Result<(Manifest, Vec<RunAnalysis>)> {
    let manifest = Manifest::load(path)?;
    if let Some(out) = output {
        let mut inputs: Vec<&Path> = manifest.runs.iter().map(|r| r.file.as_path()).collect();
        inputs.push(path);
        gyronoise::output::check_output(gyronoise::Param::Output, out, &inputs)?;
    }
    let analyses = analyze(&manifest, opts)?;
    Ok((manifest, analyses))
}

/// `gyronoise plot …`.
pub fn run_plot(cmd: PlotCommand) -> Result<()> {
    match cmd {
        PlotCommand::Allan(a) => {
            let o = crate::hiargs::plot_allan(&a)?;
            crate::axes_cmd::warn_assumed_tau0(&a.read);
            let t = o.target;
            let src = a.read.file.display().to_string();
            let several = o.axes.as_ref().is_some_and(|ax| ax.select.is_some());
            let series: Vec<(String, gyronoise::Series)> = match &o.axes {
                None => vec![(src.clone(), read_series(&a.read.file, &o.read)?)],
                Some(ax) => crate::axes_cmd::read(
                    &a.read.file,
                    &o.read,
                    ax,
                    &a.read.column,
                    o.request.estimator.name(),
                    true,
                )?
                .axes
                .into_iter()
                .map(|x| (x.name, x.series))
                .collect(),
            };
            let mut curves = Vec::with_capacity(series.len());
            let mut fits = Vec::new();
            for (name, s) in series {
                let req = &o.request;
                let axis = several.then_some(name.as_str());
                let curve = if req.grid == gyronoise::TauGrid::All && req.fit.is_none() {
                    // Every tau: only the points a figure can show are held.
                    crate::stream::figure_curve(s, req, axis)?
                } else {
                    // The analysis of `allan` (without --fit) or `fit` (with it).
                    let analysis = crate::analyse(s, o.read.input, req, axis)?;
                    fits.extend(analysis.fit);
                    analysis.curve
                };
                curves.push((name, curve));
            }
            if !several {
                let fig = allan_figure(
                    &file_label(&src),
                    &curves[0].1,
                    fits.first(),
                    a.fig.title.clone(),
                );
                return write_prepared(&t, &fig);
            }
            let curves: Vec<(&str, &Curve)> = curves.iter().map(|(n, c)| (n.as_str(), c)).collect();
            let fits = o.request.fit.is_some().then_some(fits.as_slice());
            crate::axes_cmd::plot(Some(&t), &src, &curves, fits, a.fig.title.clone())
        }
        PlotCommand::AllanSweep(a) => {
            let o = crate::hiargs::plot_allan_sweep(&a)?;
            let t = o.target;
            let (_, analyses) = analyse_manifest(&a.manifest, &o.analysis, Some(&t.path))?;
            let runs: Vec<&RunAnalysis> = analyses
                .iter()
                .filter(|r| a.campaign.as_ref().is_none_or(|c| &r.run.campaign == c))
                .collect();
            if runs.is_empty() {
                let mut names: Vec<&str> =
                    analyses.iter().map(|r| r.run.campaign.as_str()).collect();
                names.dedup();
                return Err(gyronoise::Error::invalid(
                    "--campaign",
                    a.campaign.as_deref().unwrap_or(""),
                    &format!("the manifest's campaigns are {}", names.join(", ")),
                )
                .into());
            }
            let fig = allan_sweep_figure(&runs, a.fig.title.clone())?;
            notes(&fig);
            write_figure(&t, render_allan(&fig.figure, t.format, t.size))
        }
        PlotCommand::Sweep(a) => {
            let o = crate::hiargs::plot_sweep(&a)?;
            let t = o.target;
            let runs = match &o.analysis {
                Some(opts) => sweep_runs(&analyse_manifest(&a.input, opts, Some(&t.path))?.1),
                None => read_sweep_csv(&a.input)?,
            };
            let fits = fit_sweep(&runs, o.sweep)?;
            let fig = sweep_figure(&fits, a.fig.title.clone());
            notes(&fig);
            write_figure(&t, render_sweep(&fig.figure, t.format, t.size))
        }
    }
}

/// `gyronoise report`.
pub fn run_report(a: ReportArgs) -> Result<()> {
    let o = crate::hiargs::report(&a)?;
    // The store is read first: a wrong --store or --gyro costs no analysis.
    let trend = o
        .store
        .as_deref()
        .zip(a.gyro.as_deref())
        .map(|(store, g)| crate::store_cmd::trend_of(store, g))
        .transpose()?;
    let (manifest, analyses) = analyse_manifest(&a.manifest, &o.analysis, a.output.as_deref())?;
    let provenance = Provenance {
        version: env!("CARGO_PKG_VERSION").to_string(),
        command_line: Some(command_line()),
        generated: (!a.no_timestamp).then(generation_time),
    };
    let mut data = ReportData::collect(manifest, analyses, o.analysis, o.sweep, provenance)?;
    if let Some(t) = a.title {
        data.title = t;
    }
    data.trend = trend;
    data.respell = crate::flags::respell;
    let html = render_html(&data)?;
    match &a.output {
        Some(p) => write_atomic(p, &html),
        None => {
            use std::io::Write;
            let mut out = std::io::stdout().lock();
            out.write_all(&html)?;
            out.flush()?;
            Ok(())
        }
    }
}

/// The command line, each argument shell-quoted when it needs it.
fn command_line() -> String {
    let mut args: Vec<String> = std::env::args_os()
        .map(|a| a.to_string_lossy().into_owned())
        .collect();
    if let Some(first) = args.first_mut() {
        *first = file_label(first);
    }
    args.iter()
        .map(|a| shell_quote(a))
        .collect::<Vec<_>>()
        .join(" ")
}

fn shell_quote(a: &str) -> String {
    let plain = !a.is_empty()
        && a.chars()
            .all(|c| c.is_ascii_alphanumeric() || "-_./=:,+@%^".contains(c));
    if plain {
        a.to_string()
    } else {
        format!("'{}'", a.replace('\'', r"'\''"))
    }
}

/// Now, or SOURCE_DATE_EPOCH when set, as "YYYY-MM-DD HH:MM:SS UTC".
fn generation_time() -> String {
    let secs = std::env::var("SOURCE_DATE_EPOCH")
        .ok()
        .and_then(|s| s.trim().parse::<i64>().ok())
        .unwrap_or_else(|| {
            std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map_or(0, |d| d.as_secs() as i64)
        });
    utc_text(secs)
}

/// Seconds since 1970 as a UTC date and time (proleptic Gregorian; H. Hinnant's
/// days-to-civil algorithm).
fn utc_text(secs: i64) -> String {
    let days = secs.div_euclid(86_400);
    let rem = secs.rem_euclid(86_400);
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!(
        "{y:04}-{m:02}-{d:02} {:02}:{:02}:{:02} UTC",
        rem / 3600,
        rem % 3600 / 60,
        rem % 60
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn times() {
        assert_eq!(utc_text(0), "1970-01-01 00:00:00 UTC");
        assert_eq!(utc_text(951_782_400), "2000-02-29 00:00:00 UTC");
        assert_eq!(utc_text(1_797_197_556), "2026-12-13 21:32:36 UTC");
    }

    #[test]
    fn quoting() {
        assert_eq!(shell_quote("a/b.toml"), "a/b.toml");
        assert_eq!(shell_quote("my file"), "'my file'");
        assert_eq!(shell_quote("it's"), r"'it'\''s'");
        assert_eq!(shell_quote(""), "''");
    }
}
