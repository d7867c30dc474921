//! Several axes of one log (`--columns`) and a clock from a time column
//! (`--time-column`) on `allan`, `fit` and `plot allan`.

use std::path::{Path, PathBuf};

mod common;
use common::{bad, gyronoise};

/// Rate noise per axis, deg/s (white: ARW N = sigma * 3600 * sqrt(tau0) / 60 deg/sqrt(h)).
const SIGMA_DEG_PER_S: [f64; 3] = [0.01, 0.02, 0.04];
const TAU0_S: f64 = 0.01;

/// A 100 Hz log `t,gx,gy,gz` in s and deg/s, with the time written as a logger does
/// (six decimals), and `extra` lines appended as they are.
fn log(dir: &Path, n: usize, extra: &str) -> PathBuf {
    let z: Vec<Vec<f64>> = (0..3).map(|k| common::normals(n, 11 + k as u64)).collect();
    let mut s = String::from("t,gx,gy,gz\n");
    for i in 0..n {
        s += &format!("{:.6}", 1000.0 + i as f64 * TAU0_S);
        for k in 0..3 {
            s += &format!(",{:.6e}", 0.5 + SIGMA_DEG_PER_S[k] * z[k][i]);
        }
        s.push('\n');
    }
    s += extra;
    let p = dir.join("imu.csv");
    std::fs::write(&p, s).unwrap();
    p
}

