//! The Allan-deviation figure: curves with confidence bars, model, asymptotes, fit range.

use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::chart;
use crate::font::FAMILY;
use crate::geom::{clip_polyline, log_range, Rect};
use crate::legend::{self, Entry, Swatch};
use crate::style::{compact, draw_marker, series_color, series_marker, Scale};
use crate::{Figure, OrPlot, PlotError};

/// One point of an Allan-deviation curve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlotPoint {
    /// Averaging time tau, in seconds; must be finite and > 0.
    pub tau_s: f64,
    /// Allan deviation (or another deviation of the rate) at `tau_s`, in the figure's
    /// `rate_unit`; must be finite and > 0.
    pub deviation: f64,
    /// Lower end of the confidence interval of `deviation`, same unit: finite and
    /// 0 <= ci_low <= deviation. A zero lower end draws the bar down to the axis.
    pub ci_low: Option<f64>,
    /// Upper end of the confidence interval, same unit: finite and >= deviation.
    pub ci_high: Option<f64>,
}

impl PlotPoint {
    /// Can this point be drawn on log-log axes (tau and deviation finite and > 0)?
    pub fn is_plottable(&self) -> bool {
        positive(self.tau_s) && positive(self.deviation)
    }
}

fn positive(v: f64) -> bool {
    v.is_finite() && v > 0.0
}

/// One curve: a run, drawn with its own colour and marker and named in the legend.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct CurveData {
    /// Legend label, e.g. "run 3, I = 0.6 mA".
    pub label: String,
    /// The points, in any order (they are joined in order of tau).
    pub points: Vec<PlotPoint>,
}

impl CurveData {
    /// Drop the points a log axis cannot show (see [`PlotPoint::is_plottable`]) and
    /// clear confidence bounds that are unusable (non-finite, negative, or on the wrong
    /// side of the deviation). Returns how many points were dropped, so the caller can
    /// say so. Without this, [`crate::render_allan`] refuses such points.
    pub fn retain_plottable(&mut self) -> usize {
        let before = self.points.len();
        self.points.retain(PlotPoint::is_plottable);
        for p in &mut self.points {
            if p.ci_low
                .is_some_and(|l| !(l.is_finite() && l >= 0.0 && l <= p.deviation))
            {
                p.ci_low = None;
            }
            if p.ci_high
                .is_some_and(|h| !(h.is_finite() && h >= p.deviation))
            {
                p.ci_high = None;
            }
        }
        before - self.points.len()
    }
}

/// The fitted noise model of eq. (1) (docs/conventions.md §5), to overlay on the curves.
///
/// sigma^2(tau) = a0 + a1/tau + a2/tau^2 + a3*tau + a4*tau^2 with **tau in hours and the
/// rate in deg/h** (docs/conventions.md §5): a0 in (deg/h)^2, a1 in deg^2/h, a2 in deg^2, a3 in
/// (deg/h)^2/h, a4 in (deg/h)^2/h^2.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ModelOverlay {
    /// The fit's exponentially correlated (Gauss–Markov) term, if any, and whether it
    /// is resolved (IEEE Std 952-1997 Annex C.6): in the model curve, and drawn on its
    /// own (dashed) when resolved.
    pub markov: Option<(gyronoise::model::Markov, bool)>,
    /// The fit's sinusoidal term, if any, and whether it is resolved (Annex C.7).
    pub sinusoid: Option<(gyronoise::model::Sinusoid, bool)>,
    /// a0..a4; `None` for a term the fit did not include. Each must be finite; a
    /// negative or zero coefficient (an unconstrained fit) is kept in the model curve but
    /// gets no asymptote, and the legend says so.
    pub a: [Option<f64>; 5],
    /// The tau range used by the fit, in seconds (start, end), 0 < start <= end; shaded.
    pub fit_range_s: (f64, f64),
    /// Terms the fit did not resolve (its 95 % interval reaches zero, or it sits on the
    /// bound): kept in the model curve, but drawn without an asymptote, and the legend
    /// says so, so that no line suggests a noise level the data do not support.
    pub unresolved: [bool; 5],
    /// The fit's model adequacy test, when it was run: the legend gives the verdict (a
    /// rejected model resolves nothing, so no asymptote is drawn).
    pub adequacy: Option<gyronoise::model::Adequacy>,
}

