//! Renderers: each result as a readable table, CSV or JSON. Every renderer returns the
//! bytes to write; nothing here prints.

use gyronoise::model::{ModelFit, NoiseTerm, Term};
use gyronoise::outliers::{OutlierPolicy, OutlierReport};
use gyronoise::sweep::CampaignFit;
use gyronoise::theory::Arw;
use gyronoise::{Curve, CurvePoint, SeriesUnit};
use serde_json::{json, Value};
use std::fmt::Write;

/// Version of the JSON layout; bumped on any incompatible change.
pub const JSON_SCHEMA_VERSION: u32 = gyronoise::json::SCHEMA_VERSION;

/// Output format.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Style {
    /// Aligned text table.
    Table,
    /// Comma-separated values with a header.
    Csv,
    /// JSON.
    Json,
}

/// Numbers print as the library formats them ([`gyronoise::fmt`], which the report uses too).
pub use gyronoise::fmt::{num, push_sci};

/// `s` with every control character (C0, DEL, C1: terminal escape sequences, newlines)
/// written as a Rust-style escape (`\u{1b}`), so a name taken from a manifest or a file
/// can neither drive the terminal nor split a table row; borrowed when there is none.
pub fn clean(s: &str) -> std::borrow::Cow<'_, str> {
    if !s.chars().any(char::is_control) {
        return std::borrow::Cow::Borrowed(s);
    }
    let mut out = String::with_capacity(s.len() + 8);
    for c in s.chars() {
        if c.is_control() {
            let _ = write!(out, "\\u{{{:x}}}", u32::from(c));
        } else {
            out.push(c);
        }
    }
    std::borrow::Cow::Owned(out)
}

fn opt(v: Option<f64>, sig: usize) -> String {
    v.map_or_else(|| "-".into(), |v| num(v, sig))
}

/// The printed width of a cell: its length in characters (bytes when ASCII, as
/// numbers are).
fn width(c: &str) -> usize {
    if c.is_ascii() {
        c.len()
    } else {
        c.chars().count()
    }
}

/// The cells of some rows of a table in one buffer, row by row (`cols` per row): a dense
/// tau grid has N/2 rows of nine numbers, and a `String` per cell would be half a
/// million allocations.
pub struct Cells {
    text: String,
    ends: Vec<usize>,
    cols: usize,
}

impl Cells {
    /// No rows yet, `cols` cells per row.
    pub fn new(cols: usize) -> Self {
        Cells {
            text: String::new(),
            ends: Vec::new(),
            cols,
        }
    }

    /// Appends one cell.
    pub fn push(&mut self, cell: &str) {
        self.text.push_str(cell);
        self.ends.push(self.text.len());
    }

    /// Appends one cell written by `write` into the buffer.
    pub fn push_with(&mut self, write: impl FnOnce(&mut String)) {
        write(&mut self.text);
        self.ends.push(self.text.len());
    }

    fn cell(&self, i: usize) -> &str {
        let start = if i == 0 { 0 } else { self.ends[i - 1] };
        &self.text[start..self.ends[i]]
    }

    fn n_rows(&self) -> usize {
        self.ends.len() / self.cols.max(1)
    }
}

/// Right-aligned columns under a header.
pub fn table(headers: &[&str], rows: &[Vec<String>]) -> String {
    use rayon::prelude::*;
    let blocks: Vec<Cells> = rows
        .par_chunks(TABLE_BLOCK_ROWS)
        .map(|block| {
            let mut c = Cells::new(headers.len());
            for r in block {
                for x in r {
                    c.push(&clean(x));
                }
            }
            c
        })
        .collect();
    table_of_cells(headers, &blocks)
}

/// Rows per block of a long table, formatted and laid out in parallel.
const TABLE_BLOCK_ROWS: usize = 2048;

/// [`table`] of rows given as blocks of [`Cells`] (joined in order).
pub fn table_of_cells(headers: &[&str], blocks: &[Cells]) -> String {
    use rayon::prelude::*;
    let cols = headers.len();
    let w: Vec<usize> = blocks
        .par_iter()
        .map(|b| {
            let mut w = vec![0usize; cols];
            for i in 0..b.ends.len() {
                let k = i % cols;
                w[k] = w[k].max(width(b.cell(i)));
            }
            w
        })
        .reduce(
            || headers.iter().map(|h| h.len()).collect(),
            |a, b| a.iter().zip(&b).map(|(x, y)| *x.max(y)).collect(),
        );
    // Each cell right-aligned to its column's width (as `{:>width$}`), two spaces
    // between cells, trailing blanks dropped.
    let line = |cells: &mut dyn Iterator<Item = &str>, out: &mut String| {
        let start = out.len();
        for (i, c) in cells.enumerate() {
            if i > 0 {
                out.push_str("  ");
            }
            let pad = w[i].saturating_sub(width(c));
            out.extend(std::iter::repeat_n(' ', pad));
            out.push_str(c);
        }
        let kept = out[start..].trim_end().len();
        out.truncate(start + kept);
        out.push('\n');
    };
    let mut out = String::new();
    line(&mut headers.iter().copied(), &mut out);
    let texts: Vec<String> = blocks
        .par_iter()
        .map(|b| {
            let mut s = String::with_capacity(b.text.len() + b.ends.len() * 4);
            for r in 0..b.n_rows() {
                line(&mut (r * cols..(r + 1) * cols).map(|i| b.cell(i)), &mut s);
            }
            s
        })
        .collect();
    for t in texts {
        out.push_str(&t);
    }
    out
}