fn json(args: &[&str], dir: &Path) -> serde_json::Value {
    let out = gyronoise().current_dir(dir).args(args).output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn every_axis_fitted_from_one_read_with_the_clock_of_its_time_column() {
    let d = tempfile::tempdir().unwrap();
    log(d.path(), 20_000, "");
    let v = json(
        &[
            "fit",
            "imu.csv",
            "--columns",
            "all",
            "--time-column",
            "t",
            "--unit",
            "deg/s",
            "--json",
        ],
        d.path(),
    );
    let clock = &v["clock"];
    assert!(
        (clock["tau0_s"].as_f64().unwrap() - TAU0_S).abs() < 1e-9,
        "{clock}"
    );
    assert_eq!(clock["gaps"], 0);
    let axes = v["axes"].as_array().unwrap();
    let names: Vec<&str> = axes.iter().map(|a| a["axis"].as_str().unwrap()).collect();
    assert_eq!(names, ["gx", "gy", "gz"]);
    for (a, sigma) in axes.iter().zip(SIGMA_DEG_PER_S) {
        let truth = sigma * 3600.0 * TAU0_S.sqrt() / 60.0;
        let n = &a["terms"]["arw_deg_per_sqrt_h"];
        let (value, se) = (n["value"].as_f64().unwrap(), n["stderr"].as_f64().unwrap());
        assert!(n["resolved"].as_bool().unwrap(), "{n}");
        assert!(
            (value - truth).abs() < 3.0 * se,
            "{}: N {value} +- {se}, true {truth}",
            a["axis"]
        );
        assert!((a["tau0_s"].as_f64().unwrap() - TAU0_S).abs() < 1e-9);
    }
}

#[test]
fn one_read_of_several_columns_equals_a_read_of_each() {
    let d = tempfile::tempdir().unwrap();
    log(d.path(), 3_000, "");
    let all = json(
        &[
            "allan",
            "imu.csv",
            "--columns",
            "gz,2",
            "--rate-hz",
            "100",
            "--json",
        ],
        d.path(),
    );
    for (k, col) in ["gz", "2"].iter().enumerate() {
        let mut one = json(
            &[
                "allan", "imu.csv", "--column", col, "--tau0", "0.01", "--json",
            ],
            d.path(),
        );
        one["axis"] = all["axes"][k]["axis"].clone();
        assert_eq!(all["axes"][k], one, "column {col}");
    }
    assert_eq!(
        all["axes"][1]["axis"], "gx",
        "an index is named by its header"
    );
    assert!(all["clock"].is_null());
}

#[test]
fn table_csv_and_figure_show_every_axis() {
    let d = tempfile::tempdir().unwrap();
    log(d.path(), 2_000, "");
    let args = [
        "allan",
        "imu.csv",
        "--columns",
        "gx,gy",
        "--time-column",
        "t",
        "--taus",
        "decade",
    ];
    let out = gyronoise()
        .current_dir(d.path())
        .args(args)
        .args(["--plot", "axes.svg"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let table = String::from_utf8(out.stdout).unwrap();
    assert!(table.starts_with("# imu.csv: 2 axes (gx, gy)\n# clock from the time column"));
    assert!(
        table.contains("\n## axis gx\n# oavar of imu.csv, axis gx:"),
        "{table}"
    );
    assert!(table.contains("\n## axis gy\n"), "{table}");
    let svg = std::fs::read_to_string(d.path().join("axes.svg")).unwrap();
    assert!(
        svg.contains(">\ngx\n<") && svg.contains(">\ngy\n<"),
        "legend"
    );
    let out = gyronoise()
        .current_dir(d.path())
        .args(args)
        .arg("--csv")
        .output()
        .unwrap();
    let csv = String::from_utf8(out.stdout).unwrap();
    let mut lines = csv.lines();
    assert!(lines
        .next()
        .unwrap()
        .starts_with("axis,m,tau_s,variance,deviation"));
    let axes: std::collections::BTreeSet<&str> =
        lines.map(|l| l.split(',').next().unwrap()).collect();
    assert_eq!(axes.into_iter().collect::<Vec<_>>(), ["gx", "gy"]);
}

#[test]
fn a_clock_with_a_gap_is_skipped_by_oavar_and_refused_by_the_others() {
    let d = tempfile::tempdir().unwrap();
    // 1 s missing after the last regular sample (at 1000 + 2999 * 0.01 s), then more.
    log(
        d.path(),
        3_000,
        "1031.000000,0.5,0.5,0.5\n1031.010000,0.6,0.4,0.5\n",
    );
    let v = json(
        &[
            "allan",
            "imu.csv",
            "--columns",
            "gx",
            "--time-column",
            "t",
            "--json",
        ],
        d.path(),
    );
    assert_eq!(v["clock"]["gaps"], 1);
    assert!(v["clock"]["missing_samples"].as_u64().unwrap() >= 99);
    for cmd in [
        &[
            "allan",
            "imu.csv",
            "--columns",
            "gx",
            "--time-column",
            "t",
            "--estimator",
            "mvar",
        ][..],
        &["fit", "imu.csv", "--column", "gy", "--time-column", "t"][..],
    ] {
        bad(cmd, d.path(), &["imu.csv", "line 3002", "gap-free"]);
    }
}

#[test]
fn bad_clocks_and_selections_are_refused_with_their_place() {
    let d = tempfile::tempdir().unwrap();
    log(d.path(), 50, "1000.100000,1,2,3\n");
    bad(
        &["allan", "imu.csv", "--columns", "gx", "--time-column", "t"],
        d.path(),
        &["imu.csv", "line 52", "goes back in time", "line 51"],
    );
    let d = tempfile::tempdir().unwrap();
    log(d.path(), 50, "");
    bad(
        &["allan", "imu.csv", "--columns", "gx,gq", "--tau0", "0.01"],
        d.path(),
        &["no column named \"gq\"", "t, gx, gy, gz"],
    );
    bad(
        &[
            "allan",
            "imu.csv",
            "--columns",
            "t,gx",
            "--time-column",
            "t",
        ],
        d.path(),
        &["--columns", "time column"],
    );
    bad(
        &["allan", "imu.csv", "--columns", "gx,gx", "--tau0", "0.01"],
        d.path(),
        &["--columns", "named twice"],
    );
    bad(
        &["allan", "imu.csv", "--columns", "gx", "--rate-hz", "0"],
        d.path(),
        &["--rate-hz", "positive"],
    );
    bad(
        &[
            "allan",
            "imu.csv",
            "--columns",
            "gx",
            "--time-column",
            "t",
            "--input",
            "angle",
        ],
        d.path(),
        &["--time-column", "angle"],
    );
    bad(
        &[
            "fit",
            "imu.csv",
            "--columns",
            "gx",
            "--unit",
            "g",
            "--rate-hz",
            "100",
        ],
        d.path(),
        &["--unit", "accelerometer unit", "gyronoise imu"],
    );
    let text = std::fs::read(d.path().join("imu.csv")).unwrap();
    let out = gyronoise()
        .current_dir(d.path())
        .args(["allan", "-", "--columns", "all", "--tau0", "0.01"])
        .write_stdin(text.clone())
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("name the columns"));
    // Named columns and a time column read from standard input.
    let out = gyronoise()
        .current_dir(d.path())
        .args([
            "allan",
            "-",
            "--columns",
            "gy",
            "--time-column",
            "t",
            "--taus",
            "octave",
        ])
        .write_stdin(text)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn an_assumed_interval_is_said_and_a_given_one_is_not() {
    let d = tempfile::tempdir().unwrap();
    log(d.path(), 100, "");
    let run = |extra: &[&str]| {
        let out = gyronoise()
            .current_dir(d.path())
            .args(["allan", "imu.csv", "--column", "gx"])
            .args(extra)
            .output()
            .unwrap();
        assert!(out.status.success());
        String::from_utf8(out.stderr).unwrap()
    };
    assert!(run(&[]).contains("assuming tau0 = 1 s"));
    for given in [
        &["--tau0", "0.01"][..],
        &["--rate-hz", "100"],
        &["--time-column", "t"],
    ] {
        assert!(!run(given).contains("assuming"), "{given:?}");
    }
}