/// The Allan-deviation figure: one or more curves, optionally a model.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct AllanFigure {
    /// Title above the chart, if any.
    pub title: Option<String>,
    /// Unit of the deviations, for the axis label, e.g. "deg/h". Must be deg/h when a
    /// model is given.
    pub rate_unit: String,
    /// The curves (at least one).
    pub curves: Vec<CurveData>,
    /// The fitted model with its fit range, if any.
    pub model: Option<ModelOverlay>,
}

/// The IEEE terms of eq. (1) as drawn: coefficient index, letter, name, slope of the
/// deviation on log-log axes (the power of tau and the IEEE value come from
/// [`gyronoise::model::Term`]).
struct Term {
    index: usize,
    letter: &'static str,
    name: &'static str,
    slope: &'static str,
}

/// In order of the tau where each dominates: short to long.
const TERMS: [Term; 5] = [
    Term {
        index: 2,
        letter: "Q",
        name: "Q (quantization)",
        slope: "slope −1",
    },
    Term {
        index: 1,
        letter: "N",
        name: "N (ARW)",
        slope: "slope −1/2",
    },
    Term {
        index: 0,
        letter: "B",
        name: "B (bias instability)",
        slope: "flat",
    },
    Term {
        index: 3,
        letter: "K",
        name: "K (RRW)",
        slope: "slope +1/2",
    },
    Term {
        index: 4,
        letter: "R",
        name: "R (rate ramp)",
        slope: "slope +1",
    },
];

/// The IEEE coefficient of a term from its eq. (1) coefficient (IEEE Std 952-1997
/// Table C.1, through [`gyronoise::model::Term`]), as text.
fn term_value(index: usize, a: f64) -> String {
    let term = gyronoise::model::Term::from_index(index);
    let v = term.ieee_from_coefficient(a);
    match index {
        0 => format!("B = {} deg/h", compact(v, 3)),
        1 => format!("N = {} deg/√h", compact(v, 3)),
        2 => format!("Q = {} deg = {}″", compact(v, 3), compact(v * 3600.0, 3)),
        3 => format!("K = {} deg/h/√h", compact(v, 3)),
        _ => format!("R = {} deg/h²", compact(v, 3)),
    }
}

/// A point in plotted (or pixel, as f64) coordinates.
type XY = (f64, f64);

const SECONDS_PER_HOUR: f64 = 3600.0;

/// With a model, the y axis reaches this many decades below the lowest data point (or
/// the B line), so the asymptotes leaving the data can be seen and labelled.
const MODEL_FLOOR_DECADES: f64 = 0.4;

/// sigma^2 of the model at `tau_s`, rate in deg/h, with its Markov and sinusoidal terms.
fn model_var(m: &ModelOverlay, tau_s: f64) -> f64 {
    let mut model = gyronoise::model::NoiseModel::from_coefficients(m.a.map(|c| c.unwrap_or(0.0)));
    model.markov.extend(m.markov.map(|k| k.0));
    model.sinusoids.extend(m.sinusoid.map(|s| s.0));
    model.avar(tau_s)
}

/// The legend text of the extra terms: (label, detail, drawn).
fn extra_entries(m: &ModelOverlay) -> Vec<(String, String, bool)> {
    let mut v = Vec::new();
    if let Some((k, resolved)) = m.markov {
        let what = format!(
            "T_c = {} s, q_c = {} deg/h/√h",
            compact(k.t_c_s, 3),
            compact(k.q_c_deg_per_h_per_sqrt_h, 3)
        );
        v.push(if resolved {
            ("Gauss–Markov term".to_string(), what, true)
        } else {
            (
                "Gauss–Markov, not resolved".into(),
                format!("{what}, not drawn"),
                false,
            )
        });
    }
    if let Some((s, resolved)) = m.sinusoid {
        let what = format!(
            "f₀ = {} Hz, amplitude {} deg/h",
            compact(s.f_hz, 3),
            compact(s.amplitude_deg_per_h, 3)
        );
        v.push(if resolved {
            ("sinusoidal term".to_string(), what, true)
        } else {
            (
                "sinusoid, not resolved".into(),
                format!("{what}, not drawn"),
                false,
            )
        });
    }
    v
}

