//! `--columns` and `--time-column` of `allan`, `fit` and `plot allan`: the axes of one log
//! read once, each analysed as one run, the results per axis (blocks in the table, an
//! `axis` column in CSV, an `axes` array in JSON, every axis in one figure).

use crate::args_shared::{AxesRead, PlotTarget};
use crate::render::{self, Style};
use anyhow::{Context, Result};
use gyronoise::axes::{read_axes, Axes, AxisSelection};
use gyronoise::read::{Column, ReadOptions};
use gyronoise::timebase::TimeBase;
use gyronoise::Curve;
use serde_json::{json, Value};
use std::path::Path;

/// Reads the axes of `file`: those `--columns` names, or the one `--column` when only
/// `--time-column` is given. Says the clock on standard error. A gap of the clock is
/// refused, naming its line, unless `opts.allow_gaps`; `what` names the analysis that
/// needs a gap-free record.
pub fn read(
    file: &Path,
    opts: &ReadOptions,
    ax: &AxesRead,
    column: &str,
    what: &str,
    quiet: bool,
) -> Result<Axes> {
    let gaps_ok = ReadOptions {
        allow_gaps: true,
        ..opts.clone()
    };
    let select = match &ax.select {
        Some(s) => s.clone(),
        None => AxisSelection::Columns(vec![column.parse::<Column>()?]),
    };
    let bar = crate::progress::Bar::new(0, "reading", quiet);
    let mut cb = |done: u64, total: u64| bar.update(done, total);
    let axes = read_axes(file, &gaps_ok, &select, ax.time.as_ref(), Some(&mut cb));
    bar.finish();
    let axes = axes?;
    if !opts.allow_gaps {
        axes.refuse_gaps(what, &file.display().to_string())?;
    }
    if let Some(c) = &axes.clock {
        eprintln!("gyronoise: note: {}", clock_text(c));
    }
    Ok(axes)
}

/// Says that tau0 is assumed when no flag gives the sample interval: every tau, and
/// every term's scale with it, then rests on that guess.
pub fn warn_assumed_tau0(r: &crate::args_shared::ReadArgs) {
    if r.tau0_assumed() {
        eprintln!(
            "gyronoise: warning: no --tau0, --rate-hz or --time-column: assuming tau0 = {} s (every tau and every noise term's scale rest on it)",
            crate::args_shared::ASSUMED_TAU0_S
        );
    }
}

/// The clock of a time column in one line: rate, interval, jitter, gaps.
pub fn clock_text(c: &TimeBase) -> String {
    let mut s = format!(
        "clock from the time column: {} samples, {:.6} Hz (tau0 {:.6e} s, median step {:.6e} s, jitter {:.3e} s); {} gap(s)",
        c.n_samples,
        c.rate_hz(),
        c.tau0_s,
        c.median_step_s,
        c.jitter_s,
        c.gaps.len()
    );
    if let Some(g) = c.gaps.first() {
        s += &format!(
            ", {} missing sample(s) (first: a step of {:.6} s after {:.6} s; oavar skips every term that touches a gap)",
            c.n_missing(),
            g.step_s,
            g.t_before_s
        );
    }
    s
}

fn clock_json(c: &TimeBase) -> Value {
    json!({
        "n_samples": c.n_samples, "tau0_s": c.tau0_s, "rate_hz": c.rate_hz(),
        "median_step_s": c.median_step_s, "jitter_s": c.jitter_s,
        "gaps": c.gaps.len(), "missing_samples": c.n_missing(),
    })
}

/// Every axis analysed as one run, with its result rendered as for one run.
pub struct PerAxis<R> {
    /// Name, curve and result of each axis, in order.
    pub results: Vec<(String, Curve, R)>,
    /// Each axis's result rendered.
    pub blocks: Vec<String>,
}

impl<R> PerAxis<R> {
    /// The named curves, for the figure and the joined output.
    pub fn curves(&self) -> Vec<(&str, &Curve)> {
        self.results
            .iter()
            .map(|(n, c, _)| (n.as_str(), c))
            .collect()
    }
}

