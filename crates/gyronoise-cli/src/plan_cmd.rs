//! `gyronoise plan`: the test planner (docs/plan.md). From a record (fitted through the
//! library's one analysis), a `fit --json` output or datasheet values, the record length
//! and tau range that resolve each term of eq. 1 to a relative error at a confidence
//! ([`gyronoise::plan`]). Arguments, their checks (named by this command's flags) and the
//! printers.

use crate::args_shared::{OutputArgs, PlotFlags, ReadArgs};
use crate::choices::{FormatArg, InputArg, TimeUnitArg};
use crate::output::{emit, style};
use crate::render::{csv, json_string, table, Style};
use anyhow::Result;
use clap::Args;
use gyronoise::model::{NoiseModel, Term};
use gyronoise::plan::{plan, Plan, PlanRequest};
use gyronoise::{Error, Param};
use serde_json::{json, Value};
use std::path::{Path, PathBuf};

/// Default requested relative error of each term.
pub const DEFAULT_REL_ERROR: f64 = 0.1;

/// `gyronoise plan`.
#[derive(Debug, Args)]
#[command(
    after_help = "Examples:\n  gyronoise plan run.txt --tau0 0.01 --plot plan.svg\n  gyronoise plan --fit fit.json --rel-error 0.05\n  gyronoise plan --arw 0.005 --bias-instability 0.01 --rrw 0.002 --tau0 0.01"
)]
pub struct PlanArgs {
    /// A record to fit (read with the reading flags below) and plan from; or use --fit,
    /// or the datasheet flags (--arw, --bias-instability, --rrw, --quantization,
    /// --rate-ramp).
    #[arg(conflicts_with = "fit")]
    pub file: Option<PathBuf>,
    /// A `gyronoise fit --json` output to plan from (its coefficients a0..a4 and tau0).
    #[arg(long, value_name = "FIT.json")]
    pub fit: Option<PathBuf>,
    /// Datasheet angle random walk N, deg/sqrt(h).
    #[arg(long, allow_negative_numbers = true, conflicts_with_all = ["file", "fit"])]
    pub arw: Option<f64>,
    /// Datasheet bias instability B, deg/h.
    #[arg(long, allow_negative_numbers = true, conflicts_with_all = ["file", "fit"])]
    pub bias_instability: Option<f64>,
    /// Datasheet rate random walk K, deg/h/sqrt(h).
    #[arg(long, allow_negative_numbers = true, conflicts_with_all = ["file", "fit"])]
    pub rrw: Option<f64>,
    /// Datasheet quantization noise Q, deg.
    #[arg(long, allow_negative_numbers = true, conflicts_with_all = ["file", "fit"])]
    pub quantization: Option<f64>,
    /// Datasheet rate ramp R, deg/h^2.
    #[arg(long, allow_negative_numbers = true, conflicts_with_all = ["file", "fit"])]
    pub rate_ramp: Option<f64>,
    /// Requested relative error of each term (0.1 for 10 %).
    #[arg(long, default_value_t = DEFAULT_REL_ERROR, allow_negative_numbers = true)]
    pub rel_error: f64,
    /// Confidence of the requested error (two-sided normal: z se / term <= rel-error).
    #[arg(long, default_value_t = 0.95, allow_negative_numbers = true)]
    pub confidence: f64,
    /// How to read FILE (and, for the datasheet values, the planned sample interval).
    #[command(flatten)]
    pub read: PlanRead,
    /// The figure: each term's relative error against the record length.
    #[command(flatten)]
    pub fig: PlotFlags,
    /// Figure title (default: none).
    #[arg(long, requires = "plot")]
    pub title: Option<String>,
    /// Output.
    #[command(flatten)]
    pub out: OutputArgs,
}

