//! Reading runs (docs/conventions.md §1): text columns or little-endian binary, counts, rate or angle.
//!
//! Text: one value per line or delimited columns (comma, semicolon, tab or white space,
//! detected from the first data line), an optional header line (the first non-comment
//! line, when one of its cells is not a number), `#` comments (whole lines or after the
//! data), CRLF line ends. The column is picked by 1-based index or header name. The file
//! is streamed through a buffered reader, one line at a time, into the angle array of a
//! [`Series`]; no copy of the whole file is made.
//!
//! Binary: little-endian `f64`, `f32`, `i32` or `i64`, no header, one sample after another.
//!
//! Sample kinds: `counts` (pulses per interval, converted with the scale factor K in
//! pulses per radian: `omega = n / (K tau0)`), `rate` (in a stated unit), `angle`
//! (accumulated angle in a stated unit, differenced to rate: `N + 1` angles give `N`
//! rates).
//!
//! Non-finite values: infinities are always refused; NaN (text `nan`, any case) is refused
//! unless [`ReadOptions::allow_gaps`] is set, in which case it marks a gap (see
//! [`crate::series::PhaseBuilder::push_missing`]). A missing angle point marks both rate
//! samples it bounds as missing.

use crate::error::{Error, Location, Param, Result};
use crate::series::{check_tau0, PhaseBuilder, Series};
use crate::units::{AngleUnit, RateUnit, SeriesUnit, DEG_PER_RAD, S_PER_H};
use serde::{Deserialize, Serialize};
use std::fs::File;
use std::io::Read;
use std::path::Path;
use std::str::FromStr;

/// File format of a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Format {
    /// Delimited text (the default).
    #[default]
    Text,
    /// Little-endian IEEE 754 double.
    F64,
    /// Little-endian IEEE 754 single.
    F32,
    /// Little-endian 32-bit signed integer.
    I32,
    /// Little-endian 64-bit signed integer.
    I64,
}

impl Format {
    /// The name as `--format` and the manifest spell it.
    pub fn name(self) -> &'static str {
        match self {
            Format::Text => "text",
            Format::F64 => "f64",
            Format::F32 => "f32",
            Format::I32 => "i32",
            Format::I64 => "i64",
        }
    }

    /// The file extension the simulator's sweep writer uses.
    pub fn extension(self) -> &'static str {
        match self {
            Format::Text => "txt",
            other => other.name(),
        }
    }

    /// Bytes per sample of a binary format (`None` for text).
    pub fn width(self) -> Option<usize> {
        match self {
            Format::Text => None,
            Format::F64 | Format::I64 => Some(8),
            Format::F32 | Format::I32 => Some(4),
        }
    }
}

impl FromStr for Format {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        Ok(match s {
            "text" => Format::Text,
            "f64" => Format::F64,
            "f32" => Format::F32,
            "i32" => Format::I32,
            "i64" => Format::I64,
            _ => {
                return Err(Error::invalid(
                    Param::Format,
                    s,
                    "formats are text, f64, f32, i32, i64",
                ))
            }
        })
    }
}

/// What the samples are, with the unit or scale factor that converts them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum InputKind {
    /// Pulse counts per sample interval; the scale factor is in pulses per radian.
    Counts {
        /// K, pulses per radian.
        scale_factor_per_rad: f64,
    },
    /// Angular rate in the given unit.
    Rate(RateUnit),
    /// Accumulated angle in the given unit.
    Angle(AngleUnit),
}

/// What a run's samples are, before their unit or scale factor is known: the choice
/// of [`InputKind`] without its data.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SampleKind {
    /// Pulse counts per sample interval.
    Counts,
    /// Angular rate.
    Rate,
    /// Accumulated angle.
    Angle,
}

impl SampleKind {
    /// The name as a manifest writes it.
    pub fn name(self) -> &'static str {
        match self {
            SampleKind::Counts => "counts",
            SampleKind::Rate => "rate",
            SampleKind::Angle => "angle",
        }
    }
}

impl FromStr for SampleKind {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        Ok(match s {
            "counts" => SampleKind::Counts,
            "rate" => SampleKind::Rate,
            "angle" => SampleKind::Angle,
            _ => {
                return Err(Error::invalid(
                    Param::Input,
                    s,
                    "sample kinds are counts, rate and angle",
                ))
            }
        })
    }
}

impl InputKind {
    /// Builds the kind from what the user typed: `kind` is `counts`, `rate` or `angle`
    /// ([`SampleKind`]); see [`InputKind::from_kind`].
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming [`Param::Input`], [`Param::Unit`] or [`Param::ScaleFactor`].
    pub fn from_parts(kind: &str, unit: Option<&str>, scale_factor: Option<f64>) -> Result<Self> {
        Self::from_kind(kind.parse()?, unit, scale_factor)
    }

    /// Builds the kind: `unit` defaults to deg/h for rates and deg for angles; counts
    /// take no unit and need the scale factor.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming [`Param::Unit`] or [`Param::ScaleFactor`].
    pub fn from_kind(
        kind: SampleKind,
        unit: Option<&str>,
        scale_factor: Option<f64>,
    ) -> Result<Self> {
        let k = match kind {
            SampleKind::Counts => {
                if let Some(u) = unit {
                    return Err(Error::invalid(
                        Param::Unit,
                        u,
                        &format!(
                            "counts take no unit; give {} in pulses per radian",
                            Param::ScaleFactor.mention()
                        ),
                    ));
                }
                InputKind::Counts {
                    scale_factor_per_rad: scale_factor.ok_or_else(|| {
                        Error::invalid(
                            Param::ScaleFactor,
                            "(missing)",
                            "counts need the scale factor K in pulses per radian",
                        )
                    })?,
                }
            }
            SampleKind::Rate => InputKind::Rate(unit.unwrap_or("deg/h").parse()?),
            SampleKind::Angle => InputKind::Angle(unit.unwrap_or("deg").parse()?),
        };
        k.validate()?;
        Ok(k)
    }

    /// The unit the resulting series holds.
    pub fn series_unit(self) -> SeriesUnit {
        match self {
            InputKind::Rate(RateUnit::None) | InputKind::Angle(AngleUnit::None) => SeriesUnit::None,
            _ => SeriesUnit::DegPerHour,
        }
    }

    /// Checks the scale factor.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming [`Param::ScaleFactor`] for K <= 0 or not finite.
    pub fn validate(self) -> Result<()> {
        if let InputKind::Counts {
            scale_factor_per_rad: k,
        } = self
        {
            if !(k.is_finite() && k > 0.0) {
                return Err(Error::invalid(
                    Param::ScaleFactor,
                    k,
                    "the scale factor K must be a positive number of pulses per radian",
                ));
            }
        }
        Ok(())
    }

    /// Factor from one raw sample (count, rate or angle) to the series' angle unit
    /// (rate unit times seconds), given tau0.
    pub(crate) fn angle_factor(self, tau0_s: f64) -> f64 {
        match self {
            // n pulses = n / K rad = n / K * deg/rad deg = (…)*3600 deg/h·s.
            InputKind::Counts {
                scale_factor_per_rad: k,
            } => DEG_PER_RAD * S_PER_H / k,
            InputKind::Rate(u) => u.to_deg_per_h() * tau0_s,
            InputKind::Angle(AngleUnit::None) => 1.0,
            InputKind::Angle(u) => u.to_deg() * S_PER_H,
        }
    }
}

