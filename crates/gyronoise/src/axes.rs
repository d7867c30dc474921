//! Several axes of one text log in one read: the columns a user names, or every column
//! but the clock's, each as a [`Series`], with the sampling clock from a time column
//! when the log has one ([`crate::timebase`]).
//!
//! A three-axis gyro log is one file: reading it once per axis would parse it three
//! times, and an axis's name (its header) belongs in the results beside its numbers.

use std::path::Path;
use std::str::FromStr;

use crate::error::{Error, Param, Result};
use crate::read::{layout, read_columns, read_table, Column, Format, InputKind, ReadOptions};
use crate::series::Series;
use crate::timebase::TimeBase;

/// Which columns of a table are the axes.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum AxisSelection {
    /// These columns, in this order.
    Columns(Vec<Column>),
    /// Every column but the time column.
    All,
}

impl FromStr for AxisSelection {
    type Err = Error;
    /// `all`, or a comma list of 1-based indices and header names (`gx,gy,gz`, `2,3,4`).
    fn from_str(s: &str) -> Result<Self> {
        if s.trim().eq_ignore_ascii_case("all") {
            return Ok(AxisSelection::All);
        }
        let mut cols: Vec<Column> = Vec::new();
        for part in s.split(',') {
            let c: Column = part.parse().map_err(|_| {
                Error::invalid(
                    Param::Columns,
                    s,
                    "give 1-based indices or header names separated by commas, or all",
                )
            })?;
            if cols.contains(&c) {
                return Err(Error::invalid(
                    Param::Columns,
                    s,
                    &format!("column {c} is named twice"),
                ));
            }
            cols.push(c);
        }
        Ok(AxisSelection::Columns(cols))
    }
}

/// A time column: where the sampling clock comes from.
#[derive(Debug, Clone, PartialEq)]
pub struct TimeColumn {
    /// The column.
    pub column: Column,
    /// Seconds per unit of its values (1e-9 for nanoseconds).
    pub seconds_per_unit: f64,
}

/// One axis of a log.
#[derive(Debug, Clone)]
pub struct Axis {
    /// Its name: the header's, or `column K` for a table without a header.
    pub name: String,
    /// Its samples.
    pub series: Series,
}

/// The axes of a log and, when they came from a time column, its clock.
#[derive(Debug, Clone)]
pub struct Axes {
    /// The axes, in the order asked for.
    pub axes: Vec<Axis>,
    /// The clock read from the time column (`None`: `opts.tau0_s` was used).
    pub clock: Option<TimeBase>,
    /// The line of the first sample after each of the clock's gaps.
    pub gap_lines: Vec<u64>,
}

impl Axes {
    /// The pointed refusal of the clock's first gap, for an analysis (`what`, such as an
    /// estimator's name) that needs a gap-free record.
    ///
    /// # Errors
    /// [`Error::BadTimestamps`] naming the line after the first gap.
    pub fn refuse_gaps(&self, what: &str, source_name: &str) -> Result<()> {
        let Some(clock) = &self.clock else {
            return Ok(());
        };
        let line = |k: usize| {
            clock.gaps.iter().position(|g| g.index == k).map_or_else(
                || format!("sample {}", k + 1),
                |j| format!("line {}", self.gap_lines[j]),
            )
        };
        clock.refuse_gaps(what, source_name, &line)
    }
}