/// The reading flags of `plan FILE` (those of `fit`, one column only); `--tau0` is also
/// the sample interval of a datasheet plan and overrides a fit JSON's.
#[derive(Debug, Args, Clone)]
pub struct PlanRead {
    /// File format.
    #[arg(long, value_enum, default_value = "text")]
    pub format: FormatArg,
    /// Sample kind.
    #[arg(long, value_enum, default_value = "rate")]
    pub input: InputArg,
    /// Unit (as for `fit`): rate deg/h|deg/s|rad/s|arcsec/s|none; angle deg|rad|arcsec|none.
    #[arg(long)]
    pub unit: Option<String>,
    /// Scale factor K in pulses per radian (counts).
    #[arg(long)]
    pub scale_factor: Option<f64>,
    /// Sample interval tau0, s (FILE: as for `fit`; datasheet values: required; --fit:
    /// overrides the JSON's).
    #[arg(long, allow_negative_numbers = true, conflicts_with_all = ["rate_hz", "time_column"])]
    pub tau0: Option<f64>,
    /// Sampling rate in Hz (instead of --tau0).
    #[arg(long, allow_negative_numbers = true, conflicts_with = "time_column")]
    pub rate_hz: Option<f64>,
    /// Text column: 1-based index or header name.
    #[arg(long, default_value = "1")]
    pub column: String,
    /// Text time column (1-based index or header name), as for `fit`.
    #[arg(long, requires = "file")]
    pub time_column: Option<String>,
    /// Unit of the time column.
    #[arg(long, value_enum, default_value = "s")]
    pub time_unit: TimeUnitArg,
    /// Text cells use a decimal comma.
    #[arg(long)]
    pub decimal_comma: bool,
}

impl PlanRead {
    fn read_args(&self, file: &Path) -> ReadArgs {
        ReadArgs {
            file: file.to_path_buf(),
            format: self.format,
            input: self.input,
            unit: self.unit.clone(),
            scale_factor: self.scale_factor,
            tau0: self.tau0,
            rate_hz: self.rate_hz,
            column: self.column.clone(),
            columns: None,
            time_column: self.time_column.clone(),
            time_unit: self.time_unit,
            decimal_comma: self.decimal_comma,
        }
    }
}

/// Where the model came from.
enum Source {
    File(PathBuf),
    Fit(PathBuf),
    Datasheet,
}

fn bad(flag: &'static str, v: impl std::fmt::Display, why: &str) -> anyhow::Error {
    Error::invalid(Param::Named(flag), v, why).into()
}

fn check_tau0(flag: &'static str, t: f64) -> Result<f64> {
    if t.is_finite() && t > 0.0 {
        Ok(t)
    } else {
        Err(bad(
            flag,
            t,
            "the sample interval must be a positive number of seconds",
        ))
    }
}

/// The flags' sample interval (`--tau0` or `--rate-hz`), checked.
fn flag_tau0(r: &PlanRead) -> Result<Option<f64>> {
    match (r.tau0, r.rate_hz) {
        (Some(t), _) => check_tau0("--tau0", t).map(Some),
        (None, Some(hz)) if hz.is_finite() && hz > 0.0 => Ok(Some(1.0 / hz)),
        (None, Some(hz)) => Err(bad(
            "--rate-hz",
            hz,
            "the rate must be a positive number of Hz",
        )),
        (None, None) => Ok(None),
    }
}

/// The model and tau0 of a `fit --json` output: bad JSON is named with its line and
/// column, a JSON without `coefficients` as not a fit's.
fn model_from_fit_json(path: &Path) -> Result<(NoiseModel, f64)> {
    let text = std::fs::read_to_string(path).map_err(|e| {
        bad(
            "--fit",
            path.display(),
            &format!("cannot read the fit JSON: {e}"),
        )
    })?;
    let v: Value = serde_json::from_str(&text).map_err(|e| {
        bad(
            "--fit",
            path.display(),
            &format!(
                "not valid JSON at line {}, column {}: {e}",
                e.line(),
                e.column()
            ),
        )
    })?;
    let not_fit = |why: &str| bad("--fit", path.display(), why);
    if v.get("axes").is_some() {
        return Err(not_fit(
            "a several-axes fit: plan one axis (`fit --column C --json`)",
        ));
    }
    let coefs = v
        .get("coefficients")
        .ok_or_else(|| not_fit("no `coefficients`: not a `gyronoise fit --json` output"))?;
    let mut c = [0.0; 5];
    for t in Term::ALL {
        let key = t.coefficient_name();
        let value = &coefs[key]["value"];
        c[t.index()] = match value {
            Value::Null => 0.0,
            Value::Number(n) => n.as_f64().unwrap_or(f64::NAN),
            _ => {
                return Err(not_fit(&format!(
                    "`coefficients.{key}.value` is not a number"
                )))
            }
        }
        .max(0.0);
        if !c[t.index()].is_finite() {
            return Err(not_fit(&format!(
                "`coefficients.{key}.value` is not finite"
            )));
        }
    }
    let tau0 = v["tau0_s"]
        .as_f64()
        .ok_or_else(|| not_fit("no `tau0_s`: not a `gyronoise fit --json` output"))?;
    Ok((NoiseModel::from_coefficients(c), tau0))
}