/// A CSV table through the `csv` crate: cells quoted where RFC 4180 needs it (a comma,
/// a quote, a CR or LF), and those holding `#` too, so that a reader taking `#` lines as
/// comments (the sweep table's) reads every row back; control characters in a cell are
/// escaped ([`clean`]) so that a hostile name cannot drive a terminal that shows the file.
/// Every CSV this tool writes goes through here.
pub fn csv(headers: &[&str], rows: &[Vec<String>]) -> String {
    csv_records(
        std::iter::once(headers.iter().map(|h| h.to_string()).collect())
            .chain(rows.iter().cloned()),
    )
}

/// CSV records (each ends in `\n`) without a header line, written as [`csv()`] writes them.
pub fn csv_records(rows: impl IntoIterator<Item = Vec<String>>) -> String {
    let mut w = csv::WriterBuilder::new()
        .comment(Some(b'#'))
        .flexible(true)
        .from_writer(Vec::new());
    let io = "writing CSV to memory cannot fail";
    for r in rows {
        w.write_record(r.iter().map(|c| clean(c).into_owned()))
            .expect(io);
    }
    String::from_utf8(w.into_inner().expect(io)).expect("CSV of strings is UTF-8")
}

/// One CSV field, quoted and escaped as [`csv()`] writes it (no line end).
pub fn csv_field(s: &str) -> String {
    let mut line = csv_records([vec![s.to_string()]]);
    line.pop();
    line
}

pub(crate) fn json_string(v: &Value) -> String {
    let mut s = serde_json::to_string_pretty(v).expect("JSON values serialise");
    s.push('\n');
    s
}

fn rate_unit(u: SeriesUnit) -> &'static str {
    u.rate_label()
}

fn variance_unit(u: SeriesUnit) -> String {
    match u {
        SeriesUnit::DegPerHour => "(deg/h)^2".into(),
        SeriesUnit::None => "1".into(),
    }
}

/// The outliers of a screened record and what was done with them.
pub type Screened<'a> = Option<(&'a OutlierReport, OutlierPolicy)>;

/// The note on a record with gaps ([`gyronoise::analysis::AnalysisWarning::Gaps`]).
pub fn gaps_note(n_missing: usize) -> String {
    format!(
        "{n_missing} missing sample(s) skipped (gap-tolerant OAVAR: a term is used only when its window has no gap); no confidence intervals for data with gaps"
    )
}

/// What the outliers of a screened record mean for its curve (`None` without outliers).
pub fn allan_outlier_note(screened: Screened) -> Option<String> {
    let (r, policy) = screened.filter(|(r, _)| r.any())?;
    Some(match policy {
        OutlierPolicy::Remove => format!(
            "{r}; the curve is computed with them replaced by the line between their neighbours"
        ),
        _ => format!(
            "{r}; the curve includes them (--outliers remove computes it without them; a fit judges them by their effect, docs/fit.md)"
        ),
    })
}

/// The JSON member `outliers` (present only when some were found): the report and the
/// policy. Under `--outliers keep` the record is not screened, so the member is absent.
fn outliers_json(screened: Screened) -> Option<Value> {
    let (r, policy) = screened?;
    gyronoise::json::outliers(r, policy)
}