/// A column chosen by 1-based index or by header name.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Column {
    /// 1-based column index.
    Index(usize),
    /// Header name.
    Name(String),
}

impl Default for Column {
    fn default() -> Self {
        Column::Index(1)
    }
}

impl FromStr for Column {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s.parse::<usize>() {
            Ok(0) => Err(Error::invalid(
                Param::Column,
                s,
                "columns are numbered from 1 (or give a header name)",
            )),
            Ok(i) => Ok(Column::Index(i)),
            Err(_) if !s.trim().is_empty() => Ok(Column::Name(s.trim().to_string())),
            Err(_) => Err(Error::invalid(Param::Column, s, "empty column name")),
        }
    }
}

impl std::fmt::Display for Column {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Column::Index(i) => write!(f, "{i}"),
            Column::Name(n) => write!(f, "{n:?}"),
        }
    }
}

/// How to read one run.
#[derive(Debug, Clone, PartialEq)]
pub struct ReadOptions {
    /// File format.
    pub format: Format,
    /// Sample kind and unit.
    pub input: InputKind,
    /// Sampling interval, s.
    pub tau0_s: f64,
    /// Text column.
    pub column: Column,
    /// Accept NaN samples as gaps.
    pub allow_gaps: bool,
    /// Text cells use a decimal comma (`1,5` is 1.5); the delimiter is then `;`, tab or
    /// white space, never `,`. Without it a cell with a decimal comma is refused.
    pub decimal_comma: bool,
}

impl ReadOptions {
    /// Checks tau0 and the scale factor.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the parameter.
    pub fn validate(&self) -> Result<()> {
        check_tau0(self.tau0_s)?;
        self.input.validate()
    }
}

/// Progress of a long read: called now and then with (bytes done, bytes in all; 0 when
/// unknown, as for standard input).
pub type Progress<'a> = &'a mut dyn FnMut(u64, u64);

/// How many bytes are parsed between progress calls (and, for mapped files, released
/// from memory once parsed).
const CHUNK_BYTES: usize = 64 << 20;

/// Size of the reused buffer for binary reads (fits in L2 with room to spare).
const READ_BYTES: usize = 256 << 10;

/// Reads a run from `path` (`-` reads standard input, text only).
///
/// # Errors
/// Every bad input of docs/conventions.md §1, naming file, line and column: [`Error::Io`],
/// [`Error::NotANumber`], [`Error::NonFinite`], [`Error::NonFiniteBinary`],
/// [`Error::MissingColumn`], [`Error::UnknownColumnName`], [`Error::Empty`],
/// [`Error::TruncatedBinary`], [`Error::InvalidParameter`].
///
/// # Examples
/// ```
/// use gyronoise::read::{read_series, Column, Format, InputKind, ReadOptions};
/// use gyronoise::RateUnit;
/// let dir = tempfile::tempdir().unwrap();
/// let p = dir.path().join("r.csv");
/// std::fs::write(&p, "t,rate\n0,1.5\n1,2.5\n").unwrap();
/// let opts = ReadOptions {
///     format: Format::Text,
///     input: InputKind::Rate(RateUnit::DegPerHour),
///     tau0_s: 1.0,
///     column: Column::Name("rate".into()),
///     allow_gaps: false,
///     decimal_comma: false,
/// };
/// let s = read_series(&p, &opts).unwrap();
/// assert_eq!(s.rates().collect::<Vec<_>>(), vec![1.5, 2.5]);
/// ```
pub fn read_series(path: &Path, opts: &ReadOptions) -> Result<Series> {
    let mut v = read_columns(path, opts, std::slice::from_ref(&opts.column), None)?;
    Ok(v.pop().expect("one series per column"))
}

/// Reads several columns of a text file (for example the three axes of an IMU) in one
/// pass, one [`Series`] per column, in the order given; `opts.column` is ignored. Binary
/// files hold one column. Regular files are memory-mapped and parsed in place (pages
/// are released once parsed, so memory holds the angle arrays and one chunk of input);
/// standard input is streamed through a buffer.
///
/// # Errors
/// As [`read_series`]; [`Error::InvalidParameter`] naming [`Param::Column`] for an empty column
/// list or several columns of a binary file.
pub fn read_columns(
    path: &Path,
    opts: &ReadOptions,
    columns: &[Column],
    mut progress: Option<Progress>,
) -> Result<Vec<Series>> {
    opts.validate()?;
    if columns.is_empty() {
        return Err(Error::invalid(
            Param::Column,
            "",
            "name at least one column",
        ));
    }
    let io = |source| Error::Io {
        path: path.to_path_buf(),
        source,
    };
    let mut sinks: Vec<Sink> = columns.iter().map(|_| Sink::new(opts)).collect();
    match opts.format {
        Format::Text => {
            let mut parser = TextParser::new(path, columns, opts.decimal_comma);
            if path == Path::new("-") {
                read_text(
                    std::io::stdin().lock(),
                    0,
                    &mut parser,
                    &mut sinks,
                    progress,
                )
                .map_err(|e| e.into_error(path))?;
            } else {
                // Read, never mapped: a file truncated by another process while it is read
                // then ends early instead of killing the process with SIGBUS, and pipes
                // (/dev/stdin, <(cmd)) read like files.
                let f = File::open(path).map_err(io)?;
                let total = f.metadata().map(|m| m.len()).unwrap_or(0);
                read_text(f, total, &mut parser, &mut sinks, progress)
                    .map_err(|e| e.into_error(path))?;
            }
        }
        fmt => {
            if columns.len() > 1 {
                return Err(Error::invalid(
                    Param::Column,
                    columns.len(),
                    "binary files hold a single column",
                ));
            }
            let width = fmt.width().expect("binary format");
            if path == Path::new("-") {
                read_binary_stream(std::io::stdin().lock(), fmt, path, &mut sinks[0])?;
                return sinks.into_iter().map(|s| s.finish(path)).collect();
            }
            let f = File::open(path).map_err(io)?;
            let meta = f.metadata().map_err(io)?;
            if !meta.is_file() {
                // A pipe, FIFO or device: its length is not known in advance.
                read_binary_stream(f, fmt, path, &mut sinks[0])?;
                return sinks.into_iter().map(|s| s.finish(path)).collect();
            }
            let len = meta.len();
            if len % width as u64 != 0 {
                return Err(Error::TruncatedBinary {
                    file: path.to_path_buf(),
                    len,
                    width,
                });
            }
            sinks[0].reserve((len / width as u64) as usize);
            // Plain reads into one reused buffer: from the page cache this is a copy at
            // memory speed, without the page faults of a mapping (one per 4 KiB page).
            let mut f = f;
            let sink = &mut sinks[0];
            #[cfg(target_endian = "little")]
            if fmt == Format::F64 && !sink.angle_input && !sink.allow_gaps {
                // The common case in one pass: the file's bytes read into the angle array
                // and summed there in place.
                let n = (len / 8) as usize;
                let per = READ_BYTES / 8;
                let bad = sink
                    .builder
                    .read_f64_increments(&mut f, n, sink.factor, per, |done| {
                        if let Some(p) = progress.as_mut() {
                            p(8 * done as u64, len);
                        }
                    })
                    .map_err(io)?;
                if let Some((k, value)) = bad {
                    return Err(Error::NonFiniteBinary {
                        file: path.to_path_buf(),
                        index: k as u64 + 1,
                        offset: 8 * k as u64,
                        value,
                    });
                }
                sink.seen = n as u64;
                return sinks.into_iter().map(|s| s.finish(path)).collect();
            }
            let per_chunk = READ_BYTES / width * width;
            let mut buf = vec![0u8; per_chunk];
            let mut vals = Vec::with_capacity(per_chunk / width);
            let mut done = 0u64;
            while done < len {
                let want = per_chunk.min((len - done) as usize);
                f.read_exact(&mut buf[..want]).map_err(io)?;
                let base = done / width as u64;
                if sink.push_finite_rates(fmt, &buf[..want], &mut vals) {
                    done += want as u64;
                    if let Some(p) = progress.as_mut() {
                        p(done, len);
                    }
                    continue;
                }
                for (k, b) in buf[..want].chunks_exact(width).enumerate() {
                    let v = decode(fmt, b);
                    if sink.push_raw(fmt, b).is_err() {
                        let index = base + k as u64 + 1;
                        return Err(Error::NonFiniteBinary {
                            file: path.to_path_buf(),
                            index,
                            offset: (index - 1) * width as u64,
                            value: v,
                        });
                    }
                }
                done += want as u64;
                if let Some(p) = progress.as_mut() {
                    p(done, len);
                }
            }
        }
    }
    sinks.into_iter().map(|s| s.finish(path)).collect()
}

