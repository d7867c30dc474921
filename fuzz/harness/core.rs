//! Parser harnesses of the core crate, shared by the cargo-fuzz targets (`fuzz/`) and the
//! stable property tests of `crates/gyronoise/tests/parsers_never_panic.rs` (included there
//! with `#[path]`), so the fuzzer and CI exercise the same calls.
//!
//! Each harness writes the input to a file in `dir` (the parsers take paths, as the CLI
//! does), calls the parser, and returns its typed error's message when it refused the
//! input. A panic, an abort or a hang is the defect; a refusal is not.

use std::path::Path;

use gyronoise::manifest::Manifest;
use gyronoise::read::{read_columns, read_table, Column, Format, InputKind, ReadOptions};
use gyronoise::sweep::{fit_sweep, read_sweep_csv, SweepOptions};
use gyronoise::timebase::TimeBase;
use gyronoise::units::{AngleUnit, RateUnit, SeriesUnit};

/// The first byte chooses the options; the rest is the file.
fn split(data: &[u8]) -> (u8, &[u8]) {
    match data.split_first() {
        Some((c, rest)) => (*c, rest),
        None => (0, &[]),
    }
}

fn write(dir: &Path, name: &str, body: &[u8]) -> std::path::PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, body).expect("write the fuzz input");
    p
}

/// The text and binary sample reader (`read_columns`, as `read_series` and the CLI call
/// it) and the table reader of IMU logs (`read_table`). Control byte: bits 0-2 the format
/// (0-3 text, then f64, f32, i32, i64; text 1 and 3 read with a decimal comma), bits 3-4
/// the input kind, bit 5 gaps allowed, bits 6-7 the columns.
pub fn text_reader(dir: &Path, data: &[u8]) -> Vec<String> {
    let (ctl, body) = split(data);
    let p = write(dir, "input.dat", body);
    let format = match ctl & 7 {
        4 => Format::F64,
        5 => Format::F32,
        6 => Format::I32,
        7 => Format::I64,
        _ => Format::Text,
    };
    let input = match (ctl >> 3) & 3 {
        0 => InputKind::Counts {
            scale_factor_per_rad: 1.0e5,
        },
        1 => InputKind::Rate(RateUnit::DegPerHour),
        2 => InputKind::Angle(AngleUnit::Deg),
        _ => InputKind::Angle(AngleUnit::Rad),
    };
    let columns: Vec<Column> = match ctl >> 6 {
        0 => vec![Column::Index(1)],
        1 => vec![Column::Index(2)],
        2 => vec![Column::Name("rate".into())],
        _ => vec![
            Column::Index(1),
            Column::Name("gy".into()),
            Column::Index(3),
        ],
    };
    let opts = ReadOptions {
        format,
        input,
        tau0_s: 0.01,
        column: columns[0].clone(),
        allow_gaps: ctl & 0x20 != 0,
        decimal_comma: ctl & 7 < 4 && ctl & 1 == 1,
    };
    let mut errors = Vec::new();
    match read_columns(&p, &opts, &columns, None) {
        Ok(series) => {
            assert_eq!(series.len(), columns.len(), "one series per column");
            for s in &series {
                // The series is usable: its rates are there (NaN only for gaps).
                assert!(s.rates().all(|r| r.is_finite() || opts.allow_gaps));
            }
        }
        Err(e) => errors.push(e.to_string()),
    }
    if format == Format::Text {
        match read_table(&p, &columns, opts.decimal_comma) {
            Ok(t) => {
                assert!(t.columns.iter().all(|c| c.len() == t.lines.len()));
                assert!(t.columns.iter().flatten().all(|v| v.is_finite()));
            }
            Err(e) => errors.push(e.to_string()),
        }
        // Every column but the first, on the first column's clock.
        let clock = gyronoise::axes::TimeColumn {
            column: Column::Index(1),
            seconds_per_unit: 1.0,
        };
        let all = gyronoise::axes::AxisSelection::All;
        match gyronoise::axes::read_axes(&p, &opts, &all, Some(&clock), None) {
            Ok(a) => {
                let c = a.clock.as_ref().expect("a clock from the time column");
                assert!(c.tau0_s.is_finite() && c.tau0_s > 0.0);
                assert_eq!(a.gap_lines.len(), c.gaps.len());
                for x in &a.axes {
                    assert_eq!(x.series.n_samples(), c.n_samples + c.n_missing() as usize);
                }
            }
            Err(e) => errors.push(e.to_string()),
        }
    }
    errors
}

