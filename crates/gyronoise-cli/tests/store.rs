//! `gyronoise store …` end to end: imports, idempotence, errors, the trend, the example
//! script, and crash safety (importers killed with SIGKILL; importers running at once).

use assert_cmd::Command;
use serde_json::Value;
use std::path::{Path, PathBuf};

mod common;
use common::{gyronoise, sweep_manifest};

fn examples() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples")
}

fn bin() -> PathBuf {
    assert_cmd::cargo::cargo_bin("gyronoise")
}

/// `gyronoise store --store DB ARGS…`, with no GYRONOISE_STORE from the environment.
fn store(db: &Path) -> Command {
    let mut c = gyronoise();
    c.env_remove("GYRONOISE_STORE")
        .arg("store")
        .arg("--store")
        .arg(db);
    c
}

fn stdout_json(c: &mut Command) -> Value {
    let out = c.assert().success().get_output().stdout.clone();
    serde_json::from_slice(&out).unwrap()
}

fn stderr_of(c: &mut Command, code: i32) -> String {
    let out = c.assert().code(code).get_output().clone();
    String::from_utf8(out.stderr).unwrap()
}

/// `store add` checks its flags before it opens the store or reads the input: a bad
/// per-run flag is named even when the manifest does not exist, and no store is created
/// (a bad --date likewise, `table_import_needs_gyro_and_date_and_is_idempotent`).
#[test]
fn add_checks_its_flags_before_any_file() {
    let d = tempfile::tempdir().unwrap();
    let db = d.path().join("s.sqlite");
    let absent = d.path().join("absent.toml");
    let e = stderr_of(
        store(&db)
            .arg("add")
            .arg(&absent)
            .args(["--bootstrap-replicates", "5"]),
        2,
    );
    assert!(e.contains("--bootstrap-replicates"), "{e}");
    assert!(!db.exists());
}

/// The read commands' output file may not be the store itself, which the text would
/// replace.
#[test]
fn an_output_that_is_the_store_is_refused() {
    let d = tempfile::tempdir().unwrap();
    let db = d.path().join("s.sqlite");
    let table = examples().join("gyro1-table1.csv");
    store(&db)
        .arg("add")
        .arg(&table)
        .args(["--gyro", "G1", "--date", "2008-04-15"])
        .assert()
        .success();
    let before = std::fs::read(&db).unwrap();
    for args in [
        &["list"][..],
        &["show", "2008-04"],
        &["trend", "--gyro", "G1"],
        &["export", "--json"],
    ] {
        let e = stderr_of(store(&db).args(args).arg("-o").arg(&db), 2);
        assert!(e.contains("s.sqlite"), "{args:?}: {e}");
        assert_eq!(std::fs::read(&db).unwrap(), before, "{args:?}");
    }
    store(&db).arg("list").assert().success();
}