/// Size of the text read buffer: whole lines are parsed from it, the partial last line
/// is moved to its front before the next read (a longer line grows it).
const TEXT_BYTES: usize = 1 << 20;

/// A text read's failure: the parser's error, or the OS error of a read.
enum TextError {
    Parse(Error),
    Io(std::io::Error),
}

impl TextError {
    fn into_error(self, path: &Path) -> Error {
        match self {
            TextError::Parse(e) => e,
            TextError::Io(source) => Error::Io {
                path: path.to_path_buf(),
                source,
            },
        }
    }
}

/// Reads `r` into one buffer and feeds the parser whole lines (`total` bytes expected,
/// 0 when unknown, for the progress calls).
fn read_text<R: Read>(
    mut r: R,
    total: u64,
    parser: &mut TextParser,
    sinks: &mut [Sink],
    mut progress: Option<Progress>,
) -> std::result::Result<(), TextError> {
    let mut buf = vec![0u8; TEXT_BYTES];
    let (mut have, mut done, mut next_report) = (0usize, 0u64, CHUNK_BYTES as u64);
    loop {
        if have == buf.len() {
            buf.resize(2 * buf.len(), 0);
        }
        let n = match r.read(&mut buf[have..]) {
            Ok(n) => n,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
            Err(e) => return Err(TextError::Io(e)),
        };
        if n == 0 {
            if have > 0 {
                parser.line(&buf[..have], sinks).map_err(TextError::Parse)?;
            }
            return Ok(());
        }
        let end = have + n;
        let mut ls = 0usize;
        for nl in memchr::memchr_iter(b'\n', &buf[have..end]) {
            let nl = have + nl;
            parser
                .line(&buf[ls..=nl], sinks)
                .map_err(TextError::Parse)?;
            ls = nl + 1;
        }
        buf.copy_within(ls..end, 0);
        have = end - ls;
        done += n as u64;
        if done >= next_report {
            next_report += CHUNK_BYTES as u64;
            if let Some(p) = progress.as_mut() {
                p(done, total);
            }
        }
    }
}

/// Reads binary samples from a stream of unknown length (standard input, a pipe).
fn read_binary_stream<R: Read>(mut r: R, fmt: Format, path: &Path, sink: &mut Sink) -> Result<()> {
    let width = fmt.width().expect("binary format");
    let mut buf = vec![0u8; READ_BYTES];
    let (mut have, mut total) = (0usize, 0u64);
    let mut index = 0u64;
    loop {
        let n = match r.read(&mut buf[have..]) {
            Ok(n) => n,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
            Err(source) => {
                return Err(Error::Io {
                    path: path.to_path_buf(),
                    source,
                })
            }
        };
        total += n as u64;
        if n == 0 {
            if have > 0 {
                return Err(Error::TruncatedBinary {
                    file: path.to_path_buf(),
                    len: total,
                    width,
                });
            }
            return Ok(());
        }
        let end = have + n;
        let whole = end / width * width;
        for b in buf[..whole].chunks_exact(width) {
            index += 1;
            let v = decode(fmt, b);
            if sink.push_raw(fmt, b).is_err() {
                return Err(Error::NonFiniteBinary {
                    file: path.to_path_buf(),
                    index,
                    offset: (index - 1) * width as u64,
                    value: v,
                });
            }
        }
        buf.copy_within(whole..end, 0);
        have = end - whole;
    }
}

/// Turns raw samples into the angle array, whatever their kind.
///
/// Precision: the first sample's rate is removed before integrating (see
/// [`Series::rate_offset`]), so a large constant rate never enters the angle's rounding.
/// Integer samples (`i32`, `i64`) are differenced and summed exactly in `i128`; each
/// angle point is then rounded once.
struct Sink {
    builder: PhaseBuilder,
    factor: f64,
    tau0_s: f64,
    angle_input: bool,
    prev_angle: Option<f64>,
    /// The first angle difference (angle input): removed from every later one.
    ref_diff: Option<f64>,
    /// Exact integer state: the reference (first value, or first difference for
    /// angles), the previous angle and the running sum of `value - reference`.
    int_ref: Option<i128>,
    int_prev: Option<i128>,
    int_sum: i128,
    seen: u64,
    allow_gaps: bool,
    unit: SeriesUnit,
}

impl Sink {
    fn new(opts: &ReadOptions) -> Self {
        Sink {
            builder: PhaseBuilder::new(opts.tau0_s, 0),
            factor: opts.input.angle_factor(opts.tau0_s),
            tau0_s: opts.tau0_s,
            angle_input: matches!(opts.input, InputKind::Angle(_)),
            prev_angle: None,
            ref_diff: None,
            int_ref: None,
            int_prev: None,
            int_sum: 0,
            seen: 0,
            allow_gaps: opts.allow_gaps,
            unit: opts.input.series_unit(),
        }
    }

    fn reserve(&mut self, n: usize) {
        self.builder.reserve(n);
    }

    /// A whole buffer of binary rate samples at once when every one is finite (the
    /// common case, in a loop the compiler vectorises); `false`, having pushed nothing,
    /// when the input is angle or a value is not finite, so the caller goes value by
    /// value and names the bad one. Integer formats take the exact path.
    fn push_finite_rates(&mut self, fmt: Format, bytes: &[u8], vals: &mut Vec<f64>) -> bool {
        let width = fmt.width().expect("binary format");
        if matches!(fmt, Format::I32 | Format::I64) {
            for b in bytes.chunks_exact(width) {
                self.push_int(decode_int(fmt, b));
            }
            return true;
        }
        if self.angle_input {
            return false;
        }
        vals.clear();
        vals.extend(bytes.chunks_exact(width).map(|b| decode(fmt, b)));
        if !vals.iter().fold(true, |ok, &v| ok & in_range(v)) {
            return false;
        }
        if let Some(&first) = vals.first() {
            self.builder.set_reference(first, self.factor);
        }
        self.seen += vals.len() as u64;
        self.builder.push_scaled_increments(vals, self.factor);
        true
    }

