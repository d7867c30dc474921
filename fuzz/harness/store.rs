//! Parser harness of the store crate, shared by the cargo-fuzz target `store_import`
//! (`fuzz/`) and the stable property test of
//! `crates/gyronoise-store/tests/parsers_never_panic.rs` (included there with `#[path]`).
//!
//! Two inputs: a store file someone else wrote (the input starts with the SQLite header;
//! opened and queried as `store list/show/check/export` do), or a sweep-table import as
//! `store add TABLE --gyro G --date ...` makes it: line 1 the `--gyro` value, line 2 the
//! `--date` flags separated by `;`, the rest the CSV.

use std::path::Path;

use gyronoise::sweep::{fit_sweep, read_sweep_csv, SweepOptions};
use gyronoise_store::record::DateFlag;
use gyronoise_store::{Import, MetaFlags, OpenMode, Store};

const SQLITE_HEADER: &[u8] = b"SQLite format 3\0";

fn query(s: &Store, errors: &mut Vec<String>) {
    let mut note = |r: Result<(), gyronoise_store::Error>| {
        if let Err(e) = r {
            errors.push(e.to_string());
        }
    };
    note(s.schema_version().map(drop));
    note(s.list(None).map(drop));
    note(s.check().map(drop));
    match s.gyros() {
        Ok(gyros) => {
            for g in gyros.iter().take(4) {
                note(s.trend(g).map(drop));
            }
        }
        Err(e) => note(Err(e)),
    }
    match s.export() {
        Ok(all) => {
            for c in all.iter().take(4) {
                note(s.show(&c.campaign, Some(&c.gyro)).map(drop));
            }
        }
        Err(e) => note(Err(e)),
    }
}

/// One input, as above.
pub fn store_import(dir: &Path, data: &[u8]) -> Vec<String> {
    let db = dir.join("store.sqlite");
    for ext in ["", "-journal", "-wal", "-shm"] {
        let _ = std::fs::remove_file(dir.join(format!("store.sqlite{ext}")));
    }
    let mut errors = Vec::new();
    if data.starts_with(SQLITE_HEADER) {
        std::fs::write(&db, data).expect("write the fuzz input");
        match Store::open(&db, OpenMode::Existing) {
            Ok(s) => query(&s, &mut errors),
            Err(e) => errors.push(e.to_string()),
        }
        return errors;
    }
    let text = String::from_utf8_lossy(data);
    let mut lines = text.splitn(3, '\n');
    let gyro = lines.next().unwrap_or("").trim_end_matches('\r');
    let dates = lines.next().unwrap_or("");
    let csv = lines.next().unwrap_or("");
    let mut flags = MetaFlags {
        gyro: (!gyro.is_empty()).then(|| gyro.to_string()),
        dates: Vec::new(),
        note: None,
    };
    for d in dates.split(';').filter(|d| !d.trim().is_empty()) {
        match d.parse::<DateFlag>() {
            Ok(f) => flags.dates.push(f),
            Err(e) => errors.push(e.to_string()),
        }
    }
    let csv_path = dir.join("table.csv");
    std::fs::write(&csv_path, csv).expect("write the fuzz input");
    let runs = match read_sweep_csv(&csv_path) {
        Ok(r) => r,
        Err(e) => {
            errors.push(e.to_string());
            return errors;
        }
    };
    let opts = SweepOptions {
        weight_by_a1_uncertainty: false,
    };
    let fits = match fit_sweep(&runs, opts) {
        Ok(f) => f,
        Err(e) => {
            errors.push(e.to_string());
            return errors;
        }
    };
    let import = match Import::from_table(&csv_path, &runs, &fits, opts, &flags) {
        Ok(i) => i,
        Err(e) => {
            errors.push(e.to_string());
            return errors;
        }
    };
    match Store::open(&db, OpenMode::Create) {
        Ok(mut s) => {
            for _ in 0..2 {
                if let Err(e) = s.add(&import) {
                    errors.push(e.to_string());
                }
            }
            query(&s, &mut errors);
        }
        Err(e) => errors.push(e.to_string()),
    }
    errors
}
