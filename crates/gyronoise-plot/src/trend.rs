//! A gyro's trend across campaigns: b0 (top) and b1 (bottom) against the campaign date,
//! each campaign a marker with its one-standard-error bar.

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::font::FAMILY;
use crate::geom::Rect;
use crate::style::{compact, draw_marker, series_color, series_marker, Scale};
use crate::{Figure, OrPlot, PlotError};

/// One campaign of a trend.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TrendDatum {
    /// Campaign name (labels the marker).
    pub campaign: String,
    /// The campaign's date as a fractional year (2010.5 is mid-2010).
    pub year: f64,
    /// b0 and its standard error, 1e-8 deg^2/h (`None`: not drawn).
    pub b0: Option<(f64, Option<f64>)>,
    /// b1 and its standard error, 1e-8 deg^2/h · V.
    pub b1: Option<(f64, Option<f64>)>,
}

/// The trend figure.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TrendFigure {
    /// Title above the panels.
    pub title: Option<String>,
    /// The campaigns, in date order (at least one).
    pub campaigns: Vec<TrendDatum>,
}

pub(crate) struct Prepared<'a> {
    fig: &'a TrendFigure,
    x: (f64, f64),
}

impl<'a> Prepared<'a> {
    pub(crate) fn new(fig: &'a TrendFigure) -> Result<Self, PlotError> {
        if fig.campaigns.is_empty() {
            return Err(PlotError::NoData {
                what: "the trend figure has no campaigns".into(),
            });
        }
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for (i, c) in fig.campaigns.iter().enumerate() {
            let bad = |field, value| PlotError::InvalidValue {
                figure: "campaign",
                series: c.campaign.clone(),
                index: i,
                field,
                value,
                problem: "must be finite",
            };
            if !c.year.is_finite() {
                return Err(bad("year", c.year));
            }
            for (field, v) in [("b0", c.b0), ("b1", c.b1)] {
                if let Some((v, se)) = v {
                    if !v.is_finite() {
                        return Err(bad(field, v));
                    }
                    if let Some(se) = se.filter(|s| !(s.is_finite() && *s >= 0.0)) {
                        return Err(PlotError::InvalidValue {
                            figure: "campaign",
                            series: c.campaign.clone(),
                            index: i,
                            field: "standard error",
                            value: se,
                            problem: "must be finite and >= 0",
                        });
                    }
                }
            }
            lo = lo.min(c.year);
            hi = hi.max(c.year);
        }
        let pad = ((hi - lo) * 0.08).max(0.25);
        Ok(Prepared {
            fig,
            x: (lo - pad, hi + pad),
        })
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
        let panels = area.split_evenly((2, 1));
        let b0: Vec<_> = self.fig.campaigns.iter().map(|c| c.b0).collect();
        let b1: Vec<_> = self.fig.campaigns.iter().map(|c| c.b1).collect();
        self.panel(&panels[0], &b0, "b0 (10⁻⁸ deg²/h)", 0, scale)?;
        self.panel(&panels[1], &b1, "b1 (10⁻⁸ deg²/h · V)", 1, scale)?;
        Ok(())
    }
}

impl Prepared<'_> {
    fn panel<DB: DrawingBackend>(
        &self,
        panel: &DrawingArea<DB, Shift>,
        values: &[Option<(f64, Option<f64>)>],
        label: &str,
        k: usize,
        scale: Scale,
    ) -> Result<(), PlotError> {
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for (v, se) in values.iter().flatten() {
            let s = se.unwrap_or(0.0);
            lo = lo.min(v - s);
            hi = hi.max(v + s);
        }
        if !lo.is_finite() {
            (lo, hi) = (0.0, 1.0);
        }
        let span = (hi - lo).max(hi.abs() * 0.05).max(1e-9);
        let (y0, y1) = (lo - 0.15 * span, hi + 0.15 * span);
        let (x0, x1) = self.x;
        let tick = TextStyle::from((FAMILY, scale.font(20.0))).color(&BLACK);
        let desc = TextStyle::from((FAMILY, scale.font(22.0))).color(&BLACK);
        let mut chart = ChartBuilder::on(panel)
            .margin(scale.px(8.0))
            .margin_right(scale.px(18.0))
            .x_label_area_size(scale.px(if k == 1 { 64.0 } else { 40.0 }))
            .y_label_area_size(scale.px(96.0))
            .build_cartesian_2d(x0..x1, y0..y1)
            .plot()?;
        // Whole years on a long axis, tenths on a short one.
        let digits = if x1 - x0 > 4.0 { 0 } else { 1 };
        let xfmt = |v: &f64| format!("{v:.digits$}");
        let yfmt = |v: &f64| compact(*v, 4);
        let mut mesh = chart.configure_mesh();
        mesh.x_label_formatter(&xfmt)
            .y_label_formatter(&yfmt)
            .x_labels(8)
            .y_labels(6)
            .label_style(tick)
            .axis_desc_style(desc)
            .y_desc(label)
            .bold_line_style(RGBColor(215, 215, 215).stroke_width(1))
            .light_line_style(RGBColor(240, 240, 240).stroke_width(1))
            .axis_style(BLACK.stroke_width(scale.stroke(1.5)))
            .set_all_tick_mark_size(scale.px(7.0));
        if k == 1 {
            mesh.x_desc("campaign date (year)");
        }
        mesh.draw().plot()?;
        let pa = chart.plotting_area();
        let color = series_color(k);
        let line = color.stroke_width(scale.stroke(2.0));
        let cap = scale.px(6.0);
        let name = TextStyle::from((FAMILY, scale.font(17.0))).color(&RGBColor(60, 60, 60));
        for (c, v) in self.fig.campaigns.iter().zip(values) {
            let Some((v, se)) = *v else { continue };
            if let Some(s) = se.filter(|s| *s > 0.0) {
                pa.draw(&PathElement::new(
                    vec![(c.year, v - s), (c.year, v + s)],
                    line,
                ))
                .plot()?;
                for end in [v - s, v + s] {
                    pa.draw(
                        &(EmptyElement::at((c.year, end))
                            + PathElement::new(vec![(-cap, 0), (cap, 0)], line)),
                    )
                    .plot()?;
                }
            }
            draw_marker(
                pa,
                (c.year, v),
                series_marker(k),
                scale.px(7.0),
                color,
                scale.stroke(2.0),
            )?;
            pa.draw(
                &(EmptyElement::at((c.year, v))
                    + Text::new(
                        c.campaign.clone(),
                        (scale.px(10.0), -scale.px(22.0)),
                        name.clone(),
                    )),
            )
            .plot()?;
        }
        pa.draw(&PathElement::new(
            crate::geom::frame(Rect { x0, x1, y0, y1 }),
            BLACK.stroke_width(scale.stroke(1.5)),
        ))
        .plot()?;
        Ok(())
    }
}
