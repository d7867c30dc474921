//! `gyronoise allan --taus all`: the curve computed, annotated and written a chunk of
//! points at a time ([`gyronoise::stream`]), so that the command's memory stays within
//! about twice the angle array however many points the grid has (`N/2` for OAVAR: at
//! `N = 1e7` the points alone took ten times the angle array, their rendered table
//! more).
//!
//! The output is byte for byte what [`render::allan`] prints for the whole curve
//! (tested for every style, annotated or not, with and without outliers):
//!
//! - JSON and CSV rows are written as they come (to standard output, or into the
//!   temporary file of [`gyronoise::output::SafeFile`], renamed over the target once
//!   complete). A CSV has the confidence columns when some point has an edf: until the
//!   first such point the rows wait in an unnamed temporary file (in practice the first
//!   point has one, or the estimator has no edf and the question does not arise).
//! - The table's columns are as wide as their widest cell, known only at the end: the
//!   unpadded rows go to an unnamed temporary file (in `TMPDIR`, about the size of the
//!   table, removed by the system when the command ends however it ends) and are laid
//!   out from there. `--csv` and `--json` need no such file.
//!
//! The figure (`--plot`) of a streamed curve is drawn from the first point at or above
//! each of [`FIGURE_PER_DECADE`] log-spaced factors per decade, and from the last point
//! (every point below `m = 217`, where the factors are closer than 1 apart; about 2 400
//! points at `N = 1e7`): a figure cannot show more, and the whole curve would have to
//! be held for it.

use crate::args_shared::OutputArgs;
use crate::hiargs::Allan;
use crate::output::{results_then_figure, style};
use crate::plot_cmd;
use crate::render::{self, num, push_sci, Screened, SortedPoint, Style};
use anyhow::{Context, Result};
use gyronoise::analysis::{run_streamed, AnalysisRequest, StreamedHead};
use gyronoise::{Curve, CurvePoint, Series};
use std::fmt::Write as _;
use std::fs::File;
use std::io::{BufRead, BufReader, BufWriter, Seek, Write};
use std::path::{Path, PathBuf};

/// Log-spaced factors per decade whose points a streamed curve's figure keeps.
pub const FIGURE_PER_DECADE: f64 = 500.0;

/// The columns of the Allan table and CSV; the last four only when some point has an edf.
const HEADERS: [&str; 9] = [
    "m",
    "tau_s",
    "variance",
    "deviation",
    "n_terms",
    "edf",
    "alpha",
    "ci_low",
    "ci_high",
];

/// Points formatted per parallel block.
const BLOCK: usize = 1024;

/// `allan` on a grid whose curve is not held whole (see the module documentation): the
/// library's streamed analysis ([`gyronoise::analysis::run_streamed`]) of `series` as
/// read, `o` the checked options, `out` where the results go, `source` the input as
/// given.
///
/// # Errors
/// Those of the analysis (before anything is written) and of the output.
pub fn allan_streamed(series: Series, o: &Allan, out: &OutputArgs, source: &Path) -> Result<()> {
    return_large_blocks();
    let src = source.display().to_string();
    // The notes are said, and the output begun, once the analysis has passed its checks
    // (as when the curve is computed first): at the first chunk, or at the end when the
    // grid has no point.
    let begin = |head: &StreamedHead| -> Result<(Writer, Option<Decimated>)> {
        crate::say_warnings(&head.warnings, &head.outliers, false, None);
        let mut w = Writer::new(style(out), out.output.as_deref(), head.intervals);
        w.begin(
            &head.curve,
            Some((&head.outliers, head.outlier_policy)),
            &src,
        )?;
        let figure = o.plot.as_ref().map(|_| Decimated::new(head.curve.clone()));
        Ok((w, figure))
    };
    let mut begun: Option<(Writer, Option<Decimated>)> = None;
    let streamed = run_streamed(series, &o.request, |head, points| {
        if begun.is_none() {
            begun = Some(begin(head)?);
        }
        let (w, figure) = begun.as_mut().expect("begun just above");
        if let Some(d) = figure.as_mut() {
            d.keep(points);
        }
        w.points(points)
    });
    // The output is finished before the figure is drawn, as for a whole curve.
    let (written, figure) = match streamed {
        Err(e) => (Err(e), None),
        Ok(head) => match begun.map_or_else(|| begin(&head), Ok) {
            Ok((w, figure)) => (w.finish(), figure),
            Err(e) => (Err(e), None),
        },
    };
    results_then_figure(written, || match figure {
        Some(d) => plot_cmd::plot_allan(o.plot.as_ref(), &d.finish(), None, &src),
        None => Ok(()),
    })
}

