//! The dynamic Allan deviation as a heat map (Galleani & Tavella 2009, their figures):
//! time along the record (the window's centre) across, tau up on a log axis, the Allan
//! deviation of each window as a colour on a log scale (viridis, which reads in grey and
//! with the common colour-vision deficiencies), its colour bar beside the map, and the
//! end of a detected warm-up as a dashed line.

use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::font::FAMILY;
use crate::geom::{Rect, TickedAxis};
use crate::style::{compact, power_of_ten, Scale};
use crate::{Figure, OrPlot, PlotError};

/// The dynamic Allan deviation of one record.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct DavarFigure {
    /// Title above the map.
    pub title: Option<String>,
    /// The deviation's unit ("deg/h").
    pub rate_unit: String,
    /// The taus, s, increasing (at least one).
    pub tau_s: Vec<f64>,
    /// The windows' centres, s, increasing (at least one).
    pub centre_s: Vec<f64>,
    /// The window's length, s: the time axis spans the windows, from the first one's
    /// start to the last one's end (the cells sit at the centres, a step wide).
    pub window_s: f64,
    /// `adev[w][k]`: the deviation of window `w` at `tau_s[k]` (NaN: not computed, drawn
    /// empty).
    pub adev: Vec<Vec<f64>>,
    /// The end of a detected warm-up, s (a dashed line), if any.
    pub warmup_end_s: Option<f64>,
}

/// Viridis at five stops (matplotlib's), interpolated linearly in RGB.
const VIRIDIS: [(f64, (u8, u8, u8)); 5] = [
    (0.0, (0x44, 0x01, 0x54)),
    (0.25, (0x3b, 0x52, 0x8b)),
    (0.5, (0x21, 0x91, 0x8c)),
    (0.75, (0x5e, 0xc9, 0x62)),
    (1.0, (0xfd, 0xe7, 0x25)),
];

fn viridis(t: f64) -> RGBColor {
    let t = t.clamp(0.0, 1.0);
    let k = VIRIDIS
        .windows(2)
        .position(|w| t <= w[1].0)
        .unwrap_or(VIRIDIS.len() - 2);
    let ((t0, a), (t1, b)) = (VIRIDIS[k], VIRIDIS[k + 1]);
    let u = (t - t0) / (t1 - t0);
    let mix = |x: u8, y: u8| (f64::from(x) + u * (f64::from(y) - f64::from(x))).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

pub(crate) struct Prepared<'a> {
    fig: &'a DavarFigure,
    /// Time (s) across, log10 tau up.
    frame: Rect,
    /// log10 of the smallest and largest deviation.
    colour: (f64, f64),
    /// Half the width of a cell in time, s.
    half_step: f64,
    /// Each tau's cell, bottom and top in log10 s: half-way to its neighbours, half an
    /// octave beyond the first and the last.
    tau_cells: Vec<(f64, f64)>,
}