    /// One binary sample; integers go the exact way.
    fn push_raw(&mut self, fmt: Format, b: &[u8]) -> std::result::Result<(), ()> {
        if matches!(fmt, Format::I32 | Format::I64) {
            self.push_int(decode_int(fmt, b));
            Ok(())
        } else {
            self.push(decode(fmt, b))
        }
    }

    /// One integer sample, differenced and summed exactly.
    #[inline]
    fn push_int(&mut self, v: i64) {
        let v = i128::from(v);
        self.seen += 1;
        let d = if self.angle_input {
            let Some(p) = self.int_prev.replace(v) else {
                return;
            };
            v - p
        } else {
            v
        };
        let r = *self.int_ref.get_or_insert_with(|| {
            self.builder
                .set_rate_offset(d as f64 * self.factor / self.tau0_s);
            d
        });
        self.int_sum += d - r;
        self.builder.push_point(self.int_sum as f64 * self.factor);
    }

    /// One raw value; `Err(())` when it is not allowed (the caller names the place).
    #[inline]
    fn push(&mut self, v: f64) -> std::result::Result<(), ()> {
        if !(in_range(v) || (v.is_nan() && self.allow_gaps)) {
            return Err(());
        }
        self.seen += 1;
        if self.angle_input {
            let first = self.seen == 1;
            if v.is_nan() {
                if !first {
                    self.builder.push_missing();
                }
                self.prev_angle = None;
            } else {
                match self.prev_angle {
                    Some(p) => {
                        let d = v - p;
                        let r = *self.ref_diff.get_or_insert_with(|| {
                            self.builder.set_rate_offset(d * self.factor / self.tau0_s);
                            d
                        });
                        self.builder.push_increment((d - r) * self.factor);
                    }
                    None if !first => self.builder.push_missing(),
                    None => {}
                }
                self.prev_angle = Some(v);
            }
        } else if v.is_nan() {
            self.builder.push_missing();
        } else {
            self.builder.set_reference(v, self.factor);
            self.builder.push_scaled_increments(&[v], self.factor);
        }
        Ok(())
    }

    fn finish(self, file: &Path) -> Result<Series> {
        if self.builder.is_empty() {
            if self.seen == 0 {
                return Err(Error::Empty {
                    file: file.to_path_buf(),
                });
            }
            return Err(Error::TooFewSamples {
                what: format!("{} (angle input)", file.display()),
                needed: 2,
                have: self.seen,
            });
        }
        self.builder.finish(self.unit)
    }
}

/// Largest magnitude of a sample, in the input's own unit. A finite value near f64's
/// limit overflows to infinity once scaled to deg/h, differenced or summed into the
/// angle (a fuzzed f64 count of -2.8e307 gave an infinite rate); no sensor's output is
/// within a hundred orders of magnitude of this, so larger values are refused as data
/// errors rather than carried as infinities.
pub const MAX_SAMPLE_MAGNITUDE: f64 = 1e150;

/// The one rule for a sample value, every reader's (text, binary, a time-stamped table,
/// ROS bags, arrays from Python): finite and at most [`MAX_SAMPLE_MAGNITUDE`] in the
/// input's unit. NaN is a missing sample only where the reader is told gaps are allowed.
#[inline]
pub fn sample_allowed(v: f64) -> bool {
    in_range(v)
}

#[inline]
fn in_range(v: f64) -> bool {
    v.abs() <= MAX_SAMPLE_MAGNITUDE
}

/// Checks the samples of a reader whose records are named by sample rather than by line
/// and column (a bag's messages), under the rule of [`sample_allowed`]: `field` names
/// the value within the sample ("angular_velocity.x"), `name(k)` the 0-based sample `k`.
///
/// # Errors
/// [`Error::NonFiniteSample`] at the first value not allowed.
pub fn check_samples(
    values: &[f64],
    source_name: &str,
    field: &str,
    name: &dyn Fn(usize) -> String,
) -> Result<()> {
    match values.iter().position(|&v| !in_range(v)) {
        None => Ok(()),
        Some(k) => Err(Error::NonFiniteSample {
            source_name: source_name.to_string(),
            at: format!("{}, {field}", name(k)),
            value: values[k],
        }),
    }
}

/// Builds a run from samples already in memory (a NumPy array handed over by the Python
/// bindings, for example), exactly as [`read_series`] builds it from one column of a file:
/// the same conversion of counts, rates and angles, the same gap rule (NaN is a missing
/// sample when `opts.allow_gaps`; infinity never is). `opts.format` and `opts.column` are
/// not used.
///
/// # Errors
/// [`Error::InvalidParameter`] naming `data` and the 0-based index of the first value
/// that is not allowed, [`Error::Empty`] for no samples, [`Error::TooFewSamples`] for
/// a single angle sample, and the checks of [`ReadOptions::validate`].
pub fn series_from_samples(samples: &[f64], opts: &ReadOptions) -> Result<Series> {
    opts.validate()?;
    let mut sink = Sink::new(opts);
    sink.reserve(samples.len());
    for (i, &v) in samples.iter().enumerate() {
        if sink.push(v).is_err() {
            let why = if opts.allow_gaps {
                "infinity is not allowed (NaN marks a missing sample)"
            } else {
                "NaN and infinity are not allowed here"
            };
            return Err(Error::invalid(Param::Data, format!("[{i}] = {v}"), why));
        }
    }
    sink.finish(Path::new("<array>"))
}

/// Parses one numeric cell: a decimal float, or `nan` in any case (the fast-float2
/// parser, which implements the Eisel–Lemire algorithm with correct rounding).
/// A cell in one pair of double quotes is read as its content (`"1.5"` is 1.5): most
/// CSV writers quote every cell.
#[inline]
fn parse_cell(cell: &[u8]) -> Option<f64> {
    fast_float2::parse::<f64, _>(unquote(cell)).ok()
}

/// A cell without one pair of surrounding double quotes.
#[inline]
fn unquote(cell: &[u8]) -> &[u8] {
    match cell {
        [b'"', inner @ .., b'"'] => inner,
        c => c,
    }
}

/// Parses a cell written with a decimal comma (`1,5` = 1.5).
fn parse_comma_cell(cell: &[u8]) -> Option<f64> {
    if !cell.contains(&b',') {
        return parse_cell(cell);
    }
    if cell.contains(&b'.') || memchr::memchr_iter(b',', cell).count() > 1 {
        return None;
    }
    let fixed: Vec<u8> = cell
        .iter()
        .map(|&b| if b == b',' { b'.' } else { b })
        .collect();
    parse_cell(&fixed)
}

/// True when a cell reads as a number once its one comma is a decimal point.
fn is_decimal_comma(cell: &[u8]) -> bool {
    cell.contains(&b',') && parse_comma_cell(cell).is_some()
}