/// The points of the streamed analysis of `series` as `req` asks (see the module
/// documentation) that a figure shows: `plot allan --taus all` in the memory of
/// `allan --taus all`, its outliers screened as `allan`'s are; its warnings said as
/// [`crate::analyse`] says them (prefixed by `axis` for one of several axes).
///
/// # Errors
/// Those of the analysis.
pub fn figure_curve(series: Series, req: &AnalysisRequest, axis: Option<&str>) -> Result<Curve> {
    return_large_blocks();
    let mut d: Option<Decimated> = None;
    let head = run_streamed(series, req, |head, points| {
        d.get_or_insert_with(|| Decimated::new(head.curve.clone()))
            .keep(points);
        Ok::<(), anyhow::Error>(())
    })?;
    crate::say_warnings(&head.warnings, &head.outliers, false, axis);
    Ok(d.unwrap_or_else(|| Decimated::new(head.curve)).finish())
}

/// Makes the allocator give blocks of 128 KiB and more back to the system as soon as
/// they are freed. glibc otherwise raises its threshold for that to the largest block
/// freed so far (up to 32 MiB), and the estimator's megabyte-sized buffers, made and
/// freed band after band, then come from the heap and fragment it: measured at
/// N = 1e7, 202 MB of resident memory instead of 166 MB (the angle array is 76 MB).
fn return_large_blocks() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: `mallopt` only sets one of the allocator's parameters (a fixed threshold
    // in bytes); it is safe to call at any time from any thread.
    unsafe {
        libc::mallopt(libc::M_MMAP_THRESHOLD, 128 << 10);
    }
}

/// The points a streamed curve's figure is drawn from (see the module documentation),
/// and always the curve's last point (its longest tau).
struct Decimated {
    curve: Curve,
    /// The exponent `k` of the next factor kept, `10^(k / FIGURE_PER_DECADE)`.
    next: f64,
    /// The last point seen, when it was not kept.
    last: Option<CurvePoint>,
}

impl Decimated {
    fn new(curve: Curve) -> Self {
        Decimated {
            curve,
            next: 0.0,
            last: None,
        }
    }

    fn keep(&mut self, points: &[CurvePoint]) {
        for p in points {
            if p.m as f64 >= 10f64.powf(self.next / FIGURE_PER_DECADE) {
                self.curve.points.push(p.clone());
                self.last = None;
                while 10f64.powf(self.next / FIGURE_PER_DECADE) <= p.m as f64 {
                    self.next += 1.0;
                }
            } else {
                self.last = Some(p.clone());
            }
        }
    }

    /// The curve of the kept points.
    fn finish(mut self) -> Curve {
        self.curve.points.extend(self.last.take());
        self.curve
    }
}

/// An unnamed temporary file of lines, written once and read back once.
struct Spool(BufWriter<File>);

impl Spool {
    fn new() -> Result<Self> {
        let f = tempfile::tempfile().with_context(|| {
            format!(
                "creating a temporary file in {} for the table",
                std::env::temp_dir().display()
            )
        })?;
        Ok(Spool(BufWriter::with_capacity(1 << 20, f)))
    }