impl<'a> Prepared<'a> {
    pub(crate) fn new(fig: &'a DavarFigure) -> Result<Self, PlotError> {
        if fig.tau_s.is_empty() || fig.centre_s.is_empty() {
            return Err(PlotError::NoData {
                what: "the dynamic Allan deviation has no window or no tau".into(),
            });
        }
        let invalid = |series: &str, index, field, value, problem| PlotError::InvalidValue {
            figure: "davar",
            series: series.to_string(),
            index,
            field,
            value,
            problem,
        };
        for (k, w) in fig.tau_s.windows(2).enumerate() {
            if w[1].partial_cmp(&w[0]) != Some(std::cmp::Ordering::Greater) {
                return Err(invalid("tau", k + 1, "tau_s", w[1], "must increase"));
            }
        }
        if let Some(k) = fig.tau_s.iter().position(|t| !(t.is_finite() && *t > 0.0)) {
            return Err(invalid(
                "tau",
                k,
                "tau_s",
                fig.tau_s[k],
                "must be finite and > 0",
            ));
        }
        for (k, w) in fig.centre_s.windows(2).enumerate() {
            if w[1].partial_cmp(&w[0]) != Some(std::cmp::Ordering::Greater) {
                return Err(invalid("time", k + 1, "centre_s", w[1], "must increase"));
            }
        }
        if let Some(k) = fig.centre_s.iter().position(|t| !t.is_finite()) {
            return Err(invalid(
                "time",
                k,
                "centre_s",
                fig.centre_s[k],
                "must be finite",
            ));
        }
        if fig.adev.len() != fig.centre_s.len() {
            return Err(PlotError::InvalidParameter {
                what: "windows of deviations".into(),
                value: fig.adev.len() as f64,
                problem: "must be one per window centre",
            });
        }
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for (w, row) in fig.adev.iter().enumerate() {
            if row.len() != fig.tau_s.len() {
                return Err(PlotError::InvalidParameter {
                    what: format!("deviations of window {w}"),
                    value: row.len() as f64,
                    problem: "must be one per tau",
                });
            }
            for &d in row {
                if d.is_nan() {
                    continue;
                }
                if !(d.is_finite() && d > 0.0) {
                    return Err(invalid("window", w, "adev", d, "must be finite and > 0"));
                }
                lo = lo.min(d.log10());
                hi = hi.max(d.log10());
            }
        }
        if !lo.is_finite() {
            return Err(PlotError::NoData {
                what: "the dynamic Allan deviation has no computed value".into(),
            });
        }
        if hi - lo < 1e-6 {
            (lo, hi) = (lo - 0.5, hi + 0.5);
        }
        let n = fig.centre_s.len();
        let half_step = if n > 1 {
            0.5 * (fig.centre_s[n - 1] - fig.centre_s[0]) / (n - 1) as f64
        } else {
            0.5 * fig.centre_s[0].abs().max(1.0)
        };
        let half_oct = 0.5 * 2f64.log10();
        let t: Vec<f64> = fig.tau_s.iter().map(|t| t.log10()).collect();
        let tau_cells = (0..t.len())
            .map(|k| {
                let lo = if k == 0 {
                    t[0] - half_oct
                } else {
                    0.5 * (t[k - 1] + t[k])
                };
                let hi = if k + 1 == t.len() {
                    t[k] + half_oct
                } else {
                    0.5 * (t[k] + t[k + 1])
                };
                (lo, hi)
            })
            .collect::<Vec<_>>();
        if !(fig.window_s.is_finite() && fig.window_s > 0.0) {
            return Err(PlotError::InvalidParameter {
                what: "window length (s)".into(),
                value: fig.window_s,
                problem: "must be finite and > 0",
            });
        }
        let half_window = (0.5 * fig.window_s).max(half_step);
        let frame = Rect {
            x0: fig.centre_s[0] - half_window,
            x1: fig.centre_s[n - 1] + half_window,
            y0: tau_cells[0].0,
            y1: tau_cells[tau_cells.len() - 1].1,
        };
        Ok(Prepared {
            fig,
            frame,
            colour: (lo, hi),
            half_step,
            tau_cells,
        })
    }

    fn shade(&self, d: f64) -> RGBColor {
        let (lo, hi) = self.colour;
        viridis((d.log10() - lo) / (hi - lo))
    }
}

impl Figure for Prepared<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), PlotError> {
        let scale = Scale::new(root.dim_in_pixel());
        let area = crate::chart::under_title(root, self.fig.title.as_deref(), scale)?;
        let (w, _) = area.dim_in_pixel();
        let w = i32::try_from(w).unwrap_or(i32::MAX);
        let bar_w = scale.px(190.0).min(w / 3);
        let (map_area, bar_area) = area.split_horizontally(w - bar_w);
        let r = self.frame;
        let tick = TextStyle::from((FAMILY, scale.font(21.0))).color(&BLACK);
        let desc = TextStyle::from((FAMILY, scale.font(23.0))).color(&BLACK);
        let margin = scale.px(18.0);
        let mut chart = ChartBuilder::on(&map_area)
            .margin(margin)
            .margin_right(scale.px(8.0))
            .x_label_area_size(scale.px(72.0))
            .y_label_area_size(scale.px(108.0))
            .build_cartesian_2d(r.x0..r.x1, TickedAxis::log(r.y0, r.y1, 10))
            .plot()?;
        let yfmt = |v: &f64| power_of_ten(v.round() as i32);
        let xfmt = |v: &f64| compact(*v, 4);
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc("time along the record, window centre (s)")
            .y_desc("τ (s)")
            .x_label_formatter(&xfmt)
            .y_label_formatter(&yfmt)
            .x_labels(8)
            .label_style(tick.clone())
            .axis_desc_style(desc)
            .axis_style(BLACK.stroke_width(scale.stroke(1.5)))
            .set_all_tick_mark_size(scale.px(8.0))
            .draw()
            .plot()?;
        let pa = chart.plotting_area();
        for (c, row) in self.fig.centre_s.iter().zip(&self.fig.adev) {
            for (k, &d) in row.iter().enumerate() {
                if d.is_nan() {
                    continue;
                }
                let (y0, y1) = self.tau_cells[k];
                pa.draw(&Rectangle::new(
                    [(c - self.half_step, y0), (c + self.half_step, y1)],
                    self.shade(d).filled(),
                ))
                .plot()?;
            }
        }
        if let Some(t) = self.fig.warmup_end_s.filter(|t| (r.x0..=r.x1).contains(t)) {
            pa.draw(&DashedPathElement::new(
                vec![(t, r.y0), (t, r.y1)],
                scale.px(10.0),
                scale.px(6.0),
                WHITE.stroke_width(scale.stroke(3.0)),
            ))
            .plot()?;
            let label = TextStyle::from((FAMILY, scale.font(19.0)))
                .color(&WHITE)
                .pos(Pos::new(HPos::Left, VPos::Top));
            pa.draw(
                &(EmptyElement::at((t, r.y1))
                    + Text::new(
                        format!("warm-up ends at {} s", compact(t, 3)),
                        (scale.px(8.0), scale.px(8.0)),
                        label,
                    )),
            )
            .plot()?;
        }
        crate::chart::frame(pa, r, scale)?;
        self.colour_bar(&bar_area, scale, margin, tick)
    }
}