#[test]
fn table_import_needs_gyro_and_date_and_is_idempotent() {
    let d = tempfile::tempdir().unwrap();
    let db = d.path().join("s.sqlite");
    let table = examples().join("gyro1-table1.csv");
    let e = stderr_of(store(&db).arg("add").arg(&table), 2);
    assert!(e.contains("no gyro") && e.contains("--gyro"), "{e}");
    let e = stderr_of(store(&db).arg("add").arg(&table).args(["--gyro", "G1"]), 2);
    assert!(e.contains("no date") && e.contains("2008-04"), "{e}");
    let e = stderr_of(
        store(&db)
            .arg("add")
            .arg(&table)
            .args(["--gyro", "G1", "--date", "2008-13-01"]),
        2,
    );
    assert!(e.contains("--date") && e.contains("2008-13-01"), "{e}");
    assert!(!db.exists(), "a refused import leaves no store behind");

    let add = |c: &mut Command| {
        c.arg("add")
            .arg(&table)
            .args(["--gyro", "G1", "--date", "2008-04=2008-04-15"])
            .args([
                "--date",
                "2009-02=2009-02-15",
                "--date",
                "2010-02=2010-02-10",
            ]);
    };
    let mut c = store(&db);
    add(&mut c);
    let out = String::from_utf8(c.assert().success().get_output().stdout.clone()).unwrap();
    assert_eq!(out.matches("stored: gyro G1").count(), 3, "{out}");
    let mut c = store(&db);
    add(&mut c);
    let out = String::from_utf8(c.assert().success().get_output().stdout.clone()).unwrap();
    assert_eq!(
        out.matches("already stored, nothing changed").count(),
        3,
        "{out}"
    );

    // The trend: exactly the documented JSON, in date order, with the paper's b0.
    let t = stdout_json(store(&db).args(["trend", "--gyro", "G1", "--json"]));
    assert_eq!(t["gyro"], "G1");
    let cs = t["campaigns"].as_array().unwrap();
    assert_eq!(cs.len(), 3);
    let dates: Vec<&str> = cs.iter().map(|c| c["date"].as_str().unwrap()).collect();
    assert_eq!(dates, ["2008-04-15", "2009-02-15", "2010-02-10"]);
    for c in cs {
        for k in [
            "campaign",
            "date",
            "b0",
            "b0_stderr",
            "b1",
            "b1_stderr",
            "n_runs",
        ] {
            assert!(!c[k].is_null(), "{k} in {c}");
        }
    }
    // docs/conventions.md §6's published b0 of campaign 2008-04 (14.1329), b1 3.7814.
    assert!(
        (cs[0]["b0"].as_f64().unwrap() - 14.1329).abs() < 1e-3,
        "{}",
        cs[0]
    );
    assert_eq!(cs[0]["n_runs"], 5);
    let csv = store(&db)
        .args(["trend", "--gyro", "G1", "--csv"])
        .output()
        .unwrap();
    let csv = String::from_utf8(csv.stdout).unwrap();
    assert!(
        csv.starts_with("gyro,campaign,date,b0,b0_stderr,b1,b1_stderr"),
        "{csv}"
    );
    assert_eq!(csv.lines().count(), 4);
    let svg = d.path().join("trend.svg");
    store(&db)
        .args(["trend", "--gyro", "G1", "--plot"])
        .arg(&svg)
        .assert()
        .success();
    assert!(std::fs::read_to_string(&svg).unwrap().starts_with("<svg"));

    let e = stderr_of(store(&db).args(["trend", "--gyro", "G9"]), 2);
    assert!(e.contains("G9") && e.contains("G1"), "{e}");
    let e = stderr_of(store(&db).args(["show", "nope"]), 2);
    assert!(e.contains("nope"), "{e}");
    let shown = stdout_json(store(&db).args(["show", "2009-02", "--json"]));
    assert_eq!(shown["analyses"][0]["runs"].as_array().unwrap().len(), 4);
    let list = stdout_json(store(&db).args(["list", "--json"]));
    assert_eq!(list["schema_version"], 3);
    assert_eq!(list["campaigns"].as_array().unwrap().len(), 3);
    assert_eq!(shown["schema_version"], 3);
    let export = stdout_json(store(&db).args(["export", "--json"]));
    assert_eq!(export["schema_version"], 3);
    assert_eq!(export["store_schema_version"], 2);
    let check = stdout_json(store(&db).args(["check", "--json"]));
    assert_eq!(check["schema_version"], 3);
    assert_eq!(check["store_schema_version"], 2);
    let csv = store(&db).args(["export", "--csv"]).output().unwrap();
    assert_eq!(
        String::from_utf8(csv.stdout).unwrap().lines().count(),
        1 + 15
    );

    // Reading commands never create a store.
    let none = d.path().join("none.sqlite");
    let e = stderr_of(store(&none).arg("list"), 2);
    assert!(e.contains("no store"), "{e}");
    assert!(!none.exists());
}

#[test]
fn a_foreign_file_is_refused_and_left_as_it_was() {
    let d = tempfile::tempdir().unwrap();
    let notes = d.path().join("notes.sqlite");
    std::fs::write(&notes, "not a database\n").unwrap();
    let e = stderr_of(
        store(&notes)
            .arg("add")
            .arg(examples().join("gyro1-table1.csv"))
            .args(["--gyro", "G1", "--date", "2008-04-01"]),
        2,
    );
    assert!(
        e.contains("notes.sqlite") && e.contains("not a gyronoise store"),
        "{e}"
    );
    assert_eq!(std::fs::read(&notes).unwrap(), b"not a database\n");
    let e = stderr_of(store(&notes).arg("check"), 2);
    assert!(e.contains("not an SQLite database"), "{e}");
}