    fn write(&mut self, text: &str) -> Result<()> {
        self.0
            .write_all(text.as_bytes())
            .context("writing the table's temporary file")
    }

    fn lines(self) -> Result<impl BufRead> {
        let mut f = self
            .0
            .into_inner()
            .map_err(|e| e.into_error())
            .context("writing the table's temporary file")?;
        f.rewind().context("reading the table's temporary file")?;
        Ok(BufReader::with_capacity(1 << 20, f))
    }
}

/// Standard output, or a file written atomically.
enum Out {
    Stdout(std::io::StdoutLock<'static>),
    File(BufWriter<gyronoise::output::SafeFile>, PathBuf),
}

impl Out {
    fn open(path: Option<&Path>) -> Result<Out> {
        Ok(match path {
            None => Out::Stdout(std::io::stdout().lock()),
            Some(p) => Out::File(
                BufWriter::with_capacity(1 << 20, gyronoise::output::SafeFile::create(p)?),
                p.to_path_buf(),
            ),
        })
    }

    fn write(&mut self, text: &str) -> Result<()> {
        match self {
            Out::Stdout(s) => s.write_all(text.as_bytes())?,
            Out::File(f, p) => {
                f.write_all(text.as_bytes())
                    .map_err(|source| gyronoise::Error::Io {
                        path: p.clone(),
                        source,
                    })?
            }
        }
        Ok(())
    }

    fn finish(self) -> Result<()> {
        match self {
            Out::Stdout(mut s) => s.flush()?,
            Out::File(f, p) => {
                let f = f.into_inner().map_err(|e| gyronoise::Error::Io {
                    path: p,
                    source: e.into_error(),
                })?;
                f.commit()?;
            }
        }
        Ok(())
    }
}

/// The output of one streamed curve, in one of the three styles.
struct Writer {
    style: Style,
    path: Option<PathBuf>,
    out: Option<Out>,
    begun: bool,
    /// Whether some point has an edf (the confidence columns), once known.
    has_ci: Option<bool>,
    /// Rows not written yet: the whole table (its widths are known at the end), CSV
    /// rows until `has_ci` is known.
    spool: Option<Spool>,
    /// The table's column widths so far (from the headers).
    widths: [usize; 9],
    table_head: String,
    /// JSON: what follows the points, and whether a point was written.
    json_tail: String,
    json_any: bool,
    buf: String,
}

impl Writer {
    fn new(style: Style, path: Option<&Path>, annotated: bool) -> Self {
        Writer {
            style,
            path: path.map(Path::to_path_buf),
            out: None,
            begun: false,
            has_ci: (!annotated).then_some(false),
            spool: None,
            widths: HEADERS.map(str::len),
            table_head: String::new(),
            json_tail: String::new(),
            json_any: false,
            buf: String::new(),
        }
    }

    /// Opens the output and writes what comes before the points.
    fn begin(&mut self, head: &Curve, screened: Screened, src: &str) -> Result<()> {
        self.begun = true;
        let mut out = Out::open(self.path.as_deref())?;
        match self.style {
            Style::Table => {
                // The lines above the table, as the renderer prints them.
                let text = render::allan(head, screened, src, Style::Table);
                self.table_head = text
                    .split_inclusive('\n')
                    .take_while(|l| l.starts_with('#'))
                    .collect();
                self.spool = Some(Spool::new()?);
            }
            Style::Csv => {
                if self.has_ci == Some(false) {
                    out.write(&csv_header(false))?;
                } else {
                    self.spool = Some(Spool::new()?);
                }
            }
            Style::Json => {
                let text = render::allan(head, screened, src, Style::Json);
                let at = text
                    .find("\"points\": []")
                    .expect("the JSON of a curve has its points");
                let open = at + "\"points\": [".len();
                out.write(&text[..open])?;
                self.json_tail = text[open + 1..].to_string();
            }
        }
        self.out = Some(out);
        Ok(())
    }

