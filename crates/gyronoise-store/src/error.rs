//! The store's errors.

use std::path::PathBuf;

/// What can go wrong with a store.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The file exists but is not a gyronoise store (not SQLite, or another program's
    /// database). It is left untouched.
    #[error("{path}: not a gyronoise store ({reason}); the file was left untouched")]
    NotAStore {
        /// The file.
        path: PathBuf,
        /// Why.
        reason: String,
    },
    /// The store was written by a newer gyronoise (a later schema).
    #[error("{path}: the store has schema version {found}, this gyronoise knows versions up to {supported}: use a newer gyronoise")]
    NewerSchema {
        /// The file.
        path: PathBuf,
        /// Its schema version.
        found: i64,
        /// The newest version this build knows.
        supported: i64,
    },
    /// A command that reads a store was given a file that does not exist.
    #[error(
        "{path}: no store there (add a campaign with `gyronoise store add` first, or give --store)"
    )]
    NoStore {
        /// The file.
        path: PathBuf,
    },
    /// A campaign lacks its gyro serial or date after both the input and the flags.
    #[error("campaign {campaign:?}: no {what} ({hint})")]
    MissingMeta {
        /// The campaign.
        campaign: String,
        /// `"gyro"` or `"date"`.
        what: &'static str,
        /// Where it could come from.
        hint: String,
    },
    /// The input and the flags disagree, or the import contradicts what is stored.
    #[error("{0}")]
    Conflict(String),
    /// A value given by the user is invalid.
    #[error("invalid {name} = {value:?}: {reason}")]
    Invalid {
        /// The flag or key.
        name: String,
        /// The value.
        value: String,
        /// Why.
        reason: String,
    },
    /// What was asked for is not in the store.
    #[error("{0}")]
    NotFound(String),
    /// An input file could not be read.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// SQLite failed (disk full, lock timeout, corruption found while reading).
    #[error("{path}: SQLite: {source}")]
    Sqlite {
        /// The store.
        path: PathBuf,
        /// The cause.
        #[source]
        source: rusqlite::Error,
    },
    /// A store whose schema lacks tables it must have (dropped by hand or by another
    /// program): nothing is read from it or written to it.
    #[error("{path}: the store is damaged: table(s) {} missing from its schema (version {version}); restore it from a backup", missing.join(", "))]
    Damaged {
        /// The store.
        path: PathBuf,
        /// Its schema version.
        version: i64,
        /// The tables not there.
        missing: Vec<String>,
    },
    /// A stored JSON document could not be read back.
    #[error("stored JSON: {0}")]
    Json(#[from] serde_json::Error),
}

impl Error {
    /// Whether the user can fix it by changing the input or the flags (the command line
    /// exits with 2 for these).
    pub fn is_user_error(&self) -> bool {
        !matches!(
            self,
            Error::Sqlite { .. } | Error::Json(_) | Error::Damaged { .. }
        )
    }
}

/// The store's result type.
pub type Result<T> = std::result::Result<T, Error>;
