//! `gyronoise davar`: the dynamic Allan deviation of a record (Galleani & Tavella 2009),
//! the segments' stationarity test and the warm-up detector ([`gyronoise::davar`],
//! docs/davar.md). Arguments, their checks (named by this command's flags) and the
//! printers.

use crate::args_shared::{OutputArgs, PlotFlags, ReadArgs};
use crate::output::{emit, style};
use crate::render::{csv, json_string, table, Style};
use anyhow::Result;
use clap::Args;
use gyronoise::davar::{
    davar, samples_of_seconds, Davar, DavarOptions, Stationarity, DEFAULT_LEVEL, DEFAULT_SEGMENTS,
};
use gyronoise::{Error, Param};
use serde_json::json;

/// `gyronoise davar`.
#[derive(Debug, Args)]
#[command(
    after_help = "Examples:\n  gyronoise davar run.txt --tau0 0.01 --json\n  gyronoise davar run.txt --tau0 0.01 --plot davar.png"
)]
pub struct DavarArgs {
    /// How to read the run (no gaps: the test needs the whole record).
    #[command(flatten)]
    pub read: ReadArgs,
    /// Window of the sliding Allan deviation, s (default: a quarter of the record).
    #[arg(long, allow_negative_numbers = true)]
    pub window: Option<f64>,
    /// Step between windows, s (default: a quarter of the window).
    #[arg(long, allow_negative_numbers = true)]
    pub step: Option<f64>,
    /// Disjoint segments of the stationarity test (Bartlett's test at each tau).
    #[arg(long, default_value_t = DEFAULT_SEGMENTS)]
    pub segments: usize,
    /// Level of the test (its false-alarm rate on a stationary record).
    #[arg(long, default_value_t = DEFAULT_LEVEL, allow_negative_numbers = true)]
    pub level: f64,
    /// The heat map: window centre across, tau up, the deviation's colour.
    #[command(flatten)]
    pub fig: PlotFlags,
    /// Figure title (default: none).
    #[arg(long, requires = "plot")]
    pub title: Option<String>,
    /// Output.
    #[command(flatten)]
    pub out: OutputArgs,
}

/// Checks the flags, reads the run, computes.
pub fn run(a: &DavarArgs) -> Result<()> {
    if a.segments < 2 {
        return Err(Error::invalid(
            Param::Named("--segments"),
            a.segments,
            "the test needs at least 2 segments",
        )
        .into());
    }
    if !(a.level.is_finite() && a.level > 0.0 && a.level < 1.0) {
        return Err(Error::invalid(
            Param::Named("--level"),
            a.level,
            "the level must be between 0 and 1 (0.05)",
        )
        .into());
    }
    crate::axes_cmd::warn_assumed_tau0(&a.read);
    if a.read.columns.is_some() {
        return Err(Error::invalid(
            Param::Columns,
            a.read.columns.as_deref().unwrap_or_default(),
            "davar analyses one column: give --column C",
        )
        .into());
    }
    let target = a.fig.target()?;
    crate::output::check_outputs(&a.out, target.as_ref(), &[&a.read.file])?;
    let opts = a.read.options(false)?;
    let series = gyronoise::read::read_series(&a.read.file, &opts)?;
    let tau0 = series.tau0_s();
    let o = DavarOptions {
        window_samples: samples_of_seconds(Param::Named("--window"), a.window, tau0)?,
        step_samples: samples_of_seconds(Param::Named("--step"), a.step, tau0)?,
        segments: a.segments,
        level: a.level,
        ..DavarOptions::default()
    };
    let d = davar(&series, &o).map_err(|e| match e {
        Error::InvalidParameter {
            param: Param::Named("window"),
            value,
            reason,
        } => Error::InvalidParameter {
            param: Param::Named("--window"),
            value,
            reason,
        },
        e => e,
    })?;
    let src = a.read.file.display().to_string();
    let unit = series.unit().rate_label();
    crate::output::results_then_figure(emit(&a.out, &render(&d, &src, unit, style(&a.out))), || {
        match &target {
            Some(t) => {
                let fig = gyronoise_report::figures::davar_figure(&d, unit, a.title.clone());
                crate::plot_cmd::write_figure(
                    t,
                    gyronoise_plot::render_davar(&fig, t.format, t.size),
                )
            }
            None => Ok(()),
        }
    })
}

/// One sentence of the verdict.
pub fn verdict_line(s: &Stationarity) -> String {
    if s.stationary {
        return format!(
            "stationary: the {} segments' Allan curves agree (Bartlett's test, level {})",
            s.test.segments, s.test.level
        );
    }
    let at = match (s.change_tau_s, s.change_time_s) {
        (Some(t), Some(w)) => format!(" (most at tau = {t} s, in the segment from {w} s)"),
        _ => String::new(),
    };
    match s.warmup_end_s {
        Some(end) => format!("not stationary{at}: stationary after a warm-up ending at {end} s"),
        None => format!("not stationary{at}, and no warm-up end found in the first half"),
    }
}

fn render(d: &Davar, source: &str, unit: &str, style: Style) -> String {
    let st = &d.stationarity;
    match style {
        Style::Json => {
            let mut v = gyronoise::json::davar(d, unit);
            v["source"] = json!(source);
            json_string(&v)
        }
        Style::Csv => {
            let mut rows = Vec::new();
            for w in &d.windows {
                for (tau, a) in d.tau_s.iter().zip(&w.adev) {
                    rows.push(vec![
                        w.start_s.to_string(),
                        w.centre_s.to_string(),
                        tau.to_string(),
                        if a.is_finite() {
                            format!("{a:.6e}")
                        } else {
                            String::new()
                        },
                    ]);
                }
            }
            csv(&["start_s", "centre_s", "tau_s", "adev"], &rows)
        }
        Style::Table => {
            let mut s = format!(
                "# dynamic Allan deviation ({unit}) of {}: window {} s, step {} s\n# {}\n",
                crate::render::clean(source),
                d.window_s,
                d.step_s,
                verdict_line(st)
            );
            let mut headers = vec!["centre (s)".to_string()];
            headers.extend(d.tau_s.iter().map(|t| format!("tau {t} s")));
            let hdr: Vec<&str> = headers.iter().map(String::as_str).collect();
            let rows: Vec<Vec<String>> = d
                .windows
                .iter()
                .map(|w| {
                    let mut r = vec![format!("{}", w.centre_s)];
                    r.extend(w.adev.iter().map(|a| {
                        if a.is_finite() {
                            format!("{a:.3e}")
                        } else {
                            "-".into()
                        }
                    }));
                    r
                })
                .collect();
            s.push_str(&table(&hdr, &rows));
            if !d.term_shifts.is_empty() {
                s.push_str("\n# dropping the warm-up moves the fitted terms:\n");
                let rows: Vec<Vec<String>> = d
                    .term_shifts
                    .iter()
                    .map(|t| {
                        let f = |v: Option<f64>| v.map_or("-".into(), |x| format!("{x:.4e}"));
                        vec![
                            format!("{} ({})", t.term.symbol(), t.term.name()),
                            f(t.whole),
                            f(t.after_warmup),
                            t.term.ieee_unit().to_string(),
                        ]
                    })
                    .collect();
                s.push_str(&table(
                    &["term", "whole record", "after warm-up", "unit"],
                    &rows,
                ));
            }
            s
        }
    }
}