#[test]
fn manifest_campaigns_with_gyro_and_date_other_options_make_a_new_analysis() {
    let d = tempfile::tempdir().unwrap();
    let m = sweep_manifest(d.path(), &common::TWO_CAMPAIGNS, 4096, false);
    let text = std::fs::read_to_string(&m).unwrap();
    std::fs::write(
        &m,
        format!("{text}\n[campaign.exp1]\ngyro = \"RLG-7\"\ndate = \"2019-03-01\"\nnote = \"before cleaning\"\n\n[campaign.exp2]\ngyro = \"RLG-7\"\n"),
    )
    .unwrap();
    let db = d.path().join("s.sqlite");
    let fast = ["--uncertainty", "independent"];
    // exp2 has no date: the flag supplies it; a conflicting --gyro is refused.
    let e = stderr_of(store(&db).arg("add").arg(&m).args(fast), 2);
    assert!(e.contains("exp2") && e.contains("no date"), "{e}");
    let e = stderr_of(
        store(&db)
            .arg("add")
            .arg(&m)
            .args(fast)
            .args(["--gyro", "RLG-8", "--date", "2020-01-01"]),
        2,
    );
    assert!(e.contains("RLG-7") && e.contains("RLG-8"), "{e}");
    let add = |extra: &[&str]| {
        let out = store(&db)
            .arg("add")
            .arg(&m)
            .args(fast)
            .args(["--date", "exp2=2020-01-01", "--json"])
            .args(extra)
            .assert()
            .success()
            .get_output()
            .stdout
            .clone();
        serde_json::from_slice::<Value>(&out).unwrap()
    };
    assert_eq!(add(&[])["added"].as_array().unwrap().len(), 2);
    let again = add(&[]);
    assert!(again["added"].as_array().unwrap().is_empty());
    assert_eq!(again["unchanged"].as_array().unwrap().len(), 2);
    assert_eq!(
        add(&["--taus", "decade"])["added"]
            .as_array()
            .unwrap()
            .len(),
        2
    );

    let shown = stdout_json(store(&db).args(["show", "exp1", "--json"]));
    assert_eq!(shown["note"], "before cleaning");
    let a = &shown["analyses"];
    assert_eq!(a.as_array().unwrap().len(), 2);
    assert_eq!(a[0]["options"]["taus"], "octave");
    assert_eq!(a[1]["options"]["taus"], "decade");
    let run = &a[0]["runs"][0];
    assert_eq!(run["file"]["sha256"].as_str().unwrap().len(), 64);
    assert!(run["n_curve_points"].as_i64().unwrap() >= 5);
    let terms = run["terms"].as_array().unwrap();
    assert!(terms
        .iter()
        .any(|t| t["name"] == "a1" && t["kind"] == "coefficient"));
    assert!(terms.iter().any(|t| t["name"] == "arw_deg_per_sqrt_h"));
    let export = stdout_json(store(&db).args(["export", "--json"]));
    let curve = &export["campaigns"][0]["analyses"][0]["runs"][0]["curve"];
    assert!(curve.as_array().unwrap().len() >= 5);

    // check: a changed input file is named, and the check fails.
    store(&db).arg("check").assert().success();
    let file = d.path().join("runs/c0_r0.txt");
    let mut bytes = std::fs::read(&file).unwrap();
    bytes.extend_from_slice(b"7\n");
    std::fs::write(&file, bytes).unwrap();
    let out = store(&db)
        .arg("check")
        .assert()
        .code(1)
        .get_output()
        .clone();
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(
        text.contains("changed: ") && text.contains("c0_r0.txt"),
        "{text}"
    );

    // The report's trend section.
    let html = d.path().join("r.html");
    gyronoise()
        .arg("report")
        .arg(&m)
        .args(fast)
        .args(["--no-timestamp", "--gyro", "RLG-7", "--store"])
        .arg(&db)
        .arg("-o")
        .arg(&html)
        .assert()
        .success();
    let html = std::fs::read_to_string(&html).unwrap();
    assert!(html.contains("Trend of gyro RLG-7") && html.contains("id=\"trend-figure\""));
    let e = stderr_of(
        gyronoise()
            .arg("report")
            .arg(&m)
            .args(["--gyro", "NOPE", "--store"])
            .arg(&db),
        2,
    );
    assert!(e.contains("NOPE"), "{e}");
}

#[test]
fn the_example_script_builds_a_store_and_prints_the_trend() {
    let d = tempfile::tempdir().unwrap();
    let db = d.path().join("demo.sqlite");
    let out = std::process::Command::new("sh")
        .arg(examples().join("store_demo.sh"))
        .arg(&db)
        .env("GYRONOISE", bin())
        .env("GYRONOISE_FIT_FLAGS", "--uncertainty independent")
        .env_remove("GYRONOISE_STORE")
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{text}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(text.contains("already stored, nothing changed"), "{text}");
    let trend: Vec<&str> = text
        .lines()
        .skip_while(|l| !l.starts_with("gyro RLG-1"))
        .skip(2)
        .take_while(|l| !l.is_empty())
        .collect();
    let dates: Vec<&str> = trend.iter().map(|l| &l[..10]).collect();
    assert_eq!(
        dates,
        ["2008-04-15", "2009-02-15", "2010-02-10", "2026-12-01"],
        "{text}"
    );
    assert!(text.contains("integrity check: ok"), "{text}");
}