/// True when a cell begins as a number does (optional sign, then a digit or a point and
/// a digit): such a cell that does not parse is a typo, never a header name.
fn starts_like_number(cell: &[u8]) -> bool {
    let c = unquote(cell)
        .strip_prefix(b"-")
        .or_else(|| cell.strip_prefix(b"+"))
        .unwrap_or(cell);
    match c {
        [d, ..] if d.is_ascii_digit() => true,
        [b'.', d, ..] => d.is_ascii_digit(),
        _ => false,
    }
}

/// True for an integer cell (optional sign, digits).
fn is_integer(cell: &[u8]) -> bool {
    let c = cell.strip_prefix(b"-").unwrap_or(cell);
    !c.is_empty() && c.iter().all(u8::is_ascii_digit)
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Delim {
    Byte(u8),
    Whitespace,
}

/// The delimiter of a first data line: `;` or tab when present (a comma is then inside
/// a cell: a decimal comma, refused or read as `--decimal-comma` says), else `,`, else
/// white space. With a decimal comma, `,` is never a delimiter.
fn detect_delim(line: &[u8], decimal_comma: bool) -> Delim {
    for b in [b';', b'\t'] {
        if line.contains(&b) {
            return Delim::Byte(b);
        }
    }
    // `0 1,5`: white space inside a comma-separated cell means the commas are decimal.
    let spaced = |c: &[u8]| c.trim_ascii().contains(&b' ');
    if !decimal_comma && line.contains(&b',') && !line.split(|&b| b == b',').any(spaced) {
        return Delim::Byte(b',');
    }
    Delim::Whitespace
}

/// Number of cells of a line.
#[inline]
fn count_cells(line: &[u8], delim: Delim) -> usize {
    match delim {
        Delim::Byte(b) => memchr::memchr_iter(b, line).count() + 1,
        Delim::Whitespace => cells(line, delim).count(),
    }
}

#[inline]
fn trim(c: &[u8]) -> &[u8] {
    c.trim_ascii()
}

/// The cells of a line.
#[inline]
fn cells(line: &[u8], delim: Delim) -> impl Iterator<Item = &[u8]> {
    let (by_byte, ws) = match delim {
        Delim::Byte(b) => (Some(line.split(move |&c| c == b).map(trim)), None),
        Delim::Whitespace => (
            None,
            Some(
                line.split(|c| *c == b' ' || *c == b'\t')
                    .filter(|c| !c.is_empty()),
            ),
        ),
    };
    by_byte
        .into_iter()
        .flatten()
        .chain(ws.into_iter().flatten())
}

/// Whether a first line is UTF-16 text: a UTF-16 byte-order mark (`FF FE` or `FE FF`),
/// or a NUL byte in one of the first two places (ASCII text in UTF-16 without a mark).
/// UTF-8 text has no NUL bytes.
fn is_utf16(first_line: &[u8]) -> bool {
    matches!(first_line, [0xFF, 0xFE, ..] | [0xFE, 0xFF, ..])
        || matches!(first_line, [a, 0, ..] | [0, a, ..] if *a != 0)
}

/// Strips a line end and a trailing comment; `None` for a blank or comment line.
#[inline]
fn content(raw: &[u8]) -> Option<&[u8]> {
    let l = match memchr::memchr(b'#', raw) {
        Some(p) => &raw[..p],
        None => raw,
    };
    let l = l.trim_ascii_end();
    if l.trim_ascii_start().is_empty() {
        None
    } else {
        Some(l)
    }
}

/// Longest cell text quoted in a message, in characters.
const QUOTE_CHARS: usize = 80;

/// A cell's text for a message: at most [`QUOTE_CHARS`] characters (a 10 MB cell is not
/// echoed whole), with its full length when shortened.
fn lossy(b: &[u8]) -> String {
    let s = String::from_utf8_lossy(b);
    if s.chars().count() <= QUOTE_CHARS {
        return s.into_owned();
    }
    let head: String = s.chars().take(QUOTE_CHARS).collect();
    format!("{head}… ({} bytes in all)", b.len())
}

/// The text parser's state across lines.
struct TextParser<'a> {
    file: &'a Path,
    columns: &'a [Column],
    line_no: u64,
    /// Delimiter and 0-based cell index of each wanted column, once the first data line
    /// (or header) has been seen.
    layout: Option<(Delim, Vec<usize>)>,
    /// Cells per data line and the line that set it (the first data line).
    n_cells: Option<(usize, u64)>,
    decimal_comma: bool,
    /// The first blank line after a data line, until the next data line refuses it.
    blank: Option<u64>,
}

impl<'a> TextParser<'a> {
    fn new(file: &'a Path, columns: &'a [Column], decimal_comma: bool) -> Self {
        TextParser {
            file,
            columns,
            line_no: 0,
            layout: None,
            n_cells: None,
            decimal_comma,
            blank: None,
        }
    }

