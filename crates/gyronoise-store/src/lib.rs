//! # gyronoise-store
//!
//! The results store: every campaign of every gyro, across years, in one SQLite file
//! that needs no server. A lab adds each campaign once (`gyronoise store add`) and asks
//! for any gyro's trend of b0 (the non-quantum ARW) and b1 across campaigns.
//!
//! ## The file
//!
//! SQLite 3 (the bundled library, the same everywhere), in WAL mode with
//! `synchronous = FULL` (a committed import survives a power cut, not only a killed
//! process), foreign keys on, and a busy timeout of [`BUSY_TIMEOUT`] so that importers
//! running at once wait for each other instead of failing. A new store is made whole under
//! a temporary name beside it and linked into place (never over an existing file), so
//! importers racing to create it never see a half-made one. `PRAGMA application_id` is
//! [`schema::APPLICATION_ID`]; a file that is not SQLite, or is another program's
//! database, is refused and left untouched. `PRAGMA user_version` is the schema version
//! ([`schema::SCHEMA_VERSION`]); an older store is migrated when opened, in one
//! transaction ([`schema::MIGRATIONS`]).
//!
//! **One transaction per import**: [`Store::add`] writes all campaigns of one input or
//! none, so a process killed mid-import leaves the store as it was before.
//!
//! ## Schema (version 2)
//!
//! | table | one row per | columns |
//! |---|---|---|
//! | `gyro` | gyro | `serial` (unique) |
//! | `campaign` | campaign of a gyro | `gyro_id`, `name` (unique per gyro), `date` (`YYYY-MM-DD`), `note` |
//! | `analysis` | analysis of a campaign's data with one set of options | `campaign_id`, `content_key` (unique, below), `added_at` (UTC), `tool_version`, `source_kind` (`manifest` or `table`), `source_path`, `source_size_bytes`, `source_sha256`, `options_json`; the sweep fit `b0`, `b0_stderr`, `b0_ci_low`, `b0_ci_high`, `b1`, `b1_stderr`, `b1_ci_low`, `b1_ci_high`, `b0_b1_correlation`, `error` (the paper's fitting error), `r_squared`, `weighted`, `n_runs`, `warnings_json`, and `sweep_json` (the whole [`gyronoise::sweep::CampaignFit`]) |
//! | `run` | run of an analysis | `analysis_id`, `ordinal`, `current_ma`, `intensity`, `a1`, `a1_stderr`, `a1_fit`, `b1_over_p`, `quantum_share`; for a manifest run the data file's `file_path`, `file_size_bytes`, `file_sha256`, `read_options_json`, `n_samples`, `estimator`; the model fit's `fit_tau_min_s`, `fit_tau_max_s`, `fit_n_points`, `weighting`, `reduced_chi2`, `fit_warnings_json`, `fit_json` (the whole [`gyronoise::model::ModelFit`]), `adequacy_json`, `model_adequate`, `adequacy_p_value` (NULL when the fit did not assess adequacy); `n_curve_points` and `n_terms` (the rows it owns below, so a partial write is detectable) |
//! | `term` | fitted term of a run | `run_id`, `name` (`a0`..`a4`, or a noise term's name with its unit), `kind` (`coefficient` or `noise_term`), `value`, `stderr`, `resolved`, `at_bound`, `fixed`, `unit` |
//! | `curve_point` | point of a run's stability curve | `run_id`, `m`, `tau_s`, `variance`, `deviation`, `n_terms`, `edf`, `alpha` (the noise type, `S_y ~ f^alpha`), `ci_low`, `ci_high` |
//!
//! Units are the library's: a1, b0, b1/P and `error` in 1e-8 deg^2/h, b1 in
//! 1e-8 deg^2/h · V, model coefficients in the units of
//! [`gyronoise::model::Term::coefficient_unit`], curve variances in the run's rate unit squared.
//! A non-finite number is stored as NULL.
//!
//! The term rows come from the typed fit ([`record::term_rows`]): each coefficient and
//! each IEEE term with its value, error and resolved flag (the term's one verdict, as
//! `fit --json` gives it); the whole fit is kept as JSON beside them.
//!
//! **Content key**: SHA-256 of the tool version, the analysis options and, per run, the
//! data file's SHA-256 with its read options (a manifest) or the run's values (a table).
//! Adding the same inputs with the same options again changes nothing
//! ([`AddOutcome::unchanged`]); other options make a new analysis of the same campaign.
//! The gyro, date and note are not in the key: the same analysis under another label is
//! refused ([`Error::Conflict`]) rather than stored twice. A campaign's trend point is
//! its latest analysis.
#![deny(missing_docs)]

mod error;
pub mod record;
pub mod schema;

pub use error::{Error, Result};
pub use record::{digest_file, CampaignRecord, DateFlag, Import, InputFile, MetaFlags, TermRow};

use rusqlite::{params, Connection, OpenFlags, OptionalExtension, TransactionBehavior};
use serde::Serialize;
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::time::Duration;

/// How long a writer waits for another's transaction before giving up.
pub const BUSY_TIMEOUT: Duration = Duration::from_secs(30);

/// The first 16 bytes of every SQLite 3 database file.
const SQLITE_HEADER: &[u8; 16] = b"SQLite format 3\0";

/// An open store.
#[derive(Debug)]
pub struct Store {
    conn: Connection,
    path: PathBuf,
}

/// The suffixes of the files SQLite keeps beside a store: the write-ahead log, its
/// shared-memory index and the rollback journal (`STORE-wal`, `STORE-shm`,
/// `STORE-journal`).
pub const SIDE_FILE_SUFFIXES: [&str; 3] = ["-wal", "-shm", "-journal"];

/// Whether `candidate` is one of the store's files: the store at `store` itself or one
/// of its side files ([`SIDE_FILE_SUFFIXES`]), whether or not it exists now, also
/// through a symbolic link or another spelling of its folder. An output written there
/// would be removed by SQLite when the store closes, or would damage the store for its
/// other readers.
pub fn is_store_file(store: &Path, candidate: &Path) -> bool {
    // The folder resolved, the name kept: a side file that does not exist yet still
    // compares by name.
    let resolve = |p: &Path| -> Option<PathBuf> {
        let name = p.file_name()?;
        let dir = match p.parent() {
            Some(d) if !d.as_os_str().is_empty() => d,
            _ => Path::new("."),
        };
        Some(std::fs::canonicalize(dir).ok()?.join(name))
    };
    let Some(s) = resolve(store) else {
        return false;
    };
    let mut names = vec![s.clone()];
    for suffix in SIDE_FILE_SUFFIXES {
        let mut n = s.clone().into_os_string();
        n.push(suffix);
        names.push(PathBuf::from(n));
    }
    let through_link = std::fs::canonicalize(candidate).ok();
    [resolve(candidate), through_link]
        .into_iter()
        .flatten()
        .any(|c| names.contains(&c))
}