    /// Writes (or spools) the next points.
    fn points(&mut self, points: &[CurvePoint]) -> Result<()> {
        let out = self.out.as_mut().expect("begun");
        match self.style {
            Style::Table => {
                let (text, widths) = table_rows(points);
                for (w, c) in self.widths.iter_mut().zip(widths) {
                    *w = (*w).max(c);
                }
                if self.has_ci != Some(true) && points.iter().any(|p| p.edf.is_some()) {
                    self.has_ci = Some(true);
                }
                self.spool.as_mut().expect("a table spools").write(&text)?;
            }
            Style::Csv => {
                if self.has_ci.is_none() && points.iter().any(|p| p.edf.is_some()) {
                    // The confidence columns are there: the header, the rows that
                    // waited, and from now on the rows as they come.
                    self.has_ci = Some(true);
                    out.write(&csv_header(true))?;
                    let spool = self.spool.take().expect("rows waited");
                    copy_lines(spool, out, |l, _| l.to_string())?;
                }
                self.buf.clear();
                render::push_allan_csv_rows(points, self.has_ci.unwrap_or(true), &mut self.buf);
                match &mut self.spool {
                    Some(s) => s.write(&self.buf)?,
                    None => out.write(&self.buf)?,
                }
            }
            Style::Json => {
                self.buf.clear();
                for p in points {
                    self.buf
                        .push_str(if self.json_any { ",\n    " } else { "\n    " });
                    self.json_any = true;
                    let v = serde_json::to_string_pretty(&SortedPoint(p))
                        .expect("JSON values serialise");
                    self.buf.push_str(&v.replace('\n', "\n    "));
                }
                out.write(&self.buf)?;
            }
        }
        Ok(())
    }

    /// Writes what was spooled and what comes after the points, and closes the output.
    fn finish(mut self) -> Result<()> {
        let mut out = self.out.take().expect("begun");
        match self.style {
            Style::Table => {
                let cols = if self.has_ci == Some(true) { 9 } else { 5 };
                let w = &self.widths[..cols];
                out.write(&self.table_head)?;
                out.write(&table_line(HEADERS[..cols].iter().copied(), w))?;
                let spool = self.spool.take().expect("a table spools");
                copy_lines(spool, &mut out, |l, _| {
                    table_line(l.split(' ').take(cols), w)
                })?;
            }
            Style::Csv => {
                if let Some(spool) = self.spool.take() {
                    // No point had an edf: the rows without the confidence columns.
                    out.write(&csv_header(false))?;
                    copy_lines(spool, &mut out, |l, _| {
                        let end = l.match_indices(',').nth(4).map_or(l.len(), |(i, _)| i);
                        format!("{}\n", &l[..end])
                    })?;
                }
            }
            Style::Json => {
                if self.json_any {
                    out.write("\n  ]")?;
                } else {
                    out.write("]")?;
                }
                out.write(&self.json_tail)?;
            }
        }
        out.finish()
    }
}

/// Copies the spooled lines (without their newlines) to `out`, each as `f` makes it
/// (with its newline), a block of lines at a time.
fn copy_lines(spool: Spool, out: &mut Out, f: impl Fn(&str, usize) -> String) -> Result<()> {
    let mut text = String::new();
    for (i, line) in spool.lines()?.lines().enumerate() {
        let line = line.context("reading the table's temporary file")?;
        text.push_str(&f(&line, i));
        if text.len() >= 1 << 20 {
            out.write(&text)?;
            text.clear();
        }
    }
    out.write(&text)
}

fn csv_header(has_ci: bool) -> String {
    let cols = if has_ci { 9 } else { 5 };
    let mut s = HEADERS[..cols].join(",");
    s.push('\n');
    s
}

/// A table line: each cell right-aligned to its column's width, two spaces between
/// cells, trailing blanks dropped (as `render::table_of_cells` lays it out).
fn table_line<'a>(cells: impl Iterator<Item = &'a str>, widths: &[usize]) -> String {
    let mut out = String::new();
    for (i, c) in cells.enumerate() {
        if i > 0 {
            out.push_str("  ");
        }
        out.extend(std::iter::repeat_n(' ', widths[i].saturating_sub(c.len())));
        out.push_str(c);
    }
    let kept = out.trim_end().len();
    out.truncate(kept);
    out.push('\n');
    out
}