/// The run manifest (TOML). The folder holds `a.txt` (text counts) and `b.f64` so that
/// runs naming them get past the file check to the options.
pub fn manifest(dir: &Path, data: &[u8]) -> Vec<String> {
    write(dir, "a.txt", b"1\n2\n3\n4\n5\n");
    write(dir, "b.f64", &[0u8; 32]);
    let p = write(dir, "manifest.toml", data);
    match Manifest::load(&p) {
        Ok(m) => {
            assert!(!m.runs.is_empty(), "a manifest loads with at least one run");
            Vec::new()
        }
        Err(e) => vec![e.to_string()],
    }
}

/// The sweep table (CSV of a1 per run) and the fit it feeds (weighted too when every
/// run has its a1_stderr).
pub fn sweep_csv(dir: &Path, data: &[u8]) -> Vec<String> {
    let p = write(dir, "sweep.csv", data);
    let runs = match read_sweep_csv(&p) {
        Ok(r) => r,
        Err(e) => return vec![e.to_string()],
    };
    assert!(!runs.is_empty());
    let mut errors = Vec::new();
    // Weighting needs every a1_stderr; without them the refusal is by design.
    let all_stderr = runs.iter().all(|r| r.a1_stderr.is_some());
    for weight in [false, all_stderr] {
        let opts = SweepOptions {
            weight_by_a1_uncertainty: weight,
        };
        if let Err(e) = fit_sweep(&runs, opts) {
            errors.push(e.to_string());
        }
    }
    errors
}

/// Sampling clocks from timestamps. Control byte bit 0: the times are raw little-endian
/// f64 (as a bag's stamps become), else a text table `t,value` read as the CLI's `imu`
/// command reads a CSV log with `--time-column`.
pub fn timestamps(dir: &Path, data: &[u8]) -> Vec<String> {
    let (ctl, body) = split(data);
    let (times, values) = if ctl & 1 == 0 {
        let t: Vec<f64> = body
            .chunks_exact(8)
            .map(|b| f64::from_le_bytes(b.try_into().expect("8 bytes")))
            .collect();
        let v = vec![1.0; t.len()];
        (t, v)
    } else {
        let p = write(dir, "log.csv", body);
        match read_table(&p, &[Column::Index(1), Column::Index(2)], false) {
            Ok(mut t) => {
                let v = t.columns.pop().expect("two columns");
                let mut times = t.columns.pop().expect("two columns");
                let t0 = times[0];
                for x in times.iter_mut() {
                    *x -= t0;
                }
                (times, v)
            }
            Err(e) => return vec![e.to_string()],
        }
    };
    let name = |k: usize| format!("sample {}", k + 1);
    let tb = match TimeBase::from_times(&times, "fuzz", &name) {
        Ok(tb) => tb,
        Err(e) => return vec![e.to_string()],
    };
    assert!(
        tb.tau0_s > 0.0 && tb.tau0_s.is_finite(),
        "tau0 {}",
        tb.tau0_s
    );
    let mut errors = Vec::new();
    if let Err(e) = tb.refuse_gaps("totdev", "fuzz", &name) {
        errors.push(e.to_string());
    }
    if let Err(e) = tb.series(&values, 1.0, SeriesUnit::None) {
        errors.push(e.to_string());
    }
    errors
}