    /// The content of the current line (`raw`, numbered `line_no`), `None` for a blank
    /// or comment line. A blank line between data lines is refused at the next data
    /// line (blank lines before the data and after it are skipped): skipping it would
    /// shift the time base by one sample silently, and reading it as a gap would guess.
    #[inline]
    fn content<'b>(&mut self, raw: &'b [u8]) -> Result<Option<&'b [u8]>> {
        if self.line_no == 1 && is_utf16(raw) {
            return Err(Error::Utf16 {
                file: self.file.to_path_buf(),
            });
        }
        match content(raw) {
            None => {
                if self.blank.is_none() && self.n_cells.is_some() && raw.trim_ascii().is_empty() {
                    self.blank = Some(self.line_no);
                }
                Ok(None)
            }
            Some(l) => match self.blank {
                Some(line) => Err(Error::BlankLine {
                    at: Location {
                        file: self.file.to_path_buf(),
                        line,
                        column: 0,
                    },
                    next: self.line_no,
                }),
                None => Ok(Some(l)),
            },
        }
    }

    fn at(&self, column: usize) -> Location {
        Location {
            file: self.file.to_path_buf(),
            line: self.line_no,
            column,
        }
    }

    #[inline]
    fn line(&mut self, raw: &[u8], sinks: &mut [Sink]) -> Result<()> {
        self.line_no += 1;
        let raw = if self.line_no == 1 {
            raw.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(raw)
        } else {
            raw
        };
        let Some(line) = self.content(raw)? else {
            return Ok(());
        };
        if self.layout.is_none() && self.first_line(line)? {
            return Ok(());
        }
        let delim = self.layout.as_ref().expect("layout set").0;
        self.check_cells(line, delim)?;
        let idx = &self.layout.as_ref().expect("layout set").1;
        let single = (idx.len() == 1).then(|| idx[0]);
        if let Some(i) = single {
            // The common case: one column.
            let cell = cells(line, delim).nth(i);
            let Some(cell) = cell else {
                return Err(self.missing(line, delim, 0));
            };
            return self.value(cell, i, &mut sinks[0]);
        }
        let idx = idx.clone();
        let row: Vec<&[u8]> = cells(line, delim).collect();
        for (k, &i) in idx.iter().enumerate() {
            let Some(cell) = row.get(i) else {
                return Err(self.missing(line, delim, k));
            };
            self.value(cell, i, &mut sinks[k])?;
        }
        Ok(())
    }

    /// Refuses a row whose number of cells differs from the first data row's.
    #[inline]
    fn check_cells(&mut self, line: &[u8], delim: Delim) -> Result<()> {
        let found = count_cells(line, delim);
        match self.n_cells {
            None => self.n_cells = Some((found, self.line_no)),
            Some((expected, first_line)) if expected != found => {
                return Err(Error::RaggedRow {
                    at: self.at(0),
                    found,
                    expected,
                    first_line,
                })
            }
            Some(_) => {}
        }
        Ok(())
    }

    #[inline]
    fn value(&self, cell: &[u8], i: usize, sink: &mut Sink) -> Result<()> {
        let v = self.number(cell, i)?;
        sink.push(v).map_err(|()| Error::NonFinite {
            at: self.at(i + 1),
            cell: lossy(cell),
        })
    }

    /// The number in `cell` (0-based cell `i` of the current line), or the error that
    /// names it.
    #[inline]
    fn number(&self, cell: &[u8], i: usize) -> Result<f64> {
        let parsed = match parse_cell(cell) {
            None if self.decimal_comma => parse_comma_cell(cell),
            p => p,
        };
        match parsed {
            Some(v) => Ok(v),
            None if is_decimal_comma(cell) => Err(Error::DecimalComma {
                at: self.at(i + 1),
                cell: lossy(cell),
                hint: String::new(),
            }),
            None => Err(Error::NotANumber {
                at: self.at(i + 1),
                cell: lossy(cell),
            }),
        }
    }

    fn missing(&self, line: &[u8], delim: Delim, k: usize) -> Error {
        Error::MissingColumn {
            at: self.at(0),
            column: self.columns[k].to_string(),
            found: cells(line, delim).count(),
        }
    }

    /// Sets the layout from the first data line; true when that line is a header.
    fn first_line(&mut self, line: &[u8]) -> Result<bool> {
        let delim = detect_delim(line, self.decimal_comma);
        let row: Vec<&[u8]> = cells(line, delim).collect();
        // A header only when no cell reads, or begins, as a number: a first data line
        // with a typo (`1.5x`, or one bad cell among numbers) is then an error at its
        // line and column, never a header that silently drops a sample.
        let is_header = is_header_row(&row);
        // `1,5` with no header: a decimal comma, or two integer columns? Reading the
        // first column of it silently would give 1 for 1.5; ask.
        if !is_header
            && !self.decimal_comma
            && delim == Delim::Byte(b',')
            && row.len() == 2
            && row.iter().all(|c| is_integer(c))
            && self.columns.contains(&Column::Index(1))
        {
            return Err(Error::DecimalComma {
                at: self.at(0),
                cell: lossy(line),
                hint: " (or two integer columns: then add a header line naming them)".into(),
            });
        }
        let mut idx = Vec::with_capacity(self.columns.len());
        for column in self.columns {
            let i = match column {
                Column::Index(i) => i - 1,
                Column::Name(name) => {
                    let named: Vec<usize> = if is_header {
                        row.iter()
                            .enumerate()
                            .filter(|(_, c)| {
                                let c = c.strip_prefix(b"\"").unwrap_or(c);
                                let c = c.strip_suffix(b"\"").unwrap_or(c);
                                c == name.as_bytes()
                            })
                            .map(|(i, _)| i)
                            .collect()
                    } else {
                        Vec::new()
                    };
                    // Two columns of one name: taking the first would be a guess.
                    if named.len() > 1 {
                        return Err(Error::AmbiguousColumn {
                            at: self.at(0),
                            name: name.clone(),
                            columns: named.iter().map(|i| i + 1).collect(),
                        });
                    }
                    let pos = named.first().copied();
                    pos.ok_or_else(|| Error::UnknownColumnName {
                        file: self.file.to_path_buf(),
                        name: name.clone(),
                        header: if is_header {
                            row.iter().map(|c| lossy(c)).collect::<Vec<_>>().join(", ")
                        } else {
                            "no header line".to_string()
                        },
                    })?
                }
            };
            if is_header && i >= row.len() {
                return Err(Error::MissingColumn {
                    at: self.at(0),
                    column: column.to_string(),
                    found: row.len(),
                });
            }
            idx.push(i);
        }
        self.layout = Some((delim, idx));
        Ok(is_header)
    }
}

/// Whether the first content line `row` is a header: no cell reads, or begins, as a
/// number.
fn is_header_row(row: &[&[u8]]) -> bool {
    row.iter()
        .filter(|c| !c.is_empty())
        .all(|c| parse_cell(c).is_none() && !starts_like_number(c))
        && row.iter().any(|c| !c.is_empty())
}

/// The columns of a text table, from its first line that is not a comment.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Layout {
    /// The number of cells of that line.
    pub n_columns: usize,
    /// The header's names, when that line is a header (quotes removed).
    pub header: Option<Vec<String>>,
}

impl Layout {
    /// The name of the 1-based column `i`: its header name, or `column i`.
    pub fn name(&self, i: usize) -> String {
        self.header
            .as_ref()
            .and_then(|h| h.get(i - 1))
            .filter(|n| !n.is_empty())
            .cloned()
            .unwrap_or_else(|| format!("column {i}"))
    }

    /// The 1-based index of `column` (a header name resolved), if the table has it.
    pub fn index(&self, column: &Column) -> Option<usize> {
        match column {
            Column::Index(i) => (*i <= self.n_columns).then_some(*i),
            Column::Name(n) => self
                .header
                .as_ref()
                .and_then(|h| h.iter().position(|c| c == n))
                .map(|k| k + 1),
        }
    }
}

/// Reads the [`Layout`] of the text table at `path`: only up to its first line that is
/// not blank or a comment. The file is opened again by the reader afterwards, so `path`
/// must be a file (not standard input or a pipe).
///
/// # Errors
/// [`Error::Io`]; [`Error::Empty`] for a file without a content line.
pub fn layout(path: &Path, decimal_comma: bool) -> Result<Layout> {
    use std::io::BufRead;
    let io = |source| Error::Io {
        path: path.to_path_buf(),
        source,
    };
    let mut r = std::io::BufReader::new(File::open(path).map_err(io)?);
    let mut raw = Vec::new();
    let mut first = true;
    loop {
        raw.clear();
        if r.read_until(b'\n', &mut raw).map_err(io)? == 0 {
            return Err(Error::Empty {
                file: path.to_path_buf(),
            });
        }
        if first && is_utf16(&raw) {
            return Err(Error::Utf16 {
                file: path.to_path_buf(),
            });
        }
        let line = if first {
            raw.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(&raw)
        } else {
            &raw
        };
        first = false;
        let Some(line) = content(line) else { continue };
        let delim = detect_delim(line, decimal_comma);
        let row: Vec<&[u8]> = cells(line, delim).collect();
        let header = is_header_row(&row).then(|| {
            row.iter()
                .map(|c| {
                    let c = c.strip_prefix(b"\"").unwrap_or(c);
                    let c = c.strip_suffix(b"\"").unwrap_or(c);
                    String::from_utf8_lossy(c).into_owned()
                })
                .collect()
        });
        return Ok(Layout {
            n_columns: row.len(),
            header,
        });
    }
}

/// Decodes one little-endian integer sample exactly.
#[inline]
fn decode_int(fmt: Format, b: &[u8]) -> i64 {
    match fmt {
        Format::I32 => i64::from(i32::from_le_bytes(b.try_into().expect("4 bytes"))),
        Format::I64 => i64::from_le_bytes(b.try_into().expect("8 bytes")),
        _ => unreachable!("decode_int is for integer formats"),
    }
}

