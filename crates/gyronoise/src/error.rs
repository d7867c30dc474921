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
    #[error("{at}: non-finite value {cell:?} (NaN and infinity are not allowed here)")]
    NonFinite {
        /// Where.
        at: Location,
        /// The cell's text.
        cell: String,
    },
    /// A cell written with a decimal comma, read without `--decimal-comma`.
    #[error("{at}: {cell:?} looks like a number with a decimal comma{hint}; give --decimal-comma to read it so (the delimiter is then ';', tab or space), or write decimal points")]
    DecimalComma {
        /// Where.
        at: Location,
        /// The cell (or line) as read, shortened.
        cell: String,
        /// What else it could be.
        hint: String,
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
    #[error("{}: sample {index} (byte offset {offset}): non-finite value {value} (NaN and infinity are not allowed here)", file.display())]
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
    /// A parameter outside its allowed range (names the parameter as the user spells it).
    #[error("invalid {name} = {value}: {reason}")]
    InvalidParameter {
        /// The parameter (flag or key) name.
        name: String,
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
}

/// Shorthand for results of this library.
pub type Result<T, E = Error> = std::result::Result<T, E>;

impl Error {
    /// An [`Error::InvalidParameter`].
    pub fn invalid(name: &str, value: impl std::fmt::Display, reason: &str) -> Self {
        Error::InvalidParameter {
            name: name.to_string(),
            value: value.to_string(),
            reason: reason.to_string(),
        }
    }
}
