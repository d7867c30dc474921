//! The a1-versus-1/P figure (eq. 10, docs/conventions.md §6), one panel per campaign.

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::font::FAMILY;
use crate::geom::{clip_polyline, Rect};
use crate::legend::titled;
use crate::style::{compact, draw_marker, series_color, series_marker, Scale};
use crate::{Figure, OrPlot, PlotError};

/// One measurement campaign: runs at several laser intensities, and the fitted line.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct CampaignData {
    /// Campaign name, e.g. "experiment 1 (2008-04)"; the panel's heading.
    pub name: String,
    /// The runs as (1/P in 1/V, a1 in 1e-8 deg^2/h); 1/P finite and > 0, a1 finite.
    pub points: Vec<(f64, f64)>,
    /// Fitted intercept b0 (the non-quantum ARW a1e), 1e-8 deg^2/h.
    pub b0: f64,
    /// Fitted slope b1 (a1q = b1/P), 1e-8 deg^2/h times V.
    pub b1: f64,
}

/// The sweep figure: a1 = b0 + b1 (1/P) per campaign, panels sharing the a1 axis.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SweepFigure {
    /// Title above the panels, if any.
    pub title: Option<String>,
    /// The campaigns (at least one); each gets its own panel, since P (and b1) compare
    /// only within a campaign (docs/conventions.md §6).
    pub campaigns: Vec<CampaignData>,
}

pub(crate) struct Prepared<'a> {
    fig: &'a SweepFigure,
    /// Shared a1 range.
    y: (f64, f64),
    /// Per-campaign 1/P range, starting at 0.
    x: Vec<(f64, f64)>,
}

fn bad_point(
    name: &str,
    index: usize,
    field: &'static str,
    value: f64,
    problem: &'static str,
) -> PlotError {
    PlotError::InvalidValue {
        figure: "campaign",
        series: name.to_string(),
        index,
        field,
        value,
        problem,
    }
}

impl<'a> Prepared<'a> {
    pub(crate) fn new(fig: &'a SweepFigure) -> Result<Self, PlotError> {
        if fig.campaigns.is_empty() {
            return Err(PlotError::NoData {
                what: "the sweep figure has no campaigns".into(),
            });
        }
        let (mut ylo, mut yhi) = (f64::INFINITY, f64::NEG_INFINITY);
        let mut xs = Vec::with_capacity(fig.campaigns.len());
        for c in &fig.campaigns {
            if c.points.is_empty() {
                return Err(PlotError::NoData {
                    what: format!("campaign {:?} has no points", c.name),
                });
            }
            for (what, v) in [("b0", c.b0), ("b1", c.b1)] {
                if !v.is_finite() {
                    return Err(PlotError::InvalidParameter {
                        what: format!("campaign {:?}: {what}", c.name),
                        value: v,
                        problem: "is not finite",
                    });
                }
            }
            let mut xmax: f64 = 0.0;
            for (i, &(x, y)) in c.points.iter().enumerate() {
                if !(x.is_finite() && x > 0.0) {
                    return Err(bad_point(&c.name, i, "1/P", x, "must be finite and > 0"));
                }
                if !y.is_finite() {
                    return Err(bad_point(&c.name, i, "a1", y, "must be finite"));
                }
                xmax = xmax.max(x);
                ylo = ylo.min(y);
                yhi = yhi.max(y);
            }
            let x1 = xmax * 1.12;
            // The fitted line over the panel, and its intercept, are in range too.
            for v in [c.b0, c.b0 + c.b1 * x1] {
                ylo = ylo.min(v);
                yhi = yhi.max(v);
            }
            xs.push((0.0, x1));
        }
        let span = (yhi - ylo).max(yhi.abs() * 1e-3).max(1e-12);
        if !(span.is_finite() && (yhi + span).is_finite() && (ylo - span).is_finite()) {
            return Err(PlotError::InvalidParameter {
                what: "a1 range of the sweep figure (1e-8 deg^2/h)".into(),
                value: span,
                problem: "is too large to draw",
            });
        }
        Ok(Prepared {
            fig,
            // More room below: the b0 tag sits under the line's start.
            y: (ylo - 0.12 * span, yhi + 0.06 * span),
            x: xs,
        })
    }
}

/// Rows and columns for `n` panels: one row up to three, then a near-square grid.
fn grid(n: usize) -> (usize, usize) {
    if n <= 3 {
        (1, n)
    } else {
        let cols = (n as f64).sqrt().ceil() as usize;
        (n.div_ceil(cols), cols)
    }
}

impl Figure for Prepared<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), PlotError> {
        let scale = Scale::new(root.dim_in_pixel());
        let area = crate::chart::under_title(root, self.fig.title.as_deref(), scale)?;
        let area = area.margin(
            scale.px(10.0),
            scale.px(10.0),
            scale.px(6.0),
            scale.px(16.0),
        );
        let n = self.fig.campaigns.len();
        let (rows, cols) = grid(n);
        let panels = area.split_evenly((rows, cols));
        for (i, (c, panel)) in self.fig.campaigns.iter().zip(panels.iter()).enumerate() {
            let first_col = i % cols == 0;
            self.draw_panel(panel, c, i, first_col, scale)?;
        }
        Ok(())
    }
}

