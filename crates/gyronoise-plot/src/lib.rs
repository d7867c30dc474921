//! Figures for gyronoise, rendered to SVG or PNG bytes with [plotters].
//!
//! Two figures, as in the ring-laser-gyro paper (docs/conventions.md §8):
//!
//! * [`render_allan`]: Allan deviation of the rate against the averaging time tau on
//!   log-log axes, one or more curves (a sweep of runs) with confidence bars and a
//!   legend, optionally with the fitted noise model of eq. (1) (docs/conventions.md §5), each present term's
//!   asymptote labelled with its IEEE name, and the tau range used by the fit shaded.
//! * [`render_sweep`]: the white-noise coefficient a1 against the inverse detected
//!   intensity 1/P, one panel per campaign (P compares only within a campaign, docs/conventions.md §6),
//!   with the runs as markers, the fitted line a1 = b0 + b1/P and the intercept b0
//!   marked at 1/P = 0. The panels share the a1 axis so b0 compares across campaigns.
//!
//! # Conventions
//!
//! * tau is in seconds everywhere in this crate's inputs ([`PlotPoint::tau_s`],
//!   [`ModelOverlay::fit_range_s`]).
//! * Curve deviations are in [`AllanFigure::rate_unit`]; a [`ModelOverlay`] holds the
//!   coefficients a0..a4 of eq. (1) (docs/conventions.md §5) in docs/conventions.md §5 units (rate in deg/h, tau in hours),
//!   so a figure with a model must have its curves in deg/h ([`PlotError::UnitMismatch`]).
//! * a1 values, b0 and b1 in [`SweepFigure`] are in 1e-8 deg^2/h (b1 in 1e-8 deg^2/h
//!   times volt), 1/P in 1/V.
//! * Values that a log axis cannot show (zero, negative, NaN, infinite tau or deviation)
//!   are **refused** with an error that names the curve, the point and the value; nothing
//!   is silently dropped. Callers that prefer to drop them can call
//!   [`CurveData::retain_plottable`] first and report the count it returns.
//!
//! # Fonts
//!
//! Text is laid out (and, for PNG, drawn) with DejaVu Sans, embedded in the crate
//! (`assets/DejaVuSans.ttf`, Bitstream Vera licence in `assets/LICENSE-DejaVu.txt`) and
//! registered with plotters' `ab_glyph` font registry as `sans-serif`; no system font is
//! needed. SVG output uses `<text>` elements with `font-family="sans-serif"`.
//!
//! # Examples
//!
//! ```
//! use gyronoise_plot::{render_allan, AllanFigure, CurveData, Format, PlotPoint, DEFAULT_SIZE};
//!
//! let points = [1.0, 10.0, 100.0]
//!     .iter()
//!     .map(|&tau_s| PlotPoint { tau_s, deviation: 0.1 / f64::sqrt(tau_s), ci_low: None, ci_high: None })
//!     .collect();
//! let fig = AllanFigure {
//!     title: None,
//!     rate_unit: "deg/h".into(),
//!     curves: vec![CurveData { label: "run 1".into(), points }],
//!     model: None,
//! };
//! let svg = render_allan(&fig, Format::Svg, DEFAULT_SIZE)?;
//! assert!(svg.starts_with(b"<svg"));
//! # Ok::<(), gyronoise_plot::PlotError>(())
//! ```
#![deny(missing_docs)]

mod allan;
mod chart;
mod davar;
mod font;
mod geom;
mod legend;
mod plan;
mod style;
mod sweep;
mod trend;

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

pub use allan::{AllanFigure, CurveData, ModelOverlay, PlotPoint};
pub use davar::DavarFigure;
pub use plan::{PlanFigure, PlanSeries};
pub use sweep::{CampaignData, SweepFigure};
pub use trend::{TrendDatum, TrendFigure};

/// Default figure size in pixels (width, height): sized for print, as the issue asks.
pub const DEFAULT_SIZE: (u32, u32) = (1200, 800);

/// Smallest accepted width or height, in pixels: below this the text cannot fit.
pub const MIN_SIDE: u32 = 300;

/// Largest accepted width or height, in pixels (a PNG of 8000 x 8000 needs 192 MB of RGB).
pub const MAX_SIDE: u32 = 8000;

/// Output format of a figure.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Format {
    /// Scalable vector graphics, text as `<text>` elements.
    Svg,
    /// Portable network graphics, 8-bit RGB.
    Png,
}