/// Decodes one little-endian sample.
#[inline]
pub fn decode(fmt: Format, b: &[u8]) -> f64 {
    match fmt {
        Format::F64 => f64::from_le_bytes(b.try_into().expect("8 bytes")),
        Format::F32 => f32::from_le_bytes(b.try_into().expect("4 bytes")) as f64,
        Format::I32 => i32::from_le_bytes(b.try_into().expect("4 bytes")) as f64,
        Format::I64 => i64::from_le_bytes(b.try_into().expect("8 bytes")) as f64,
        Format::Text => unreachable!("decode is for binary formats"),
    }
}

/// Several columns of a text table, read in one pass: one `Vec<f64>` per column asked
/// for, and the 1-based line number of every row (for errors that name a line, such as
/// the timestamp checks of [`crate::timebase`]).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Table {
    /// The values, one vector per column asked for, in that order.
    pub columns: Vec<Vec<f64>>,
    /// The line of each row.
    pub lines: Vec<u64>,
}

/// Reads `columns` (1-based indices or header names) of the text table at `path` (`-`
/// for standard input) in one pass: the layout rules of [`read_series`] (delimiter from
/// the first data line, an optional header, `#` comments, rows of equal length, a
/// decimal comma only when `decimal_comma`). Every cell must be a finite number.
///
/// # Errors
/// [`Error::Io`], [`Error::Empty`], [`Error::NotANumber`] / [`Error::NonFinite`] /
/// [`Error::DecimalComma`] / [`Error::RaggedRow`] / [`Error::MissingColumn`] naming line
/// and column, [`Error::UnknownColumnName`].
pub fn read_table(path: &Path, columns: &[Column], decimal_comma: bool) -> Result<Table> {
    if columns.is_empty() {
        return Err(Error::invalid(
            Param::Columns,
            "",
            "name at least one column",
        ));
    }
    let io = |source| Error::Io {
        path: path.to_path_buf(),
        source,
    };
    let text = if path == Path::new("-") {
        let mut v = Vec::new();
        std::io::stdin().lock().read_to_end(&mut v).map_err(io)?;
        v
    } else {
        std::fs::read(path).map_err(io)?
    };
    let text = text.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(&text);
    let mut parser = TextParser::new(path, columns, decimal_comma);
    let mut out = Table {
        columns: vec![Vec::new(); columns.len()],
        lines: Vec::new(),
    };
    let mut row: Vec<&[u8]> = Vec::new();
    for raw in text.split(|&b| b == b'\n') {
        parser.line_no += 1;
        let Some(line) = parser.content(raw)? else {
            continue;
        };
        if parser.layout.is_none() && parser.first_line(line)? {
            continue;
        }
        let (delim, idx) = parser.layout.clone().expect("layout set");
        parser.check_cells(line, delim)?;
        row.clear();
        row.extend(cells(line, delim));
        for (k, &i) in idx.iter().enumerate() {
            let Some(cell) = row.get(i) else {
                return Err(parser.missing(line, delim, k));
            };
            let v = parser.number(cell, i)?;
            if !in_range(v) {
                return Err(Error::NonFinite {
                    at: parser.at(i + 1),
                    cell: lossy(cell),
                });
            }
            out.columns[k].push(v);
        }
        out.lines.push(parser.line_no);
    }
    if out.lines.is_empty() {
        return Err(Error::Empty {
            file: path.to_path_buf(),
        });
    }
    Ok(out)
}

#[cfg(test)]
mod table_tests {
    use super::*;

