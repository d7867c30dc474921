//! The store through its library API: idempotence, new analyses, conflicts, refusal of
//! foreign files, migration from schema version 1, and the file check.

use gyronoise::sweep::{fit_sweep, read_sweep_csv, SweepOptions};
use gyronoise_store::record::{term_rows, DateFlag};
use gyronoise_store::{schema, Error, FileState, Import, MetaFlags, OpenMode, Store};
use std::path::{Path, PathBuf};

const TABLE: &str = "\
campaign,current_ma,intensity,a1,a1_stderr
c1,0.35,0.2189,31.5114,1.2
c1,0.5,0.3601,24.5193,1.0
c1,0.6,0.4426,22.4913,0.9
c1,0.8,0.5717,20.6525,0.8
c2,0.4,0.382,27.3822,1.1
c2,0.6,0.620,21.6113,0.9
c2,0.8,0.795,20.2446,0.8
c2,1.0,0.930,18.8018,0.7
";

fn flags(gyro: &str, dates: &[&str]) -> MetaFlags {
    MetaFlags {
        gyro: Some(gyro.into()),
        dates: dates.iter().map(|d| d.parse().unwrap()).collect(),
        note: None,
    }
}

fn table_import(path: &Path, weighted: bool, f: &MetaFlags) -> Result<Import, Error> {
    let runs = read_sweep_csv(path).unwrap();
    let opts = SweepOptions {
        weight_by_a1_uncertainty: weighted,
    };
    let fits = fit_sweep(&runs, opts).unwrap();
    Import::from_table(path, &runs, &fits, opts, f)
}

fn setup() -> (tempfile::TempDir, PathBuf, PathBuf) {
    let d = tempfile::tempdir().unwrap();
    let csv = d.path().join("t.csv");
    std::fs::write(&csv, TABLE).unwrap();
    let db = d.path().join("s.sqlite");
    (d, csv, db)
}

#[test]
fn same_inputs_change_nothing_other_options_add_an_analysis() {
    let (_d, csv, db) = setup();
    let f = flags("G1", &["c1=2008-04-01", "c2=2009-02-01"]);
    let mut s = Store::open(&db, OpenMode::Create).unwrap();
    let first = s.add(&table_import(&csv, false, &f).unwrap()).unwrap();
    assert_eq!(first.added.len(), 2);
    assert!(first.unchanged.is_empty());
    let again = s.add(&table_import(&csv, false, &f).unwrap()).unwrap();
    assert!(again.added.is_empty());
    assert_eq!(again.unchanged, first.added);
    let weighted = s.add(&table_import(&csv, true, &f).unwrap()).unwrap();
    assert_eq!(weighted.added.len(), 2);
    let list = s.list(None).unwrap();
    assert_eq!(list.len(), 2);
    assert!(list.iter().all(|c| c.n_analyses == 2));
    let t = s.trend("G1").unwrap();
    assert_eq!(
        t.campaigns
            .iter()
            .map(|c| c.campaign.as_str())
            .collect::<Vec<_>>(),
        ["c1", "c2"]
    );
    // The trend shows the latest analysis: the weighted one.
    assert_eq!(t.campaigns[0].analysis_id, weighted.added[0].2);
    let shown = s.show("c1", None).unwrap();
    assert_eq!(shown.analyses.len(), 2);
    assert_eq!(shown.analyses[0].runs.len(), 4);
    assert_eq!(shown.analyses[1].options["weight_by_a1"], true);
    assert!(s.check().unwrap().database_ok());
}

#[test]
fn relabelling_or_redating_is_refused_and_writes_nothing() {
    let (_d, csv, db) = setup();
    let mut s = Store::open(&db, OpenMode::Create).unwrap();
    s.add(&table_import(&csv, false, &flags("G1", &["2008-04-01"])).unwrap())
        .unwrap();
    let e = s
        .add(&table_import(&csv, false, &flags("G2", &["2008-04-01"])).unwrap())
        .unwrap_err();
    assert!(matches!(e, Error::Conflict(_)), "{e}");
    assert!(
        e.to_string().contains("G1") && e.to_string().contains("relabel"),
        "{e}"
    );
    assert_eq!(s.gyros().unwrap(), ["G1"]);
    // Other data for a stored campaign with another date.
    std::fs::write(&csv, TABLE.replace("31.5114", "31.6")).unwrap();
    let e = s
        .add(&table_import(&csv, false, &flags("G1", &["2010-01-01"])).unwrap())
        .unwrap_err();
    assert!(e.to_string().contains("stored with date 2008-04-01"), "{e}");
    assert_eq!(
        s.list(None)
            .unwrap()
            .iter()
            .map(|c| c.n_analyses)
            .sum::<i64>(),
        2
    );
}