impl Format {
    /// The format named by a path's extension: `.svg` or `.png`, in any letter case.
    ///
    /// # Errors
    ///
    /// [`PlotError::UnknownFormat`] when the path has no extension or another one.
    ///
    /// # Examples
    ///
    /// ```
    /// use gyronoise_plot::Format;
    /// use std::path::Path;
    /// assert_eq!(Format::from_path(Path::new("out/allan.PNG"))?, Format::Png);
    /// assert!(Format::from_path(Path::new("allan.pdf")).is_err());
    /// # Ok::<(), gyronoise_plot::PlotError>(())
    /// ```
    pub fn from_path(path: &Path) -> Result<Self, PlotError> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("svg") => Ok(Format::Svg),
            Some("png") => Ok(Format::Png),
            _ => Err(PlotError::UnknownFormat {
                path: path.to_path_buf(),
            }),
        }
    }

    /// The file extension of this format, without the dot.
    pub fn extension(self) -> &'static str {
        match self {
            Format::Svg => "svg",
            Format::Png => "png",
        }
    }
}

/// Why a figure could not be rendered.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PlotError {
    /// The output path's extension names no supported format.
    #[error("cannot tell the figure format of {path:?}: the file name must end in .svg or .png")]
    UnknownFormat {
        /// The path as given.
        path: PathBuf,
    },
    /// The requested size is outside [`MIN_SIDE`]..=[`MAX_SIDE`] on some side.
    #[error(
        "figure size {width}x{height} is out of range: each side must be {MIN_SIDE} to {MAX_SIDE} pixels"
    )]
    InvalidSize {
        /// Requested width in pixels.
        width: u32,
        /// Requested height in pixels.
        height: u32,
    },
    /// There is nothing to draw.
    #[error("nothing to plot: {what}")]
    NoData {
        /// What is missing, e.g. "the Allan figure has no curves".
        what: String,
    },
    /// A value cannot be drawn (non-finite, or not positive on a log axis, or an
    /// inconsistent confidence interval).
    #[error("{figure} {series:?}, point {index}: {field} = {value} {problem}")]
    InvalidValue {
        /// "curve", "campaign", "plan" or "davar".
        figure: &'static str,
        /// The curve label or campaign name.
        series: String,
        /// Index of the point in its curve or campaign (0-based).
        index: usize,
        /// Which field, e.g. "tau_s", "deviation", "ci_low", "1/P".
        field: &'static str,
        /// The offending value.
        value: f64,
        /// What is wrong with it.
        problem: &'static str,
    },
    /// A model coefficient, a fit range or a fitted line parameter is unusable.
    #[error("{what} = {value} {problem}")]
    InvalidParameter {
        /// Which parameter, e.g. "model coefficient a2", "fit range start (s)".
        what: String,
        /// Its value.
        value: f64,
        /// What is wrong with it.
        problem: &'static str,
    },
    /// A model overlay was given but the curves are not in deg/h.
    #[error(
        "the model overlay is in docs/conventions.md §5 units (rate in deg/h, tau in h) but the curves are in {rate_unit:?}; convert the curves to deg/h"
    )]
    UnitMismatch {
        /// The figure's rate unit.
        rate_unit: String,
    },
    /// The embedded font could not be registered (should not happen: the font is
    /// compiled into the crate).
    #[error("the embedded DejaVu Sans font could not be loaded")]
    Font,
    /// plotters failed while drawing.
    #[error("drawing the figure failed: {0}")]
    Backend(String),
    /// The PNG encoder failed.
    #[error("encoding the PNG failed: {0}")]
    PngEncode(String),
}

/// A figure that can draw itself on any plotters backend. Private: the public entry
/// points are [`render_allan`] and [`render_sweep`].
pub(crate) trait Figure {
    /// Draw on `root`, which is already filled white.
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), PlotError>;
}

/// Converts plotters' drawing errors into [`PlotError::Backend`].
pub(crate) trait OrPlot<T> {
    /// Map the error.
    fn plot(self) -> Result<T, PlotError>;
}

impl<T, E: std::error::Error + Send + Sync> OrPlot<T> for Result<T, DrawingAreaErrorKind<E>> {
    fn plot(self) -> Result<T, PlotError> {
        self.map_err(|e| PlotError::Backend(e.to_string()))
    }
}

/// Render the Allan-deviation figure.
///
/// `size` is (width, height) in pixels; [`DEFAULT_SIZE`] is 1200 x 800. Text scales with
/// the smaller of width/1200 and height/800.
///
/// # Errors
///
/// [`PlotError::InvalidSize`], [`PlotError::NoData`] (no curves, or a curve without
/// points), [`PlotError::InvalidValue`] (tau or deviation not finite and positive, a
/// confidence bound not finite, negative, or on the wrong side of the deviation),
/// [`PlotError::InvalidParameter`] (model coefficient not finite, no coefficient at all,
/// fit range not 0 < start <= end), [`PlotError::UnitMismatch`], and the rare
/// [`PlotError::Backend`] / [`PlotError::PngEncode`] / [`PlotError::Font`].
pub fn render_allan(
    fig: &AllanFigure,
    format: Format,
    size: (u32, u32),
) -> Result<Vec<u8>, PlotError> {
    let prepared = allan::Prepared::new(fig)?;
    render(&prepared, format, size)
}

