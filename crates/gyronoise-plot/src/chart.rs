//! The layout the log-log figures share (the Allan figure, the plan's): a title on top
//! when there is one, the legend in its own panel on the right, and a log-log chart with
//! decade labels, its grid and its axes drawn.

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::font::FAMILY;
use crate::geom::{Rect, TickedAxis};
use crate::legend::{self, Entry};
use crate::style::{power_of_ten, Scale};
use crate::{OrPlot, PlotError};

/// The grid's decade lines.
pub(crate) const GRID_BOLD: RGBColor = RGBColor(200, 200, 200);
/// The grid's lines within a decade.
pub(crate) const GRID_LIGHT: RGBColor = RGBColor(232, 232, 232);

/// The chart's margin, which the legend's first entry also keeps from the top.
pub(crate) fn margin(scale: Scale) -> i32 {
    scale.px(18.0)
}

/// The chart's area and the legend's panel.
pub(crate) type Panels<DB> = (DrawingArea<DB, Shift>, DrawingArea<DB, Shift>);

/// `root` under its title (when there is one): every figure's title, in one style.
pub(crate) fn under_title<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: Option<&str>,
    scale: Scale,
) -> Result<DrawingArea<DB, Shift>, PlotError> {
    match title {
        Some(title) => {
            let size = scale.font(28.0);
            let style = TextStyle::from((FAMILY, size)).color(&BLACK);
            legend::titled(root, title, style, size)
        }
        None => Ok(root.clone()),
    }
}

/// `root` under its title (when there is one), split into the chart's area and the
/// legend's panel, as wide as `entries` want but at most two fifths of the width.
pub(crate) fn title_and_legend<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: Option<&str>,
    entries: &[Entry],
    scale: Scale,
) -> Result<Panels<DB>, PlotError> {
    let area = under_title(root, title, scale)?;
    let (w, _) = area.dim_in_pixel();
    let w = i32::try_from(w).unwrap_or(i32::MAX);
    let legend_w = legend::wanted_width(&area, entries, scale)?.min(w * 2 / 5);
    Ok(area.split_horizontally(w - legend_w))
}

/// A log-log chart over `r` (log10 coordinates) on `area`, its mesh drawn with decade
/// labels (`10³`) and the two axis descriptions.
pub(crate) fn log_log<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    r: Rect,
    x_desc: &str,
    y_desc: &str,
    scale: Scale,
) -> Result<ChartContext<'a, DB, Cartesian2d<TickedAxis, TickedAxis>>, PlotError> {
    let tick = TextStyle::from((FAMILY, scale.font(21.0))).color(&BLACK);
    let desc = TextStyle::from((FAMILY, scale.font(23.0))).color(&BLACK);
    let mut chart = ChartBuilder::on(area)
        .margin(margin(scale))
        .margin_right(scale.px(8.0))
        .x_label_area_size(scale.px(72.0))
        .y_label_area_size(scale.px(108.0))
        .build_cartesian_2d(
            TickedAxis::log(r.x0, r.x1, 12),
            TickedAxis::log(r.y0, r.y1, 10),
        )
        .plot()?;
    let fmt = |v: &f64| power_of_ten(v.round() as i32);
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .x_label_formatter(&fmt)
        .y_label_formatter(&fmt)
        .label_style(tick)
        .axis_desc_style(desc)
        .bold_line_style(GRID_BOLD.stroke_width(1))
        .light_line_style(GRID_LIGHT.stroke_width(1))
        .axis_style(BLACK.stroke_width(scale.stroke(1.5)))
        .set_all_tick_mark_size(scale.px(8.0))
        .draw()
        .plot()?;
    Ok(chart)
}

/// A frame on all four sides of `r` (a path, not a rectangle: plotters' SVG rectangles
/// ignore the stroke width).
pub(crate) fn frame<DB: DrawingBackend, X, Y>(
    pa: &DrawingArea<DB, Cartesian2d<X, Y>>,
    r: Rect,
    scale: Scale,
) -> Result<(), PlotError>
where
    X: plotters::coord::ranged1d::Ranged<ValueType = f64>,
    Y: plotters::coord::ranged1d::Ranged<ValueType = f64>,
{
    pa.draw(&PathElement::new(
        crate::geom::frame(r),
        BLACK.stroke_width(scale.stroke(1.5)),
    ))
    .plot()
}