fn is_deg_per_hour(unit: &str) -> bool {
    let u: String = unit
        .chars()
        .filter(|c| !c.is_whitespace())
        .collect::<String>()
        .to_lowercase();
    matches!(u.as_str(), "deg/h" | "°/h" | "deg/hr" | "deg/hour" | "º/h")
}

fn invalid(
    series: &str,
    index: usize,
    field: &'static str,
    value: f64,
    problem: &'static str,
) -> PlotError {
    PlotError::InvalidValue {
        figure: "curve",
        series: series.to_string(),
        index,
        field,
        value,
        problem,
    }
}

/// A validated figure with its axis ranges (log10 of tau in s and of the deviation).
pub(crate) struct Prepared<'a> {
    fig: &'a AllanFigure,
    frame: Rect,
}

impl<'a> Prepared<'a> {
    pub(crate) fn new(fig: &'a AllanFigure) -> Result<Self, PlotError> {
        if fig.curves.is_empty() {
            return Err(PlotError::NoData {
                what: "the Allan figure has no curves".into(),
            });
        }
        let (mut tlo, mut thi) = (f64::INFINITY, f64::NEG_INFINITY);
        let (mut dlo, mut dhi) = (f64::INFINITY, f64::NEG_INFINITY);
        for c in &fig.curves {
            if c.points.is_empty() {
                return Err(PlotError::NoData {
                    what: format!("curve {:?} has no points", c.label),
                });
            }
            for (i, p) in c.points.iter().enumerate() {
                const LOG: &str = "cannot be drawn on a log axis (must be finite and > 0)";
                if !positive(p.tau_s) {
                    return Err(invalid(&c.label, i, "tau_s", p.tau_s, LOG));
                }
                if !positive(p.deviation) {
                    return Err(invalid(&c.label, i, "deviation", p.deviation, LOG));
                }
                if let Some(l) = p.ci_low {
                    if !(l.is_finite() && l >= 0.0 && l <= p.deviation) {
                        return Err(invalid(
                            &c.label,
                            i,
                            "ci_low",
                            l,
                            "must be finite and between 0 and the deviation",
                        ));
                    }
                    if l > 0.0 {
                        dlo = dlo.min(l);
                    }
                }
                if let Some(h) = p.ci_high {
                    if !(h.is_finite() && h >= p.deviation) {
                        return Err(invalid(
                            &c.label,
                            i,
                            "ci_high",
                            h,
                            "must be finite and not below the deviation",
                        ));
                    }
                    dhi = dhi.max(h);
                }
                tlo = tlo.min(p.tau_s);
                thi = thi.max(p.tau_s);
                dlo = dlo.min(p.deviation);
                dhi = dhi.max(p.deviation);
            }
        }
        if let Some(m) = &fig.model {
            if !is_deg_per_hour(&fig.rate_unit) {
                return Err(PlotError::UnitMismatch {
                    rate_unit: fig.rate_unit.clone(),
                });
            }
            if m.a.iter().all(Option::is_none) {
                return Err(PlotError::NoData {
                    what: "the model overlay has no coefficient".into(),
                });
            }
            for (i, c) in m.a.iter().enumerate() {
                if let Some(c) = c {
                    if !c.is_finite() {
                        return Err(PlotError::InvalidParameter {
                            what: format!("model coefficient a{i}"),
                            value: *c,
                            problem: "is not finite",
                        });
                    }
                }
            }
            let (lo, hi) = m.fit_range_s;
            if !positive(lo) {
                return Err(PlotError::InvalidParameter {
                    what: "fit range start (s)".into(),
                    value: lo,
                    problem: "must be finite and > 0",
                });
            }
            if !(hi.is_finite() && hi >= lo) {
                return Err(PlotError::InvalidParameter {
                    what: "fit range end (s)".into(),
                    value: hi,
                    problem: "must be finite and not below the start",
                });
            }
        }
        let (x0, x1) = log_range(tlo, thi);
        let (mut y0, y1) = log_range(dlo, dhi);
        if let Some(m) = &fig.model {
            // Room below the data and the flat B line for the asymptotes and their tags.
            let floor = match m.a[0] {
                Some(a0) if a0 > 0.0 => dlo.min(a0.sqrt()),
                _ => dlo,
            };
            y0 = y0.min(floor.log10() - MODEL_FLOOR_DECADES);
        }
        Ok(Prepared {
            fig,
            frame: Rect { x0, x1, y0, y1 },
        })
    }