/// Render the a1-versus-1/P figure, one panel per campaign.
///
/// # Errors
///
/// [`PlotError::InvalidSize`], [`PlotError::NoData`] (no campaigns, or a campaign
/// without points), [`PlotError::InvalidValue`] (1/P not finite and positive, a1 not
/// finite), [`PlotError::InvalidParameter`] (b0 or b1 not finite), and the rare
/// [`PlotError::Backend`] / [`PlotError::PngEncode`] / [`PlotError::Font`].
pub fn render_sweep(
    fig: &SweepFigure,
    format: Format,
    size: (u32, u32),
) -> Result<Vec<u8>, PlotError> {
    let prepared = sweep::Prepared::new(fig)?;
    render(&prepared, format, size)
}

/// Render a gyro's trend across campaigns: b0 and b1 against the campaign date, with
/// one-standard-error bars.
///
/// # Errors
///
/// [`PlotError::InvalidSize`], [`PlotError::NoData`] (no campaigns),
/// [`PlotError::InvalidValue`] (a year, value or standard error not finite), and the rare
/// [`PlotError::Backend`] / [`PlotError::PngEncode`] / [`PlotError::Font`].
pub fn render_trend(
    fig: &TrendFigure,
    format: Format,
    size: (u32, u32),
) -> Result<Vec<u8>, PlotError> {
    let prepared = trend::Prepared::new(fig)?;
    render(&prepared, format, size)
}

/// Render the test plan's figure: each term's relative error against the record length,
/// the requested error dashed, each term's planned length marked on it.
///
/// # Errors
///
/// [`PlotError::InvalidSize`], [`PlotError::NoData`] (no point at all),
/// [`PlotError::InvalidValue`] (a length or error not finite and positive),
/// [`PlotError::InvalidParameter`] (requested error or confidence outside (0, 1)), and
/// the rare [`PlotError::Backend`] / [`PlotError::PngEncode`] / [`PlotError::Font`].
pub fn render_plan(
    fig: &PlanFigure,
    format: Format,
    size: (u32, u32),
) -> Result<Vec<u8>, PlotError> {
    let prepared = plan::Prepared::new(fig)?;
    render(&prepared, format, size)
}

/// Render the dynamic Allan deviation as a heat map: window centre across, tau up, the
/// deviation's colour on a log scale with its colour bar, the warm-up's end dashed.
///
/// # Errors
///
/// [`PlotError::InvalidSize`], [`PlotError::NoData`] (no window, tau or value),
/// [`PlotError::InvalidValue`] (taus or centres not increasing and finite, a deviation
/// neither NaN nor finite and positive), [`PlotError::InvalidParameter`] (rows not one per
/// window and tau), and the rare [`PlotError::Backend`] / [`PlotError::PngEncode`] /
/// [`PlotError::Font`].
pub fn render_davar(
    fig: &DavarFigure,
    format: Format,
    size: (u32, u32),
) -> Result<Vec<u8>, PlotError> {
    let prepared = davar::Prepared::new(fig)?;
    render(&prepared, format, size)
}

fn check_size((width, height): (u32, u32)) -> Result<(), PlotError> {
    let ok = |s: u32| (MIN_SIDE..=MAX_SIDE).contains(&s);
    if ok(width) && ok(height) {
        Ok(())
    } else {
        Err(PlotError::InvalidSize { width, height })
    }
}

fn render<F: Figure>(fig: &F, format: Format, size: (u32, u32)) -> Result<Vec<u8>, PlotError> {
    check_size(size)?;
    font::ensure_registered()?;
    match format {
        Format::Svg => {
            let mut out = String::new();
            {
                let root = SVGBackend::with_string(&mut out, size).into_drawing_area();
                root.fill(&WHITE).plot()?;
                fig.draw(&root)?;
                root.present().plot()?;
            }
            Ok(out.into_bytes())
        }
        Format::Png => {
            let (w, h) = size;
            // Sizes are checked above, so this neither overflows nor gets huge.
            let mut buf = vec![0u8; w as usize * h as usize * 3];
            {
                let root = BitMapBackend::with_buffer(&mut buf, size).into_drawing_area();
                root.fill(&WHITE).plot()?;
                fig.draw(&root)?;
                root.present().plot()?;
            }
            encode_png(&buf, size)
        }
    }
}

fn encode_png(rgb: &[u8], (w, h): (u32, u32)) -> Result<Vec<u8>, PlotError> {
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, w, h);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let mut writer = enc
            .write_header()
            .map_err(|e| PlotError::PngEncode(e.to_string()))?;
        writer
            .write_image_data(rgb)
            .map_err(|e| PlotError::PngEncode(e.to_string()))?;
        writer
            .finish()
            .map_err(|e| PlotError::PngEncode(e.to_string()))?;
    }
    Ok(out)
}