/// The Allan curve; `outliers`, when some were found, is said in the table's header and
/// in JSON.
pub fn allan(curve: &Curve, outliers: Screened, source: &str, style: Style) -> String {
    let has_ci = curve.points.iter().any(|p| p.edf.is_some());
    let mut headers = vec!["m", "tau_s", "variance", "deviation", "n_terms"];
    if has_ci {
        headers.extend(["edf", "alpha", "ci_low", "ci_high"]);
    }
    // Tables print 7 significant digits and "-" for a missing value; CSV the shortest
    // exact representation and an empty cell.
    use rayon::prelude::*;
    match style {
        Style::Table => {
            let missing = "-";
            use std::fmt::Write;
            let blocks: Vec<Cells> = curve
                .points
                .par_chunks(TABLE_BLOCK_ROWS)
                .map(|block| {
                    let mut c = Cells::new(headers.len());
                    let sci = |c: &mut Cells, v: f64| c.push_with(|s| push_sci(s, v, 7));
                    let opt_sci = |c: &mut Cells, v: Option<f64>| match v {
                        Some(v) => sci(c, v),
                        None => c.push(missing),
                    };
                    for p in block {
                        c.push_with(|s| write!(s, "{}", p.m).expect("write to String"));
                        c.push_with(|s| write!(s, "{}", p.tau_s).expect("write to String"));
                        sci(&mut c, p.variance);
                        sci(&mut c, p.deviation);
                        c.push_with(|s| write!(s, "{}", p.n_terms).expect("write to String"));
                        if has_ci {
                            match p.edf {
                                Some(v) => c.push(&num(v, 4)),
                                None => c.push(missing),
                            }
                            match p.alpha {
                                Some(a) => {
                                    c.push_with(|s| write!(s, "{a}").expect("write to String"))
                                }
                                None => c.push(missing),
                            }
                            opt_sci(&mut c, p.ci_low);
                            opt_sci(&mut c, p.ci_high);
                        }
                    }
                    c
                })
                .collect();
            let mut s = format!(
                "# {} of {}: N = {} samples, tau0 = {} s, deviation in {}\n",
                curve.estimator.name(),
                clean(source),
                curve.n_samples,
                curve.tau0_s,
                deviation_unit(curve)
            );
            if let Some(note) = allan_outlier_note(outliers) {
                let _ = writeln!(s, "# warning: {note}");
            }
            s.push_str(&table_of_cells(&headers, &blocks));
            s
        }
        Style::Csv => {
            let mut out = headers.join(",");
            out.push('\n');
            push_allan_csv_rows(&curve.points, has_ci, &mut out);
            out
        }
        Style::Json => allan_json_string(curve, outliers),
    }
}

/// The CSV rows of `points` as `allan` writes them, appended to `out`: the shortest
/// exact representations, an empty cell for a missing value, the four confidence columns
/// when `has_ci`. Numbers never need CSV quoting; each block of rows is written straight
/// into one string (no string per cell), in parallel like the table.
pub(crate) fn push_allan_csv_rows(points: &[CurvePoint], has_ci: bool, out: &mut String) {
    use rayon::prelude::*;
    let blocks: Vec<String> = points
        .par_chunks(TABLE_BLOCK_ROWS)
        .map(|block| {
            let mut s = String::with_capacity(block.len() * 112);
            for p in block {
                write!(
                    s,
                    "{},{},{:e},{:e},{}",
                    p.m, p.tau_s, p.variance, p.deviation, p.n_terms
                )
                .expect("write to String");
                if has_ci {
                    s.push(',');
                    if let Some(v) = p.edf {
                        write!(s, "{v}").expect("write to String");
                    }
                    s.push(',');
                    if let Some(a) = p.alpha {
                        write!(s, "{a}").expect("write to String");
                    }
                    for v in [p.ci_low, p.ci_high] {
                        s.push(',');
                        if let Some(v) = v {
                            write!(s, "{v:e}").expect("write to String");
                        }
                    }
                }
                s.push('\n');
            }
            s
        })
        .collect();
    for b in blocks {
        out.push_str(&b);
    }
}

/// A curve point serialised with its keys in alphabetical order, as a
/// `serde_json::Value` prints them: the same bytes as `allan_json` without building a
/// map per point (on dense grids that took longer than the estimator).
pub(crate) struct SortedPoint<'a>(pub(crate) &'a gyronoise::CurvePoint);

impl serde::Serialize for SortedPoint<'_> {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let p = self.0;
        let mut m = s.serialize_map(None)?;
        if let Some(a) = p.alpha {
            m.serialize_entry("alpha", &a)?;
        }
        if let Some(v) = p.ci_high {
            m.serialize_entry("ci_high", &v)?;
        }
        if let Some(v) = p.ci_low {
            m.serialize_entry("ci_low", &v)?;
        }
        m.serialize_entry("deviation", &p.deviation)?;
        if let Some(v) = p.edf {
            m.serialize_entry("edf", &v)?;
        }
        m.serialize_entry("m", &p.m)?;
        m.serialize_entry("n_terms", &p.n_terms)?;
        m.serialize_entry("tau_s", &p.tau_s)?;
        m.serialize_entry("variance", &p.variance)?;
        m.end()
    }
}

/// `allan_json` printed, with the points serialised straight from the curve.
fn allan_json_string(curve: &Curve, outliers: Screened) -> String {
    #[derive(serde::Serialize)]
    struct Doc<'a> {
        // Alphabetical, as the map of `allan_json` prints.
        estimator: &'a str,
        n_samples: usize,
        #[serde(skip_serializing_if = "Option::is_none")]
        outliers: Option<Value>,
        points: Vec<SortedPoint<'a>>,
        schema_version: u32,
        tau0_s: f64,
        units: Value,
    }
    let mut head = allan_json_head(curve, outliers);
    let doc = Doc {
        estimator: curve.estimator.name(),
        n_samples: curve.n_samples,
        outliers: head.get_mut("outliers").map(Value::take),
        points: curve.points.iter().map(SortedPoint).collect(),
        schema_version: JSON_SCHEMA_VERSION,
        tau0_s: curve.tau0_s,
        units: head["units"].clone(),
    };
    let mut s = serde_json::to_string_pretty(&doc).expect("JSON values serialise");
    s.push('\n');
    s
}

