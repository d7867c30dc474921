//! Library errors. Every variant carries the bad value and where it was.

use std::path::PathBuf;

/// Where in a text input something went wrong (1-based line and column).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Location {
    /// The file (or `-` for standard input / in-memory data).
    pub file: PathBuf,
    /// 1-based line number.
    pub line: u64,
    /// 1-based column (field) number; 0 when the error concerns the whole line or file.
    pub column: usize,
}

impl std::fmt::Display for Location {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.column > 0 {
            write!(
                f,
                "{}:{}: column {}",
                self.file.display(),
                self.line,
                self.column
            )
        } else {
            write!(f, "{}:{}", self.file.display(), self.line)
        }
    }
}

/// Defines [`Param`] from one list of `Variant => "neutral_name"`, with
/// [`Param::name`] and [`Param::ALL`] generated from it, so that a new parameter has its
/// name and its place in `ALL` where it is declared.
macro_rules! params {
    ($($(#[doc = $doc:literal])* $variant:ident => $name:literal,)*) => {
        /// A parameter the library checks, named by what it is rather than by how a front end
        /// spells it: the CLI maps each to its flag, the manifest to its key, the Python binding
        /// to its keyword. [`Param::name`] is the neutral name (snake_case, units in the name,
        /// as a manifest or config file writes it).
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
        #[non_exhaustive]
        pub enum Param {
            $($(#[doc = $doc])* $variant,)*
            /// A parameter named by the caller, printed as given: a field of the library's own
            /// types (the covariance model's `t_c_s`), or a front end's own flag (the CLI's
            /// `--threads`).
            Named(&'static str),
        }

        impl Param {
            /// The neutral name: snake_case with units, as a manifest or config file writes it
            /// (`tau0_s`, `scale_factor`).
            pub fn name(self) -> &'static str {
                match self {
                    $(Param::$variant => $name,)*
                    Param::Named(s) => s,
                }
            }

            /// Every parameter with a neutral name of its own (all but [`Param::Named`]).
            pub const ALL: [Param; [$(stringify!($variant)),*].len()] = [$(Param::$variant),*];
        }
    };
}

params! {
    /// The sample interval tau0, s.
    Tau0 => "tau0_s",
    /// A counts input's scale factor K, pulses per radian (also the cavity's).
    ScaleFactor => "scale_factor",
    /// The file format (text, f64, f32, i32, i64).
    Format => "format",
    /// The rate or angle unit of the input.
    Unit => "unit",
    /// What the samples are (counts, rate, angle).
    Input => "input",
    /// The column of a text file.
    Column => "column",
    /// Text cells written with a decimal comma.
    DecimalComma => "decimal_comma",
    /// The columns of a multi-column table.
    Columns => "columns",
    /// The time column of a log.
    TimeColumn => "time_column",
    /// The unit of a log's time column.
    TimeUnit => "time_unit",
    /// The sampling rate, Hz.
    RateHz => "rate_hz",
    /// Samples given in memory.
    Data => "data",
    /// The variance estimator.
    Estimator => "estimator",
    /// The confidence level of intervals.
    Confidence => "confidence",
    /// The power-law noise exponent alpha.
    Alpha => "alpha",
    /// The equivalent degrees of freedom.
    Edf => "edf",
    /// The tau grid.
    Taus => "taus",
    /// The outlier policy.
    Outliers => "outliers",
    /// The sensor kind (gyro, accel).
    Sensor => "sensor",
    /// The accelerometer unit.
    AccelUnit => "accel_unit",
    /// The unit of the outputs.
    OutputUnit => "output_unit",
    /// The results file.
    Output => "output",
    /// The figure file.
    Plot => "plot",
    /// The simulator's output file or folder.
    SimOutput => "out",
    /// What the simulator writes (counts, rate, ideal rate).
    SimOutputKind => "output_kind",
    /// The number of samples.
    Samples => "n_samples",
    /// The sweep's runs.
    Sweep => "sweep",
    /// A run's campaign name.
    Campaign => "campaign",
    /// A run's discharge current, mA.
    CurrentMa => "current_ma",
    /// A run's detected intensity P, V.
    Intensity => "intensity",
    /// A run's a1, 1e-8 deg^2/h.
    A1 => "a1",
    /// A run's a1 standard error, 1e-8 deg^2/h.
    A1Stderr => "a1_stderr",
    /// The simulator's intensities, V (one run each).
    Intensities => "intensities",
    /// The simulator's discharge currents, mA (one per intensity).
    Currents => "currents",
    /// The angle random walk, deg/sqrt(h).
    Arw => "arw_deg_per_sqrt_h",
    /// The non-quantum part b0 of a1, 1e-8 deg^2/h.
    B0 => "b0_1e8_deg2_per_h",
    /// The quantum coefficient b1, 1e-8 deg^2/h V.
    B1 => "b1_1e8_deg2_per_h_v",
    /// The constant bias, deg/h.
    Bias => "bias_deg_per_h",
    /// The bias instability B, deg/h.
    BiasInstability => "bias_instability_deg_per_h",
    /// The rate random walk K, deg/h/sqrt(h).
    Rrw => "rrw_deg_per_h_per_sqrt_h",
    /// The rate ramp R, deg/h^2.
    Ramp => "ramp_deg_per_h2",
    /// Counts per pulse.
    Resolution => "resolution",
    /// A Gauss-Markov rate component.
    Markov => "markov",
    /// A sinusoidal rate component.
    Sine => "sine",
    /// The low-pass bandwidth, Hz.
    Bandwidth => "lowpass_bandwidth_hz",
    /// The moving average's taps.
    MovingAverage => "moving_average_taps",
    /// The decimation factor.
    Decimation => "decimation",
    /// The output's LSB, deg/h.
    Lsb => "lsb_deg_per_h",
    /// Outliers added by the simulator.
    Spikes => "spikes",
    /// The cavity's number of modes.
    Modes => "modes",
    /// The cavity's optical path length, m.
    PathLength => "path_length_m",
    /// The power per mode, W.
    Power => "power_w",
    /// The laser frequency, Hz.
    Frequency => "frequency_hz",
    /// The cavity's round-trip loss.
    Loss => "loss",
    /// The cavity's quality factor.
    QFactor => "q_factor",
    /// The lock-in threshold, deg/s.
    LockInThreshold => "lock_in_threshold_deg_per_s",
    /// The dither frequency, Hz.
    DitherFrequency => "dither_frequency_hz",
    /// The dither rate amplitude, deg/s.
    DitherAmplitude => "dither_amplitude_deg_per_s",
    /// The crossing acceleration, deg/s^2.
    CrossingAcceleration => "crossing_acceleration_deg_per_s2",
    /// The fitted model's terms.
    Terms => "terms",
    /// The smallest tau of the fit, s.
    TauMin => "tau_min_s",
    /// The largest tau of the fit, s.
    TauMax => "tau_max_s",
    /// The fit range policy.
    Range => "range",
    /// The fit's weighting.
    Weighting => "weighting",
    /// The quantization model of the fit.
    Quantization => "quantization",
    /// How the fit's standard errors are computed.
    Uncertainty => "uncertainty",
    /// The number of bootstrap replicates.
    BootstrapReplicates => "bootstrap_replicates",
}

impl Param {
    /// The parameter whose neutral name is `name`.
    pub fn from_name(name: &str) -> Option<Param> {
        Param::ALL.into_iter().find(|p| p.name() == name)
    }

    /// The parameter as a message mentions it: its neutral name in backquotes
    /// (`` `scale_factor` ``), which a front end spells its own way with [`respell`].
    pub fn mention(self) -> String {
        format!("`{}`", self.name())
    }

    /// A setting of a choice parameter as a message mentions it (`` `outliers = remove` ``),
    /// which a front end spells its own way with [`respell`].
    pub fn mention_setting(self, value: &str) -> String {
        format!("`{} = {value}`", self.name())
    }
}

/// How a front end spells the parameters that the library's messages mention
/// ([`Param::mention`], [`Param::mention_setting`]): the CLI as flags (`--scale-factor`,
/// `--outliers remove`), the Python binding as keywords.
pub trait Spelling {
    /// The parameter.
    fn param(&self, p: Param) -> String;
    /// The parameter set to `value`.
    fn setting(&self, p: Param, value: &str) -> String;
}

/// The spelling of a manifest or config file: a parameter by its key (its neutral name,
/// `scale_factor`), a setting as the line that writes it (`outliers = "remove"`).
pub struct Keys;

impl Spelling for Keys {
    fn param(&self, p: Param) -> String {
        p.name().to_string()
    }
    fn setting(&self, p: Param, value: &str) -> String {
        format!("{} = \"{value}\"", p.name())
    }
}

/// `text` (an error's or a warning's message) with every parameter it mentions spelled
/// by `spelling`; other backquoted text is kept as it is.
pub fn respell(text: &str, spelling: &dyn Spelling) -> String {
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    while let Some(open) = rest.find('`') {
        out.push_str(&rest[..open]);
        let after = &rest[open + 1..];
        let Some(close) = after.find('`') else {
            rest = &rest[open..];
            break;
        };
        let inner = &after[..close];
        let spelled = match inner.split_once(" = ") {
            Some((name, value)) => Param::from_name(name).map(|p| spelling.setting(p, value)),
            None => Param::from_name(inner).map(|p| spelling.param(p)),
        };
        match spelled {
            Some(s) => out.push_str(&s),
            None => {
                out.push('`');
                out.push_str(inner);
                out.push('`');
            }
        }
        rest = &after[close + 1..];
    }
    out.push_str(rest);
    out
}

impl std::fmt::Display for Param {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// A name kept as given ([`Param::Named`]).
impl From<&'static str> for Param {
    fn from(s: &'static str) -> Self {
        Param::Named(s)
    }
}

/// Errors of the gyronoise library.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// An I/O error while reading or writing a file.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// An output file that is one of the inputs (same file, also through links).
    #[error("{}: the output is the input {} (refusing to overwrite it)", output.display(), input.display())]
    OutputIsInput {
        /// The output as given.
        output: PathBuf,
        /// The input it would replace.
        input: PathBuf,
    },
    /// A cell that should hold a number does not.
    #[error("{at}: not a number: {cell:?}")]
    NotANumber {
        /// Where.
        at: Location,
        /// The cell's text.
        cell: String,
    },
    /// A NaN or infinite value where it is not allowed.
    #[error("{at}: non-finite value {cell:?} (NaN, infinity and, as samples, magnitudes above 1e150 in the input's unit are not allowed here)")]
    NonFinite {
        /// Where.
        at: Location,
        /// The cell's text.
        cell: String,
    },
    /// A cell written with a decimal comma, read without [`Param::DecimalComma`].
    #[error("{at}: {cell:?} looks like a number with a decimal comma{hint}; give `decimal_comma` to read it so (the delimiter is then ';', tab or space), or write decimal points")]
    DecimalComma {
        /// Where.
        at: Location,
        /// The cell (or line) as read, shortened.
        cell: String,
        /// What else it could be.
        hint: String,
    },
    /// A text file in UTF-16 (a byte-order mark, or NUL bytes between ASCII
    /// characters); gyronoise reads UTF-8 (and ASCII).
    #[error("{}: the file is UTF-16 text; gyronoise reads UTF-8: convert it (iconv -f UTF-16 -t UTF-8 IN > OUT, or save as UTF-8)", file.display())]
    Utf16 {
        /// The file.
        file: PathBuf,
    },
    /// A column asked for by a header name that several columns have.
    #[error("{at}: the header has {} columns named {name:?} (columns {}); name the column by its number", columns.len(), columns.iter().map(|c| c.to_string()).collect::<Vec<_>>().join(", "))]
    AmbiguousColumn {
        /// The header line.
        at: Location,
        /// The name asked for.
        name: String,
        /// The 1-based columns of that name.
        columns: Vec<usize>,
    },
    /// A blank line between data lines (a sample or row left empty).
    #[error("{at}: a blank line between data lines (the next is line {next}); skipping it would shift the time base by one sample: write nan for a missing sample (a gap where gaps are allowed), or delete the line")]
    BlankLine {
        /// The blank line.
        at: Location,
        /// The data line after it.
        next: u64,
    },
    /// A data line with more or fewer cells than the first data line.
    #[error("{at}: {found} cell(s) where the first data line (line {first_line}) has {expected}")]
    RaggedRow {
        /// Where.
        at: Location,
        /// Cells on this line.
        found: usize,
        /// Cells on the first data line.
        expected: usize,
        /// The first data line's number.
        first_line: u64,
    },
    /// The requested column does not exist on a line or in the header.
    #[error("{at}: no column {column} (this line has {found} column(s))")]
    MissingColumn {
        /// Where.
        at: Location,
        /// The column asked for (index or name).
        column: String,
        /// How many columns were found.
        found: usize,
    },
    /// A header column name that is not in the header.
    #[error("{}: no column named {name:?} in the header (columns: {header})", file.display())]
    UnknownColumnName {
        /// The file.
        file: PathBuf,
        /// The name asked for.
        name: String,
        /// The header as read.
        header: String,
    },
    /// The input holds no samples.
    #[error("{}: no data (the file is empty or holds only comments/header)", file.display())]
    Empty {
        /// The file.
        file: PathBuf,
    },
    /// A NaN or infinite value in a binary file.
    #[error("{}: sample {index} (byte offset {offset}): non-finite value {value:e} (NaN, infinity and magnitudes above 1e150 in the input's unit are not allowed here)", file.display())]
    NonFiniteBinary {
        /// The file.
        file: PathBuf,
        /// 1-based sample index.
        index: u64,
        /// Byte offset of the sample.
        offset: u64,
        /// The value.
        value: f64,
    },
    /// A binary file whose length is not a whole number of samples.
    #[error("{}: {len} bytes is not a whole number of {width}-byte samples", file.display())]
    TruncatedBinary {
        /// The file.
        file: PathBuf,
        /// File length in bytes.
        len: u64,
        /// Sample width in bytes.
        width: usize,
    },
    /// A parameter outside its allowed range. Displayed with the parameter's neutral name
    /// ([`Param::name`]); a front end rewrites it in its own spelling.
    #[error("invalid {param} = {value}: {reason}")]
    InvalidParameter {
        /// The parameter.
        param: Param,
        /// The value given.
        value: String,
        /// Why it is refused.
        reason: String,
    },
    /// Too few samples for what was asked.
    #[error("too few samples: {what} needs at least {needed} samples, the series has {have}")]
    TooFewSamples {
        /// What needed them.
        what: String,
        /// How many are needed.
        needed: u64,
        /// How many there are.
        have: u64,
    },
    /// A manifest or sweep table problem.
    #[error("{}: {message}", file.display())]
    Manifest {
        /// The manifest file.
        file: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// The data do not allow the computation (for example a singular fit).
    #[error("{0}")]
    Numerical(String),
    /// An estimator that does not tolerate gaps was given a series with missing samples.
    #[error(
        "{estimator} does not accept gaps: the series has {n_missing} missing sample(s) \
         (only the overlapping Allan variance, oavar, skips terms that touch a gap)"
    )]
    GapsNotSupported {
        /// The estimator's name.
        estimator: String,
        /// How many rate samples are missing.
        n_missing: usize,
    },
    /// Timestamps that cannot be a sampling clock (repeated, backwards, or a gap where
    /// gaps are not accepted), naming the sample as the source counts it.
    #[error("{source_name}: {at}: {reason}")]
    BadTimestamps {
        /// The file or bag.
        source_name: String,
        /// The sample: "line 12" for text, "message 5" for a bag.
        at: String,
        /// What is wrong, with the times.
        reason: String,
    },
    /// A sampling clock whose rate changes within the record: one sample interval
    /// cannot describe it, and an average of the two would be neither.
    #[error(
        "{source_name}: {at}: the sampling rate changes here: {} Hz against {} Hz where \
         the record starts; one record has one sample interval: cut the record where \
         the rate changes and analyse each part",
        crate::fmt::short(*rate_here_hz, 6),
        crate::fmt::short(*rate_hz, 6)
    )]
    RateChange {
        /// The file or bag.
        source_name: String,
        /// The first sample at the other rate, as the source counts it.
        at: String,
        /// The rate there, Hz.
        rate_here_hz: f64,
        /// The rate where the record starts (or of most of it), Hz.
        rate_hz: f64,
    },
    /// A sample value that is not allowed (NaN, infinity, or a magnitude above
    /// [`crate::read::MAX_SAMPLE_MAGNITUDE`]), in a source named by sample (a bag's
    /// message) rather than by line and column.
    #[error("{source_name}: {at}: non-finite value {value:e} (NaN, infinity and, as samples, magnitudes above 1e150 in the input's unit are not allowed here)")]
    NonFiniteSample {
        /// The file or bag.
        source_name: String,
        /// The sample and field: "message 5 on /imu, angular_velocity.x".
        at: String,
        /// The value.
        value: f64,
    },
}