    fn legend_entries(&self, scale: Scale) -> Vec<Entry> {
        let mut v: Vec<Entry> = self
            .fig
            .curves
            .iter()
            .enumerate()
            .map(|(i, c)| Entry {
                swatch: Swatch::Series {
                    color: series_color(i),
                    marker: series_marker(i),
                    joined: self.fig.model.is_none(),
                },
                label: c.label.clone(),
                detail: None,
            })
            .collect();
        if let Some(m) = &self.fig.model {
            v.push(Entry {
                swatch: Swatch::Line {
                    color: BLACK,
                    width: scale.stroke(3.0),
                    dashed: false,
                },
                label: match (m.markov.is_some(), m.sinusoid.is_some()) {
                    (false, false) => "model fit, eq. (1)".into(),
                    (true, false) => "model fit, eq. (1) + Gauss–Markov".into(),
                    (false, true) => "model fit, eq. (1) + sinusoid".into(),
                    (true, true) => "model fit, eq. (1) + Gauss–Markov + sinusoid".into(),
                },
                detail: Some("dashed where extrapolated".into()),
            });
            for (label, detail, drawn) in extra_entries(m) {
                v.push(Entry {
                    swatch: if drawn {
                        Swatch::Line {
                            color: EXTRA_TERM,
                            width: scale.stroke(2.0),
                            dashed: true,
                        }
                    } else {
                        Swatch::Blank
                    },
                    label,
                    detail: Some(detail),
                });
            }
            if let Some(a) = m.adequacy {
                let rejected = a.verdict == gyronoise::model::Verdict::Rejected;
                v.push(Entry {
                    swatch: Swatch::Blank,
                    label: format!("model {}", if rejected { "REJECTED" } else { "adequate" }),
                    detail: Some(format!(
                        "p = {}{}",
                        compact(a.p_value, 2),
                        if rejected { ": nothing resolved" } else { "" }
                    )),
                });
            }
            v.push(Entry {
                swatch: Swatch::Fill { color: FIT_SHADE },
                label: "τ range of the fit".into(),
                detail: Some(format!(
                    "{} s to {} s",
                    compact(m.fit_range_s.0, 4),
                    compact(m.fit_range_s.1, 4)
                )),
            });
            let visible: Vec<usize> = self
                .asymptote_runs(m)
                .iter()
                .map(|(t, _)| t.index)
                .collect();
            for t in &TERMS {
                let Some(a) = m.a[t.index] else { continue };
                if a > 0.0 && m.unresolved[t.index] {
                    v.push(Entry {
                        swatch: Swatch::Blank,
                        label: format!("{}, not resolved", t.name),
                        detail: Some(format!("{}, no asymptote", term_value(t.index, a))),
                    });
                } else if a > 0.0 && !visible.contains(&t.index) {
                    v.push(Entry {
                        swatch: Swatch::Blank,
                        label: format!("{}, {}", t.name, t.slope),
                        detail: Some(format!(
                            "{}, below the plotted range",
                            term_value(t.index, a)
                        )),
                    });
                } else if a > 0.0 {
                    v.push(Entry {
                        swatch: Swatch::Line {
                            color: ASYMPTOTE,
                            width: scale.stroke(2.0),
                            dashed: true,
                        },
                        label: format!("{}, {}", t.name, t.slope),
                        detail: Some(term_value(t.index, a)),
                    });
                } else {
                    v.push(Entry {
                        swatch: Swatch::Blank,
                        label: t.name.into(),
                        detail: Some(format!(
                            "a{} = {} ≤ 0: no asymptote",
                            t.index,
                            compact(a, 3)
                        )),
                    });
                }
            }
        }
        v
    }
}

const FIT_SHADE: RGBAColor = RGBAColor(0xE6, 0x9F, 0x00, 0.16);
const ASYMPTOTE: RGBColor = RGBColor(95, 95, 95);
/// The curves of the resolved Markov and sinusoidal terms (Okabe–Ito blue).
const EXTRA_TERM: RGBColor = RGBColor(0x00, 0x72, 0xB2);

impl Figure for Prepared<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), PlotError> {
        let scale = Scale::new(root.dim_in_pixel());
        let entries = self.legend_entries(scale);
        let (plot_area, legend_area) =
            chart::title_and_legend(root, self.fig.title.as_deref(), &entries, scale)?;
        let r = self.frame;
        let y_desc = format!("Allan deviation ({})", self.fig.rate_unit);
        let chart = chart::log_log(&plot_area, r, "τ (s)", &y_desc, scale)?;
        let pa = chart.plotting_area();