/// `path` for an SQLite `file:` URI (RFC 3986): every byte but unreserved characters
/// and `/` percent-encoded, so `?`, `#` and `%` in a file name stay in the name.
fn uri_path(path: &Path) -> String {
    use std::os::unix::ffi::OsStrExt;
    let abs = std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf());
    let mut out = String::new();
    for &b in abs.as_os_str().as_bytes() {
        if b.is_ascii_alphanumeric() || b"-._~/".contains(&b) {
            out.push(b as char);
        } else {
            out.push_str(&format!("%{b:02X}"));
        }
    }
    out
}

/// Whether [`Store::open`] may create the file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OpenMode {
    /// Create the store when the file does not exist (`store add`).
    Create,
    /// The file must exist; opened for reading and writing (an older schema is
    /// migrated).
    Existing,
    /// The file must exist and be a store; opened read-only (SQLite's `mode=ro`, or
    /// `immutable=1` when no writer can exist: no `-wal` file and a folder this process
    /// cannot write), so a store in a read-only folder can be read, and an empty file is
    /// refused rather than given a schema: only [`OpenMode::Create`] creates. A store of
    /// an older schema is opened read-write once to migrate it.
    Read,
}

/// What [`Store::add`] did, campaign by campaign.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize)]
pub struct AddOutcome {
    /// Campaigns stored now: (gyro, campaign, analysis id).
    pub added: Vec<(String, String, i64)>,
    /// Campaigns whose analysis was already stored, unchanged: (gyro, campaign, analysis id).
    pub unchanged: Vec<(String, String, i64)>,
}

/// One campaign in [`Store::list`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CampaignSummary {
    /// Gyro serial.
    pub gyro: String,
    /// Campaign name.
    pub campaign: String,
    /// Date, `YYYY-MM-DD`.
    pub date: String,
    /// Note.
    pub note: Option<String>,
    /// Analyses stored.
    pub n_analyses: i64,
    /// The latest analysis (the one the trend uses).
    pub analysis_id: i64,
    /// Its b0, 1e-8 deg^2/h.
    pub b0: Option<f64>,
    /// Its standard error.
    pub b0_stderr: Option<f64>,
    /// Its b1, 1e-8 deg^2/h · V.
    pub b1: Option<f64>,
    /// Its standard error.
    pub b1_stderr: Option<f64>,
    /// Its runs.
    pub n_runs: i64,
    /// Where it came from: `manifest` or `table`.
    pub source_kind: String,
}

/// One campaign of a gyro's trend (its latest analysis).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrendPoint {
    /// Campaign name.
    pub campaign: String,
    /// Date, `YYYY-MM-DD`.
    pub date: String,
    /// b0 (non-quantum part of a1), 1e-8 deg^2/h.
    pub b0: Option<f64>,
    /// Standard error of b0.
    pub b0_stderr: Option<f64>,
    /// b1, 1e-8 deg^2/h · V (compares only within a campaign's detector gain).
    pub b1: Option<f64>,
    /// Standard error of b1.
    pub b1_stderr: Option<f64>,
    /// Number of runs N.
    pub n_runs: i64,
    /// 95 % interval of b0.
    pub b0_ci95: [Option<f64>; 2],
    /// 95 % interval of b1.
    pub b1_ci95: [Option<f64>; 2],
    /// The paper's fitting error, 1e-8 deg^2/h.
    pub error: Option<f64>,
    /// R^2 of the sweep fit.
    pub r_squared: Option<f64>,
    /// The analysis shown.
    pub analysis_id: i64,
}

/// A gyro's campaigns in date order.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Trend {
    /// Gyro serial.
    pub gyro: String,
    /// Its campaigns, by date (then name).
    pub campaigns: Vec<TrendPoint>,
}

/// One stored run in [`CampaignDetail`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunDetail {
    /// Place in the campaign.
    pub ordinal: i64,
    /// Discharge current, mA.
    pub current_ma: f64,
    /// Intensity P, V.
    pub intensity: f64,
    /// a1, 1e-8 deg^2/h.
    pub a1: Option<f64>,
    /// Its standard error.
    pub a1_stderr: Option<f64>,
    /// Fitted a1.
    pub a1_fit: Option<f64>,
    /// Quantum part b1/P.
    pub b1_over_p: Option<f64>,
    /// Quantum share.
    pub quantum_share: Option<f64>,
    /// The data file (manifest runs).
    pub file: Option<InputFile>,
    /// Read options.
    pub read_options: Option<Value>,
    /// Samples read.
    pub n_samples: Option<i64>,
    /// The fitted terms.
    pub terms: Vec<TermRow>,
    /// The fit's tau range, s.
    pub fit_tau_range_s: Option<[Option<f64>; 2]>,
    /// The fit's reduced chi-squared.
    pub reduced_chi2: Option<f64>,
    /// The model-adequacy assessment, when the fit made one.
    pub model_adequacy: Option<Value>,
    /// The fit's warnings.
    pub fit_warnings: Vec<String>,
    /// Points of the stability curve stored.
    pub n_curve_points: i64,
    /// The curve points (exports only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub curve: Option<Vec<Value>>,
    /// The whole fit (exports only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fit: Option<Value>,
}

/// One stored analysis in [`CampaignDetail`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AnalysisDetail {
    /// Its id.
    pub id: i64,
    /// When it was added, UTC.
    pub added_at: String,
    /// The gyronoise version that computed it.
    pub tool_version: String,
    /// `manifest` or `table`.
    pub source_kind: String,
    /// The manifest or table.
    pub source: InputFile,
    /// The analysis options.
    pub options: Value,
    /// The content key.
    pub content_key: String,
    /// The sweep fit (b0, b1 with errors and intervals, Error, R^2, runs, warnings).
    pub sweep: Value,
    /// The runs.
    pub runs: Vec<RunDetail>,
}

/// A campaign with every analysis stored.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CampaignDetail {
    /// Gyro serial.
    pub gyro: String,
    /// Campaign name.
    pub campaign: String,
    /// Date.
    pub date: String,
    /// Note.
    pub note: Option<String>,
    /// Analyses, oldest first.
    pub analyses: Vec<AnalysisDetail>,
}

/// The state of one input file in [`CheckReport`].
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum FileState {
    /// Present with the stored SHA-256.
    Ok,
    /// Present with another SHA-256 (the data the analysis used are gone).
    Changed,
    /// Not there (moved or archived).
    Missing,
}

/// One input file checked.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct FileCheck {
    /// The path stored.
    pub path: PathBuf,
    /// The SHA-256 stored.
    pub sha256: String,
    /// What was found.
    pub state: FileState,
    /// The analyses that used it.
    pub analyses: Vec<i64>,
}