/// The unit of a curve's deviation: the rate unit, or for the time-type statistics
/// (TDEV, TTOT, MTIE, TIE rms) the angle unit, rate unit times seconds.
fn deviation_unit(curve: &Curve) -> String {
    use gyronoise::Estimator as E;
    let time_type = matches!(curve.estimator, E::Tdev | E::Ttotdev | E::Mtie | E::Tierms);
    match (time_type, curve.unit) {
        (false, u) => rate_unit(u).to_string(),
        (true, SeriesUnit::DegPerHour) => "deg/h*s".to_string(),
        (true, SeriesUnit::None) => "s".to_string(),
    }
}

/// The Allan curve as a JSON value: the reference that [`allan_json_string`] prints
/// without building it.
#[cfg(test)]
fn allan_json(curve: &Curve, outliers: Screened) -> Value {
    let mut v = allan_json_head(curve, outliers);
    v["points"] = json!(curve.points);
    v
}

/// Everything of `allan_json` but the points.
fn allan_json_head(curve: &Curve, outliers: Screened) -> Value {
    let dev = deviation_unit(curve);
    let var = if dev == rate_unit(curve.unit) {
        variance_unit(curve.unit)
    } else {
        format!("({dev})^2")
    };
    let mut v = json!({
        "schema_version": JSON_SCHEMA_VERSION,
        "estimator": curve.estimator.name(),
        "tau0_s": curve.tau0_s,
        "n_samples": curve.n_samples,
        "units": {
            "tau_s": "s",
            "variance": var,
            "deviation": dev,
            "ci_low": dev,
            "ci_high": dev,
        },
    });
    if let Some(o) = outliers_json(outliers) {
        v["outliers"] = o;
    }
    v
}

/// The IEEE terms as the fit reports them, in the tables' order
/// ([`ModelFit::ieee_terms`]).
fn term_list(f: &ModelFit) -> [(Term, NoiseTerm); 5] {
    f.ieee_terms()
}

/// Whether a term of the extra table is resolved, and if not why.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Resolution {
    Yes,
    No,
    AtBound,
    AtSearchLimit,
}

impl Resolution {
    fn of(resolved: bool, at_bound: bool) -> Resolution {
        match (resolved, at_bound) {
            (true, _) => Resolution::Yes,
            (false, true) => Resolution::AtBound,
            (false, false) => Resolution::No,
        }
    }

    /// A search parameter (T_c, f_0) stuck at the edge of its search is not resolved.
    fn or_search_limit(self, at_search_limit: bool) -> Resolution {
        if at_search_limit {
            Resolution::AtSearchLimit
        } else {
            self
        }
    }

    /// The `resolved` cell of the text table.
    fn cell(self) -> &'static str {
        match self {
            Resolution::Yes => "yes",
            Resolution::No => "NO",
            Resolution::AtBound => "NO (at bound)",
            Resolution::AtSearchLimit => "NO (at search limit)",
        }
    }
}

/// A row of the extra terms' table (Gauss-Markov, sinusoid).
struct ExtraRow {
    name: &'static str,
    value: String,
    stderr: String,
    unit: &'static str,
    resolution: Resolution,
    kind: String,
}

impl ExtraRow {
    /// The text table's cells.
    fn cells(&self) -> Vec<String> {
        vec![
            self.name.to_string(),
            self.value.clone(),
            self.stderr.clone(),
            self.unit.to_string(),
            self.resolution.cell().to_string(),
            self.kind.clone(),
        ]
    }
}

/// The fitted Markov and sinusoidal terms as rows, for the table and CSV.
fn extra_rows(f: &ModelFit) -> Vec<ExtraRow> {
    let e = |v: Option<f64>| v.map_or("-".into(), |v| format!("{v:.2e}"));
    let mut rows = Vec::new();
    if let Some(k) = f.markov {
        let r = Resolution::of(k.resolved, k.at_bound);
        let kind = format!(
            "exponentially correlated (Gauss-Markov){}",
            if k.added { ", added" } else { "" }
        );
        rows.push(ExtraRow {
            name: "markov q_c",
            value: format!("{:.5e}", k.q_c_deg_per_h_per_sqrt_h),
            stderr: e(k.q_c_stderr),
            unit: "deg/h/sqrt(h)",
            resolution: r,
            kind: kind.clone(),
        });
        rows.push(ExtraRow {
            name: "markov T_c",
            value: format!("{:.5e}", k.t_c_s),
            stderr: e(k.t_c_s_stderr),
            unit: "s",
            resolution: r.or_search_limit(k.at_search_limit),
            kind,
        });
    }
    if let Some(s) = f.sinusoid {
        let r = Resolution::of(s.resolved, s.at_bound);
        let kind = format!("sinusoidal{}", if s.added { ", added" } else { "" });
        rows.push(ExtraRow {
            name: "sine amplitude",
            value: format!("{:.5e}", s.amplitude_deg_per_h),
            stderr: e(s.amplitude_stderr),
            unit: "deg/h",
            resolution: r,
            kind: kind.clone(),
        });
        rows.push(ExtraRow {
            name: "sine f_0",
            value: format!("{:.5e}", s.f_hz),
            stderr: e(s.f_hz_stderr),
            unit: "Hz",
            resolution: r.or_search_limit(s.at_search_limit),
            kind,
        });
    }
    rows
}

