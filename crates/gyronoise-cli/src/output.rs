//! Where results go: standard output or a file written atomically, in the style the
//! output flags ask for, and the checks of every output path before a computation starts.

use crate::args_shared::{OutputArgs, PlotTarget};
use crate::render::Style;
use anyhow::Result;
use std::io::Write;
use std::path::Path;

/// Marks a figure that failed after the results were written: the results are safe,
/// so the run ends with 1 (a failure, not bad input) whatever the figure's error.
#[derive(Debug)]
pub struct FigureAfterResults;

impl std::fmt::Display for FigureAfterResults {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("the results were written, but the figure was not")
    }
}

/// Writes the results, then the figure; a figure's failure is reported after the
/// results are safe (see [`FigureAfterResults`]).
pub fn results_then_figure(results: Result<()>, figure: impl FnOnce() -> Result<()>) -> Result<()> {
    results?;
    figure().map_err(|e| e.context(FigureAfterResults))
}

/// Checks every output path before the computation starts.
pub fn check_outputs(out: &OutputArgs, plot: Option<&PlotTarget>, inputs: &[&Path]) -> Result<()> {
    if let Some(o) = &out.output {
        gyronoise::output::check_output(gyronoise::Param::Output, o, inputs)?;
    }
    if let Some(t) = plot {
        gyronoise::output::check_output(gyronoise::Param::Plot, &t.path, inputs)?;
        if let Some(o) = &out.output {
            if gyronoise::output::same_file(o, &t.path) {
                return Err(gyronoise::Error::invalid(
                    gyronoise::Param::Plot,
                    t.path.display(),
                    "the figure and --output are the same file",
                )
                .into());
            }
        }
    }
    Ok(())
}

pub fn style(o: &OutputArgs) -> Style {
    if o.json {
        Style::Json
    } else if o.csv {
        Style::Csv
    } else {
        Style::Table
    }
}

/// Writes to standard output, or to a file through [`gyronoise::output`] (an existing
/// file is never left half-written, a device or a link's target is written in place).
pub fn emit(o: &OutputArgs, text: &str) -> Result<()> {
    match &o.output {
        None => {
            let mut out = std::io::stdout().lock();
            out.write_all(text.as_bytes())?;
            out.flush()?;
            Ok(())
        }
        Some(path) => write_atomic(path, text.as_bytes()),
    }
}

pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    Ok(gyronoise::output::write_file(path, bytes)?)
}