/// A sweep table of `campaigns` campaigns of three runs, named `{prefix}-{k}`, with
/// values of their own (the store refuses the same data under another name).
fn big_table(path: &Path, prefix: &str, campaigns: usize) {
    let salt = prefix
        .bytes()
        .fold(0u64, |h, b| h.wrapping_mul(131).wrapping_add(u64::from(b)))
        % 1_000_003;
    let mut s = String::from("campaign,current_ma,intensity,a1\n");
    for k in 0..campaigns {
        for (j, p) in [0.2189, 0.4426, 0.6808].iter().enumerate() {
            let a1 = 14.0 + 0.001 * k as f64 + 1e-9 * salt as f64 + 3.8 / p + 0.01 * j as f64;
            s += &format!("{prefix}-{k},{},{p},{a1}\n", 0.35 + 0.3 * j as f64);
        }
    }
    std::fs::write(path, s).unwrap();
}

fn add_cmd(db: &Path, table: &Path) -> std::process::Command {
    let mut c = std::process::Command::new(bin());
    c.env_remove("GYRONOISE_STORE")
        .arg("store")
        .arg("--store")
        .arg(db)
        .arg("add")
        .arg(table)
        .args(["--gyro", "G-crash", "--date", "2020-01-01"])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null());
    c
}

/// Campaign names per prefix, from `store list --json`.
fn campaigns_by_prefix(db: &Path) -> std::collections::BTreeMap<String, usize> {
    let list = stdout_json(store(db).args(["list", "--json"]));
    let mut m = std::collections::BTreeMap::new();
    for c in list["campaigns"].as_array().unwrap() {
        let name = c["campaign"].as_str().unwrap();
        let prefix = name.rsplit_once('-').unwrap().0.to_string();
        *m.entry(prefix).or_insert(0) += 1;
    }
    m
}

fn assert_consistent(db: &Path) {
    let r = stdout_json(store(db).args(["check", "--json"]));
    assert_eq!(r["integrity"], serde_json::json!(["ok"]), "{r}");
    assert_eq!(r["foreign_key_violations"], 0, "{r}");
    assert_eq!(r["incomplete"], serde_json::json!([]), "{r}");
}

#[test]
fn importers_killed_at_random_points_leave_a_consistent_store() {
    const CAMPAIGNS: usize = 300;
    let d = tempfile::tempdir().unwrap();
    let db = d.path().join("s.sqlite");
    // A first import, so that the store exists and later kills hit other imports.
    let base = d.path().join("base.csv");
    big_table(&base, "base", CAMPAIGNS);
    let t0 = std::time::Instant::now();
    assert!(add_cmd(&db, &base).status().unwrap().success());
    let full = t0.elapsed();
    // The same table without the store: the kills after this long hit the store's part
    // (opening, the transaction, the commit).
    let t0 = std::time::Instant::now();
    let swept = std::process::Command::new(bin())
        .arg("sweep")
        .arg(&base)
        .stdout(std::process::Stdio::null())
        .status()
        .unwrap();
    assert!(swept.success());
    let analysis = t0.elapsed().min(full);
    let mut rng = 0x2545_F491_4F6C_DD1Du64;
    let mut next = move || {
        rng ^= rng << 13;
        rng ^= rng >> 7;
        rng ^= rng << 17;
        rng
    };
    let (mut kills, mut attempts) = (0, 0);
    while kills < 24 && attempts < 200 {
        attempts += 1;
        let table = d.path().join(format!("t{attempts}.csv"));
        big_table(&table, &format!("t{attempts}"), CAMPAIGNS);
        let mut child = add_cmd(&db, &table).spawn().unwrap();
        // Every other kill anywhere from the start to a little past the time a whole
        // import took; the others in the store's part of it.
        let u = (next() % 1000) as f64 / 1000.0;
        let delay = if attempts % 2 == 0 {
            full.mul_f64(u * 1.1)
        } else {
            analysis + (full - analysis).mul_f64(u)
        };
        std::thread::sleep(delay);
        if child.try_wait().unwrap().is_none() {
            child.kill().unwrap(); // SIGKILL
            kills += 1;
        }
        child.wait().unwrap();
    }
    assert!(
        kills >= 20,
        "only {kills} importers were still running when killed"
    );
    assert_consistent(&db);
    let by_prefix = campaigns_by_prefix(&db);
    for (prefix, n) in &by_prefix {
        assert_eq!(
            *n, CAMPAIGNS,
            "import {prefix}: {n} of {CAMPAIGNS} campaigns"
        );
    }
    let stored = by_prefix.len() - 1;
    eprintln!(
        "{kills} kills in {attempts} imports (whole import {full:?}, analysis alone {analysis:?}); {stored} imports complete, the others absent"
    );
    // The store still takes imports, and a killed import can simply be run again.
    let table = d.path().join("t1.csv");
    assert!(add_cmd(&db, &table).status().unwrap().success());
    assert_eq!(campaigns_by_prefix(&db)["t1"], CAMPAIGNS);
    assert_consistent(&db);
}

