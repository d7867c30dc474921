//! One record, one result (issue #24, item 5), as far as it is built: the same rate
//! records through `gyronoise fit --json`, through `gyronoise imu` on a CSV with the
//! record as its gyro column, and through `gyronoise plot allan --fit` (the figure's
//! labels, read from the SVG's text) give the same N, B, K and the same resolved
//! flags, and a manifest `sweep` of the three records as one campaign's runs gives each
//! run the fit's a1 = N^2 and resolved flags. Records: white rate noise; the same with three isolated spikes (the
//! screen flags them and neither front end resolves a term); white plus a sinusoid.
//!
//! The one documented difference: `imu` takes tau0 from the CSV's time column and reads
//! the rate through the IMU reader, `fit` from `--tau0` and the text reader, so the
//! values agree to rounding (1e-9 relative here), not to the bit. The two JSON shapes
//! differ too (`fit --json` keys coefficients `a0`..`a4` and puts `resolved` on each
//! term; `imu --json` has the library's serde `ModelFit`, coefficients as an array):
//! this test maps one onto the other. The figure prints three significant digits
//! (`N = 0.0166 deg/√h`), so its values agree to that rounding (0.5 %), and it says
//! "not resolved" in a term's heading; a term held at zero has no value label
//! (`a3 = 0 ≤ 0: no asymptote`) and its heading says nothing of resolution, where the
//! fit marks it not resolved (the second documented difference).
//!
//! The store: `store add` of the same manifest keeps, for each run, the fit's coefficients
//! and N, B, K with their errors and resolved flags (read back with `store show --json`).
//! The Python package's side is in crates/gyronoise-py/tests (test_fit_matches_cli_json:
//! `gyronoise.fit` against `fit --json` on the same records).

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

/// The texts of an SVG's `<text>` elements, trimmed, in document order.
fn svg_texts(svg: &str) -> Vec<String> {
    svg.split("<text")
        .skip(1)
        .filter_map(|t| {
            let body = &t[t.find('>')? + 1..t.find("</text>")?];
            let body = body.trim();
            (!body.is_empty()).then(|| body.to_string())
        })
        .collect()
}

/// `plot allan --fit` of the text record of `name`: per term letter (N, B, K), whether
/// the figure calls it resolved and the value it prints (None without a value label).
fn figure_terms(dir: &Path, name: &str) -> Vec<(bool, Option<f64>)> {
    let txt = dir.join(format!("{name}.txt"));
    let svg = dir.join(format!("{name}.svg"));
    common::gyronoise()
        .args(["plot", "allan", txt.to_str().unwrap(), "--input", "rate"])
        .args(["--unit", "deg/h", "--tau0", "1", "--fit", "-o"])
        .arg(&svg)
        .assert()
        .success();
    let texts = svg_texts(&std::fs::read_to_string(&svg).unwrap());
    ["N", "B", "K"]
        .iter()
        .map(|l| {
            let head = texts
                .iter()
                .find(|t| t.starts_with(&format!("{l} (")))
                .unwrap_or_else(|| panic!("{name}: no {l} heading in {texts:?}"));
            let value = texts
                .iter()
                .find_map(|t| t.strip_prefix(&format!("{l} = ")))
                .map(|v| v.split(' ').next().unwrap().parse::<f64>().unwrap());
            (!head.contains("not resolved"), value)
        })
        .collect()
}

#[test]
fn fit_imu_plot_and_sweep_give_one_result() {
    let dir = tempfile::tempdir().unwrap();
    let mut fits: Vec<Value> = Vec::new();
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
        for ((key, _), (resolved, value)) in TERMS.iter().zip(figure_terms(dir.path(), name)) {
            let t = &fit["terms"][key];
            let v = t["value"].as_f64().unwrap_or(0.0);
            match value {
                Some(shown) => {
                    assert_eq!(
                        t["resolved"], resolved,
                        "{name}: the figure's {key} resolved"
                    );
                    assert!(
                        (shown / v - 1.0).abs() < 5e-3,
                        "{name}: the figure's {key} {shown} vs {v}"
                    );
                }
                // A term held at zero: drawn nowhere, so the figure calls it neither
                // resolved nor not; the fit calls it not resolved.
                None => {
                    assert_eq!(v, 0.0, "{name}: {key} has no value label");
                    assert_eq!(t["resolved"], false, "{name}: {key} at zero");
                }
            }
        }
        if name == "white" {
            assert_eq!(fit["terms"]["arw_deg_per_sqrt_h"]["resolved"], true);
        }
        if name == "spiked" {
            // The screen found the spikes; they move N (3 x 40^2 / 2e4 = 24 % of the
            // white variance) and are few (0.015 % of the samples), so every front end
            // reports the fit of the record with them replaced, N resolved.
            assert!(fit.get("outliers").is_some(), "{fit}");
            assert_eq!(
                fit["terms"]["arw_deg_per_sqrt_h"]["resolved"], true,
                "{fit}"
            );
            let n = fit["terms"]["arw_deg_per_sqrt_h"]["value"]
                .as_f64()
                .unwrap();
            let n_white = fits[0]["terms"]["arw_deg_per_sqrt_h"]["value"]
                .as_f64()
                .unwrap();
            assert!(
                (n / n_white - 1.0).abs() < 0.01,
                "spiked N {n} vs white {n_white}"
            );
        }
        fits.push(fit);
    }
    sweep_agrees(dir.path(), &fits);
}