/// What [`Store::check`] found.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct CheckReport {
    /// The store's schema version (`PRAGMA user_version`); in JSON `store_schema_version`,
    /// apart from the output's own `schema_version`.
    #[serde(rename = "store_schema_version")]
    pub schema_version: i64,
    /// `PRAGMA integrity_check`'s lines (`["ok"]` when sound).
    pub integrity: Vec<String>,
    /// Rows violating a foreign key.
    pub foreign_key_violations: i64,
    /// Analyses or runs missing rows they own (never expected: each import is one
    /// transaction).
    pub incomplete: Vec<String>,
    /// The input files.
    pub files: Vec<FileCheck>,
}

impl CheckReport {
    /// Whether the database is sound (integrity, foreign keys, completeness); files that
    /// changed or are missing do not make it unsound.
    pub fn database_ok(&self) -> bool {
        self.integrity == ["ok"] && self.foreign_key_violations == 0 && self.incomplete.is_empty()
    }
}

/// A finite number, or NULL.
fn fin(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}

impl Store {
    /// Opens (or, with [`OpenMode::Create`], creates) the store at `path`, migrating an
    /// older schema.
    ///
    /// # Errors
    /// [`Error::NoStore`] (missing file with [`OpenMode::Existing`]),
    /// [`Error::NotAStore`] (not SQLite, another program's database, a folder),
    /// [`Error::NewerSchema`], [`Error::Sqlite`].
    pub fn open(path: &Path, mode: OpenMode) -> Result<Store> {
        let not_store = |reason: &str| Error::NotAStore {
            path: path.to_path_buf(),
            reason: reason.into(),
        };
        match std::fs::metadata(path) {
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                if mode != OpenMode::Create {
                    return Err(Error::NoStore {
                        path: path.to_path_buf(),
                    });
                }
                Store::create_new(path)?;
            }
            Err(source) => {
                return Err(Error::Io {
                    path: path.to_path_buf(),
                    source,
                })
            }
            Ok(m) if m.is_dir() => return Err(not_store("it is a folder")),
            Ok(m) if m.len() > 0 => {
                let mut head = [0u8; 16];
                let n = {
                    use std::io::Read;
                    let mut f = std::fs::File::open(path).map_err(|source| Error::Io {
                        path: path.to_path_buf(),
                        source,
                    })?;
                    let mut n = 0;
                    while n < 16 {
                        match f.read(&mut head[n..]) {
                            Ok(0) => break,
                            Ok(k) => n += k,
                            Err(source) => {
                                return Err(Error::Io {
                                    path: path.to_path_buf(),
                                    source,
                                })
                            }
                        }
                    }
                    n
                };
                if n < 16 || &head != SQLITE_HEADER {
                    return Err(not_store("not an SQLite database"));
                }
            }
            Ok(_) if mode == OpenMode::Read => {
                return Err(not_store(
                    "an empty file (0 bytes); only adding results creates a store, and \
                     reading leaves the file as it is",
                ))
            }
            Ok(_) => {}
        }
        let sql = |source| Error::Sqlite {
            path: path.to_path_buf(),
            source,
        };
        let conn = if mode == OpenMode::Read {
            Store::open_read_only(path).map_err(sql)?
        } else {
            let mut flags = OpenFlags::SQLITE_OPEN_READ_WRITE | OpenFlags::SQLITE_OPEN_NO_MUTEX;
            if mode == OpenMode::Create {
                flags |= OpenFlags::SQLITE_OPEN_CREATE;
            }
            Connection::open_with_flags(path, flags).map_err(sql)?
        };
        conn.busy_timeout(BUSY_TIMEOUT).map_err(sql)?;
        // Identity before any write: a damaged or foreign file is refused untouched.
        // The three answers are read in one read transaction, from one state of the file:
        // another process may be creating the store at this moment, and read one by one
        // they could pair its schema with the application_id of before (a new store refused
        // as another program's).
        let probe = |conn: &Connection| -> rusqlite::Result<(i32, i64, i64)> {
            let tx = conn.unchecked_transaction()?;
            let app: i32 = tx.query_row("PRAGMA application_id", [], |r| r.get(0))?;
            let version: i64 = tx.query_row("PRAGMA user_version", [], |r| r.get(0))?;
            let tables: i64 =
                tx.query_row("SELECT count(*) FROM sqlite_schema", [], |r| r.get(0))?;
            tx.commit()?;
            Ok((app, version, tables))
        };
        let (app, version, tables) = probe(&conn).map_err(|e| match e {
            rusqlite::Error::SqliteFailure(f, _)
                if matches!(
                    f.code,
                    rusqlite::ErrorCode::NotADatabase | rusqlite::ErrorCode::DatabaseCorrupt
                ) =>
            {
                not_store("SQLite reports the file as damaged or not a database")
            }
            e => sql(e),
        })?;
        if app != schema::APPLICATION_ID && (tables > 0 || version != 0) {
            return Err(not_store(&format!(
                "an SQLite database of another program (application_id {app}, {tables} schema objects)"
            )));
        }
        if version > schema::SCHEMA_VERSION {
            return Err(Error::NewerSchema {
                path: path.to_path_buf(),
                found: version,
                supported: schema::SCHEMA_VERSION,
            });
        }
        if mode == OpenMode::Read {
            if version < schema::SCHEMA_VERSION {
                // An older schema is migrated once, read-write, as before.
                drop(conn);
                return Store::open(path, OpenMode::Existing);
            }
            conn.execute_batch("PRAGMA foreign_keys = ON;")
                .map_err(sql)?;
            let store = Store {
                conn,
                path: path.to_path_buf(),
            };
            store.check_tables(version)?;
            return Ok(store);
        }
        // A store is made in WAL mode and stays in it; the switch (which needs the file to
        // itself, and may fail at once rather than wait) is only for an empty file.
        let mode: String = conn
            .query_row("PRAGMA journal_mode", [], |r| r.get(0))
            .map_err(sql)?;
        if !mode.eq_ignore_ascii_case("wal") {
            Store::switch_to_wal(&conn).map_err(|e| match e {
                Some(e) => sql(e),
                None => not_store(&format!(
                    "SQLite could not switch it to WAL mode (journal mode {mode})"
                )),
            })?;
        }
        conn.execute_batch("PRAGMA foreign_keys = ON; PRAGMA synchronous = FULL;")
            .map_err(sql)?;
        let mut store = Store {
            conn,
            path: path.to_path_buf(),
        };
        store.migrate()?;
        store.check_tables(schema::SCHEMA_VERSION)?;
        Ok(store)
    }

    /// Refuses a store whose schema lacks one of [`schema::TABLES`] with a typed error
    /// ([`Error::Damaged`]), before any command meets it as a raw SQL error.
    fn check_tables(&self, version: i64) -> Result<()> {
        let mut st = self
            .conn
            .prepare("SELECT name FROM sqlite_schema WHERE type = 'table'")
            .map_err(self.sql())?;
        let have: Vec<String> = st
            .query_map([], |r| r.get(0))
            .map_err(self.sql())?
            .collect::<rusqlite::Result<_>>()
            .map_err(self.sql())?;
        let missing: Vec<String> = schema::TABLES
            .iter()
            .filter(|t| !have.iter().any(|h| h == *t))
            .map(|t| t.to_string())
            .collect();
        if missing.is_empty() {
            Ok(())
        } else {
            Err(Error::Damaged {
                path: self.path.clone(),
                version,
                missing,
            })
        }
    }

    /// A read-only connection to the existing store at `path`: `SQLITE_OPEN_READ_ONLY`
    /// (`mode=ro`), which still takes part in WAL locking through the `-shm` file;
    /// `immutable=1` when there is no `-wal` file and the folder cannot be written (a
    /// read-only folder or medium), where no writer can exist and SQLite could not
    /// create the `-shm` file it otherwise needs (SQLITE_READONLY_DIRECTORY).
    fn open_read_only(path: &Path) -> rusqlite::Result<Connection> {
        let flags = OpenFlags::SQLITE_OPEN_READ_ONLY | OpenFlags::SQLITE_OPEN_NO_MUTEX;
        let mut wal = path.as_os_str().to_owned();
        wal.push("-wal");
        let dir = match path.parent() {
            Some(d) if !d.as_os_str().is_empty() => d,
            _ => Path::new("."),
        };
        let writable_dir = tempfile::tempfile_in(dir).is_ok();
        if Path::new(&wal).exists() || writable_dir {
            return Connection::open_with_flags(path, flags);
        }
        let uri = format!("file:{}?immutable=1", uri_path(path));
        Connection::open_with_flags(uri, flags | OpenFlags::SQLITE_OPEN_URI)
    }

    /// `PRAGMA journal_mode = WAL`: `Err(None)` when SQLite answers with another mode.
    fn switch_to_wal(conn: &Connection) -> std::result::Result<(), Option<rusqlite::Error>> {
        let mode: String = conn
            .query_row("PRAGMA journal_mode = WAL", [], |r| r.get(0))
            .map_err(Some)?;
        if mode.eq_ignore_ascii_case("wal") {
            Ok(())
        } else {
            Err(None)
        }
    }

    /// Makes a new, empty store at `path` whole before anyone can see it: the schema is
    /// written into a temporary file beside it (unpredictable name, created exclusively),
    /// which is then linked to `path` only if `path` still does not exist. Two processes
    /// creating the same store at once thus never see each other's half-made file; the one
    /// that loses the race opens the winner's store. Nothing already at `path` is replaced.
    fn create_new(path: &Path) -> Result<()> {
        use std::os::unix::fs::PermissionsExt;
        let io = |source| Error::Io {
            path: path.to_path_buf(),
            source,
        };
        let dir = match path.parent() {
            Some(d) if !d.as_os_str().is_empty() => d,
            _ => Path::new("."),
        };
        let tmp = tempfile::Builder::new()
            .prefix(".gyronoise-store-")
            .suffix(".tmp")
            // As SQLite creates its files (0644, less the umask).
            .permissions(std::fs::Permissions::from_mode(0o644))
            .tempfile_in(dir)
            .map_err(io)?;
        let sql = |source| Error::Sqlite {
            path: path.to_path_buf(),
            source,
        };
        {
            let conn = Connection::open_with_flags(
                tmp.path(),
                OpenFlags::SQLITE_OPEN_READ_WRITE | OpenFlags::SQLITE_OPEN_NO_MUTEX,
            )
            .map_err(sql)?;
            Store::switch_to_wal(&conn).map_err(|e| match e {
                Some(e) => sql(e),
                None => Error::NotAStore {
                    path: path.to_path_buf(),
                    reason: "SQLite could not make it in WAL mode".into(),
                },
            })?;
            conn.execute_batch("PRAGMA synchronous = FULL;")
                .map_err(sql)?;
            let mut store = Store {
                conn,
                path: path.to_path_buf(),
            };
            store.migrate()?;
            // Closing the only connection checkpoints the log into the file and removes
            // the -wal and -shm files of the temporary name.
            store.conn.close().map_err(|(_, e)| sql(e))?;
        }
        match tmp.persist_noclobber(path) {
            Ok(_) => Ok(()),
            // Another process made it first: its store is opened instead.
            Err(e) if e.error.kind() == std::io::ErrorKind::AlreadyExists => Ok(()),
            Err(e) => Err(io(e.error)),
        }
    }

    fn sql(&self) -> impl Fn(rusqlite::Error) -> Error + '_ {
        move |source| Error::Sqlite {
            path: self.path.clone(),
            source,
        }
    }

    /// Brings the schema to [`schema::SCHEMA_VERSION`] in one transaction (re-reading the
    /// version inside it, so two processes upgrading at once upgrade once).
    fn migrate(&mut self) -> Result<()> {
        let path = self.path.clone();
        let sql = move |source| Error::Sqlite {
            path: path.clone(),
            source,
        };
        let tx = self
            .conn
            .transaction_with_behavior(TransactionBehavior::Immediate)
            .map_err(&sql)?;
        let version: i64 = tx
            .query_row("PRAGMA user_version", [], |r| r.get(0))
            .map_err(&sql)?;
        if version > schema::SCHEMA_VERSION {
            return Err(Error::NewerSchema {
                path: self.path.clone(),
                found: version,
                supported: schema::SCHEMA_VERSION,
            });
        }
        if version < schema::SCHEMA_VERSION {
            for m in &schema::MIGRATIONS[version as usize..] {
                tx.execute_batch(m).map_err(&sql)?;
            }
            tx.execute_batch(&format!(
                "PRAGMA application_id = {}; PRAGMA user_version = {};",
                schema::APPLICATION_ID,
                schema::SCHEMA_VERSION
            ))
            .map_err(&sql)?;
        }
        tx.commit().map_err(&sql)
    }

    /// The store's file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The schema version of the open store.
    ///
    /// # Errors
    /// [`Error::Sqlite`].
    pub fn schema_version(&self) -> Result<i64> {
        self.conn
            .query_row("PRAGMA user_version", [], |r| r.get(0))
            .map_err(self.sql())
    }

    /// Stores an import in one transaction: every campaign or none.
    ///
    /// # Errors
    /// [`Error::Conflict`] when a campaign's analysis is stored under another gyro,
    /// campaign or date, or the campaign is stored with another date (nothing is
    /// written then); [`Error::Sqlite`].
    pub fn add(&mut self, import: &Import) -> Result<AddOutcome> {
        let path = self.path.clone();
        let sql = move |source| Error::Sqlite {
            path: path.clone(),
            source,
        };
        let tx = self
            .conn
            .transaction_with_behavior(TransactionBehavior::Immediate)
            .map_err(&sql)?;
        let mut out = AddOutcome::default();
        for c in &import.campaigns {
            let gyro = &c.meta.gyro;
            let date = c.meta.date.to_string();
            let existing: Option<(i64, String, String, String)> = tx
                .query_row(
                    "SELECT a.id, g.serial, k.name, k.date FROM analysis a
                     JOIN campaign k ON k.id = a.campaign_id JOIN gyro g ON g.id = k.gyro_id
                     WHERE a.content_key = ?1",
                    [&c.content_key],
                    |r| Ok((r.get(0)?, r.get(1)?, r.get(2)?, r.get(3)?)),
                )
                .optional()
                .map_err(&sql)?;
            if let Some((id, g, k, d)) = existing {
                if (&g, &k, &d) == (gyro, &c.name, &date) {
                    out.unchanged.push((g, k, id));
                    continue;
                }
                return Err(Error::Conflict(format!(
                    "campaign {:?} of gyro {gyro:?} ({date}): the same data with the same options are stored as campaign {k:?} of gyro {g:?} ({d}), analysis {id}; the store does not relabel an analysis",
                    c.name
                )));
            }
            tx.execute(
                "INSERT INTO gyro (serial) VALUES (?1) ON CONFLICT (serial) DO NOTHING",
                [gyro],
            )
            .map_err(&sql)?;
            let gyro_id: i64 = tx
                .query_row("SELECT id FROM gyro WHERE serial = ?1", [gyro], |r| {
                    r.get(0)
                })
                .map_err(&sql)?;
            let campaign: Option<(i64, String, Option<String>)> = tx
                .query_row(
                    "SELECT id, date, note FROM campaign WHERE gyro_id = ?1 AND name = ?2",
                    params![gyro_id, c.name],
                    |r| Ok((r.get(0)?, r.get(1)?, r.get(2)?)),
                )
                .optional()
                .map_err(&sql)?;
            let campaign_id = match campaign {
                Some((id, d, _)) if d != date => {
                    let _ = id;
                    return Err(Error::Conflict(format!(
                        "campaign {:?} of gyro {gyro:?} is stored with date {d}; this import says {date}",
                        c.name
                    )));
                }
                Some((id, _, note)) => {
                    if note.is_none() && c.meta.note.is_some() {
                        tx.execute(
                            "UPDATE campaign SET note = ?1 WHERE id = ?2",
                            params![c.meta.note, id],
                        )
                        .map_err(&sql)?;
                    }
                    id
                }
                None => {
                    tx.execute(
                        "INSERT INTO campaign (gyro_id, name, date, note) VALUES (?1, ?2, ?3, ?4)",
                        params![gyro_id, c.name, date, c.meta.note],
                    )
                    .map_err(&sql)?;
                    tx.last_insert_rowid()
                }
            };
            let id = insert_analysis(&tx, import, c, campaign_id).map_err(&sql)?;
            out.added.push((gyro.clone(), c.name.clone(), id));
        }
        tx.commit().map_err(&sql)?;
        Ok(out)
    }

    /// Every campaign (of one gyro, when given), by gyro, date and name.
    ///
    /// # Errors
    /// [`Error::NotFound`] for a gyro not stored; [`Error::Sqlite`].
    pub fn list(&self, gyro: Option<&str>) -> Result<Vec<CampaignSummary>> {
        // An unknown gyro is refused as `trend` refuses it, never an empty list.
        if let Some(g) = gyro {
            if !self.gyros()?.iter().any(|k| k == g) {
                return Err(self.unknown_gyro(g)?);
            }
        }
        let mut st = self
            .conn
            .prepare_cached(
                "SELECT g.serial, k.name, k.date, k.note,
                        (SELECT count(*) FROM analysis WHERE campaign_id = k.id),
                        a.id, a.b0, a.b0_stderr, a.b1, a.b1_stderr, a.n_runs, a.source_kind
                 FROM campaign k JOIN gyro g ON g.id = k.gyro_id
                 JOIN analysis a ON a.id = (SELECT max(id) FROM analysis WHERE campaign_id = k.id)
                 WHERE ?1 IS NULL OR g.serial = ?1
                 ORDER BY g.serial, k.date, k.name",
            )
            .map_err(self.sql())?;
        let rows = st
            .query_map([gyro], |r| {
                Ok(CampaignSummary {
                    gyro: r.get(0)?,
                    campaign: r.get(1)?,
                    date: r.get(2)?,
                    note: r.get(3)?,
                    n_analyses: r.get(4)?,
                    analysis_id: r.get(5)?,
                    b0: r.get(6)?,
                    b0_stderr: r.get(7)?,
                    b1: r.get(8)?,
                    b1_stderr: r.get(9)?,
                    n_runs: r.get(10)?,
                    source_kind: r.get(11)?,
                })
            })
            .map_err(self.sql())?;
        rows.collect::<rusqlite::Result<_>>().map_err(self.sql())
    }

    /// The gyro serials stored, sorted.
    ///
    /// # Errors
    /// [`Error::Sqlite`].
    pub fn gyros(&self) -> Result<Vec<String>> {
        let mut st = self
            .conn
            .prepare_cached("SELECT serial FROM gyro ORDER BY serial")
            .map_err(self.sql())?;
        let rows = st.query_map([], |r| r.get(0)).map_err(self.sql())?;
        rows.collect::<rusqlite::Result<_>>().map_err(self.sql())
    }

    fn unknown_gyro(&self, gyro: &str) -> Result<Error> {
        let known = self.gyros()?;
        Ok(Error::NotFound(if known.is_empty() {
            format!("gyro {gyro:?} is not in the store (the store is empty)")
        } else {
            format!(
                "gyro {gyro:?} is not in the store (it has: {})",
                known.join(", ")
            )
        }))
    }

    /// A gyro's campaigns in date order, each with its latest analysis.
    ///
    /// # Errors
    /// [`Error::NotFound`] for a gyro not stored; [`Error::Sqlite`].
    pub fn trend(&self, gyro: &str) -> Result<Trend> {
        let gyro_id: Option<i64> = self
            .conn
            .query_row("SELECT id FROM gyro WHERE serial = ?1", [gyro], |r| {
                r.get(0)
            })
            .optional()
            .map_err(self.sql())?;
        let Some(gyro_id) = gyro_id else {
            return Err(self.unknown_gyro(gyro)?);
        };
        let mut st = self
            .conn
            .prepare_cached(
                "SELECT k.name, k.date, a.b0, a.b0_stderr, a.b1, a.b1_stderr, a.n_runs,
                        a.b0_ci_low, a.b0_ci_high, a.b1_ci_low, a.b1_ci_high, a.error,
                        a.r_squared, a.id
                 FROM campaign k
                 JOIN analysis a ON a.id = (SELECT max(id) FROM analysis WHERE campaign_id = k.id)
                 WHERE k.gyro_id = ?1
                 ORDER BY k.date, k.name",
            )
            .map_err(self.sql())?;
        let rows = st
            .query_map([gyro_id], |r| {
                Ok(TrendPoint {
                    campaign: r.get(0)?,
                    date: r.get(1)?,
                    b0: r.get(2)?,
                    b0_stderr: r.get(3)?,
                    b1: r.get(4)?,
                    b1_stderr: r.get(5)?,
                    n_runs: r.get(6)?,
                    b0_ci95: [r.get(7)?, r.get(8)?],
                    b1_ci95: [r.get(9)?, r.get(10)?],
                    error: r.get(11)?,
                    r_squared: r.get(12)?,
                    analysis_id: r.get(13)?,
                })
            })
            .map_err(self.sql())?;
        Ok(Trend {
            gyro: gyro.into(),
            campaigns: rows.collect::<rusqlite::Result<_>>().map_err(self.sql())?,
        })
    }

    /// A campaign with all its analyses. `gyro` picks the gyro when several have a
    /// campaign of that name.
    ///
    /// # Errors
    /// [`Error::NotFound`]; [`Error::Conflict`] when the name is ambiguous without
    /// `gyro`; [`Error::Sqlite`], [`Error::Json`].
    pub fn show(&self, campaign: &str, gyro: Option<&str>) -> Result<CampaignDetail> {
        let mut st = self
            .conn
            .prepare_cached(
                "SELECT k.id, g.serial FROM campaign k JOIN gyro g ON g.id = k.gyro_id
                 WHERE k.name = ?1 AND (?2 IS NULL OR g.serial = ?2) ORDER BY g.serial",
            )
            .map_err(self.sql())?;
        let found: Vec<(i64, String)> = st
            .query_map(params![campaign, gyro], |r| Ok((r.get(0)?, r.get(1)?)))
            .map_err(self.sql())?
            .collect::<rusqlite::Result<_>>()
            .map_err(self.sql())?;
        match found.as_slice() {
            [] => Err(Error::NotFound(match gyro {
                Some(g) => format!("campaign {campaign:?} of gyro {g:?} is not in the store"),
                None => format!("campaign {campaign:?} is not in the store"),
            })),
            [(id, _)] => self.campaign_detail(*id, false),
            many => Err(Error::Conflict(format!(
                "campaign {campaign:?} exists for gyros {}: give --gyro",
                many.iter()
                    .map(|(_, g)| g.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            ))),
        }
    }

    fn campaign_detail(&self, campaign_id: i64, full: bool) -> Result<CampaignDetail> {
        let (gyro, campaign, date, note) = self
            .conn
            .query_row(
                "SELECT g.serial, k.name, k.date, k.note FROM campaign k
                 JOIN gyro g ON g.id = k.gyro_id WHERE k.id = ?1",
                [campaign_id],
                |r| Ok((r.get(0)?, r.get(1)?, r.get(2)?, r.get(3)?)),
            )
            .map_err(self.sql())?;
        let ids: Vec<i64> = {
            let mut st = self
                .conn
                .prepare_cached("SELECT id FROM analysis WHERE campaign_id = ?1 ORDER BY id")
                .map_err(self.sql())?;
            let rows = st
                .query_map([campaign_id], |r| r.get(0))
                .map_err(self.sql())?;
            rows.collect::<rusqlite::Result<_>>().map_err(self.sql())?
        };
        let analyses = ids
            .into_iter()
            .map(|id| self.analysis_detail(id, full))
            .collect::<Result<_>>()?;
        Ok(CampaignDetail {
            gyro,
            campaign,
            date,
            note,
            analyses,
        })
    }

    fn analysis_detail(&self, id: i64, full: bool) -> Result<AnalysisDetail> {
        let parse = |s: String| -> Result<Value> { Ok(serde_json::from_str(&s)?) };
        type Head = (
            String,
            String,
            String,
            String,
            i64,
            String,
            String,
            String,
            String,
        );
        let h: Head = self
            .conn
            .query_row(
                "SELECT added_at, tool_version, source_kind, source_path, source_size_bytes,
                        source_sha256, options_json, content_key, sweep_json
                 FROM analysis WHERE id = ?1",
                [id],
                |r| {
                    Ok((
                        r.get(0)?,
                        r.get(1)?,
                        r.get(2)?,
                        r.get(3)?,
                        r.get(4)?,
                        r.get(5)?,
                        r.get(6)?,
                        r.get(7)?,
                        r.get(8)?,
                    ))
                },
            )
            .map_err(self.sql())?;
        let mut runs = Vec::new();
        let mut st = self
            .conn
            .prepare_cached(
                "SELECT id, ordinal, current_ma, intensity, a1, a1_stderr, a1_fit, b1_over_p,
                        quantum_share, file_path, file_size_bytes, file_sha256,
                        read_options_json, n_samples, fit_tau_min_s, fit_tau_max_s,
                        reduced_chi2, adequacy_json, fit_warnings_json, n_curve_points, fit_json
                 FROM run WHERE analysis_id = ?1 ORDER BY ordinal",
            )
            .map_err(self.sql())?;
        type Raw = (
            i64,
            RunDetail,
            Option<String>,
            Option<String>,
            Option<String>,
            Option<String>,
        );
        let raw: Vec<Raw> = st
            .query_map([id], |r| {
                let file = match (
                    r.get::<_, Option<String>>(9)?,
                    r.get::<_, Option<i64>>(10)?,
                    r.get::<_, Option<String>>(11)?,
                ) {
                    (Some(p), Some(s), Some(h)) => Some(InputFile {
                        path: p.into(),
                        size_bytes: s as u64,
                        sha256: h,
                    }),
                    _ => None,
                };
                let lo: Option<f64> = r.get(14)?;
                let hi: Option<f64> = r.get(15)?;
                Ok((
                    r.get(0)?,
                    RunDetail {
                        ordinal: r.get(1)?,
                        current_ma: r.get(2)?,
                        intensity: r.get(3)?,
                        a1: r.get(4)?,
                        a1_stderr: r.get(5)?,
                        a1_fit: r.get(6)?,
                        b1_over_p: r.get(7)?,
                        quantum_share: r.get(8)?,
                        file,
                        read_options: None,
                        n_samples: r.get(13)?,
                        terms: Vec::new(),
                        fit_tau_range_s: (lo.is_some() || hi.is_some()).then_some([lo, hi]),
                        reduced_chi2: r.get(16)?,
                        model_adequacy: None,
                        fit_warnings: Vec::new(),
                        n_curve_points: r.get(19)?,
                        curve: None,
                        fit: None,
                    },
                    r.get(12)?,
                    r.get(17)?,
                    r.get(18)?,
                    r.get(20)?,
                ))
            })
            .map_err(self.sql())?
            .collect::<rusqlite::Result<_>>()
            .map_err(self.sql())?;
        for (run_id, mut d, read, adequacy, warnings, fit) in raw {
            d.read_options = read.map(parse).transpose()?;
            d.model_adequacy = adequacy.map(parse).transpose()?;
            d.fit_warnings = match warnings {
                Some(w) => serde_json::from_str(&w)?,
                None => Vec::new(),
            };
            d.terms = self.terms(run_id)?;
            if full {
                d.fit = fit.map(parse).transpose()?;
                d.curve = Some(self.curve(run_id)?);
            }
            runs.push(d);
        }
        Ok(AnalysisDetail {
            id,
            added_at: h.0,
            tool_version: h.1,
            source_kind: h.2,
            source: InputFile {
                path: h.3.into(),
                size_bytes: h.4 as u64,
                sha256: h.5,
            },
            options: parse(h.6)?,
            content_key: h.7,
            sweep: parse(h.8)?,
            runs,
        })
    }

    fn terms(&self, run_id: i64) -> Result<Vec<TermRow>> {
        let mut st = self
            .conn
            .prepare_cached(
                "SELECT name, kind, value, stderr, resolved, at_bound, fixed, unit
                 FROM term WHERE run_id = ?1 ORDER BY kind, name",
            )
            .map_err(self.sql())?;
        let rows = st
            .query_map([run_id], |r| {
                Ok(TermRow {
                    name: r.get(0)?,
                    kind: r.get(1)?,
                    value: r.get(2)?,
                    stderr: r.get(3)?,
                    resolved: r.get(4)?,
                    at_bound: r.get(5)?,
                    fixed: r.get(6)?,
                    unit: r.get(7)?,
                })
            })
            .map_err(self.sql())?;
        rows.collect::<rusqlite::Result<_>>().map_err(self.sql())
    }

    fn curve(&self, run_id: i64) -> Result<Vec<Value>> {
        let mut st = self
            .conn
            .prepare_cached(
                "SELECT m, tau_s, variance, deviation, n_terms, edf, alpha, ci_low, ci_high
                 FROM curve_point WHERE run_id = ?1 ORDER BY m",
            )
            .map_err(self.sql())?;
        let rows = st
            .query_map([run_id], |r| {
                Ok(serde_json::json!({
                    "m": r.get::<_, i64>(0)?, "tau_s": r.get::<_, f64>(1)?,
                    "variance": r.get::<_, Option<f64>>(2)?, "deviation": r.get::<_, Option<f64>>(3)?,
                    "n_terms": r.get::<_, i64>(4)?, "edf": r.get::<_, Option<f64>>(5)?,
                    "alpha": r.get::<_, Option<i64>>(6)?, "ci_low": r.get::<_, Option<f64>>(7)?,
                    "ci_high": r.get::<_, Option<f64>>(8)?,
                }))
            })
            .map_err(self.sql())?;
        rows.collect::<rusqlite::Result<_>>().map_err(self.sql())
    }

    /// Everything stored, campaign by campaign (by gyro, date, name), with every
    /// analysis, run, term, curve point and fit.
    ///
    /// # Errors
    /// [`Error::Sqlite`], [`Error::Json`].
    pub fn export(&self) -> Result<Vec<CampaignDetail>> {
        let ids: Vec<i64> = {
            let mut st = self
                .conn
                .prepare_cached(
                    "SELECT k.id FROM campaign k JOIN gyro g ON g.id = k.gyro_id
                     ORDER BY g.serial, k.date, k.name",
                )
                .map_err(self.sql())?;
            let rows = st.query_map([], |r| r.get(0)).map_err(self.sql())?;
            rows.collect::<rusqlite::Result<_>>().map_err(self.sql())?
        };
        ids.into_iter()
            .map(|id| self.campaign_detail(id, true))
            .collect()
    }

    /// Checks the database (`PRAGMA integrity_check`, foreign keys, every analysis and
    /// run complete) and re-hashes every input file still present.
    ///
    /// # Errors
    /// [`Error::Sqlite`].
    pub fn check(&self) -> Result<CheckReport> {
        let integrity: Vec<String> = {
            let mut st = self
                .conn
                .prepare("PRAGMA integrity_check")
                .map_err(self.sql())?;
            let rows = st.query_map([], |r| r.get(0)).map_err(self.sql())?;
            rows.collect::<rusqlite::Result<_>>().map_err(self.sql())?
        };
        let foreign_key_violations: i64 = self
            .conn
            .query_row("SELECT count(*) FROM pragma_foreign_key_check", [], |r| {
                r.get(0)
            })
            .map_err(self.sql())?;
        let mut incomplete = Vec::new();
        let strings = |q: &str| -> Result<Vec<String>> {
            let mut st = self.conn.prepare(q).map_err(self.sql())?;
            let rows = st.query_map([], |r| r.get(0)).map_err(self.sql())?;
            rows.collect::<rusqlite::Result<_>>().map_err(self.sql())
        };
        incomplete.extend(strings(
            "SELECT 'analysis ' || a.id || ': ' || count(r.id) || ' of ' || a.n_runs || ' runs'
             FROM analysis a LEFT JOIN run r ON r.analysis_id = a.id
             GROUP BY a.id HAVING count(r.id) != a.n_runs",
        )?);
        incomplete.extend(strings(
            "SELECT 'run ' || r.id || ': ' || (SELECT count(*) FROM curve_point WHERE run_id = r.id)
                    || ' of ' || r.n_curve_points || ' curve points, '
                    || (SELECT count(*) FROM term WHERE run_id = r.id) || ' of ' || r.n_terms || ' terms'
             FROM run r
             WHERE (SELECT count(*) FROM curve_point WHERE run_id = r.id) != r.n_curve_points
                OR (SELECT count(*) FROM term WHERE run_id = r.id) != r.n_terms",
        )?);
        incomplete.extend(strings(
            "SELECT 'campaign ' || k.id || ' (' || k.name || '): no analysis' FROM campaign k
             WHERE NOT EXISTS (SELECT 1 FROM analysis WHERE campaign_id = k.id)",
        )?);
        let mut files: Vec<FileCheck> = Vec::new();
        {
            let mut st = self
                .conn
                .prepare(
                    "SELECT path, sha256, group_concat(aid) FROM (
                       SELECT source_path AS path, source_sha256 AS sha256, id AS aid FROM analysis
                       UNION SELECT file_path, file_sha256, analysis_id FROM run
                             WHERE file_path IS NOT NULL)
                     GROUP BY path, sha256 ORDER BY path",
                )
                .map_err(self.sql())?;
            let rows = st
                .query_map([], |r| {
                    Ok((
                        r.get::<_, String>(0)?,
                        r.get::<_, String>(1)?,
                        r.get::<_, String>(2)?,
                    ))
                })
                .map_err(self.sql())?;
            for row in rows {
                let (path, sha256, ids) = row.map_err(self.sql())?;
                let p = PathBuf::from(&path);
                let state = if !p.is_file() {
                    FileState::Missing
                } else {
                    match digest_file(&p) {
                        Ok(d) if d.sha256 == sha256 => FileState::Ok,
                        Ok(_) => FileState::Changed,
                        Err(_) => FileState::Missing,
                    }
                };
                let mut analyses: Vec<i64> =
                    ids.split(',').filter_map(|s| s.parse().ok()).collect();
                analyses.sort_unstable();
                analyses.dedup();
                files.push(FileCheck {
                    path: p,
                    sha256,
                    state,
                    analyses,
                });
            }
        }
        Ok(CheckReport {
            schema_version: self.schema_version()?,
            integrity,
            foreign_key_violations,
            incomplete,
            files,
        })
    }
}