impl Prepared<'_> {
    /// The colour bar: the log scale of the deviation, bottom (smallest) to top.
    fn colour_bar<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        scale: Scale,
        margin: i32,
        tick: TextStyle,
    ) -> Result<(), PlotError> {
        let (lo, hi) = self.colour;
        let desc = TextStyle::from((FAMILY, scale.font(21.0))).color(&BLACK);
        let mut chart = ChartBuilder::on(area)
            .margin(margin)
            .margin_left(scale.px(4.0))
            .x_label_area_size(scale.px(72.0))
            .right_y_label_area_size(scale.px(130.0))
            .build_cartesian_2d(0.0..1.0, lo..hi)
            .plot()?;
        // Labels at round values of the deviation itself (a bar seldom spans a decade).
        let yfmt = |v: &f64| compact(10f64.powf(*v), 3);
        chart
            .configure_mesh()
            .disable_mesh()
            .disable_x_axis()
            .y_labels(6)
            .y_label_formatter(&yfmt)
            .y_desc(format!("Allan deviation ({})", self.fig.rate_unit))
            .label_style(tick)
            .axis_desc_style(desc)
            .axis_style(BLACK.stroke_width(scale.stroke(1.5)))
            .set_all_tick_mark_size(scale.px(8.0))
            .draw()
            .plot()?;
        let pa = chart.plotting_area();
        let steps = 64;
        for i in 0..steps {
            let (a, b) = (
                lo + (hi - lo) * i as f64 / steps as f64,
                lo + (hi - lo) * (i + 1) as f64 / steps as f64,
            );
            pa.draw(&Rectangle::new(
                [(0.0, a), (1.0, b)],
                viridis((i as f64 + 0.5) / steps as f64).filled(),
            ))
            .plot()?;
        }
        let bar = Rect {
            x0: 0.0,
            x1: 1.0,
            y0: lo,
            y1: hi,
        };
        crate::chart::frame(pa, bar, scale)?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{render_davar, Format, DEFAULT_SIZE};

    fn fig() -> DavarFigure {
        DavarFigure {
            title: Some("t".into()),
            rate_unit: "deg/h".into(),
            tau_s: vec![1.0, 2.0, 4.0],
            centre_s: vec![50.0, 75.0, 100.0],
            window_s: 100.0,
            adev: vec![vec![1.0, 0.7, f64::NAN]; 3],
            warmup_end_s: Some(60.0),
        }
    }

    #[test]
    fn draws_and_refuses_what_it_cannot_draw() {
        let svg = render_davar(&fig(), Format::Svg, DEFAULT_SIZE).unwrap();
        let svg = String::from_utf8(svg).unwrap();
        assert!(svg.contains("warm-up ends at 60 s") && svg.contains("Allan deviation (deg/h)"));
        let mut f = fig();
        f.tau_s = vec![1.0, 4.0, 2.0];
        assert!(matches!(
            render_davar(&f, Format::Svg, DEFAULT_SIZE),
            Err(PlotError::InvalidValue {
                field: "tau_s",
                index: 2,
                ..
            })
        ));
        let mut f = fig();
        f.adev[1].pop();
        assert!(matches!(
            render_davar(&f, Format::Svg, DEFAULT_SIZE),
            Err(PlotError::InvalidParameter { .. })
        ));
        let mut f = fig();
        f.adev[0][0] = -1.0;
        assert!(matches!(
            render_davar(&f, Format::Svg, DEFAULT_SIZE),
            Err(PlotError::InvalidValue { field: "adev", .. })
        ));
        let mut f = fig();
        f.adev = vec![vec![f64::NAN; 3]; 3];
        assert!(matches!(
            render_davar(&f, Format::Svg, DEFAULT_SIZE),
            Err(PlotError::NoData { .. })
        ));
        assert_eq!(viridis(0.0), RGBColor(0x44, 0x01, 0x54));
        assert_eq!(viridis(1.0), RGBColor(0xfd, 0xe7, 0x25));
    }
}