/// Shorthand for results of this library.
pub type Result<T, E = Error> = std::result::Result<T, E>;

impl Error {
    /// An [`Error::InvalidParameter`].
    pub fn invalid(param: impl Into<Param>, value: impl std::fmt::Display, reason: &str) -> Self {
        Error::InvalidParameter {
            param: param.into(),
            value: value.to_string(),
            reason: reason.to_string(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Upper;
    impl Spelling for Upper {
        fn param(&self, p: Param) -> String {
            p.name().to_uppercase()
        }
        fn setting(&self, p: Param, value: &str) -> String {
            format!("{}:{value}", self.param(p))
        }
    }

    #[test]
    fn names_are_unique_and_found_again() {
        for p in Param::ALL {
            assert_eq!(Param::from_name(p.name()), Some(p), "{p:?}");
        }
        assert_eq!(Param::from_name("no_such_parameter"), None);
    }

    #[test]
    fn respell_replaces_mentions_only() {
        let text = format!(
            "give {} or {}; `not a param`, `x = 1` and a lone ` stay",
            Param::ScaleFactor.mention(),
            Param::Outliers.mention_setting("keep")
        );
        assert_eq!(
            text,
            "give `scale_factor` or `outliers = keep`; `not a param`, `x = 1` and a lone ` stay"
        );
        assert_eq!(
            respell(&text, &Upper),
            "give SCALE_FACTOR or OUTLIERS:keep; `not a param`, `x = 1` and a lone ` stay"
        );
    }

    #[test]
    fn decimal_comma_error_mentions_its_parameter() {
        let e = Error::DecimalComma {
            at: Location {
                file: "a.txt".into(),
                line: 1,
                column: 1,
            },
            cell: "1,5".into(),
            hint: String::new(),
        };
        assert!(
            e.to_string().contains(&Param::DecimalComma.mention()),
            "{e}"
        );
    }
}