/// The model of the datasheet flags (a flag not given is a term not in the model).
fn model_from_datasheet(a: &PlanArgs) -> Result<Option<NoiseModel>> {
    let given = [
        (
            Term::BiasInstability,
            "--bias-instability",
            a.bias_instability,
        ),
        (Term::AngleRandomWalk, "--arw", a.arw),
        (Term::Quantization, "--quantization", a.quantization),
        (Term::RateRandomWalk, "--rrw", a.rrw),
        (Term::RateRamp, "--rate-ramp", a.rate_ramp),
    ];
    if given.iter().all(|(_, _, v)| v.is_none()) {
        return Ok(None);
    }
    let mut ieee = [0.0; 5];
    for (t, flag, v) in given {
        if let Some(v) = v {
            if !(v.is_finite() && v >= 0.0) {
                return Err(bad(
                    flag,
                    v,
                    &format!("the term must be finite and >= 0, in {}", t.ieee_unit()),
                ));
            }
            ieee[t.index()] = v;
        }
    }
    if ieee.iter().all(|v| *v == 0.0) {
        return Err(bad(
            "--arw",
            "0",
            "every datasheet term is zero: give at least one positive term",
        ));
    }
    Ok(Some(NoiseModel::from_ieee(ieee)))
}

/// Checks the flags, finds the model, plans.
pub fn run(a: &PlanArgs) -> Result<()> {
    if !(a.rel_error.is_finite() && a.rel_error > 0.0 && a.rel_error < 1.0) {
        return Err(bad(
            "--rel-error",
            a.rel_error,
            "the relative error must be between 0 and 1 (0.1 for 10 %)",
        ));
    }
    if !(a.confidence.is_finite() && a.confidence > 0.0 && a.confidence < 1.0) {
        return Err(bad(
            "--confidence",
            a.confidence,
            "the confidence must be between 0 and 1 (0.95 for 95 %)",
        ));
    }
    let target = a.fig.target()?;
    let inputs: Vec<&Path> = [a.file.as_deref(), a.fit.as_deref()]
        .into_iter()
        .flatten()
        .collect();
    crate::output::check_outputs(&a.out, target.as_ref(), &inputs)?;
    let datasheet = model_from_datasheet(a)?;
    let (request, p, source) = match (&a.file, &a.fit, datasheet) {
        (Some(file), _, _) => {
            let read = a.read.read_args(file);
            crate::axes_cmd::warn_assumed_tau0(&read);
            let opts = read.options(false)?;
            let series = gyronoise::read::read_series(file, &opts)?;
            // The library's plan of a record: analysed as `fit` analyses it, then planned.
            let (an, request, p) =
                gyronoise::analysis::plan_record(series, opts.input, a.rel_error, a.confidence)?;
            crate::say_warnings(&an.warnings, &an.outliers, true, None);
            (request, p, Source::File(file.clone()))
        }
        (None, Some(path), _) => {
            let (model, tau0) = model_from_fit_json(path)?;
            let tau0 = match flag_tau0(&a.read)? {
                Some(t) => t,
                None => check_tau0("--fit", tau0)?,
            };
            let (r, p) = plan_model(model, tau0, a)?;
            (r, p, Source::Fit(path.clone()))
        }
        (None, None, Some(model)) => {
            let tau0 = flag_tau0(&a.read)?.ok_or_else(|| {
                bad(
                    "--tau0",
                    "(missing)",
                    "a datasheet plan needs the sample interval: give --tau0 S or --rate-hz F",
                )
            })?;
            let (r, p) = plan_model(model, tau0, a)?;
            (r, p, Source::Datasheet)
        }
        (None, None, None) => {
            return Err(bad(
                "FILE",
                "(none)",
                "give a record (FILE), a fit (--fit FIT.json) or datasheet values (--arw, \
                 --bias-instability, --rrw, --quantization, --rate-ramp with --tau0)",
            ))
        }
    };
    crate::output::results_then_figure(emit(&a.out, &render(&p, &source, style(&a.out))), || {
        match &target {
            // The figure of relative error against record length (the library's curve).
            Some(t) => {
                let curve = gyronoise::plan::figure_curve(&request, &p)?;
                let fig = gyronoise_report::figures::plan_figure(&p, &curve, a.title.clone());
                crate::plot_cmd::write_figure(
                    t,
                    gyronoise_plot::render_plan(&fig, t.format, t.size),
                )
            }
            None => Ok(()),
        }
    })
}