/// The table's cells of `points`, nine per line separated by single spaces (the
/// confidence cells `-` where missing), and each column's widest cell: as
/// `render::allan` formats them (7 significant digits, `-` for a missing value).
fn table_rows(points: &[CurvePoint]) -> (String, [usize; 9]) {
    use rayon::prelude::*;
    let blocks: Vec<(String, [usize; 9])> = points
        .par_chunks(BLOCK)
        .map(|block| {
            let mut s = String::with_capacity(block.len() * 100);
            let mut widths = [0usize; 9];
            for p in block {
                let mut col = 0;
                let mut cell = |s: &mut String, write: &dyn Fn(&mut String)| {
                    if col > 0 {
                        s.push(' ');
                    }
                    let start = s.len();
                    write(s);
                    widths[col] = widths[col].max(s.len() - start);
                    col += 1;
                };
                let sci = |v: f64| move |s: &mut String| push_sci(s, v, 7);
                let opt_sci = |v: Option<f64>| {
                    move |s: &mut String| match v {
                        Some(v) => push_sci(s, v, 7),
                        None => s.push('-'),
                    }
                };
                cell(&mut s, &|s| write!(s, "{}", p.m).expect("write to String"));
                cell(&mut s, &|s| {
                    write!(s, "{}", p.tau_s).expect("write to String")
                });
                cell(&mut s, &sci(p.variance));
                cell(&mut s, &sci(p.deviation));
                cell(&mut s, &|s| {
                    write!(s, "{}", p.n_terms).expect("write to String")
                });
                cell(&mut s, &|s| match p.edf {
                    Some(v) => s.push_str(&num(v, 4)),
                    None => s.push('-'),
                });
                cell(&mut s, &|s| match p.alpha {
                    Some(a) => write!(s, "{a}").expect("write to String"),
                    None => s.push('-'),
                });
                cell(&mut s, &opt_sci(p.ci_low));
                cell(&mut s, &opt_sci(p.ci_high));
                s.push('\n');
            }
            (s, widths)
        })
        .collect();
    let mut text = String::with_capacity(blocks.iter().map(|b| b.0.len()).sum());
    let mut widths = [0usize; 9];
    for (s, w) in blocks {
        text.push_str(&s);
        for (a, b) in widths.iter_mut().zip(w) {
            *a = (*a).max(b);
        }
    }
    (text, widths)
}

#[cfg(test)]
mod tests {
    use super::*;
    use gyronoise::outliers::OutlierPolicy;
    use gyronoise::{Estimator, SeriesUnit, TauGrid};