fn json_text<T: Serialize>(v: &T) -> String {
    serde_json::to_string(v).expect("library results serialize")
}

fn insert_analysis(
    tx: &rusqlite::Transaction<'_>,
    import: &Import,
    c: &CampaignRecord,
    campaign_id: i64,
) -> rusqlite::Result<i64> {
    let s = &c.sweep;
    tx.execute(
        "INSERT INTO analysis (campaign_id, content_key, added_at, tool_version, source_kind,
             source_path, source_size_bytes, source_sha256, options_json,
             b0, b0_stderr, b0_ci_low, b0_ci_high, b1, b1_stderr, b1_ci_low, b1_ci_high,
             b0_b1_correlation, error, r_squared, weighted, n_runs, warnings_json, sweep_json)
         VALUES (?1, ?2, strftime('%Y-%m-%dT%H:%M:%fZ', 'now'), ?3, ?4, ?5, ?6, ?7, ?8,
             ?9, ?10, ?11, ?12, ?13, ?14, ?15, ?16, ?17, ?18, ?19, ?20, ?21, ?22, ?23)",
        params![
            campaign_id,
            c.content_key,
            import.tool_version,
            import.kind.name(),
            import.source.path.to_string_lossy(),
            import.source.size_bytes as i64,
            import.source.sha256,
            import.options.to_string(),
            fin(s.b0),
            fin(s.b0_stderr),
            fin(s.b0_ci95.0),
            fin(s.b0_ci95.1),
            fin(s.b1),
            fin(s.b1_stderr),
            fin(s.b1_ci95.0),
            fin(s.b1_ci95.1),
            fin(s.b0_b1_correlation),
            fin(s.error),
            fin(s.r_squared),
            s.weighted,
            c.runs.len() as i64,
            json_text(&s.warnings),
            json_text(s),
        ],
    )?;
    let analysis_id = tx.last_insert_rowid();
    let mut run_st = tx.prepare_cached(
        "INSERT INTO run (analysis_id, ordinal, current_ma, intensity, a1, a1_stderr, a1_fit,
             b1_over_p, quantum_share, file_path, file_size_bytes, file_sha256,
             read_options_json, n_samples, estimator, n_curve_points, n_terms, fit_tau_min_s,
             fit_tau_max_s, fit_n_points, weighting, reduced_chi2, fit_warnings_json, fit_json,
             adequacy_json, model_adequate, adequacy_p_value)
         VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15, ?16, ?17,
             ?18, ?19, ?20, ?21, ?22, ?23, ?24, ?25, ?26, ?27)",
    )?;
    let mut term_st = tx.prepare_cached(
        "INSERT INTO term (run_id, name, kind, value, stderr, resolved, at_bound, fixed, unit)
         VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9)",
    )?;
    let mut point_st = tx.prepare_cached(
        "INSERT INTO curve_point (run_id, m, tau_s, variance, deviation, n_terms, edf, alpha,
             ci_low, ci_high) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10)",
    )?;
    for (k, r) in c.runs.iter().enumerate() {
        let fit_json: Option<Value> = r
            .fit
            .as_ref()
            .map(|f| serde_json::to_value(f).expect("a fit serializes"));
        let terms = r.fit.as_ref().map(record::term_rows).unwrap_or_default();
        let (adequacy, adequate, p_value) = fit_json
            .as_ref()
            .map(record::adequacy_columns)
            .unwrap_or_default();
        let points = r.curve.as_ref().map_or(&[][..], |c| &c.points[..]);
        let w = &r.sweep;
        run_st.execute(params![
            analysis_id,
            k as i64,
            w.current_ma,
            w.intensity,
            fin(w.a1),
            w.a1_stderr.and_then(fin),
            fin(w.a1_fit),
            fin(w.b1_over_p),
            fin(w.quantum_share),
            r.input
                .as_ref()
                .map(|f| f.path.to_string_lossy().into_owned()),
            r.input.as_ref().map(|f| f.size_bytes as i64),
            r.input.as_ref().map(|f| f.sha256.clone()),
            r.read_options.as_ref().map(Value::to_string),
            r.n_samples.map(|n| n as i64),
            r.curve.as_ref().map(|c| c.estimator.name()),
            points.len() as i64,
            terms.len() as i64,
            r.fit.as_ref().and_then(|f| fin(f.tau_range_s.0)),
            r.fit.as_ref().and_then(|f| fin(f.tau_range_s.1)),
            r.fit.as_ref().map(|f| f.n_points as i64),
            r.fit.as_ref().map(|f| f.weighting.name()),
            r.fit.as_ref().and_then(|f| fin(f.reduced_chi2)),
            // Each warning's text as the library writes it, parameters by their neutral
            // names (the typed fit is in fit_json).
            r.fit.as_ref().map(|f| {
                json_text(
                    &f.warnings
                        .iter()
                        .map(ToString::to_string)
                        .collect::<Vec<_>>(),
                )
            }),
            fit_json.as_ref().map(Value::to_string),
            adequacy,
            adequate,
            p_value,
        ])?;
        let run_id = tx.last_insert_rowid();
        for t in &terms {
            term_st.execute(params![
                run_id,
                t.name,
                t.kind,
                t.value.and_then(fin),
                t.stderr.and_then(fin),
                t.resolved,
                t.at_bound,
                t.fixed,
                t.unit
            ])?;
        }
        for p in points {
            point_st.execute(params![
                run_id,
                p.m as i64,
                p.tau_s,
                fin(p.variance),
                fin(p.deviation),
                p.n_terms as i64,
                p.edf.and_then(fin),
                p.alpha,
                p.ci_low.and_then(fin),
                p.ci_high.and_then(fin),
            ])?;
        }
    }
    Ok(analysis_id)
}
