//! The schema and its migrations (see the crate docs for the tables).
//!
//! `PRAGMA user_version` is the schema version: migration `k` (1-based) takes a store
//! from version `k - 1` to `k`. A new store runs them all; an old one the missing ones,
//! in one transaction, so an interrupted upgrade leaves the old version intact.

/// The schema version this build writes.
pub const SCHEMA_VERSION: i64 = MIGRATIONS.len() as i64;

/// `PRAGMA application_id` of a gyronoise store ("GyNs"): tells a store from another
/// program's SQLite database, which is refused rather than written to.
pub const APPLICATION_ID: i32 = 0x4779_4E73;

/// The tables of the current schema: a store without one of them is damaged.
pub const TABLES: [&str; 6] = ["gyro", "campaign", "analysis", "run", "term", "curve_point"];

/// The migrations, in order: `MIGRATIONS[k]` takes version `k` to `k + 1`.
///
/// Version 1 kept campaigns, analyses, runs, fitted terms and curve points. Version 2
/// adds a free-text note per campaign, the model-adequacy columns of a run's fit (NULL
/// when the fit did not assess adequacy) and the index that answers a gyro's trend in
/// date order.
pub const MIGRATIONS: [&str; 2] = [V1, V2];

/// Version 1 (the first released schema).
pub const V1: &str = r#"
CREATE TABLE gyro (
    id      INTEGER PRIMARY KEY,
    serial  TEXT NOT NULL UNIQUE CHECK (length(serial) > 0)
);
CREATE TABLE campaign (
    id      INTEGER PRIMARY KEY,
    gyro_id INTEGER NOT NULL REFERENCES gyro(id),
    name    TEXT NOT NULL,
    date    TEXT NOT NULL CHECK (date GLOB '[0-9][0-9][0-9][0-9]-[0-1][0-9]-[0-3][0-9]'),
    UNIQUE (gyro_id, name)
);
CREATE TABLE analysis (
    id                INTEGER PRIMARY KEY,
    campaign_id       INTEGER NOT NULL REFERENCES campaign(id),
    content_key       TEXT NOT NULL UNIQUE,
    added_at          TEXT NOT NULL,
    tool_version      TEXT NOT NULL,
    source_kind       TEXT NOT NULL CHECK (source_kind IN ('manifest', 'table')),
    source_path       TEXT NOT NULL,
    source_size_bytes INTEGER NOT NULL,
    source_sha256     TEXT NOT NULL,
    options_json      TEXT NOT NULL,
    b0                REAL,
    b0_stderr         REAL,
    b0_ci_low         REAL,
    b0_ci_high        REAL,
    b1                REAL,
    b1_stderr         REAL,
    b1_ci_low         REAL,
    b1_ci_high        REAL,
    b0_b1_correlation REAL,
    error             REAL,
    r_squared         REAL,
    weighted          INTEGER NOT NULL,
    n_runs            INTEGER NOT NULL,
    warnings_json     TEXT NOT NULL,
    sweep_json        TEXT NOT NULL
);
CREATE INDEX analysis_by_campaign ON analysis (campaign_id);
CREATE TABLE run (
    id                INTEGER PRIMARY KEY,
    analysis_id       INTEGER NOT NULL REFERENCES analysis(id),
    ordinal           INTEGER NOT NULL,
    current_ma        REAL NOT NULL,
    intensity         REAL NOT NULL,
    a1                REAL,
    a1_stderr         REAL,
    a1_fit            REAL,
    b1_over_p         REAL,
    quantum_share     REAL,
    file_path         TEXT,
    file_size_bytes   INTEGER,
    file_sha256       TEXT,
    read_options_json TEXT,
    n_samples         INTEGER,
    estimator         TEXT,
    n_curve_points    INTEGER NOT NULL,
    n_terms           INTEGER NOT NULL,
    fit_tau_min_s     REAL,
    fit_tau_max_s     REAL,
    fit_n_points      INTEGER,
    weighting         TEXT,
    reduced_chi2      REAL,
    fit_warnings_json TEXT,
    fit_json          TEXT,
    UNIQUE (analysis_id, ordinal)
);
CREATE TABLE term (
    run_id   INTEGER NOT NULL REFERENCES run(id),
    name     TEXT NOT NULL,
    kind     TEXT NOT NULL CHECK (kind IN ('coefficient', 'noise_term')),
    value    REAL,
    stderr   REAL,
    resolved INTEGER,
    at_bound INTEGER,
    fixed    INTEGER,
    unit     TEXT,
    PRIMARY KEY (run_id, name)
) WITHOUT ROWID;
CREATE TABLE curve_point (
    run_id    INTEGER NOT NULL REFERENCES run(id),
    m         INTEGER NOT NULL,
    tau_s     REAL NOT NULL,
    variance  REAL,
    deviation REAL,
    n_terms   INTEGER NOT NULL,
    edf       REAL,
    alpha     INTEGER,
    ci_low    REAL,
    ci_high   REAL,
    PRIMARY KEY (run_id, m)
) WITHOUT ROWID;
"#;

/// Version 2: campaign notes, model adequacy, the trend index.
pub const V2: &str = r#"
ALTER TABLE campaign ADD COLUMN note TEXT;
ALTER TABLE run ADD COLUMN adequacy_json TEXT;
ALTER TABLE run ADD COLUMN model_adequate INTEGER;
ALTER TABLE run ADD COLUMN adequacy_p_value REAL;
CREATE INDEX campaign_by_gyro_date ON campaign (gyro_id, date, name);
"#;