impl Prepared<'_> {
    fn draw_panel<DB: DrawingBackend>(
        &self,
        panel: &DrawingArea<DB, Shift>,
        c: &CampaignData,
        i: usize,
        first_col: bool,
        scale: Scale,
    ) -> Result<(), PlotError> {
        let (x0, x1) = self.x.get(i).copied().unwrap_or((0.0, 1.0));
        let (y0, y1) = self.y;
        let r = Rect { x0, x1, y0, y1 };
        let color = series_color(i);
        let tick = TextStyle::from((FAMILY, scale.font(20.0))).color(&BLACK);
        let desc = TextStyle::from((FAMILY, scale.font(22.0))).color(&BLACK);
        let caption_size = scale.font(23.0);
        let caption = TextStyle::from((FAMILY, caption_size)).color(&BLACK);
        // Heading: the campaign, then its fit, above the panel where it hides nothing.
        let fit = format!(
            "b0 = {}, b1 = {} V (10⁻⁸ deg²/h)",
            compact(c.b0, 4),
            compact(c.b1, 4)
        );
        let panel = titled(panel, &c.name, caption, caption_size)?;
        let fit_size = scale.font(19.0);
        let fit_style = TextStyle::from((FAMILY, fit_size)).color(&RGBColor(60, 60, 60));
        let panel = titled(&panel, &fit, fit_style, fit_size)?;
        let mut chart = ChartBuilder::on(&panel)
            .margin(scale.px(8.0))
            .margin_right(scale.px(18.0))
            .x_label_area_size(scale.px(64.0))
            .y_label_area_size(scale.px(if first_col { 84.0 } else { 52.0 }))
            .build_cartesian_2d(x0..x1, y0..y1)
            .plot()?;
        let xfmt = |v: &f64| compact(*v, 3);
        let yfmt = |v: &f64| compact(*v, 4);
        let mut mesh = chart.configure_mesh();
        mesh.x_desc("1/P (1/V)")
            .x_label_formatter(&xfmt)
            .y_label_formatter(&yfmt)
            .x_labels(6)
            .y_labels(8)
            .label_style(tick)
            .axis_desc_style(desc)
            .bold_line_style(RGBColor(215, 215, 215).stroke_width(1))
            .light_line_style(RGBColor(240, 240, 240).stroke_width(1))
            .axis_style(BLACK.stroke_width(scale.stroke(1.5)))
            .x_max_light_lines(4)
            .y_max_light_lines(4)
            .set_all_tick_mark_size(scale.px(7.0));
        if first_col {
            mesh.y_desc("a1 (10⁻⁸ deg²/h)");
        }
        mesh.draw().plot()?;
        let pa = chart.plotting_area();

        // The fitted line from 1/P = 0 to the right edge.
        let line = [(0.0, c.b0), (x1, c.b0 + c.b1 * x1)];
        for run in clip_polyline(&line, &r) {
            pa.draw(&PathElement::new(
                run,
                color.stroke_width(scale.stroke(2.5)),
            ))
            .plot()?;
        }
        // The runs.
        let marker = series_marker(i);
        for &(x, y) in &c.points {
            draw_marker(pa, (x, y), marker, scale.px(7.0), color, scale.stroke(2.0))?;
        }
        // The intercept b0 at 1/P = 0: an open diamond on the axis, labelled.
        if c.b0 >= y0 && c.b0 <= y1 {
            let h = scale.px(10.0);
            let diamond = vec![(0, -h), (h, 0), (0, h), (-h, 0), (0, -h)];
            pa.draw(
                &(EmptyElement::at((0.0, c.b0))
                    + Polygon::new(diamond.clone(), WHITE.filled())
                    + PathElement::new(diamond, BLACK.stroke_width(scale.stroke(2.0)))),
            )
            .plot()?;
            let label = TextStyle::from((FAMILY, scale.font(20.0)))
                .color(&BLACK)
                .pos(Pos::new(HPos::Left, VPos::Top));
            pa.draw(
                &(EmptyElement::at((0.0, c.b0))
                    + Text::new(
                        format!("b0 = {}", compact(c.b0, 4)),
                        (h + scale.px(4.0), h / 2),
                        label,
                    )),
            )
            .plot()?;
        }
        // A frame on all four sides.
        // (A path, not a rectangle: plotters' SVG rectangles ignore the stroke width.)
        pa.draw(&PathElement::new(
            crate::geom::frame(r),
            BLACK.stroke_width(scale.stroke(1.5)),
        ))
        .plot()?;
        Ok(())
    }
}
