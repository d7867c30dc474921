//! Conversions from library results to the figure inputs of `gyronoise-plot`, one
//! function per figure. The CLI's `plot` command, its `--plot` flags and the report all
//! use these, so a figure looks the same wherever it is made.
//!
//! * [`allan_figure`]: one run's curve, optionally with its fitted model.
//! * [`allan_sweep_figure`]: several runs' curves overlaid (a sweep), no model.
//! * [`sweep_figure`]: a1 against 1/P per campaign with the fitted line.
//! * [`trend_figure`]: a gyro's b0 and b1 across campaigns (the results store).
//!
//! Points a log axis cannot show (a zero deviation, for example) are dropped and counted
//! in [`Prepared::notes`], never silently; confidence bounds are shown when the curve
//! carries them.

use crate::error::Error;
use gyronoise::manifest::RunAnalysis;
use gyronoise::model::ModelFit;
use gyronoise::sweep::CampaignFit;
use gyronoise::{Curve, SeriesUnit};
use gyronoise_plot::{
    AllanFigure, CampaignData, CurveData, DavarFigure, ModelOverlay, PlanFigure, PlanSeries,
    PlotPoint, SweepFigure, TrendDatum, TrendFigure,
};

/// A figure ready to render, with what the conversion had to say about it.
#[derive(Debug, Clone, PartialEq)]
pub struct Prepared<F> {
    /// The plot crate's input.
    pub figure: F,
    /// Notes for the reader (points dropped, a model that could not be drawn); empty
    /// when there is nothing to say.
    pub notes: Vec<String>,
}

/// The legend label of a manifest run: "campaign, I = 0.6 mA".
pub fn run_label(a: &RunAnalysis) -> String {
    format!(
        "{}, I = {} mA",
        a.run.campaign,
        crate::fmt::short(a.run.current_ma, 6)
    )
}

fn curve_data(label: &str, curve: &Curve, notes: &mut Vec<String>) -> CurveData {
    let mut c = CurveData {
        label: label.to_string(),
        points: curve
            .points
            .iter()
            .map(|p| PlotPoint {
                tau_s: p.tau_s,
                deviation: p.deviation,
                ci_low: p.ci_low,
                ci_high: p.ci_high,
            })
            .collect(),
    };
    let dropped = c.retain_plottable();
    if dropped > 0 {
        notes.push(format!(
            "{label}: {dropped} of {} points not drawn (a log axis cannot show a zero or non-finite deviation)",
            curve.points.len()
        ));
    }
    c
}

/// The Allan-deviation figure of one run: its curve (with confidence bars when the curve
/// has them) and, when `fit` is given, the fitted model with each term's asymptote and
/// the fit's tau range shaded.
///
/// The model is in docs/conventions.md §5 units (rate in deg/h); for a unitless curve (`--unit none`)
/// it is left out and a note says so.
///
/// # Examples
/// ```
/// use gyronoise::{compute, Estimator, Series, SeriesUnit, TauGrid};
/// use gyronoise_report::figures::allan_figure;
/// let rate: Vec<f64> = (0..64).map(|k| if k % 3 == 0 { 1.0 } else { -0.5 }).collect();
/// let s = Series::from_rate(&rate, 1.0, SeriesUnit::DegPerHour).unwrap();
/// let curve = compute(&s, Estimator::Oavar, &TauGrid::Octave).unwrap();
/// let fig = allan_figure("run 1", &curve, None, Some("Run 1".into()));
/// assert_eq!(fig.figure.curves.len(), 1);
/// assert_eq!(fig.figure.rate_unit, "deg/h");
/// ```
pub fn allan_figure(
    label: &str,
    curve: &Curve,
    fit: Option<&ModelFit>,
    title: Option<String>,
) -> Prepared<AllanFigure> {
    let mut notes = Vec::new();
    let curves = vec![curve_data(label, curve, &mut notes)];
    let model = match fit {
        Some(f) if curve.unit == SeriesUnit::DegPerHour => Some(ModelOverlay {
            a: f.coefficients.map(|c| c.value),
            fit_range_s: f.tau_range_s,
            unresolved: f.coefficients.map(|c| c.value.is_some() && !c.resolved),
            adequacy: f.adequacy,
            markov: f.markov.map(|k| (k.term(), k.resolved)),
            sinusoid: f.sinusoid.map(|s| (s.term(), s.resolved)),
        }),
        Some(_) => {
            notes.push(
                "the fitted model is not drawn: it is in deg/h and tau in hours, and this rate has no physical unit"
                    .into(),
            );
            None
        }
        None => None,
    };
    Prepared {
        figure: AllanFigure {
            title,
            rate_unit: curve.unit.rate_label().to_string(),
            curves,
            model,
        },
        notes,
    }
}

/// The Allan deviation of several runs overlaid, one colour and legend entry per run
/// (labelled by [`run_label`]), without models.
///
/// # Errors
/// [`Error::MixedUnits`] when the runs' rates are in different units.
pub fn allan_sweep_figure(
    runs: &[&RunAnalysis],
    title: Option<String>,
) -> Result<Prepared<AllanFigure>, Error> {
    let labelled: Vec<(String, &Curve)> = runs.iter().map(|a| (run_label(a), &a.curve)).collect();
    curves_figure(&labelled, title)
}