#[test]
fn missing_or_wrong_gyro_and_date() {
    let (_d, csv, _db) = setup();
    let none = MetaFlags::default();
    let e = table_import(&csv, false, &none).unwrap_err();
    assert!(matches!(e, Error::MissingMeta { what: "gyro", .. }), "{e}");
    let e = table_import(&csv, false, &flags("G1", &[])).unwrap_err();
    assert!(matches!(e, Error::MissingMeta { what: "date", .. }), "{e}");
    assert!(e.to_string().contains("--date"), "{e}");
    let e = table_import(&csv, false, &flags("G1", &["c1=2008-04-01"])).unwrap_err();
    assert!(e.to_string().contains("\"c2\""), "{e}");
    let e = table_import(&csv, false, &flags("G1", &["c9=2008-04-01"])).unwrap_err();
    assert!(
        e.to_string().contains("c9") && e.to_string().contains("--date"),
        "{e}"
    );
    let e = "2008-02-30".parse::<DateFlag>().unwrap_err();
    assert!(
        e.to_string().contains("--date") && e.to_string().contains("2008-02-30"),
        "{e}"
    );
}

#[test]
fn foreign_and_damaged_files_are_refused_untouched() {
    let d = tempfile::tempdir().unwrap();
    let text = d.path().join("notes.txt");
    std::fs::write(&text, "my lab notes\n").unwrap();
    let e = Store::open(&text, OpenMode::Create).unwrap_err();
    assert!(matches!(e, Error::NotAStore { .. }), "{e}");
    assert_eq!(std::fs::read(&text).unwrap(), b"my lab notes\n");

    let other = d.path().join("other.db");
    {
        let c = rusqlite::Connection::open(&other).unwrap();
        c.execute_batch(
            "CREATE TABLE inventory (item TEXT); INSERT INTO inventory VALUES ('mirror');",
        )
        .unwrap();
    }
    let before = std::fs::read(&other).unwrap();
    let e = Store::open(&other, OpenMode::Create).unwrap_err();
    assert!(e.to_string().contains("another program"), "{e}");
    assert_eq!(std::fs::read(&other).unwrap(), before);
    assert!(!d.path().join("other.db-wal").exists());

    // An SQLite header followed by garbage.
    let broken = d.path().join("broken.sqlite");
    let mut bytes = b"SQLite format 3\0".to_vec();
    bytes.extend(std::iter::repeat_n(0xA5u8, 4096));
    std::fs::write(&broken, &bytes).unwrap();
    let e = Store::open(&broken, OpenMode::Create).unwrap_err();
    assert!(matches!(e, Error::NotAStore { .. }), "{e}");
    assert_eq!(std::fs::read(&broken).unwrap(), bytes);

    let missing = d.path().join("none.sqlite");
    let e = Store::open(&missing, OpenMode::Existing).unwrap_err();
    assert!(matches!(e, Error::NoStore { .. }), "{e}");
    assert!(!missing.exists());

    let e = Store::open(d.path(), OpenMode::Create).unwrap_err();
    assert!(e.to_string().contains("folder"), "{e}");

    let newer = d.path().join("newer.sqlite");
    {
        let c = rusqlite::Connection::open(&newer).unwrap();
        c.execute_batch(&format!(
            "PRAGMA application_id = {}; PRAGMA user_version = 99; CREATE TABLE x (y);",
            schema::APPLICATION_ID
        ))
        .unwrap();
    }
    let e = Store::open(&newer, OpenMode::Existing).unwrap_err();
    assert!(matches!(e, Error::NewerSchema { found: 99, .. }), "{e}");
}

#[test]
fn a_version_1_store_opens_after_the_upgrade() {
    let (_d, csv, db) = setup();
    {
        // What gyronoise wrote with schema version 1, rows included.
        let c = rusqlite::Connection::open(&db).unwrap();
        c.execute_batch(schema::V1).unwrap();
        c.execute_batch(&format!(
            "PRAGMA application_id = {}; PRAGMA user_version = 1;
             INSERT INTO gyro (serial) VALUES ('G-old');
             INSERT INTO campaign (gyro_id, name, date) VALUES (1, 'c-2007', '2007-05-01');
             INSERT INTO analysis (campaign_id, content_key, added_at, tool_version, source_kind,
                 source_path, source_size_bytes, source_sha256, options_json, b0, b0_stderr, b1,
                 b1_stderr, weighted, n_runs, warnings_json, sweep_json)
             VALUES (1, 'k', '2007-06-01T00:00:00Z', '0.0.9', 'table', '/gone.csv', 10, 'ab',
                 '{{}}', 15.5, 0.5, 4.0, 0.2, 0, 1, '[]', '{{\"b0\": 15.5}}');
             INSERT INTO run (analysis_id, ordinal, current_ma, intensity, a1, n_curve_points, n_terms)
             VALUES (1, 0, 0.5, 0.3, 28.0, 0, 0);",
            schema::APPLICATION_ID
        ))
        .unwrap();
    }
    let mut s = Store::open(&db, OpenMode::Existing).unwrap();
    assert_eq!(s.schema_version().unwrap(), schema::SCHEMA_VERSION);
    let old = s.show("c-2007", None).unwrap();
    assert_eq!(old.note, None);
    assert_eq!(old.analyses[0].runs[0].model_adequacy, None);
    s.add(&table_import(&csv, false, &flags("G-old", &["2008-04-01"])).unwrap())
        .unwrap();
    let t = s.trend("G-old").unwrap();
    assert_eq!(t.campaigns.len(), 3);
    assert_eq!(t.campaigns[0].campaign, "c-2007");
    assert_eq!(t.campaigns[0].b0, Some(15.5));
    let check = s.check().unwrap();
    assert!(check.database_ok(), "{check:?}");
    let gone = check
        .files
        .iter()
        .find(|f| f.path == Path::new("/gone.csv"))
        .unwrap();
    assert_eq!(gone.state, FileState::Missing);
    drop(s);
    // Opening again does not migrate again.
    assert_eq!(
        Store::open(&db, OpenMode::Existing)
            .unwrap()
            .schema_version()
            .unwrap(),
        2
    );
}