/// The plan of a model from a fit JSON or the datasheet flags, with its request.
fn plan_model(model: NoiseModel, tau0_s: f64, a: &PlanArgs) -> Result<(PlanRequest, Plan)> {
    if model.coefficients.iter().all(|c| *c == 0.0) {
        return Err(bad(
            "--fit",
            "all terms zero",
            "the model has no term to plan for",
        ));
    }
    let r = PlanRequest {
        model,
        tau0_s,
        rel_error: a.rel_error,
        confidence: a.confidence,
    };
    let p = plan(&r)?;
    Ok((r, p))
}

fn source_json(s: &Source) -> Value {
    match s {
        Source::File(p) => json!({"kind": "record", "path": p.display().to_string()}),
        Source::Fit(p) => json!({"kind": "fit_json", "path": p.display().to_string()}),
        Source::Datasheet => json!({"kind": "datasheet"}),
    }
}

fn hours(s: f64) -> String {
    format!("{:.3}", s / 3600.0)
}

fn render(p: &Plan, source: &Source, style: Style) -> String {
    match style {
        Style::Json => {
            let mut v = gyronoise::json::plan(p);
            v["source"] = source_json(source);
            json_string(&v)
        }
        Style::Csv => {
            let f = |v: Option<f64>| v.map_or(String::new(), |x| format!("{x:.6e}"));
            let rows: Vec<Vec<String>> = p
                .terms
                .iter()
                .map(|t| {
                    vec![
                        t.term.ieee_key().to_string(),
                        format!("{:.6e}", t.value),
                        t.term.ieee_unit().to_string(),
                        f(t.record_length_s),
                        t.n_samples.map_or(String::new(), |n| n.to_string()),
                        f(t.tau_range_s.map(|r| r.0)),
                        f(t.tau_range_s.map(|r| r.1)),
                    ]
                })
                .collect();
            csv(
                &[
                    "term",
                    "value",
                    "unit",
                    "record_length_s",
                    "n_samples",
                    "tau_low_s",
                    "tau_high_s",
                ],
                &rows,
            )
        }
        Style::Table => {
            let mut s = format!(
                "# record length to resolve each term to {} % at {} % confidence (z = {:.3}); tau0 = {} s\n",
                p.rel_error * 100.0,
                p.confidence * 100.0,
                p.z,
                p.tau0_s
            );
            let rows: Vec<Vec<String>> = p
                .terms
                .iter()
                .map(|t| {
                    vec![
                        format!("{} ({})", t.term.symbol(), t.term.name()),
                        format!("{:.4e}", t.value),
                        t.term.ieee_unit().to_string(),
                        t.record_length_s
                            .map_or("not reachable".into(), |l| format!("{l:.4e}")),
                        t.record_length_s.map_or("-".into(), hours),
                        t.n_samples.map_or("-".into(), |n| n.to_string()),
                        t.tau_range_s
                            .map_or("-".into(), |(a, b)| format!("{a:.3e} .. {b:.3e}")),
                    ]
                })
                .collect();
            s.push_str(&table(
                &[
                    "term",
                    "value",
                    "unit",
                    "record (s)",
                    "record (h)",
                    "samples",
                    "tau range (s)",
                ],
                &rows,
            ));
            match p.record_length_s {
                Some(l) => s.push_str(&format!(
                    "\nrecord resolving every term: {l:.4e} s ({} h)\n",
                    hours(l)
                )),
                None => s.push_str(
                    "\nsome term is not reachable within the longest record looked for\n",
                ),
            }
            s
        }
    }
}