/// The adequacy test in one line.
fn adequacy_line(f: &ModelFit) -> String {
    match f.adequacy {
        Some(a) => format!(
            "model adequacy: chi^2 {} on {} dof, p = {} ({} reference): {} at the {} % level",
            num(a.statistic, 4),
            a.dof,
            num(a.p_value, 3),
            a.reference.name(),
            a.verdict.name().to_uppercase(),
            100.0 * gyronoise::model::ADEQUACY_LEVEL,
        ),
        None => "model adequacy: not tested (overlapping Allan variance only)".into(),
    }
}

/// The model fit.
pub fn fit(f: &ModelFit, curve: &Curve, source: &str, style: Style) -> String {
    match style {
        Style::Json => json_string(&fit_json(f, curve)),
        Style::Csv => {
            let mut rows = Vec::new();
            for term in Term::ALL {
                let c = f.coefficients[term.index()];
                rows.push(vec![
                    term.coefficient_name().to_string(),
                    opt(c.value, 8),
                    opt(c.stderr, 8),
                    term.coefficient_unit().to_string(),
                    c.resolved.to_string(),
                    String::new(),
                    String::new(),
                    String::new(),
                    f.verdict(term).name().to_string(),
                    String::new(),
                ]);
            }
            for (term, t) in term_list(f) {
                rows.push(vec![
                    term.ieee_key().to_string(),
                    opt(t.value, 8),
                    opt(t.stderr, 8),
                    term.ieee_unit().to_string(),
                    f.verdict(term).is_resolved().to_string(),
                    String::new(),
                    String::new(),
                    String::new(),
                    f.verdict(term).name().to_string(),
                    f.upper_95(term).map_or(String::new(), |u| opt(Some(u), 8)),
                ]);
            }
            for r in extra_rows(f) {
                rows.push(vec![
                    r.name.replace(' ', "_"),
                    r.value,
                    r.stderr,
                    r.unit.to_string(),
                    (r.resolution == Resolution::Yes).to_string(),
                    String::new(),
                    String::new(),
                    String::new(),
                    String::new(),
                    String::new(),
                ]);
            }
            rows.extend(readings_csv_rows(f));
            csv(
                &[
                    "name", "value", "stderr", "unit", "resolved", "low", "high", "tau_s",
                    "verdict", "upper_95",
                ],
                &rows,
            )
        }
        Style::Table => {
            let mut s = String::new();
            let _ = writeln!(
                s,
                "# fit of sigma^2 = a0 + a1/tau + a2/tau^2 + a3*tau + a4*tau^2 (tau in h) to the {} of {}",
                curve.estimator.name(),
                clean(source)
            );
            let _ = writeln!(
                s,
                "# N = {} samples, tau0 = {} s; tau {} .. {} s ({} points); weighting {}; {}; reduced chi^2 {}",
                curve.n_samples,
                curve.tau0_s,
                f.tau_range_s.0,
                f.tau_range_s.1,
                f.n_points,
                f.weighting.name(),
                if f.nonneg { "non-negative" } else { "unconstrained" },
                num(f.reduced_chi2, 3),
            );
            let _ = writeln!(s, "# {}", adequacy_line(f));
            let rows: Vec<Vec<String>> = Term::ALL
                .iter()
                .map(|term| {
                    let c = f.coefficients[term.index()];
                    vec![
                        term.coefficient_name().to_string(),
                        c.value
                            .map_or("(not fitted)".into(), |v| format!("{v:.5e}")),
                        c.stderr.map_or("-".into(), |v| format!("{v:.2e}")),
                        term.coefficient_unit().to_string(),
                        if c.value.is_none() {
                            "-".into()
                        } else if c.fixed {
                            "fixed (counting)".into()
                        } else if f.verdict(*term).is_resolved() {
                            "yes".into()
                        } else {
                            // The term's one verdict, as in the noise terms' table.
                            format!("NO ({})", f.verdict(*term).name())
                        },
                        term.meaning().to_string(),
                    ]
                })
                .collect();
            s.push_str(&table(
                &["coef", "value", "stderr", "unit", "resolved", "term"],
                &rows,
            ));
            let extra: Vec<Vec<String>> = extra_rows(f).iter().map(ExtraRow::cells).collect();
            if !extra.is_empty() {
                s.push('\n');
                s.push_str(&table(
                    &["term", "value", "stderr", "unit", "resolved", "kind"],
                    &extra,
                ));
            }
            s.push('\n');
            let rows: Vec<Vec<String>> = term_list(f)
                .iter()
                .map(|(term, t)| {
                    vec![
                        format!("{} ({})", term.symbol(), term.name()),
                        t.value.map_or("-".into(), |v| format!("{v:.5e}")),
                        t.stderr.map_or("-".into(), |v| format!("{v:.2e}")),
                        term.ieee_unit().to_string(),
                        if t.value.is_none() {
                            "-".into()
                        } else if f.coefficients[term.index()].fixed {
                            "fixed".into()
                        } else if f.verdict(*term).is_resolved() {
                            "yes".into()
                        } else {
                            format!("NO ({})", f.verdict(*term).name())
                        },
                        // "B < 3.1 deg/h (95 %)" for an unresolved term.
                        f.upper_95(*term).map_or(String::new(), |u| {
                            format!(
                                "{} < {} {} (95 %)",
                                term.symbol(),
                                num(u, 3),
                                term.ieee_unit()
                            )
                        }),
                    ]
                })
                .collect();
            s.push_str(&table(
                &[
                    "noise term",
                    "value",
                    "stderr",
                    "unit",
                    "resolved",
                    "upper bound",
                ],
                &rows,
            ));
            let length_s = curve.n_samples as f64 * curve.tau0_s;
            for (term, _) in term_list(f) {
                if let Some(l) = f.resolving_record_s[term.index()] {
                    let _ = writeln!(
                        s,
                        "{} would be resolved by a record of at least {} at the fitted model (this one: {}; gyronoise plan --fit plans it)",
                        term.symbol(),
                        duration(l),
                        duration(length_s)
                    );
                }
            }
            readings_table(f, &mut s);
            let (a1, a1se) = f.a1_paper_units();
            let _ = writeln!(s, "\na1 = {} ± {} x 1e-8 deg^2/h", num(a1, 6), num(a1se, 3));
            for w in &f.warnings {
                let _ = writeln!(s, "warning: {}", crate::flags::respell(&w.to_string()));
            }
            s
        }
    }
}