        if let Some(m) = &self.fig.model {
            // The fit range, shaded over the full height.
            let (f0, f1) = (
                m.fit_range_s.0.log10().max(r.x0),
                m.fit_range_s.1.log10().min(r.x1),
            );
            if f0 < f1 {
                pa.draw(&Rectangle::new(
                    [(f0, r.y0), (f1, r.y1)],
                    FIT_SHADE.filled(),
                ))
                .plot()?;
            } else if f0 == f1 {
                pa.draw(&PathElement::new(
                    vec![(f0, r.y0), (f0, r.y1)],
                    FIT_SHADE.stroke_width(scale.stroke(4.0)),
                ))
                .plot()?;
            }
            self.draw_asymptotes(pa, m, scale)?;
            self.draw_extra_terms(pa, m, scale)?;
            self.draw_model(pa, m, scale)?;
        }

        for (i, c) in self.fig.curves.iter().enumerate() {
            // With a model, the points are not joined, so the model curve stays visible.
            let joined = self.fig.model.is_none();
            draw_curve(pa, c, (series_color(i), series_marker(i), joined), r, scale)?;
        }
        chart::frame(pa, r, scale)?;
        legend::draw(&legend_area, &entries, scale, chart::margin(scale))?;
        Ok(())
    }
}

impl Term {
    /// The power of tau (in hours) of its coefficient in sigma^2.
    fn power(&self) -> i32 {
        gyronoise::model::Term::from_index(self.index).power()
    }
}