#[test]
fn check_finds_changed_and_missing_inputs() {
    let (d, csv, db) = setup();
    let mut s = Store::open(&db, OpenMode::Create).unwrap();
    s.add(&table_import(&csv, false, &flags("G1", &["2008-04-01"])).unwrap())
        .unwrap();
    let other = d.path().join("u.csv");
    std::fs::write(
        &other,
        TABLE
            .replace("c1,", "d1,")
            .replace("c2,", "d2,")
            .replace("31.5114", "31.6")
            .replace("27.3822", "27.4"),
    )
    .unwrap();
    s.add(&table_import(&other, false, &flags("G1", &["2008-05-01"])).unwrap())
        .unwrap();
    let state = |s: &Store, p: &Path| {
        let p = std::path::absolute(p).unwrap();
        s.check()
            .unwrap()
            .files
            .into_iter()
            .find(|f| f.path == p)
            .unwrap()
            .state
    };
    assert_eq!(state(&s, &csv), FileState::Ok);
    std::fs::write(&csv, format!("{TABLE}# edited\n")).unwrap();
    std::fs::remove_file(&other).unwrap();
    assert_eq!(state(&s, &csv), FileState::Changed);
    assert_eq!(state(&s, &other), FileState::Missing);
    assert!(s.check().unwrap().database_ok());
}

#[test]
fn term_rows_are_the_fit_s_terms_with_their_verdicts() {
    use gyronoise::analysis::{run, AnalysisRequest};
    use gyronoise::model::{FitOptions, Term, UncertaintyMethod};
    use gyronoise::outliers::OutlierPolicy;
    use gyronoise::{Estimator, InputKind, RateUnit, Series, SeriesUnit, TauGrid};
    let mut x = 7u64;
    let y: Vec<f64> = (0..20_000)
        .map(|_| {
            x = x
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (x >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        })
        .collect();
    let s = Series::from_rate(&y, 1.0, SeriesUnit::DegPerHour).unwrap();
    let opts = FitOptions {
        uncertainty: UncertaintyMethod::Analytic,
        ..FitOptions::new()
    };
    let req = AnalysisRequest::fitted(Estimator::Oavar, TauGrid::Octave, opts, OutlierPolicy::Flag);
    let f = run(s, InputKind::Rate(RateUnit::DegPerHour), &req)
        .unwrap()
        .fit
        .unwrap();
    let rows = term_rows(&f);
    for t in Term::ALL {
        let r = &rows[t.index()];
        let c = f.coefficients[t.index()];
        assert_eq!(r.name, t.coefficient_name());
        assert_eq!((r.value, r.stderr), (c.value, c.stderr), "{}", r.name);
        assert_eq!(r.resolved, Some(c.resolved), "{}", r.name);
    }
    let noise = &rows[5..];
    assert!(!noise.is_empty());
    for r in noise {
        let t = *Term::ALL.iter().find(|t| t.ieee_key() == r.name).unwrap();
        assert_eq!(r.kind, "noise_term");
        assert_eq!(r.value, f.terms.get(t).value, "{}", r.name);
        assert_eq!(r.resolved, Some(f.verdict(t).is_resolved()), "{}", r.name);
    }
    // White rate noise: N is there and resolved.
    let n = noise
        .iter()
        .find(|r| r.name == "arw_deg_per_sqrt_h")
        .unwrap();
    assert_eq!(n.resolved, Some(true));
}

#[test]
fn adequacy_columns_read_the_member() {
    let fit = serde_json::json!({
        "model_adequacy": {"adequate": false, "p_value": 0.001, "test": "chi2"}
    });
    let (json, adequate, p) = gyronoise_store::record::adequacy_columns(&fit);
    assert!(json.unwrap().contains("chi2"));
    assert_eq!((adequate, p), (Some(false), Some(0.001)));
}