/// A record length: hours from one hour on, else seconds.
fn duration(s: f64) -> String {
    if s >= 3600.0 {
        format!("{} h", num(s / 3600.0, 3))
    } else {
        format!("{} s", num(s, 3))
    }
}

/// The model fit as a JSON value: the library's document ([`gyronoise::json::fit`]),
/// its warnings' parameters spelled as this CLI's flags.
pub fn fit_json(f: &ModelFit, curve: &Curve) -> Value {
    gyronoise::json::fit(f, curve, &crate::flags::Flags)
}

/// The readings as CSV rows (`reading_arw` ...), with their intervals, tau and verdict.
fn readings_csv_rows(f: &ModelFit) -> Vec<Vec<String>> {
    let Some(r) = &f.readings else {
        return Vec::new();
    };
    r.list()
        .iter()
        .map(|(term, key, x)| {
            vec![
                format!("reading_{key}"),
                opt(x.value, 8),
                String::new(),
                term.ieee_unit().to_string(),
                x.resolved.to_string(),
                format!("{}", x.low),
                format!("{}", x.high),
                format!("{}", x.tau_s),
                x.verdict.name().to_string(),
                String::new(),
            ]
        })
        .collect()
}

/// The readings' table under the noise terms: value with its 95 % interval, or the
/// bound ("B < 3.1 deg/h (95 %)").
fn readings_table(f: &ModelFit, s: &mut String) {
    let Some(r) = &f.readings else { return };
    let rows: Vec<Vec<String>> = r
        .list()
        .iter()
        .map(|(term, _, x)| {
            let value = match x.value {
                Some(v) => format!("{} ({} .. {})", num(v, 4), num(x.low, 4), num(x.high, 4)),
                None => format!("{} < {} (95 %)", term.symbol(), num(x.high, 3)),
            };
            let at = match x.region_s {
                Some((a, b)) => format!(
                    "{} s (line over {} .. {} s)",
                    num(x.tau_s, 3),
                    num(a, 3),
                    num(b, 3)
                ),
                None => format!("{} s", num(x.tau_s, 3)),
            };
            vec![
                format!("{} ({})", term.symbol(), term.name()),
                value,
                term.ieee_unit().to_string(),
                at,
                x.verdict.name().to_string(),
            ]
        })
        .collect();
    s.push_str("\n# datasheet readings (IEEE Std 952 Annex C slope method, model-free; 95 %)\n");
    s.push_str(&table(
        &[
            "reading",
            "value (95 % interval)",
            "unit",
            "read at",
            "verdict",
        ],
        &rows,
    ));
}

