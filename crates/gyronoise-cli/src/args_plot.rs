//! Arguments of `gyronoise plot …`, `gyronoise report` and the `--plot` flags (first
//! stage), and their checks (second stage): a figure's path, format and size are checked
//! before any data are read, so a typo costs nothing.

use crate::args::{FitFlags, ReadArgs, TauArgs};
use anyhow::Result;
use clap::{Args, Subcommand};
use gyronoise_plot::{Format, DEFAULT_SIZE, MAX_SIDE, MIN_SIDE};
use std::path::{Path, PathBuf};

/// `--plot FILE [--size WxH]` on `allan`, `fit` and `sweep`.
#[derive(Debug, Args, Clone, Default)]
pub struct PlotFlags {
    /// Also draw the figure to FILE (.svg or .png, by extension; written atomically).
    #[arg(long, value_name = "FILE")]
    pub plot: Option<PathBuf>,
    /// Figure size in pixels, WIDTHxHEIGHT (default 1200x800).
    #[arg(long, value_name = "WxH", requires = "plot")]
    pub size: Option<String>,
}

impl PlotFlags {
    /// The checked figure target, when `--plot` was given.
    pub fn target(&self) -> Result<Option<PlotTarget>> {
        self.plot
            .as_deref()
            .map(|p| PlotTarget::new(p, "--plot", self.size.as_deref()))
            .transpose()
    }
}

/// Where and how a figure is written.
#[derive(Debug, Clone, PartialEq)]
pub struct PlotTarget {
    /// The output file.
    pub path: PathBuf,
    /// SVG or PNG, from the file's extension.
    pub format: Format,
    /// Width and height in pixels.
    pub size: (u32, u32),
}

impl PlotTarget {
    /// Checks the path's extension (naming `flag` on error) and parses the size.
    pub fn new(path: &Path, flag: &'static str, size: Option<&str>) -> Result<Self> {
        let format = Format::from_path(path).map_err(|_| {
            gyronoise::Error::invalid(
                flag,
                path.display(),
                "the figure file name must end in .svg or .png",
            )
        })?;
        let size = match size {
            Some(s) => parse_size(s)?,
            None => DEFAULT_SIZE,
        };
        Ok(PlotTarget {
            path: path.to_path_buf(),
            format,
            size,
        })
    }
}

/// Parses `WIDTHxHEIGHT` (`x` or `X`), each side in [`MIN_SIDE`]..=[`MAX_SIDE`] pixels.
pub fn parse_size(s: &str) -> Result<(u32, u32)> {
    let bad = |why: &str| gyronoise::Error::invalid("--size", s, why);
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or_else(|| bad("give the size as WIDTHxHEIGHT in pixels, e.g. 1200x800"))?;
    let side = |t: &str| -> Result<u32> {
        let v: u32 = t
            .trim()
            .parse()
            .map_err(|_| bad("give the size as WIDTHxHEIGHT in pixels, e.g. 1200x800"))?;
        if !(MIN_SIDE..=MAX_SIDE).contains(&v) {
            return Err(bad(&format!(
                "each side must be {MIN_SIDE} to {MAX_SIDE} pixels"
            ))
            .into());
        }
        Ok(v)
    };
    Ok((side(w)?, side(h)?))
}

/// Where a `plot` subcommand writes its figure.
#[derive(Debug, Args, Clone)]
pub struct FigureOut {
    /// The figure file: .svg or .png (by extension), written atomically.
    #[arg(long, short = 'o', value_name = "FILE")]
    pub output: PathBuf,
    /// Figure size in pixels, WIDTHxHEIGHT (default 1200x800).
    #[arg(long, value_name = "WxH")]
    pub size: Option<String>,
    /// Title above the figure (default: none).
    #[arg(long)]
    pub title: Option<String>,
}

impl FigureOut {
    /// The checked target.
    pub fn target(&self) -> Result<PlotTarget> {
        PlotTarget::new(&self.output, "--output", self.size.as_deref())
    }
}

/// `gyronoise plot …`: write one figure to a file.
#[derive(Debug, Subcommand)]
pub enum PlotCommand {
    /// Allan deviation of one run on log-log axes; with --fit, the fitted model, each
    /// term's asymptote and the fit's tau range.
    Allan(PlotAllanArgs),
    /// Allan deviation of every run of a manifest overlaid (or of one campaign).
    AllanSweep(PlotAllanSweepArgs),
    /// a1 against 1/P per campaign with the fitted line a1 = b0 + b1/P, from a sweep
    /// table (CSV) or a manifest (TOML).
    Sweep(PlotSweepArgs),
}

