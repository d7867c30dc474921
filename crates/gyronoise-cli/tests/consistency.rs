//! One record, one result (issue #24, item 5), as far as it is built: the same rate
//! records through `gyronoise fit --json` and through `gyronoise imu` on a CSV with the
//! record as its gyro column give the same N, B, K (values and errors) and the same
//! resolved flags. Records: white rate noise; the same with three isolated spikes (the
//! screen flags them and neither front end resolves a term); white plus a sinusoid.
//!
//! The one documented difference: `imu` takes tau0 from the CSV's time column and reads
//! the rate through the IMU reader, `fit` from `--tau0` and the text reader, so the
//! values agree to rounding (1e-9 relative here), not to the bit. The two JSON shapes
//! differ too (`fit --json` keys coefficients `a0`..`a4` and puts `resolved` on each
//! term; `imu --json` has the library's serde `ModelFit`, coefficients as an array):
//! this test maps one onto the other.
//!
//! Not yet covered here: `plot allan --fit` labels and a manifest `sweep` run.

mod common;

use serde_json::Value;
use std::path::Path;

/// The IEEE terms compared, with the coefficient each comes from (`a1` = N^2, `a0` ~ B^2,
/// `a3` ~ K^2; docs/fit.md).
const TERMS: [(&str, usize); 3] = [
    ("arw_deg_per_sqrt_h", 1),
    ("bias_instability_deg_per_h", 0),
    ("rate_random_walk_deg_per_h_per_sqrt_h", 3),
];

fn stdout_json(args: &[&str]) -> Value {
    let out = common::gyronoise()
        .args(args)
        .assert()
        .success()
        .get_output()
        .stdout
        .clone();
    serde_json::from_slice(&out).unwrap()
}

/// Equal to rounding: relative 1e-9, or both below 1e-300 in size.
fn close(a: &Value, b: &Value, what: &str) {
    match (a.as_f64(), b.as_f64()) {
        (Some(x), Some(y)) => assert!(
            (x - y).abs() <= 1e-9 * x.abs().max(y.abs()) || x.abs().max(y.abs()) < 1e-300,
            "{what}: {x} vs {y}"
        ),
        _ => assert_eq!(a, b, "{what}"),
    }
}

/// `fit --json` of `y` (deg/h, 1 Hz) and the `imu --json` fit of the same samples.
fn both(dir: &Path, name: &str, y: &[f64]) -> (Value, Value) {
    let txt = dir.join(format!("{name}.txt"));
    std::fs::write(
        &txt,
        y.iter().map(|v| format!("{v:?}\n")).collect::<String>(),
    )
    .unwrap();
    let csv = dir.join(format!("{name}.csv"));
    let mut text = String::from("t,gx\n");
    for (k, v) in y.iter().enumerate() {
        text += &format!("{k}.0,{v:?}\n");
    }
    std::fs::write(&csv, text).unwrap();
    let t = txt.to_str().unwrap();
    let fit = stdout_json(&[
        "fit", t, "--input", "rate", "--unit", "deg/h", "--tau0", "1", "--json",
    ]);
    let c = csv.to_str().unwrap();
    let imu = stdout_json(&[
        "imu",
        c,
        "--time-column",
        "t",
        "--gyro",
        "gx",
        "--gyro-unit",
        "deg/h",
        "--json",
    ]);
    let axis = imu["axes"][0]["fit"].clone();
    assert!(axis.is_object(), "{name}: imu gave no fit: {imu}");
    (fit, axis)
}

fn compare(name: &str, fit: &Value, imu: &Value) {
    for (key, a) in TERMS {
        let (f, i) = (&fit["terms"][key], &imu["terms"][key]);
        close(&f["value"], &i["value"], &format!("{name} {key} value"));
        close(&f["stderr"], &i["stderr"], &format!("{name} {key} stderr"));
        let coef = &fit["coefficients"][format!("a{a}")];
        assert_eq!(
            coef["resolved"], imu["coefficients"][a]["resolved"],
            "{name}: a{a} resolved"
        );
        assert_eq!(
            f["resolved"], imu["coefficients"][a]["resolved"],
            "{name}: {key} resolved"
        );
    }
}

#[test]
fn fit_and_imu_give_one_result() {
    let dir = tempfile::tempdir().unwrap();
    let n = 20_000;
    let white = common::normals(n, 5);
    let mut spiked = white.clone();
    for k in [2_500, 10_000, 17_500] {
        spiked[k] += 40.0;
    }
    let periodic: Vec<f64> = white
        .iter()
        .enumerate()
        .map(|(k, v)| v + 0.8 * (2.0 * std::f64::consts::PI * k as f64 / 300.0).sin())
        .collect();
    for (name, y) in [
        ("white", &white),
        ("spiked", &spiked),
        ("periodic", &periodic),
    ] {
        let (fit, imu) = both(dir.path(), name, y);
        compare(name, &fit, &imu);
        if name == "white" {
            assert_eq!(fit["terms"]["arw_deg_per_sqrt_h"]["resolved"], true);
        }
        if name == "spiked" {
            // The screen found the spikes, so the fit resolves nothing, in both.
            assert!(fit.get("outliers").is_some(), "{fit}");
            for (key, _) in TERMS {
                assert_eq!(fit["terms"][key]["resolved"], false, "spiked {key}");
            }
        }
    }
}