/// Per-run details of a manifest sweep, shown beside the campaign fits.
pub struct RunDetail {
    /// The data file as written in the manifest.
    pub file: String,
    /// Number of samples.
    pub n_samples: usize,
    /// Whether a1 is resolved by its run's fit.
    pub a1_resolved: bool,
    /// The fitted terms the data do not resolve, and whether each is at the bound.
    pub unresolved: Vec<(Term, bool)>,
    /// The fit's warnings, in full (JSON).
    pub warnings: Vec<String>,
}

/// A compact label of an unresolved term: "a2 (quantization Q)", "a3 (rate random
/// walk K, at bound)".
fn unresolved_label(term: Term, at_bound: bool) -> String {
    let bound = if at_bound { ", at bound" } else { "" };
    format!("{} ({}{bound})", term.coefficient_name(), term.meaning())
}

/// The sweep.
pub fn sweep(fits: &[CampaignFit], details: Option<&[RunDetail]>, style: Style) -> String {
    match style {
        Style::Json => json_string(&sweep_json(fits, details)),
        Style::Csv => {
            let headers = [
                "campaign",
                "current_ma",
                "intensity",
                "a1",
                "a1_fit",
                "b1_over_p",
                "quantum_share",
                "b0",
                "b0_stderr",
                "b1",
                "b1_stderr",
                "error",
                "r_squared",
            ];
            let mut rows = Vec::new();
            for c in fits {
                for r in &c.runs {
                    rows.push(vec![
                        c.name.clone(),
                        num(r.current_ma, 6),
                        num(r.intensity, 6),
                        num(r.a1, 6),
                        num(r.a1_fit, 6),
                        num(r.b1_over_p, 6),
                        num(r.quantum_share, 4),
                        num(c.b0, 6),
                        num(c.b0_stderr, 4),
                        num(c.b1, 6),
                        num(c.b1_stderr, 4),
                        num(c.error, 5),
                        num(c.r_squared, 5),
                    ]);
                }
            }
            csv(&headers, &rows)
        }
        Style::Table => {
            let mut s = String::from(
                "# a1 = b0 + b1/P per campaign (eq. 10); a1, b0, b1/P in 1e-8 deg^2/h, b1 in 1e-8 deg^2/h * V\n",
            );
            let mut k = 0;
            for c in fits {
                let _ = writeln!(
                    s,
                    "\ncampaign {}: b0 = {} ± {} (95 %: {} .. {}), b1 = {} ± {}, Error = {}, R^2 = {}{}",
                    clean(&c.name),
                    num(c.b0, 6),
                    num(c.b0_stderr, 3),
                    num(c.b0_ci95.0, 5),
                    num(c.b0_ci95.1, 5),
                    num(c.b1, 6),
                    num(c.b1_stderr, 3),
                    num(c.error, 5),
                    num(c.r_squared, 5),
                    if c.weighted { " (weighted by a1 uncertainty)" } else { "" },
                );
                let mut headers = vec!["I_mA", "P_V", "a1", "a1_fit", "b1/P", "quantum_share"];
                if details.is_some() {
                    headers.extend(["a1_stderr", "file"]);
                }
                let rows: Vec<Vec<String>> = c
                    .runs
                    .iter()
                    .map(|r| {
                        let mut row = vec![
                            format!("{:.2}", r.current_ma),
                            format!("{:.4}", r.intensity),
                            format!("{:.4}", r.a1),
                            format!("{:.4}", r.a1_fit),
                            format!("{:.4}", r.b1_over_p),
                            format!("{:.1} %", 100.0 * r.quantum_share),
                        ];
                        if let Some(d) = details {
                            let det = &d[k];
                            row.push(opt(r.a1_stderr, 3));
                            row.push(det.file.clone());
                        }
                        k += 1;
                        row
                    })
                    .collect();
                s.push_str(&table(&headers, &rows));
                for w in &c.warnings {
                    let _ = writeln!(s, "warning: {w}");
                }
            }
            if let Some(d) = details {
                for det in d {
                    if !det.a1_resolved {
                        let _ = writeln!(
                            s,
                            "WARNING: {}: a1 (angle random walk) is NOT resolved by this run; its a1 and the campaign fit are unreliable",
                            det.file
                        );
                    }
                    let list: Vec<String> = det
                        .unresolved
                        .iter()
                        .filter(|(t, _)| *t != Term::AngleRandomWalk)
                        .map(|&(t, b)| unresolved_label(t, b))
                        .collect();
                    if !list.is_empty() {
                        let _ = writeln!(
                            s,
                            "note: {}: terms not resolved by the data: {}",
                            det.file,
                            list.join(", ")
                        );
                    }
                }
            }
            s
        }
    }
}