    /// `allan_streamed`'s bytes for the curve that `render::allan` prints of the whole
    /// analysis (`allan` on another grid): every style, through a file.
    fn both(series: &Series, policy: OutlierPolicy, estimator: Estimator, bias_correction: bool) {
        let dir = tempfile::tempdir().unwrap();
        let src = Path::new("run.f64");
        for (json, csv) in [(false, false), (false, true), (true, false)] {
            let path = dir.path().join("out.txt");
            let mut args = vec![
                "gyronoise".to_string(),
                "allan".into(),
                src.display().to_string(),
                "--tau0".into(),
                series.tau0_s().to_string(),
                "--taus".into(),
                "all".into(),
                "--confidence".into(),
                "0.9".into(),
                "--estimator".into(),
                estimator.name().into(),
                "--outliers".into(),
                policy.name().into(),
                "-o".into(),
                path.display().to_string(),
            ];
            if bias_correction {
                args.push("--bias-correction".into());
            }
            if json {
                args.push("--json".into());
            }
            if csv {
                args.push("--csv".into());
            }
            let cli = <crate::args::Cli as clap::Parser>::try_parse_from(&args).unwrap();
            let crate::args::Command::Allan(a) = cli.command else {
                unreachable!("an allan command")
            };
            let o = crate::hiargs::allan(&a).unwrap();
            let out = a.out;
            allan_streamed(series.clone(), &o, &out, src).unwrap();
            let got = std::fs::read_to_string(&path).unwrap();
            // The one-shot path of `main`.
            let whole = gyronoise::analysis::run(
                series.clone(),
                gyronoise::InputKind::Rate(gyronoise::RateUnit::DegPerHour),
                &o.request,
            )
            .unwrap();
            let want = render::allan(
                &whole.curve,
                Some((&whole.outliers, policy)),
                &src.display().to_string(),
                style(&out),
            );
            assert!(
                got == want,
                "{estimator:?} json={json} csv={csv}: streamed output differs\n{}\n---\n{}",
                &got[..got.len().min(600)],
                &want[..want.len().min(600)]
            );
        }
    }

    fn white(n: usize, seed: u64) -> Vec<f64> {
        let mut s = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
        (0..n)
            .map(|_| {
                s ^= s << 13;
                s ^= s >> 7;
                s ^= s << 17;
                (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
            })
            .collect()
    }

    #[test]
    fn streamed_output_is_the_rendered_curve() {
        let y = white(9000, 3);
        let s = Series::from_rate(&y, 0.1, SeriesUnit::DegPerHour).unwrap();
        for e in [Estimator::Oavar, Estimator::Mtie, Estimator::Totdev] {
            both(&s, OutlierPolicy::Flag, e, false);
        }
        both(&s, OutlierPolicy::Flag, Estimator::Theo1, true);
        // With outliers: the table's and the JSON's notes, and the cleaned record's curve.
        let mut y2 = y.clone();
        y2[100] += 40.0;
        let s2 = Series::from_rate(&y2, 0.1, SeriesUnit::DegPerHour).unwrap();
        assert!(gyronoise::outliers::detect(&s2).any());
        both(&s2, OutlierPolicy::Flag, Estimator::Oavar, false);
        both(&s2, OutlierPolicy::Remove, Estimator::Oavar, false);
        // Gaps: no confidence columns, CSV rows written as they come.
        let mut y3 = y;
        y3[500] = f64::NAN;
        let s3 = Series::from_rate(&y3, 0.1, SeriesUnit::None).unwrap();
        both(&s3, OutlierPolicy::Keep, Estimator::Oavar, false);
    }

    /// The figure keeps the first point at or above each log-spaced factor.
    #[test]
    fn figure_points_are_log_spaced() {
        let y = white(200_000, 5);
        let s = Series::from_rate(&y, 1.0, SeriesUnit::DegPerHour).unwrap();
        let head = Curve {
            estimator: Estimator::Oavar,
            tau0_s: 1.0,
            n_samples: s.n_samples(),
            unit: s.unit(),
            points: Vec::new(),
        };
        let mut d = Decimated::new(head);
        let c = gyronoise::compute(&s, Estimator::Oavar, &TauGrid::All).unwrap();
        for chunk in c.points.chunks(777) {
            d.keep(chunk);
        }
        let ms: Vec<usize> = d.finish().points.iter().map(|p| p.m).collect();
        assert!(ms.windows(2).all(|w| w[0] < w[1]));
        assert_eq!(&ms[..5], &[1, 2, 3, 4, 5]);
        assert_eq!(*ms.last().unwrap(), 100_000);
        // Every factor below 217, then 500 per decade up to 1e5.
        let want = 217.0 + FIGURE_PER_DECADE * (1e5f64 / 217.0).log10();
        assert!(
            (ms.len() as f64 - want).abs() < 5.0,
            "{} vs {want}",
            ms.len()
        );
    }
}