    #[test]
    fn several_named_columns_in_one_pass_with_their_lines() {
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("imu.csv");
        std::fs::write(&p, "t,gx,gy\n# note\n0.0,1,2\n0.01,3,4\n\n0.02,5,6\n").unwrap();
        let cols: Vec<Column> = ["t", "gy", "2"]
            .iter()
            .map(|c| c.parse().unwrap())
            .collect();
        let t = read_table(&p, &cols, false).unwrap();
        assert_eq!(t.columns[0], vec![0.0, 0.01, 0.02]);
        assert_eq!(t.columns[1], vec![2.0, 4.0, 6.0]);
        assert_eq!(t.columns[2], vec![1.0, 3.0, 5.0]);
        assert_eq!(t.lines, vec![3, 4, 6]);
        std::fs::write(&p, "t,gx\n0,1\n1,x\n").unwrap();
        let e = read_table(&p, &["gz".parse().unwrap()], false).unwrap_err();
        assert!(matches!(e, Error::UnknownColumnName { .. }), "{e}");
        let e = read_table(&p, &["gx".parse().unwrap()], false)
            .unwrap_err()
            .to_string();
        assert!(e.contains(":3: column 2"), "{e}");
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Write;
    use std::path::PathBuf;

    fn opts(input: InputKind) -> ReadOptions {
        ReadOptions {
            format: Format::Text,
            input,
            tau0_s: 1.0,
            column: Column::Index(1),
            allow_gaps: false,
            decimal_comma: false,
        }
    }

    fn write(dir: &tempfile::TempDir, name: &str, bytes: &[u8]) -> PathBuf {
        let p = dir.path().join(name);
        std::fs::File::create(&p).unwrap().write_all(bytes).unwrap();
        p
    }

    const RATE: InputKind = InputKind::Rate(RateUnit::DegPerHour);

    #[test]
    fn text_variants() {
        let d = tempfile::tempdir().unwrap();
        let cases: [(&str, &[u8], Column); 6] = [
            ("plain", b"1\n2\n3\n", Column::Index(1)),
            ("crlf", b"# c\r\n1\r\n2\r\n3\r\n", Column::Index(1)),
            ("csv", b"a,b\n9,1\n9,2\n9,3 # x\n", Column::Name("b".into())),
            ("tab", b"9\t1\n9\t2\n\n9\t3\n", Column::Index(2)),
            ("ws", b"  9   1\n 9 2\n9 3  \n", Column::Index(2)),
            ("semi", b"x;y\n1;0\n2;0\n3;0\n", Column::Index(1)),
        ];
        for (name, bytes, col) in cases {
            let p = write(&d, name, bytes);
            let mut o = opts(RATE);
            o.column = col;
            let s = read_series(&p, &o).unwrap_or_else(|e| panic!("{name}: {e}"));
            assert_eq!(s.rates().collect::<Vec<_>>(), vec![1.0, 2.0, 3.0], "{name}");
        }
    }

    #[test]
    fn kinds_and_units() {
        let d = tempfile::tempdir().unwrap();
        let p = write(&d, "c", b"138000\n0\n");
        let mut o = opts(InputKind::Counts {
            scale_factor_per_rad: 1.38e5,
        });
        o.tau0_s = 2.0;
        let s = read_series(&p, &o).unwrap();
        let r: Vec<f64> = s.rates().collect();
        // 1 rad in 2 s = 0.5 rad/s.
        assert!((r[0] - 0.5 * DEG_PER_RAD * 3600.0).abs() < crate::prec::RATE_FROM_ANGLE_ABS);
        let p = write(&d, "a", b"0\n1\n3\n");
        let s = read_series(&p, &opts(InputKind::Angle(AngleUnit::Deg))).unwrap();
        assert_eq!(s.rates().collect::<Vec<_>>(), vec![3600.0, 7200.0]);
        let p = write(&d, "r", b"1\n");
        let s = read_series(&p, &opts(InputKind::Rate(RateUnit::DegPerSecond))).unwrap();
        assert_eq!(s.rates().next(), Some(3600.0));
        assert_eq!(s.unit(), SeriesUnit::DegPerHour);
        let s = read_series(&p, &opts(InputKind::Rate(RateUnit::None))).unwrap();
        assert_eq!(s.unit(), SeriesUnit::None);
    }

    #[test]
    fn binary_formats() {
        let d = tempfile::tempdir().unwrap();
        let vals = [1.0f64, -2.0, 3.0];
        let mut b64 = Vec::new();
        let mut b32 = Vec::new();
        let mut i32b = Vec::new();
        let mut i64b = Vec::new();
        for v in vals {
            b64.extend(v.to_le_bytes());
            b32.extend((v as f32).to_le_bytes());
            i32b.extend((v as i32).to_le_bytes());
            i64b.extend((v as i64).to_le_bytes());
        }
        for (fmt, bytes) in [
            (Format::F64, b64),
            (Format::F32, b32),
            (Format::I32, i32b),
            (Format::I64, i64b),
        ] {
            let p = write(&d, "b", &bytes);
            let mut o = opts(RATE);
            o.format = fmt;
            let s = read_series(&p, &o).unwrap();
            assert_eq!(s.rates().collect::<Vec<_>>(), vals.to_vec(), "{fmt:?}");
        }
        let p = write(&d, "t", &[0u8; 12]);
        let mut o = opts(RATE);
        o.format = Format::F64;
        assert!(matches!(
            read_series(&p, &o),
            Err(Error::TruncatedBinary { .. })
        ));
        let mut nan = 1.0f64.to_le_bytes().to_vec();
        nan.extend(f64::NAN.to_le_bytes());
        let p = write(&d, "n", &nan);
        let e = read_series(&p, &o).unwrap_err();
        assert!(e.to_string().contains("sample 2"), "{e}");
        // Several read chunks: the in-place f64 path gives the per-value path's bits
        // (f32 goes value by value), and a bad value deep in names its place.
        let n = 3 * READ_BYTES / 8 + 17;
        let y: Vec<f64> = (0..n).map(|k| ((k * 7919) % 1000) as f64 - 499.5).collect();
        let bytes: Vec<u8> = y.iter().flat_map(|v| v.to_le_bytes()).collect();
        let p = write(&d, "long", &bytes);
        let mut o = opts(RATE);
        o.format = Format::F64;
        let s = read_series(&p, &o).unwrap();
        // The first sample is the removed offset.
        let y0: Vec<f64> = y.iter().map(|v| v - y[0]).collect();
        let want = Series::from_rate(&y0, o.tau0_s, s.unit()).unwrap();
        assert_eq!(s.phase(), want.phase());
        assert_eq!(s.rate_offset(), y[0]);
        let mut bad = bytes.clone();
        let k = READ_BYTES / 8 + 5;
        bad[8 * k..8 * k + 8].copy_from_slice(&f64::INFINITY.to_le_bytes());
        let p = write(&d, "bad", &bad);
        let e = read_series(&p, &o).unwrap_err();
        assert!(
            matches!(e, Error::NonFiniteBinary { index, offset, .. }
                if index == k as u64 + 1 && offset == 8 * k as u64),
            "{e}"
        );
        // A finite value that overflows once scaled or summed is refused the same way,
        // on the vectorised path and value by value (the fuzzer's -2.8e307 count).
        for (at, v) in [(k, -2.8e307f64), (3, 1e151)] {
            let mut big = bytes.clone();
            big[8 * at..8 * at + 8].copy_from_slice(&v.to_le_bytes());
            let p = write(&d, "big", &big);
            let e = read_series(&p, &o).unwrap_err();
            assert!(
                matches!(e, Error::NonFiniteBinary { index, .. } if index == at as u64 + 1),
                "{e}"
            );
        }
    }

    #[test]
    fn errors_name_line_and_column() {
        let d = tempfile::tempdir().unwrap();
        let p = write(&d, "bad.csv", b"a,b\n1,2\n3,x\n");
        let mut o = opts(RATE);
        o.column = Column::Index(2);
        let e = read_series(&p, &o).unwrap_err().to_string();
        assert!(
            e.contains("bad.csv:3: column 2") && e.contains("\"x\""),
            "{e}"
        );
        let p = write(&d, "short.csv", b"a,b\n1,2\n3\n");
        let e = read_series(&p, &o).unwrap_err().to_string();
        assert!(
            e.contains("short.csv:3")
                && e.contains("1 cell(s) where the first data line (line 2) has 2"),
            "{e}"
        );
        let p = write(&d, "no2.csv", b"a\n1\n");
        let e = read_series(&p, &o).unwrap_err().to_string();
        assert!(e.contains("no column 2"), "{e}");
        let p = write(&d, "empty", b"# nothing\n\n");
        assert!(matches!(read_series(&p, &o), Err(Error::Empty { .. })));
        let p = write(&d, "inf", b"1\ninf\n");
        let e = read_series(&p, &opts(RATE)).unwrap_err().to_string();
        assert!(
            e.contains("inf:2: column 1") && e.contains("non-finite"),
            "{e}"
        );
        let p = write(&d, "nan", b"1\nNaN\n");
        assert!(read_series(&p, &opts(RATE)).is_err());
        let mut o = opts(RATE);
        o.column = Column::Name("zz".into());
        let p = write(&d, "h", b"a,b\n1,2\n");
        let e = read_series(&p, &o).unwrap_err().to_string();
        assert!(e.contains("no column named \"zz\""), "{e}");
        let mut o = opts(RATE);
        o.tau0_s = 0.0;
        assert!(read_series(&p, &o)
            .unwrap_err()
            .to_string()
            .contains("invalid tau0_s"));
        let o = opts(InputKind::Counts {
            scale_factor_per_rad: -1.0,
        });
        assert!(read_series(&p, &o)
            .unwrap_err()
            .to_string()
            .contains("invalid scale_factor"));
    }

    #[test]
    fn gaps() {
        let d = tempfile::tempdir().unwrap();
        let p = write(&d, "g", b"1\nnan\n3\n");
        let mut o = opts(RATE);
        o.allow_gaps = true;
        let s = read_series(&p, &o).unwrap();
        assert_eq!(s.n_samples(), 3);
        assert_eq!(s.missing_prefix().unwrap(), &[0, 0, 1, 1]);
        // A missing angle point marks both rates it bounds.
        let p = write(&d, "ga", b"0\n1\nnan\n3\n4\n");
        let mut o = opts(InputKind::Angle(AngleUnit::None));
        o.allow_gaps = true;
        let s = read_series(&p, &o).unwrap();
        assert_eq!(s.n_samples(), 4);
        assert_eq!(s.missing_prefix().unwrap(), &[0, 0, 1, 2, 2]);
        assert_eq!(s.rates().collect::<Vec<_>>(), vec![1.0, 0.0, 0.0, 1.0]);
    }
}