/// Reads the axes `select` of the log at `path` in one pass. Without `time`, every axis
/// has the interval `opts.tau0_s`; with it, the interval is the time column's (its mean
/// regular step, [`TimeBase::from_times`]) and its gaps become missing samples when
/// `opts.allow_gaps` (for the gap-tolerant estimator), or are refused naming the line
/// after the first gap ([`TimeBase::refuse_gaps`]). `opts.column` is ignored.
///
/// # Errors
/// As [`read_columns`] and [`crate::read::read_table`]; [`Error::InvalidParameter`]
/// naming [`Param::Columns`] for `all` on standard input or a pipe (whose header cannot
/// be read ahead), for an empty selection, or for a column that is the time column;
/// naming [`Param::TimeColumn`] for a time column with binary or angle input;
/// [`Error::BadTimestamps`] for times that repeat or go back, and for a gap unless
/// `opts.allow_gaps`.
pub fn read_axes(
    path: &Path,
    opts: &ReadOptions,
    select: &AxisSelection,
    time: Option<&TimeColumn>,
    progress: Option<crate::read::Progress>,
) -> Result<Axes> {
    opts.validate()?;
    if opts.format != Format::Text {
        if time.is_some() {
            return Err(Error::invalid(
                Param::TimeColumn,
                "",
                "a binary file holds one column of samples: a time column is for text tables",
            ));
        }
        let cols = match select {
            AxisSelection::All => vec![Column::Index(1)],
            AxisSelection::Columns(c) => c.clone(),
        };
        let series = read_columns(path, opts, &cols, progress)?;
        return Ok(Axes {
            axes: series
                .into_iter()
                .zip(&cols)
                .map(|(series, c)| Axis {
                    name: c.to_string().trim_matches('"').to_string(),
                    series,
                })
                .collect(),
            clock: None,
            gap_lines: Vec::new(),
        });
    }
    // The header is read ahead only from a file, which can be opened twice.
    let rereadable = if path == Path::new("-") {
        false
    } else {
        // A missing file is said as such, not as a pipe that cannot be read ahead.
        std::fs::metadata(path)
            .map_err(|source| Error::Io {
                path: path.to_path_buf(),
                source,
            })?
            .is_file()
    };
    let layout = if rereadable {
        Some(layout(path, opts.decimal_comma)?)
    } else {
        None
    };
    let time_index = match (time, &layout) {
        (Some(t), Some(l)) => l.index(&t.column),
        _ => None,
    };
    let cols: Vec<Column> =
        match (select, &layout) {
            (AxisSelection::All, Some(l)) => (1..=l.n_columns)
                .filter(|&i| Some(i) != time_index)
                .map(Column::Index)
                .collect(),
            (AxisSelection::All, None) => return Err(Error::invalid(
                Param::Columns,
                "all",
                "standard input and pipes cannot be read ahead for their header: name the columns",
            )),
            (AxisSelection::Columns(c), _) => c.clone(),
        };
    if cols.is_empty() {
        return Err(Error::invalid(
            Param::Columns,
            "all",
            "the table has no column besides the time column",
        ));
    }
    if let (Some(t), Some(l)) = (time, &layout) {
        for c in &cols {
            if c == &t.column || (time_index.is_some() && l.index(c) == time_index) {
                return Err(Error::invalid(
                    Param::Columns,
                    c.to_string(),
                    "that is the time column",
                ));
            }
        }
    }
    let name = |c: &Column| match (c, &layout) {
        (Column::Name(n), _) => n.clone(),
        (Column::Index(i), Some(l)) => l.name(*i),
        (Column::Index(i), None) => format!("column {i}"),
    };
    let names: Vec<String> = cols.iter().map(name).collect();
    let Some(t) = time else {
        let series = read_columns(path, opts, &cols, progress)?;
        return Ok(Axes {
            axes: names
                .into_iter()
                .zip(series)
                .map(|(name, series)| Axis { name, series })
                .collect(),
            clock: None,
            gap_lines: Vec::new(),
        });
    };
    if matches!(opts.input, InputKind::Angle(_)) {
        return Err(Error::invalid(
            Param::TimeColumn,
            t.column.to_string(),
            "an angle log is read on its nominal interval (tau0): a time column is for \
             rate or counts samples",
        ));
    }
    if !(t.seconds_per_unit.is_finite() && t.seconds_per_unit > 0.0) {
        return Err(Error::invalid(
            Param::TimeUnit,
            t.seconds_per_unit,
            "seconds per unit must be positive",
        ));
    }
    let mut all = vec![t.column.clone()];
    all.extend(cols.iter().cloned());
    let table = read_table(path, &all, opts.decimal_comma)?;
    let lines = table.lines;
    let mut columns = table.columns.into_iter();
    let times = columns.next().expect("the time column is read");
    let source = path.display().to_string();
    let clock = TimeBase::from_time_column(times, t.seconds_per_unit, &source, &lines)?;
    let line = |k: usize| format!("line {}", lines[k]);
    if !opts.allow_gaps {
        clock.refuse_gaps("this analysis", &source, &line)?;
    }
    let gap_lines = clock.gaps.iter().map(|g| lines[g.index]).collect();
    let unit = opts.input.series_unit();
    // The reader's per-sample angle factor for this interval, as a factor per unit of
    // time (TimeBase::series multiplies by tau0 again).
    let scale = opts.input.angle_factor(clock.tau0_s) / clock.tau0_s;
    let mut axes = Vec::with_capacity(cols.len());
    for (name, values) in names.into_iter().zip(columns) {
        let series = clock.series(&values, scale, unit)?;
        axes.push(Axis { name, series });
    }
    Ok(Axes {
        axes,
        clock: Some(clock),
        gap_lines,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::units::RateUnit;

    fn opts(tau0_s: f64) -> ReadOptions {
        ReadOptions {
            format: Format::Text,
            input: InputKind::Rate(RateUnit::DegPerHour),
            tau0_s,
            column: Column::Index(1),
            allow_gaps: true,
            decimal_comma: false,
        }
    }

    fn write(text: &str) -> (tempfile::TempDir, std::path::PathBuf) {
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("log.csv");
        std::fs::write(&p, text).unwrap();
        (d, p)
    }

    #[test]
    fn selection_parses_lists_and_all() {
        assert_eq!("all".parse::<AxisSelection>().unwrap(), AxisSelection::All);
        assert_eq!(
            "gx,2".parse::<AxisSelection>().unwrap(),
            AxisSelection::Columns(vec![Column::Name("gx".into()), Column::Index(2)])
        );
        assert!("gx,gx".parse::<AxisSelection>().is_err());
        assert!("gx,,gy".parse::<AxisSelection>().is_err());
        assert!("0".parse::<AxisSelection>().is_err());
    }

    #[test]
    fn all_columns_but_the_clock_with_their_header_names() {
        let (_d, p) = write("t,gx,gy\n0,1,10\n0.5,2,20\n1.0,3,30\n1.5,4,40\n");
        let tc = TimeColumn {
            column: Column::Name("t".into()),
            seconds_per_unit: 1.0,
        };
        let a = read_axes(&p, &opts(1.0), &AxisSelection::All, Some(&tc), None).unwrap();
        let names: Vec<&str> = a.axes.iter().map(|x| x.name.as_str()).collect();
        assert_eq!(names, ["gx", "gy"]);
        let clock = a.clock.unwrap();
        assert_eq!(clock.tau0_s, 0.5);
        assert_eq!(a.axes[1].series.tau0_s(), 0.5);
        let r: Vec<f64> = a.axes[1].series.rates().collect();
        assert_eq!(r, [10.0, 20.0, 30.0, 40.0]);
    }

    #[test]
    fn without_a_clock_the_nominal_interval_and_index_names() {
        let (_d, p) = write("1 10\n2 20\n3 30\n");
        let a = read_axes(&p, &opts(2.0), &AxisSelection::All, None, None).unwrap();
        let names: Vec<&str> = a.axes.iter().map(|x| x.name.as_str()).collect();
        assert_eq!(names, ["column 1", "column 2"]);
        assert!(a.clock.is_none());
        assert_eq!(a.axes[0].series.tau0_s(), 2.0);
        let r: Vec<f64> = a.axes[1].series.rates().collect();
        assert_eq!(r, [10.0, 20.0, 30.0]);
    }

    #[test]
    fn a_gap_in_the_clock_becomes_missing_samples() {
        let (_d, p) = write("t,g\n0,1\n1,2\n2,3\n5,4\n6,5\n");
        let tc = TimeColumn {
            column: Column::Index(1),
            seconds_per_unit: 1.0,
        };
        let sel = AxisSelection::Columns(vec![Column::Name("g".into())]);
        let a = read_axes(&p, &opts(1.0), &sel, Some(&tc), None).unwrap();
        let clock = a.clock.unwrap();
        assert_eq!(clock.gaps.len(), 1);
        assert_eq!(clock.n_missing(), 2);
        assert_eq!(a.axes[0].series.n_missing(), 2);
    }

    #[test]
    fn refusals_name_what_is_wrong() {
        let (_d, p) = write("t,g\n0,1\n1,2\n1,3\n");
        let tc = TimeColumn {
            column: Column::Name("t".into()),
            seconds_per_unit: 1.0,
        };
        let e = read_axes(&p, &opts(1.0), &AxisSelection::All, Some(&tc), None).unwrap_err();
        assert!(matches!(e, Error::BadTimestamps { .. }), "{e}");
        assert!(e.to_string().contains("line 4"), "{e}");
        let sel = AxisSelection::Columns(vec![Column::Name("t".into())]);
        let e = read_axes(&p, &opts(1.0), &sel, Some(&tc), None).unwrap_err();
        assert!(e.to_string().contains("time column"), "{e}");
        let mut angle = opts(1.0);
        angle.input = InputKind::Angle(crate::units::AngleUnit::Deg);
        let e = read_axes(&p, &angle, &AxisSelection::All, Some(&tc), None).unwrap_err();
        assert!(
            matches!(
                e,
                Error::InvalidParameter {
                    param: Param::TimeColumn,
                    ..
                }
            ),
            "{e}"
        );
        let (_d2, p2) = write("t,g\n0,1\n1,2,5\n");
        let e = read_axes(&p2, &opts(1.0), &AxisSelection::All, Some(&tc), None).unwrap_err();
        assert!(matches!(e, Error::RaggedRow { .. }), "{e}");
    }
}