#[test]
fn importers_running_at_once_both_succeed() {
    let d = tempfile::tempdir().unwrap();
    for round in 0..3 {
        // A fresh store each round: both processes may also race to create it.
        let db = d.path().join(format!("s{round}.sqlite"));
        let tables: Vec<PathBuf> = (0..2)
            .map(|k| {
                let p = d.path().join(format!("r{round}-{k}.csv"));
                big_table(&p, &format!("r{round}x{k}"), 400);
                p
            })
            .collect();
        let children: Vec<_> = tables
            .iter()
            .map(|t| {
                add_cmd(&db, t)
                    .stderr(std::process::Stdio::piped())
                    .spawn()
                    .unwrap()
            })
            .collect();
        for c in children {
            let out = c.wait_with_output().unwrap();
            assert!(
                out.status.success(),
                "round {round}: {}",
                String::from_utf8_lossy(&out.stderr)
            );
        }
        let by_prefix = campaigns_by_prefix(&db);
        assert_eq!(by_prefix.len(), 2, "{by_prefix:?}");
        assert!(by_prefix.values().all(|&n| n == 400), "{by_prefix:?}");
        assert_consistent(&db);
    }
}

/// A hostile free-text note (a lone CR, a leading `#`, a comma and quote, an escape
/// sequence, a NUL) comes out of every CSV as one cell of one row that a CSV reader
/// taking `#` lines as comments reads back (control characters escaped, as every CSV of
/// the tool writes them), and verbatim in JSON.
#[test]
fn hostile_notes_stay_in_their_csv_cell() {
    let d = tempfile::tempdir().unwrap();
    let db = d.path().join("s.sqlite");
    let table = examples().join("gyro1-table1.csv");
    let note = "#first\rsecond, \"quoted\"\n\u{1b}[31mred\u{0}";
    store(&db)
        .arg("add")
        .arg(&table)
        .args(["--gyro", "G1", "--date", "2008-04=2008-04-15"])
        .args([
            "--date",
            "2009-02=2009-02-15",
            "--date",
            "2010-02=2010-02-10",
        ])
        .args(["--note", note])
        .assert()
        .success();
    let escaped = "#first\\u{d}second, \"quoted\"\\u{a}\\u{1b}[31mred\\u{0}";
    {
        let out = store(&db).args(["list", "--csv"]).output().unwrap();
        assert!(out.status.success());
        let text = String::from_utf8(out.stdout).unwrap();
        assert!(!text.contains('\r') && !text.contains('\u{1b}'), "{text:?}");
        let mut r = csv::ReaderBuilder::new()
            .comment(Some(b'#'))
            .from_reader(text.as_bytes());
        let col = r
            .headers()
            .unwrap()
            .iter()
            .position(|h| h == "note")
            .unwrap_or_else(|| panic!("no note column: {text}"));
        let rows: Vec<csv::StringRecord> = r.records().map(Result::unwrap).collect();
        assert_eq!(text.lines().count(), 1 + rows.len(), "{text}");
        assert!(!rows.is_empty());
        for row in rows {
            assert_eq!(&row[col], escaped, "{text}");
        }
    }
    let list = stdout_json(store(&db).args(["list", "--json"]));
    assert_eq!(list["campaigns"][0]["note"], note);
    let out = store(&db).args(["show", "2008-04"]).output().unwrap();
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains(escaped), "{text:?}");
    assert!(!text.contains('\r') && !text.contains('\u{1b}'), "{text:?}");
}