impl Prepared<'_> {
    /// The visible part of each present, positive asymptote, in plotted coordinates.
    fn asymptote_runs(&self, m: &ModelOverlay) -> Vec<(&'static Term, Vec<(f64, f64)>)> {
        let r = self.frame;
        let hour = SECONDS_PER_HOUR.log10();
        let mut out = Vec::new();
        for t in &TERMS {
            let Some(a) = m.a[t.index] else { continue };
            if a <= 0.0 || m.unresolved[t.index] {
                continue;
            }
            // log10 dev = (log10 a + p (log10 tau_s - log10 3600)) / 2: a straight line.
            let y = |x: f64| 0.5 * (a.log10() + f64::from(t.power()) * (x - hour));
            let line = [(r.x0, y(r.x0)), (r.x1, y(r.x1))];
            if let Some(run) = clip_polyline(&line, &r).into_iter().next() {
                out.push((t, run));
            }
        }
        out
    }

    fn draw_asymptotes<DB: DrawingBackend, CT>(
        &self,
        pa: &DrawingArea<DB, CT>,
        m: &ModelOverlay,
        scale: Scale,
    ) -> Result<(), PlotError>
    where
        CT: plotters::coord::CoordTranslate<From = (f64, f64)>,
    {
        let r = self.frame;
        let style = ASYMPTOTE.stroke_width(scale.stroke(2.0));
        let runs = self.asymptote_runs(m);
        for (_, run) in &runs {
            pa.draw(&DashedPathElement::new(
                run.clone(),
                scale.px(10.0),
                scale.px(7.0),
                style,
            ))
            .plot()?;
        }
        // Each line gets its letter on a white tag, on the line itself, where the line is
        // farthest below the model curve (the data follow the model, so that is where
        // the tag hides nothing), away from the frame and from the other tags.
        let font = scale.font(22.0);
        let label_style = TextStyle::from((FAMILY, font))
            .color(&ASYMPTOTE)
            .pos(Pos::new(HPos::Center, VPos::Center));
        let (hw, hh) = ((0.5 * font).round() as i32, (0.55 * font).round() as i32);
        // plotters centres text on a box lower than the capitals: nudge them down so the
        // letter sits in the middle of its tag (in PNG, and near enough in SVG viewers).
        let text_dy = (0.2 * font).round() as i32;
        let corner0 = pa.map_coordinate(&(r.x0, r.y1));
        let corner1 = pa.map_coordinate(&(r.x1, r.y0));
        let edge = scale.px(6.0);
        let mut placed: Vec<(i32, i32)> = Vec::new();
        // The asymptotes in pixels, to keep each tag off the other lines.
        let segments: Vec<(usize, XY, XY)> = runs
            .iter()
            .filter_map(|(t, run)| {
                let (p, q) = (run.first()?, run.last()?);
                let (a, b) = (pa.map_coordinate(p), pa.map_coordinate(q));
                Some((
                    t.index,
                    (f64::from(a.0), f64::from(a.1)),
                    (f64::from(b.0), f64::from(b.1)),
                ))
            })
            .collect();
        let min_line_gap = 1.6 * f64::from(hh.max(hw));
        for (t, run) in &runs {
            let (Some(&p), Some(&q)) = (run.first(), run.last()) else {
                continue;
            };
            let mut best: Option<(f64, XY, (i32, i32))> = None;
            for k in 1..20 {
                let f = f64::from(k) / 20.0;
                let at = (p.0 + f * (q.0 - p.0), p.1 + f * (q.1 - p.1));
                let px = pa.map_coordinate(&at);
                let inside = px.0 - hw >= corner0.0 + edge
                    && px.0 + hw <= corner1.0 - edge
                    && px.1 - hh >= corner0.1 + edge
                    && px.1 + hh <= corner1.1 - edge;
                let clear = placed
                    .iter()
                    .all(|o| (o.0 - px.0).abs() > 3 * hw || (o.1 - px.1).abs() > 3 * hh);
                let off_others = segments.iter().all(|&(i, a, b)| {
                    i == t.index
                        || point_segment_distance((f64::from(px.0), f64::from(px.1)), a, b)
                            > min_line_gap
                });
                if !(inside && clear && off_others) {
                    continue;
                }
                let v = model_var(m, 10f64.powf(at.0));
                let gap = if v > 0.0 { 0.5 * v.log10() - at.1 } else { 0.0 };
                if best.is_none_or(|b| gap > b.0 + 1e-9) {
                    best = Some((gap, at, px));
                }
            }
            if let Some((_, at, px)) = best {
                placed.push(px);
                pa.draw(
                    &(EmptyElement::at(at)
                        + Rectangle::new([(-hw, -hh), (hw, hh)], WHITE.filled())
                        + Text::new(t.letter, (0, text_dy), label_style.clone())),
                )
                .plot()?;
            }
        }
        Ok(())
    }

    /// Each resolved Markov or sinusoidal term's own Allan deviation, dashed.
    fn draw_extra_terms<DB: DrawingBackend, CT>(
        &self,
        pa: &DrawingArea<DB, CT>,
        m: &ModelOverlay,
        scale: Scale,
    ) -> Result<(), PlotError>
    where
        CT: plotters::coord::CoordTranslate<From = (f64, f64)>,
    {
        let r = self.frame;
        const SAMPLES: usize = 600;
        let mut curves: Vec<Box<dyn Fn(f64) -> f64>> = Vec::new();
        if let Some((k, true)) = m.markov {
            curves.push(Box::new(move |t| k.avar(t)));
        }
        if let Some((s, true)) = m.sinusoid {
            curves.push(Box::new(move |t| s.avar(t)));
        }
        let style = EXTRA_TERM.stroke_width(scale.stroke(2.0));
        for avar in curves {
            let pts: Vec<(f64, f64)> = (0..=SAMPLES)
                .map(|k| {
                    let x = r.x0 + (r.x1 - r.x0) * k as f64 / SAMPLES as f64;
                    let v = avar(10f64.powf(x));
                    (x, if v > 0.0 { 0.5 * v.log10() } else { f64::NAN })
                })
                .collect();
            for run in clip_polyline(&pts, &r) {
                pa.draw(&DashedPathElement::new(
                    run,
                    scale.px(6.0),
                    scale.px(5.0),
                    style,
                ))
                .plot()?;
            }
        }
        Ok(())
    }

    fn draw_model<DB: DrawingBackend, CT>(
        &self,
        pa: &DrawingArea<DB, CT>,
        m: &ModelOverlay,
        scale: Scale,
    ) -> Result<(), PlotError>
    where
        CT: plotters::coord::CoordTranslate<From = (f64, f64)>,
    {
        let r = self.frame;
        const SAMPLES: usize = 400;
        let (f0, f1) = (m.fit_range_s.0.log10(), m.fit_range_s.1.log10());
        let mut xs: Vec<f64> = (0..=SAMPLES)
            .map(|k| r.x0 + (r.x1 - r.x0) * k as f64 / SAMPLES as f64)
            .collect();
        xs.extend([f0, f1].into_iter().filter(|x| *x > r.x0 && *x < r.x1));
        xs.sort_by(f64::total_cmp);
        let point = |x: f64| {
            let v = model_var(m, 10f64.powf(x));
            (x, if v > 0.0 { 0.5 * v.log10() } else { f64::NAN })
        };
        // Split into the fitted part (solid) and the extrapolated parts (dashed).
        let mut parts: Vec<(bool, Vec<(f64, f64)>)> = Vec::new();
        for x in xs {
            let inside = x >= f0 && x <= f1;
            let p = point(x);
            match parts.last_mut() {
                Some((ins, pts)) if *ins == inside => pts.push(p),
                Some((_, pts)) => {
                    // Share the boundary point so the parts join.
                    let last = pts.last().copied();
                    let mut v = Vec::new();
                    if let Some(l) = last {
                        v.push(l);
                    }
                    v.push(p);
                    parts.push((inside, v));
                }
                None => parts.push((inside, vec![p])),
            }
        }
        let solid = BLACK.stroke_width(scale.stroke(3.0));
        let dashed = BLACK.stroke_width(scale.stroke(2.0));
        for (inside, pts) in parts {
            for run in clip_polyline(&pts, &r) {
                if inside {
                    pa.draw(&PathElement::new(run, solid)).plot()?;
                } else {
                    pa.draw(&DashedPathElement::new(
                        run,
                        scale.px(12.0),
                        scale.px(8.0),
                        dashed,
                    ))
                    .plot()?;
                }
            }
        }
        Ok(())
    }
}