/// The three records as the three runs of one manifest campaign: each run's a1 (N^2),
/// its error and its resolved flag are the fit's, and the unresolved-term list names
/// B and K exactly where the fit leaves them unresolved. (A sweep row carries a1 and
/// that list, not B and K's values: the third documented difference.)
fn sweep_agrees(dir: &Path, fits: &[Value]) {
    let mut m = String::from(
        "[defaults]\ninput = \"rate\"\nunit = \"deg/h\"\ntau0_s = 1.0\nformat = \"text\"\ncolumn = 1\n",
    );
    for (i, name) in ["white", "spiked", "periodic"].iter().enumerate() {
        m += &format!(
            "\n[[run]]\ncampaign = \"c\"\ncurrent_ma = {}\nintensity = {}\nfile = \"{name}.txt\"\n",
            0.5 * (i + 1) as f64,
            0.3 * (i + 1) as f64
        );
    }
    let path = dir.join("manifest.toml");
    std::fs::write(&path, m).unwrap();
    let sweep = stdout_json(&["sweep", path.to_str().unwrap(), "--json"]);
    store_agrees(dir, &path, fits);
    let runs = sweep["campaigns"][0]["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 3);
    for (run, fit) in runs.iter().zip(fits) {
        let what = run["file"].as_str().unwrap();
        close(
            &run["a1"],
            &fit["a1_1e8_deg2_per_h"]["value"],
            &format!("{what} a1"),
        );
        close(
            &run["a1_stderr"],
            &fit["a1_1e8_deg2_per_h"]["stderr"],
            &format!("{what} a1 stderr"),
        );
        assert_eq!(
            run["a1_resolved"], fit["coefficients"]["a1"]["resolved"],
            "{what}"
        );
        let unresolved: Vec<&str> = run["unresolved_terms"]
            .as_array()
            .unwrap()
            .iter()
            .map(|t| t.as_str().unwrap())
            .collect();
        for (coef, prefix) in [
            ("a0", "a0 (bias instability B"),
            ("a3", "a3 (rate random walk K"),
        ] {
            let listed = unresolved.iter().any(|t| t.starts_with(prefix));
            let fit_resolved = fit["coefficients"][coef]["resolved"].as_bool().unwrap();
            assert_eq!(listed, !fit_resolved, "{what}: {coef} in {unresolved:?}");
        }
    }
}

/// `store add` of the manifest, read back with `store show --json`: each run's stored
/// coefficient `a0`..`a4` and noise terms are the fit's values, errors and resolved flags.
fn store_agrees(dir: &Path, manifest: &Path, fits: &[Value]) {
    let db = dir.join("store.sqlite");
    common::gyronoise()
        .env_remove("GYRONOISE_STORE")
        .args(["store", "--store"])
        .arg(&db)
        .arg("add")
        .arg(manifest)
        .args(["--gyro", "G1", "--date", "2026-12-01"])
        .assert()
        .success();
    let out = common::gyronoise()
        .env_remove("GYRONOISE_STORE")
        .args(["store", "--store"])
        .arg(&db)
        .args(["show", "c", "--json"])
        .assert()
        .success()
        .get_output()
        .stdout
        .clone();
    let shown: Value = serde_json::from_slice(&out).unwrap();
    let runs = shown["analyses"][0]["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 3, "{shown}");
    for (run, fit) in runs.iter().zip(fits) {
        let what = run["file"]["path"].to_string();
        let rows = run["terms"].as_array().unwrap();
        let row = |name: &str| {
            rows.iter()
                .find(|t| t["name"] == name)
                .unwrap_or_else(|| panic!("{what}: no stored {name} in {rows:?}"))
        };
        for a in 0..5 {
            let (r, c) = (row(&format!("a{a}")), &fit["coefficients"][format!("a{a}")]);
            close(&r["value"], &c["value"], &format!("{what} stored a{a}"));
            close(
                &r["stderr"],
                &c["stderr"],
                &format!("{what} stored a{a} stderr"),
            );
            assert_eq!(r["resolved"], c["resolved"], "{what}: stored a{a} resolved");
        }
        for (key, _) in TERMS {
            let t = &fit["terms"][key];
            if t["value"].is_null() {
                continue;
            }
            let r = row(key);
            close(&r["value"], &t["value"], &format!("{what} stored {key}"));
            close(
                &r["stderr"],
                &t["stderr"],
                &format!("{what} stored {key} stderr"),
            );
            assert_eq!(
                r["resolved"], t["resolved"],
                "{what}: stored {key} resolved"
            );
        }
    }
}