/// `gyronoise plot allan`.
#[derive(Debug, Args)]
pub struct PlotAllanArgs {
    /// How to read the run.
    #[command(flatten)]
    pub read: ReadArgs,
    /// The tau grid.
    #[command(flatten)]
    pub tau: TauArgs,
    /// Fit the noise model (eq. 1) and draw it.
    #[arg(long)]
    pub fit: bool,
    /// The estimator and, with --fit, the fit.
    #[command(flatten)]
    pub fit_flags: FitFlags,
    /// The figure.
    #[command(flatten)]
    pub fig: FigureOut,
}

/// `gyronoise plot allan-sweep`.
#[derive(Debug, Args)]
pub struct PlotAllanSweepArgs {
    /// The TOML manifest.
    pub manifest: PathBuf,
    /// Only this campaign's runs.
    #[arg(long)]
    pub campaign: Option<String>,
    /// The tau grid.
    #[command(flatten)]
    pub tau: TauArgs,
    /// The estimator (and the per-run fit, which the analysis of a manifest runs).
    #[command(flatten)]
    pub fit: FitFlags,
    /// The figure.
    #[command(flatten)]
    pub fig: FigureOut,
}

/// `gyronoise plot sweep`.
#[derive(Debug, Args)]
pub struct PlotSweepArgs {
    /// A CSV table (campaign,current_ma,intensity,a1) or a TOML manifest (by extension .toml).
    pub input: PathBuf,
    /// Weight each run by 1/stderr(a1)^2 (manifests, or a table with an a1_stderr column).
    #[arg(long)]
    pub weight_by_a1: bool,
    /// The tau grid (manifests).
    #[command(flatten)]
    pub tau: TauArgs,
    /// The per-run fit (manifests).
    #[command(flatten)]
    pub fit: FitFlags,
    /// The figure.
    #[command(flatten)]
    pub fig: FigureOut,
}

/// `gyronoise report`.
#[derive(Debug, Args)]
pub struct ReportArgs {
    /// The TOML manifest.
    pub manifest: PathBuf,
    /// Write the HTML to this file (atomically) instead of standard output.
    #[arg(long, short = 'o', value_name = "FILE")]
    pub output: Option<PathBuf>,
    /// The report's title (default: "gyronoise report: " and the manifest's name).
    #[arg(long)]
    pub title: Option<String>,
    /// Leave the generation time out, so the same inputs give the same bytes (the time
    /// shown is otherwise now, or SOURCE_DATE_EPOCH when that is set).
    #[arg(long)]
    pub no_timestamp: bool,
    /// Weight each run by 1/stderr(a1)^2 in the sweep.
    #[arg(long)]
    pub weight_by_a1: bool,
    /// The tau grid.
    #[command(flatten)]
    pub tau: TauArgs,
    /// The per-run fit.
    #[command(flatten)]
    pub fit: FitFlags,
    /// Add a section with this gyro's trend across the campaigns of the results store.
    #[arg(long, value_name = "SERIAL")]
    pub gyro: Option<String>,
    /// The results store for --gyro (default: as for `gyronoise store`).
    #[arg(long, value_name = "FILE", requires = "gyro")]
    pub store: Option<std::path::PathBuf>,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes() {
        assert_eq!(parse_size("800x600").unwrap(), (800, 600));
        assert_eq!(parse_size("1200X800").unwrap(), (1200, 800));
        for bad in [
            "10x",
            "x10",
            "800",
            "800x600x2",
            "-800x600",
            "100x100",
            "9000x800",
        ] {
            let e = parse_size(bad).unwrap_err().to_string();
            assert!(e.contains("--size") && e.contains(bad), "{bad}: {e}");
        }
    }

    #[test]
    fn extensions() {
        let t = PlotTarget::new(Path::new("a/b.PNG"), "--plot", None).unwrap();
        assert_eq!((t.format, t.size), (Format::Png, DEFAULT_SIZE));
        let e = PlotTarget::new(Path::new("b.pdf"), "--plot", None)
            .unwrap_err()
            .to_string();
        assert!(e.contains("--plot") && e.contains("b.pdf"), "{e}");
    }
}
