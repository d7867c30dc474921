//! Issue 22, items 1 and 3, end to end: a record like the third real MEMS record of the
//! issue (filtered white noise, 0.01 deg/s output steps, a 0.19 Hz periodic disturbance
//! that lifts the Allan deviation into a plateau at 0.3 .. 2.6 s, narrow lines at 5.8 ..
//! 23.9 Hz, a flicker floor; 0.9 h at 100 Hz). The lines above the fitted band are taken
//! out of the points, the automatic model choice finds the sinusoid at 0.19 Hz, the model
//! is adequate over the whole range, N is resolved with the value the -1/2 region gives,
//! and B is withheld with an upper bound. (Before the lines were taken out the model was
//! rejected over the whole range and the region step left the plateau out: N's error
//! was three times larger.)

mod common;

use common::gyronoise;
use serde_json::Value;

#[test]
fn a_periodic_plateau_and_lines_are_modelled_and_n_is_resolved() {
    let dir = tempfile::tempdir().unwrap();
    let n_true = 0.3;
    let rec = dir.path().join("h.txt");
    gyronoise()
        .args(["simulate", "run", "--out"])
        .arg(&rec)
        .args([
            "--output",
            "rate",
            "--arw",
            "0.3",
            "--bias-instability",
            "1.5",
            "--tau0",
            "0.01",
            "--samples",
            "324000",
            "--sine",
            "40:0.19",
            "--sine",
            "20:5.8",
            "--sine",
            "15:8.8",
            "--sine",
            "15:19.5",
            "--sine",
            "10:23.9",
            "--bandwidth",
            "40",
            "--decimation",
            "10",
            "--lsb",
            "36",
            "--seed",
            "1",
        ])
        .assert()
        .success();
    let out = gyronoise()
        .arg("fit")
        .arg(&rec)
        .args([
            "--input", "rate", "--unit", "deg/h", "--tau0", "0.01", "--json",
        ])
        .assert()
        .success()
        .get_output()
        .clone();
    let f: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(f.get("excluded_regions").is_none(), "{f}");
    assert_eq!(f["model_adequacy"]["verdict"], "adequate");
    let warnings: Vec<&str> = f["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .map(|w| w.as_str().unwrap())
        .collect();
    assert!(
        warnings
            .iter()
            .any(|w| w
                .starts_with("4 spectral line(s) above the fitted band (the lowest at 5.80 Hz)")),
        "{warnings:?}"
    );
    let sine = &f["sinusoid"];
    let f0 = sine["f_hz"].as_f64().unwrap_or(f64::NAN);
    assert!((f0 - 0.19).abs() < 0.005, "{sine}");
    let a = sine["amplitude_deg_per_h"].as_f64().unwrap();
    assert!((a / 40.0 - 1.0).abs() < 0.05, "{sine}");
    let n = &f["terms"]["arw_deg_per_sqrt_h"];
    assert_eq!(n["verdict"], "resolved", "{n}");
    let (v, se) = (n["value"].as_f64().unwrap(), n["stderr"].as_f64().unwrap());
    assert!(
        (v - n_true).abs() < 2.0 * se && (v - n_true).abs() < 0.1 * n_true,
        "N = {v} ± {se}"
    );
    // The -1/2 region's reading agrees.
    let r = &f["readings"]["arw"];
    assert!(
        r["low"].as_f64().unwrap() <= v + 1.96 * se && v - 1.96 * se <= r["high"].as_f64().unwrap()
    );
    let b = &f["terms"]["bias_instability_deg_per_h"];
    assert_ne!(b["verdict"], "resolved", "{b}");
    assert!(b["upper_95"].as_f64().is_some(), "{b}");
}

/// Issue 22, item 5: a term the record is too short for (its interval includes zero)
/// says how long a record would resolve it, at the fitted model, in the table and in
/// `terms.*.resolving_record_s`.
#[test]
fn a_term_the_record_is_too_short_for_says_how_long_would_do() {
    let dir = tempfile::tempdir().unwrap();
    let rec = dir.path().join("k.txt");
    gyronoise()
        .args(["simulate", "run", "--out"])
        .arg(&rec)
        .args(["--output", "rate", "--arw", "0.3", "--rrw", "20"])
        .args([
            "--bias-instability",
            "2",
            "--tau0",
            "0.01",
            "--samples",
            "200000",
        ])
        .args(["--seed", "2"])
        .assert()
        .success();
    let args = ["--input", "rate", "--unit", "deg/h", "--tau0", "0.01"];
    let out = gyronoise()
        .arg("fit")
        .arg(&rec)
        .args(args)
        .arg("--json")
        .assert()
        .success()
        .get_output()
        .clone();
    let f: Value = serde_json::from_slice(&out.stdout).unwrap();
    let k = &f["terms"]["rate_random_walk_deg_per_h_per_sqrt_h"];
    assert_eq!(k["verdict"], "zero", "{k}");
    let l = k["resolving_record_s"].as_f64().expect("a length");
    assert!(l > 2000.0 && l < 1e6, "{l}");
    // Only for a term the record is too short for.
    let n = &f["terms"]["arw_deg_per_sqrt_h"];
    assert_eq!(n["verdict"], "resolved");
    assert!(n.get("resolving_record_s").is_none());
    let table = gyronoise()
        .arg("fit")
        .arg(&rec)
        .args(args)
        .assert()
        .success()
        .get_output()
        .stdout
        .clone();
    let table = String::from_utf8(table).unwrap();
    assert!(
        table.contains("K would be resolved by a record of at least"),
        "{table}"
    );
}