/// The sweep as a JSON value.
pub fn sweep_json(fits: &[CampaignFit], details: Option<&[RunDetail]>) -> Value {
    let mut k = 0;
    let campaigns: Vec<Value> = fits
        .iter()
        .map(|c| {
            let runs: Vec<Value> = c
                .runs
                .iter()
                .map(|r| {
                    let mut v = json!({
                        "current_ma": r.current_ma, "intensity": r.intensity, "a1": r.a1,
                        "a1_stderr": r.a1_stderr, "a1_fit": r.a1_fit,
                        "b1_over_p": r.b1_over_p, "quantum_share": r.quantum_share,
                    });
                    if let Some(d) = details {
                        let det = &d[k];
                        v["file"] = json!(det.file);
                        v["n_samples"] = json!(det.n_samples);
                        v["a1_resolved"] = json!(det.a1_resolved);
                        v["unresolved_terms"] = json!(det
                            .unresolved
                            .iter()
                            .map(|&(t, b)| unresolved_label(t, b))
                            .collect::<Vec<_>>());
                        v["warnings"] = json!(det.warnings);
                    }
                    k += 1;
                    v
                })
                .collect();
            json!({
                "name": c.name, "b0": c.b0, "b0_stderr": c.b0_stderr, "b0_ci95": [c.b0_ci95.0, c.b0_ci95.1],
                "b1": c.b1, "b1_stderr": c.b1_stderr, "b1_ci95": [c.b1_ci95.0, c.b1_ci95.1],
                "b0_b1_correlation": c.b0_b1_correlation,
                "error": c.error, "r_squared": c.r_squared, "weighted": c.weighted,
                "warnings": c.warnings, "runs": runs,
            })
        })
        .collect();
    json!({
        "schema_version": JSON_SCHEMA_VERSION,
        "campaigns": campaigns,
        "units": {
            "a1": "1e-8 deg^2/h", "a1_fit": "1e-8 deg^2/h", "b0": "1e-8 deg^2/h",
            "b1_over_p": "1e-8 deg^2/h", "b1": "1e-8 deg^2/h * V", "error": "1e-8 deg^2/h",
            "current_ma": "mA", "intensity": "V", "quantum_share": "1",
        },
    })
}

/// A theory result.
pub fn theory(what: &str, arw: &Arw, inputs: Value, style: Style) -> String {
    match style {
        Style::Json => json_string(&json!({
            "schema_version": JSON_SCHEMA_VERSION,
            "model": what,
            "arw_deg_per_sqrt_h": arw.arw_deg_per_sqrt_h,
            "arw_rad_per_sqrt_s": arw.arw_rad_per_sqrt_s,
            "a1_1e8_deg2_per_h": arw.a1_1e8_deg2_per_h,
            "inputs": inputs,
            "units": {"arw_deg_per_sqrt_h": "deg/sqrt(h)", "arw_rad_per_sqrt_s": "rad/sqrt(s)",
                      "a1_1e8_deg2_per_h": "1e-8 deg^2/h"},
        })),
        Style::Csv => csv(
            &[
                "model",
                "arw_deg_per_sqrt_h",
                "arw_rad_per_sqrt_s",
                "a1_1e8_deg2_per_h",
            ],
            &[vec![
                what.to_string(),
                format!("{:.6e}", arw.arw_deg_per_sqrt_h),
                format!("{:.6e}", arw.arw_rad_per_sqrt_s),
                num(arw.a1_1e8_deg2_per_h, 6),
            ]],
        ),
        Style::Table => format!(
            "# {what}\nARW = {:.4e} deg/sqrt(h) = {:.4e} rad/sqrt(s)\na1  = {} x 1e-8 deg^2/h\n",
            arw.arw_deg_per_sqrt_h,
            arw.arw_rad_per_sqrt_s,
            num(arw.a1_1e8_deg2_per_h, 4)
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers() {
        assert_eq!(num(14.13291, 6), "14.1329");
        assert_eq!(num(0.000123456, 3), "1.23e-4");
        assert_eq!(num(0.0, 3), "0");
        assert_eq!(num(1234.4, 4), "1234");
    }

    #[test]
    fn allan_json_string_prints_the_json_value() {
        let rate: Vec<f64> = (0..4096)
            .map(|k| ((k * 7919) % 1000) as f64 - 499.5)
            .collect();
        let series = gyronoise::Series::from_rate(&rate, 0.5, SeriesUnit::DegPerHour).unwrap();
        for (estimator, annotate) in [
            (gyronoise::Estimator::Oavar, true),
            (gyronoise::Estimator::Mtie, false),
        ] {
            let mut curve =
                gyronoise::compute(&series, estimator, &gyronoise::TauGrid::All).unwrap();
            if annotate {
                let kind = estimator.edf_kind().unwrap();
                gyronoise::confidence::annotate(&mut curve, &series, kind, 0.95).unwrap();
            }
            assert_eq!(
                allan_json_string(&curve, None),
                json_string(&allan_json(&curve, None)),
                "{estimator:?}"
            );
        }
    }

    #[test]
    fn tables_align() {
        let t = table(&["a", "bb"], &[vec!["1".into(), "22222".into()]]);
        assert_eq!(t, "a     bb\n1  22222\n");
    }
}