/// Several labelled Allan curves overlaid (the runs of a sweep, the axes of an IMU log),
/// one colour and legend entry each, without models.
///
/// # Errors
/// [`Error::MixedUnits`] when the curves are not all in the same unit.
pub fn curves_figure(
    curves: &[(String, &Curve)],
    title: Option<String>,
) -> Result<Prepared<AllanFigure>, Error> {
    let mut notes = Vec::new();
    let unit = curves
        .first()
        .map_or(SeriesUnit::DegPerHour, |(_, c)| c.unit);
    for (_, c) in curves {
        if c.unit != unit {
            return Err(Error::MixedUnits {
                figure: title.clone().unwrap_or_else(|| "Allan figure".into()),
                first: unit.rate_label().into(),
                other: c.unit.rate_label().into(),
            });
        }
    }
    let curves = curves
        .iter()
        .map(|(label, c)| curve_data(label, c, &mut notes))
        .collect();
    Ok(Prepared {
        figure: AllanFigure {
            title,
            rate_unit: unit.rate_label().to_string(),
            curves,
            model: None,
        },
        notes,
    })
}

/// The a1-versus-1/P figure: one panel per campaign with its runs (1/P in 1/V, a1 in
/// 1e-8 deg²/h), the fitted line a1 = b0 + b1/P and the intercept b0.
///
/// # Examples
/// ```
/// use gyronoise::sweep::{fit_sweep, SweepOptions, SweepRun};
/// use gyronoise_report::figures::sweep_figure;
/// let run = |p: f64| SweepRun { campaign: "exp1".into(), current_ma: 1.0, intensity: p,
///                              a1: 14.0 + 3.8 / p, a1_stderr: None };
/// let fits = fit_sweep(&[run(0.2), run(0.4), run(0.8)], SweepOptions::default()).unwrap();
/// let fig = sweep_figure(&fits, None);
/// assert_eq!(fig.figure.campaigns[0].points[0], (5.0, 14.0 + 3.8 / 0.2));
/// ```
pub fn sweep_figure(fits: &[CampaignFit], title: Option<String>) -> Prepared<SweepFigure> {
    let campaigns = fits
        .iter()
        .map(|c| CampaignData {
            name: c.name.clone(),
            points: c.runs.iter().map(|r| (1.0 / r.intensity, r.a1)).collect(),
            b0: c.b0,
            b1: c.b1,
        })
        .collect();
    Prepared {
        figure: SweepFigure { title, campaigns },
        notes: Vec::new(),
    }
}

/// The test plan's figure: each planned term's relative error against the record length
/// (`curve`: [`gyronoise::plan::figure_curve`]), its planned length marked.
pub fn plan_figure(
    p: &gyronoise::plan::Plan,
    curve: &[gyronoise::plan::ErrorRow],
    title: Option<String>,
) -> PlanFigure {
    let series = p
        .terms
        .iter()
        .map(|t| PlanSeries {
            label: format!("{} ({})", t.term.symbol(), t.term.name()),
            points: curve
                .iter()
                .filter_map(|(n, e)| {
                    e[t.term.index()]
                        .filter(|e| e.is_finite() && *e > 0.0)
                        .map(|e| (*n as f64 * p.tau0_s, e))
                })
                .collect(),
            planned_s: t.record_length_s,
        })
        .filter(|s| !s.points.is_empty())
        .collect();
    PlanFigure {
        title,
        series,
        rel_error: p.rel_error,
        confidence: p.confidence,
    }
}

/// The dynamic Allan deviation's heat map (`rate_unit`: the deviation's unit), with the
/// warm-up's end when the detector found one.
pub fn davar_figure(
    d: &gyronoise::davar::Davar,
    rate_unit: &str,
    title: Option<String>,
) -> DavarFigure {
    DavarFigure {
        title,
        rate_unit: rate_unit.to_string(),
        tau_s: d.tau_s.clone(),
        centre_s: d.windows.iter().map(|w| w.centre_s).collect(),
        window_s: d.window_s,
        adev: d
            .windows
            .iter()
            .map(|w| {
                w.adev
                    .iter()
                    .map(|&a| {
                        if a.is_finite() && a > 0.0 {
                            a
                        } else {
                            f64::NAN
                        }
                    })
                    .collect()
            })
            .collect(),
        warmup_end_s: d
            .stationarity
            .warmup_end_s
            .filter(|_| !d.stationarity.stationary),
    }
}

/// The date `YYYY-MM-DD` as a fractional year (the middle of its day), for the trend
/// figure's time axis; `None` for a malformed date.
pub fn fractional_year(date: &str) -> Option<f64> {
    let d: gyronoise::manifest::CalendarDate = date.parse().ok()?;
    let leap =
        (d.year.is_multiple_of(4) && !d.year.is_multiple_of(100)) || d.year.is_multiple_of(400);
    let lens = [
        31,
        if leap { 29 } else { 28 },
        31,
        30,
        31,
        30,
        31,
        31,
        30,
        31,
        30,
        31,
    ];
    let before: u32 = lens[..usize::from(d.month - 1)].iter().sum();
    let days = if leap { 366.0 } else { 365.0 };
    Some(f64::from(d.year) + (f64::from(before + u32::from(d.day)) - 0.5) / days)
}

/// A gyro's trend from the results store: b0 and b1 with their standard errors against
/// the campaign date.
///
/// # Examples
/// ```
/// assert_eq!(gyronoise_report::figures::fractional_year("2010-01-01"), Some(2010.0 + 0.5 / 365.0));
/// ```
pub fn trend_figure(trend: &gyronoise_store::Trend, title: Option<String>) -> TrendFigure {
    let campaigns = trend
        .campaigns
        .iter()
        .map(|c| TrendDatum {
            campaign: c.campaign.clone(),
            year: fractional_year(&c.date).unwrap_or(f64::NAN),
            b0: c.b0.map(|v| (v, c.b0_stderr)),
            b1: c.b1.map(|v| (v, c.b1_stderr)),
        })
        .collect();
    TrendFigure { title, campaigns }
}