/// Distance in pixels from `p` to the segment a-b.
fn point_segment_distance(p: (f64, f64), a: (f64, f64), b: (f64, f64)) -> f64 {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let len2 = dx * dx + dy * dy;
    let t = if len2 > 0.0 {
        (((p.0 - a.0) * dx + (p.1 - a.1) * dy) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let (cx, cy) = (a.0 + t * dx, a.1 + t * dy);
    ((p.0 - cx).powi(2) + (p.1 - cy).powi(2)).sqrt()
}

fn draw_curve<DB: DrawingBackend, CT>(
    pa: &DrawingArea<DB, CT>,
    c: &CurveData,
    (color, marker, joined): (RGBColor, crate::style::Marker, bool),
    r: Rect,
    scale: Scale,
) -> Result<(), PlotError>
where
    CT: plotters::coord::CoordTranslate<From = (f64, f64)>,
{
    let mut pts: Vec<&PlotPoint> = c.points.iter().collect();
    pts.sort_by(|a, b| a.tau_s.total_cmp(&b.tau_s));
    let bar = color.stroke_width(scale.stroke(1.5));
    let cap = scale.px(7.0);
    for p in &pts {
        let x = p.tau_s.log10();
        let y = p.deviation.log10();
        let lo = match p.ci_low {
            Some(l) if l > 0.0 => Some(l.log10().max(r.y0)),
            Some(_) => Some(r.y0),
            None => None,
        };
        let hi = p.ci_high.map(|h| h.log10().min(r.y1));
        if lo.is_none() && hi.is_none() {
            continue;
        }
        let (l, h) = (lo.unwrap_or(y), hi.unwrap_or(y));
        pa.draw(&PathElement::new(vec![(x, l), (x, h)], bar))
            .plot()?;
        for (end, real) in [(l, lo.is_some()), (h, hi.is_some())] {
            if real {
                pa.draw(
                    &(EmptyElement::at((x, end))
                        + PathElement::new(vec![(-cap, 0), (cap, 0)], bar)),
                )
                .plot()?;
            }
        }
    }
    let line: Vec<(f64, f64)> = pts
        .iter()
        .map(|p| (p.tau_s.log10(), p.deviation.log10()))
        .collect();
    let width = scale.stroke(2.0);
    if joined {
        for run in clip_polyline(&line, &r) {
            pa.draw(&PathElement::new(run, color.stroke_width(width)))
                .plot()?;
        }
    }
    for &(x, y) in &line {
        draw_marker(pa, (x, y), marker, scale.px(6.0), color, width)?;
    }
    Ok(())
}
