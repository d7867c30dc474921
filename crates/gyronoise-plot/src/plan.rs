//! The test plan's figure: each term's relative error (`z se / term` at the plan's
//! confidence) against the record length, on log-log axes, with the requested error as
//! a dashed line and each term's planned length marked where its curve crosses it.

use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;

use crate::chart;
use crate::geom::{log_range, Rect};
use crate::legend::{self, Entry, Swatch};
use crate::style::{compact, draw_marker, series_color, series_marker, Scale};
use crate::{Figure, OrPlot, PlotError};

/// One term's relative error against the record length.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PlanSeries {
    /// The term's label ("B (bias instability)").
    pub label: String,
    /// `(record length s, relative error)`, by increasing length; both finite and > 0.
    pub points: Vec<(f64, f64)>,
    /// The planned record length, s (where the error meets the request), if reached.
    pub planned_s: Option<f64>,
}

/// The plan figure.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PlanFigure {
    /// Title above the chart.
    pub title: Option<String>,
    /// The terms (at least one with a point).
    pub series: Vec<PlanSeries>,
    /// The requested relative error (0.1 for 10 %).
    pub rel_error: f64,
    /// Its confidence (0.95).
    pub confidence: f64,
}

pub(crate) struct Prepared<'a> {
    fig: &'a PlanFigure,
    frame: Rect,
}

impl<'a> Prepared<'a> {
    pub(crate) fn new(fig: &'a PlanFigure) -> Result<Self, PlotError> {
        let bad = |what: &str, value: f64| PlotError::InvalidParameter {
            what: what.to_string(),
            value,
            problem: "must be between 0 and 1",
        };
        if !(fig.rel_error > 0.0 && fig.rel_error < 1.0) {
            return Err(bad("requested relative error", fig.rel_error));
        }
        if !(fig.confidence > 0.0 && fig.confidence < 1.0) {
            return Err(bad("confidence", fig.confidence));
        }
        let (mut x, mut y) = (
            (f64::INFINITY, f64::NEG_INFINITY),
            (fig.rel_error, fig.rel_error),
        );
        for s in &fig.series {
            for (i, &(len, e)) in s.points.iter().enumerate() {
                for (field, v) in [("record length", len), ("relative error", e)] {
                    if !(v.is_finite() && v > 0.0) {
                        return Err(PlotError::InvalidValue {
                            figure: "plan",
                            series: s.label.clone(),
                            index: i,
                            field,
                            value: v,
                            problem: "must be finite and > 0",
                        });
                    }
                }
                x = (x.0.min(len), x.1.max(len));
                y = (y.0.min(e), y.1.max(e));
            }
        }
        if !x.0.is_finite() {
            return Err(PlotError::NoData {
                what: "the plan figure has no point".into(),
            });
        }
        let (x0, x1) = log_range(x.0, x.1);
        let (y0, y1) = log_range(y.0, y.1);
        Ok(Prepared {
            fig,
            frame: Rect { x0, x1, y0, y1 },
        })
    }

    fn entries(&self, scale: Scale) -> Vec<Entry> {
        let mut v: Vec<Entry> = self
            .fig
            .series
            .iter()
            .enumerate()
            .map(|(i, s)| Entry {
                swatch: Swatch::Series {
                    color: series_color(i),
                    marker: series_marker(i),
                    joined: true,
                },
                label: s.label.clone(),
                detail: Some(match s.planned_s {
                    Some(l) => format!("planned: {}", duration(l)),
                    None => "not reached in the range drawn".into(),
                }),
            })
            .collect();
        v.push(Entry {
            swatch: Swatch::Line {
                color: BLACK,
                width: scale.stroke(2.0),
                dashed: true,
            },
            label: format!(
                "requested: {} % at {} %",
                trim(self.fig.rel_error * 100.0),
                trim(self.fig.confidence * 100.0)
            ),
            detail: None,
        });
        v
    }
}

/// A length in the unit a test engineer reads it in, to three significant digits.
fn duration(s: f64) -> String {
    let (v, unit) = if s >= 86_400.0 {
        (s / 86_400.0, "d")
    } else if s >= 3600.0 {
        (s / 3600.0, "h")
    } else {
        (s, "s")
    };
    format!("{} {unit}", compact(v, 3))
}

fn trim(v: f64) -> String {
    let s = format!("{v:.2}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

impl Figure for Prepared<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), PlotError> {
        let scale = Scale::new(root.dim_in_pixel());
        let entries = self.entries(scale);
        let (plot_area, legend_area) =
            chart::title_and_legend(root, self.fig.title.as_deref(), &entries, scale)?;
        let r = self.frame;
        let chart = chart::log_log(
            &plot_area,
            r,
            "record length (s)",
            "relative error (z·se / term)",
            scale,
        )?;
        let pa = chart.plotting_area();
        let req = self.fig.rel_error.log10();
        pa.draw(&DashedPathElement::new(
            vec![(r.x0, req), (r.x1, req)],
            scale.px(10.0),
            scale.px(6.0),
            BLACK.stroke_width(scale.stroke(2.0)),
        ))
        .plot()?;
        for (i, s) in self.fig.series.iter().enumerate() {
            let color = series_color(i);
            let pts: Vec<(f64, f64)> = s
                .points
                .iter()
                .map(|&(l, e)| (l.log10(), e.log10()))
                .collect();
            pa.draw(&PathElement::new(
                pts.clone(),
                color.stroke_width(scale.stroke(2.0)),
            ))
            .plot()?;
            if let Some(l) = s.planned_s.filter(|l| *l > 0.0 && l.is_finite()) {
                let x = l.log10();
                if (r.x0..=r.x1).contains(&x) {
                    pa.draw(&PathElement::new(
                        vec![(x, r.y0), (x, req)],
                        color.stroke_width(scale.stroke(1.0)),
                    ))
                    .plot()?;
                    draw_marker(
                        pa,
                        (x, req),
                        series_marker(i),
                        scale.px(8.0),
                        color,
                        scale.stroke(2.0),
                    )?;
                }
            }
        }
        chart::frame(pa, r, scale)?;
        legend::draw(&legend_area, &entries, scale, chart::margin(scale))?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{render_plan, Format, DEFAULT_SIZE};

    fn fig() -> PlanFigure {
        PlanFigure {
            title: None,
            series: vec![PlanSeries {
                label: "N (angle random walk)".into(),
                points: vec![(64.0, 0.5), (128.0, 0.3), (256.0, 0.15)],
                planned_s: Some(200.0),
            }],
            rel_error: 0.2,
            confidence: 0.95,
        }
    }

    #[test]
    fn draws_and_refuses_what_it_cannot_draw() {
        let svg =
            String::from_utf8(render_plan(&fig(), Format::Svg, DEFAULT_SIZE).unwrap()).unwrap();
        assert!(svg.contains("planned: 200 s") && svg.contains("requested: 20 % at 95 %"));
        let mut f = fig();
        f.series[0].points[1].1 = 0.0;
        assert!(matches!(
            render_plan(&f, Format::Svg, DEFAULT_SIZE),
            Err(PlotError::InvalidValue {
                index: 1,
                field: "relative error",
                ..
            })
        ));
        let mut f = fig();
        f.rel_error = 1.5;
        assert!(matches!(
            render_plan(&f, Format::Svg, DEFAULT_SIZE),
            Err(PlotError::InvalidParameter { .. })
        ));
        let mut f = fig();
        f.series.clear();
        assert!(matches!(
            render_plan(&f, Format::Svg, DEFAULT_SIZE),
            Err(PlotError::NoData { .. })
        ));
        assert_eq!(duration(5400.0), "1.5 h");
    }
}