/// Runs `analyse` on every axis (its name given when `--columns` named several, for the
/// notes it prints) and `render` on each result, with the axis's source label (an error
/// names the axis too).
pub fn each<R>(
    axes: Vec<gyronoise::axes::Axis>,
    ax: &AxesRead,
    src: &str,
    mut analyse: impl FnMut(gyronoise::Series, Option<&str>) -> Result<(Curve, R)>,
    render: impl Fn(&Curve, &R, &str) -> String,
) -> Result<PerAxis<R>> {
    let mut per = PerAxis {
        results: Vec::with_capacity(axes.len()),
        blocks: Vec::with_capacity(axes.len()),
    };
    for axis in axes {
        let named = ax.select.is_some().then_some(axis.name.as_str());
        let (curve, r) = analyse(axis.series, named)
            .with_context(|| format!("axis {}", render::clean(&axis.name)))?;
        let source = match named {
            Some(n) => axis_source(src, n),
            None => src.to_string(),
        };
        per.blocks.push(render(&curve, &r, &source));
        per.results.push((axis.name, curve, r));
    }
    Ok(per)
}

/// The source label of one axis in its block.
pub fn axis_source(file: &str, axis: &str) -> String {
    format!("{file}, axis {axis}")
}

/// The per-axis results as one output: `blocks[k]` is axis `names[k]`'s result rendered
/// in `style` as for a single run.
pub fn join(
    file: &str,
    clock: Option<&TimeBase>,
    names: &[&str],
    blocks: Vec<String>,
    style: Style,
) -> Result<String> {
    match style {
        Style::Table => {
            let mut s = format!(
                "# {}: {} axes ({})\n",
                render::clean(file),
                names.len(),
                render::clean(&names.join(", "))
            );
            if let Some(c) = clock {
                s += &format!("# {}\n", clock_text(c));
            }
            for (name, b) in names.iter().zip(blocks) {
                s += &format!("\n## axis {}\n", render::clean(name));
                s += &b;
            }
            Ok(s)
        }
        Style::Csv => {
            // One table: the single run's columns after an `axis` column.
            let mut out = String::new();
            for (k, (name, b)) in names.iter().zip(blocks).enumerate() {
                let cell = render::csv_field(name);
                for (i, line) in b.lines().enumerate() {
                    if i == 0 {
                        if k == 0 {
                            out += "axis,";
                            out += line;
                            out.push('\n');
                        }
                        continue;
                    }
                    out += &cell;
                    out.push(',');
                    out += line;
                    out.push('\n');
                }
            }
            Ok(out)
        }
        Style::Json => {
            let mut axes = Vec::with_capacity(blocks.len());
            for (name, b) in names.iter().zip(blocks) {
                let mut v: Value = serde_json::from_str(&b)?;
                v["axis"] = json!(name);
                axes.push(v);
            }
            let doc = json!({
                "schema_version": render::JSON_SCHEMA_VERSION,
                "source": file,
                "clock": clock.map(clock_json),
                "axes": axes,
            });
            let mut s = serde_json::to_string_pretty(&doc)?;
            s.push('\n');
            Ok(s)
        }
    }
}

/// Every axis's curve in one figure; with a single axis, its fit drawn too.
pub fn plot(
    target: Option<&PlotTarget>,
    file: &str,
    curves: &[(&str, &Curve)],
    fits: Option<&[gyronoise::model::ModelFit]>,
    title: Option<String>,
) -> Result<()> {
    let Some(t) = target else { return Ok(()) };
    if let [(name, curve)] = curves {
        return crate::plot_cmd::plot_allan_titled(
            Some(t),
            curve,
            fits.and_then(|f| f.first()),
            &axis_source(file, name),
            title,
        );
    }
    if fits.is_some() {
        eprintln!(
            "gyronoise: note: the figure shows every axis's curve; the fitted models are drawn for one axis at a time (--columns NAME)"
        );
    }
    let labelled: Vec<(String, &Curve)> = curves.iter().map(|(n, c)| (n.to_string(), *c)).collect();
    let fig = gyronoise_report::figures::curves_figure(
        &labelled,
        title.or_else(|| Some(format!("{}: every axis", crate::plot_cmd::file_label(file)))),
    )?;
    crate::plot_cmd::write_prepared(t, &fig)
}
