//! Issue 25 ("beyond the peers"): `plan`, `davar`, `fit`'s stationarity verdict and the
//! cavity loss, against hand-computed values and simulations.

mod common;

use common::{bad, gyronoise, normals};
use serde_json::Value;
use std::path::{Path, PathBuf};

fn json_of(dir: &Path, args: &[&str]) -> Value {
    let out = gyronoise()
        .current_dir(dir)
        .args(args)
        .assert()
        .success()
        .get_output()
        .clone();
    serde_json::from_slice(&out.stdout).unwrap()
}

/// White rate noise of ARW `arw` deg/sqrt(h) at tau0 = 1 s (sigma = 60 N deg/h), plus
/// `drift(t)`, written one rate per line in deg/h.
fn rate_file(
    dir: &Path,
    name: &str,
    arw: f64,
    n: usize,
    seed: u64,
    drift: impl Fn(f64) -> f64,
) -> PathBuf {
    let mut s = String::with_capacity(n * 24);
    for (k, z) in normals(n, seed).into_iter().enumerate() {
        s.push_str(&format!("{}\n", 60.0 * arw * z + drift(k as f64)));
    }
    let p = dir.join(name);
    std::fs::write(&p, s).unwrap();
    p
}

/// White noise alone: var(a1) >= 2 a1^2 / N, so se(N)/N >= 1 / sqrt(2 N) and N to 10 %
/// at 95 % needs at least (1.96 / 0.1)^2 / 2 = 192.1 samples; the Allan points' GLS
/// reaches the bound within a factor 2.
#[test]
fn plan_from_datasheet_meets_the_white_noise_bound() {
    let dir = tempfile::tempdir().unwrap();
    for (rel, bound) in [(0.1, 192.08), (0.05, 768.3)] {
        let v = json_of(
            dir.path(),
            &[
                "plan",
                "--arw",
                "0.01",
                "--tau0",
                "1",
                "--rel-error",
                &rel.to_string(),
                "--json",
            ],
        );
        assert_eq!(v["schema_version"], 3);
        let t = &v["terms"]["arw_deg_per_sqrt_h"];
        let len = t["record_length_s"].as_f64().unwrap();
        assert!(
            len >= bound && len < 2.0 * bound,
            "rel {rel}: {len} s against {bound}"
        );
        let r = t["tau_range_s"].as_array().unwrap();
        assert_eq!(r[0].as_f64(), Some(1.0), "white noise dominates from tau0");
        assert_eq!(v["record_length_s"].as_f64(), Some(len));
    }
    // At tau0 = 0.01 s the same number of samples, a hundredth of the time.
    let v = json_of(
        dir.path(),
        &["plan", "--arw", "0.01", "--tau0", "0.01", "--json"],
    );
    let len = v["terms"]["arw_deg_per_sqrt_h"]["record_length_s"]
        .as_f64()
        .unwrap();
    assert!((1.92..3.84).contains(&len), "{len}");
}

/// With a bias instability, B needs a record many times longer than N; each term has
/// its key (the fit's names) and the table names both.
/// A datasheet plan: N 0.01 deg/sqrt(h), B 0.005 deg/h at tau0 1 s, to 20 %.
const DATASHEET_PLAN: [&str; 9] = [
    "plan",
    "--arw",
    "0.01",
    "--bias-instability",
    "0.005",
    "--tau0",
    "1",
    "--rel-error",
    "0.2",
];

#[test]
fn plan_with_bias_instability() {
    let dir = tempfile::tempdir().unwrap();
    let args = DATASHEET_PLAN;
    let mut j = args.to_vec();
    j.push("--json");
    let v = json_of(dir.path(), &j);
    let n = v["terms"]["arw_deg_per_sqrt_h"]["record_length_s"]
        .as_f64()
        .unwrap();
    let b = v["terms"]["bias_instability_deg_per_h"]["record_length_s"]
        .as_f64()
        .unwrap();
    assert!(b > 10.0 * n, "B {b} s, N {n} s");
    assert_eq!(v["record_length_s"].as_f64(), Some(b));
    let out = gyronoise()
        .args(args)
        .assert()
        .success()
        .get_output()
        .clone();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("bias instability") && text.contains("angle random walk"),
        "{text}"
    );
}

/// `plan --plot`: the figure of each term's relative error against the record length,
/// as SVG (its legend names the terms, their planned lengths and the request) and PNG;
/// the results are printed as without it; a bad figure path is refused before anything
/// is computed.
#[test]
fn plan_draws_its_figure() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let base = DATASHEET_PLAN;
    let plain = gyronoise()
        .args(base)
        .assert()
        .success()
        .get_output()
        .clone();
    let mut args = base.to_vec();
    args.extend(["--plot", "plan.svg", "--title", "datasheet"]);
    let out = gyronoise()
        .current_dir(d)
        .args(&args)
        .assert()
        .success()
        .get_output()
        .clone();
    assert_eq!(
        out.stdout, plain.stdout,
        "the results do not change with --plot"
    );
    let svg = std::fs::read_to_string(d.join("plan.svg")).unwrap();
    assert!(svg.starts_with("<svg"), "{}", &svg[..100]);
    for text in [
        "N (angle random walk)",
        "B (bias instability)",
        "requested: 20 % at 95 %",
        "planned: ",
        "record length (s)",
        "datasheet",
    ] {
        assert!(svg.contains(text), "no {text:?} in the figure");
    }
    let mut args = base.to_vec();
    args.extend(["--plot", "plan.png", "--size", "600x400"]);
    gyronoise().current_dir(d).args(&args).assert().success();
    let png = std::fs::read(d.join("plan.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    let mut args = base.to_vec();
    args.extend(["--plot", "plan.pdf"]);
    bad(&args, d, &["--plot", "plan.pdf"]);
}

/// `plan --fit` reads `fit --json`; `plan FILE` fits the record through the same
/// analysis and gives the same plan.
#[test]
fn plan_from_a_fit_and_from_the_record() {
    let dir = tempfile::tempdir().unwrap();
    rate_file(dir.path(), "run.txt", 0.01, 1 << 14, 3, |_| 0.0);
    let out = gyronoise()
        .current_dir(dir.path())
        .args([
            "fit",
            "run.txt",
            "--tau0",
            "1",
            "--uncertainty",
            "analytic",
            "--json",
        ])
        .assert()
        .success()
        .get_output()
        .clone();
    std::fs::write(dir.path().join("fit.json"), &out.stdout).unwrap();
    let from_fit = json_of(dir.path(), &["plan", "--fit", "fit.json", "--json"]);
    assert_eq!(from_fit["source"]["kind"], "fit_json");
    let len = from_fit["terms"]["arw_deg_per_sqrt_h"]["record_length_s"]
        .as_f64()
        .unwrap();
    assert!((192.0..2000.0).contains(&len), "{len}");
    let from_file = json_of(dir.path(), &["plan", "run.txt", "--tau0", "1", "--json"]);
    assert_eq!(from_file["terms"], from_fit["terms"]);
}

#[test]
fn plan_refuses_bad_input_with_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    bad(
        &["plan", "--arw", "0.01", "--tau0", "1", "--rel-error", "0"],
        d,
        &["--rel-error", "0"],
    );
    bad(
        &[
            "plan",
            "--arw",
            "0.01",
            "--tau0",
            "1",
            "--confidence",
            "1.5",
        ],
        d,
        &["--confidence", "1.5"],
    );
    bad(&["plan", "--arw", "-1", "--tau0", "1"], d, &["--arw", "-1"]);
    bad(
        &["plan", "--arw", "0.01", "--tau0", "0"],
        d,
        &["--tau0", "0"],
    );
    bad(&["plan", "--arw", "0.01"], d, &["--tau0"]);
    bad(&["plan"], d, &["--fit"]);
    std::fs::write(
        d.join("broken.json"),
        "{\n  \"coefficients\": {\n    \"a0\": ,\n",
    )
    .unwrap();
    bad(
        &["plan", "--fit", "broken.json"],
        d,
        &["broken.json", "line 3"],
    );
    std::fs::write(d.join("other.json"), "{\"gamma\": 1}").unwrap();
    bad(
        &["plan", "--fit", "other.json"],
        d,
        &["other.json", "coefficients"],
    );
    bad(&["plan", "--fit", "missing.json"], d, &["missing.json"]);
}

/// A stationary record: `davar` and `fit --json` say so, with no warm-up end.
#[test]
fn davar_on_a_stationary_record() {
    let dir = tempfile::tempdir().unwrap();
    rate_file(dir.path(), "flat.txt", 0.01, 1 << 15, 5, |_| 0.0);
    let v = json_of(dir.path(), &["davar", "flat.txt", "--tau0", "1", "--json"]);
    assert_eq!(v["stationary"], true, "{:?}", v["test"]);
    assert!(v["warmup_end_s"].is_null());
    let taus = v["tau_s"].as_array().unwrap().len();
    let w = v["windows"].as_array().unwrap();
    assert!(w.len() >= 4 && w[0]["adev"].as_array().unwrap().len() == taus);
    let f = json_of(
        dir.path(),
        &[
            "fit",
            "flat.txt",
            "--tau0",
            "1",
            "--uncertainty",
            "analytic",
            "--json",
        ],
    );
    assert_eq!(f["stationarity"]["stationary"], true);
    assert!(f["stationarity"]["warmup_end_s"].is_null());
    bad(
        &["davar", "flat.txt", "--tau0", "1", "--segments", "1"],
        dir.path(),
        &["--segments", "1"],
    );
    bad(
        &["davar", "flat.txt", "--tau0", "1", "--level", "2"],
        dir.path(),
        &["--level", "2"],
    );
    bad(
        &["davar", "flat.txt", "--tau0", "1", "--window", "-5"],
        dir.path(),
        &["--window", "-5"],
    );
}

/// A warm-up `A exp(-t/T)`: its end is found within 20 % of the transient's length
/// `T ln(A / sigma0)` (the drift down to the rate's sample noise sigma0 = 60 N), and
/// `fit` warns.
#[test]
fn davar_finds_a_warmup() {
    let dir = tempfile::tempdir().unwrap();
    let (arw, t_c, a) = (0.01, 600.0, 50.0);
    rate_file(dir.path(), "warm.txt", arw, 1 << 15, 9, |t| {
        a * (-t / t_c).exp()
    });
    let len = t_c * (a / (60.0 * arw)).ln();
    let v = json_of(dir.path(), &["davar", "warm.txt", "--tau0", "1", "--json"]);
    assert_eq!(v["stationary"], false);
    let end = v["warmup_end_s"].as_f64().expect("a warm-up end");
    assert!(
        (end - len).abs() <= 0.2 * len,
        "end {end} s, length {len} s"
    );
    let f = json_of(
        dir.path(),
        &[
            "fit",
            "warm.txt",
            "--tau0",
            "1",
            "--uncertainty",
            "analytic",
            "--json",
        ],
    );
    assert_eq!(f["stationarity"]["stationary"], false);
    assert_eq!(f["stationarity"]["warmup_end_s"].as_f64(), Some(end));
    let out = gyronoise()
        .current_dir(dir.path())
        .args([
            "fit",
            "warm.txt",
            "--tau0",
            "1",
            "--uncertainty",
            "analytic",
        ])
        .assert()
        .success()
        .get_output()
        .clone();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("not stationary") && text.contains("warm-up"),
        "{text}"
    );
    // The heat map marks the warm-up's end (the JSON's, to three digits).
    let out = gyronoise()
        .current_dir(dir.path())
        .args(["davar", "warm.txt", "--tau0", "1", "--plot", "d.svg"])
        .assert()
        .success()
        .get_output()
        .clone();
    assert!(String::from_utf8_lossy(&out.stdout).contains("warm-up"));
    let svg = std::fs::read_to_string(dir.path().join("d.svg")).unwrap();
    assert!(svg.starts_with("<svg"));
    assert!(svg.contains("warm-up ends at"), "no warm-up line");
    assert!(svg.contains("Allan deviation (1)") || svg.contains("Allan deviation ("));
}

/// `davar --plot`: the heat map of a white record has its colour bar, and a warm-up line
/// only when the detector found one, as SVG and PNG; a bad figure path is refused before the record is read.
#[test]
fn davar_draws_its_heat_map() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    rate_file(d, "flat.txt", 0.01, 1 << 14, 4, |_| 0.0);
    let base = ["davar", "flat.txt", "--tau0", "1", "--unit", "deg/h"];
    let mut args = base.to_vec();
    args.extend(["--plot", "flat.svg", "--title", "flat record"]);
    gyronoise().current_dir(d).args(&args).assert().success();
    let svg = std::fs::read_to_string(d.join("flat.svg")).unwrap();
    for text in [
        "Allan deviation (deg/h)",
        "flat record",
        "time along the record",
    ] {
        assert!(svg.contains(text), "no {text:?}");
    }
    // The line is there exactly when the detector found a warm-up (this white record
    // may be a false alarm of the test's 5 % level: the figure says what the JSON says).
    let v = json_of(d, &["davar", "flat.txt", "--tau0", "1", "--json"]);
    let warm = v["stationary"] == false && v["warmup_end_s"].is_number();
    assert_eq!(svg.contains("warm-up ends at"), warm, "{}", v["stationary"]);
    let mut args = base.to_vec();
    args.extend(["--plot", "flat.png", "--size", "800x500"]);
    gyronoise().current_dir(d).args(&args).assert().success();
    let png = std::fs::read(d.join("flat.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    let mut args = base.to_vec();
    args.extend(["--plot", "flat.gif"]);
    bad(&args, d, &["--plot", "flat.gif"]);
}

/// The paper's gyro 1 both ways: Gamma = 0.001, P0 = 0.2 W, K4 = 1.38e5, L = 0.26 m,
/// 632.5 nm give sqrt(a1q) = 2.56e-4 deg/sqrt(h); b1 = a1q P0 = 1.313e-8 deg^2/h W gives
/// Gamma = 0.001 back, and its interval is b1's mapped linearly (Gamma is linear in b1).
#[test]
fn loss_of_gyro_1_both_ways() {
    let dir = tempfile::tempdir().unwrap();
    let q = json_of(
        dir.path(),
        &[
            "theory",
            "quantum",
            "--modes",
            "4",
            "--scale-factor",
            "1.38e5",
            "--path-length",
            "0.26",
            "--loss",
            "0.001",
            "--power",
            "0.2",
            "--wavelength",
            "632.5",
            "--json",
        ],
    );
    let n = q["arw_deg_per_sqrt_h"].as_f64().unwrap();
    assert!((n / 2.56e-4 - 1.0).abs() < 0.005, "{n}");
    let b1 = q["a1_1e8_deg2_per_h"].as_f64().unwrap() * 0.2;
    assert!((b1 / 1.313 - 1.0).abs() < 0.001, "{b1}");
    let cavity = [
        "--k4",
        "1.38e5",
        "--length-m",
        "0.26",
        "--wavelength-nm",
        "632.5",
        "--json",
    ];
    let mut args = vec!["theory", "loss", "--b1", "1.313", "--b1-stderr", "0.1"];
    args.extend(cavity);
    let l = json_of(dir.path(), &args);
    let g = l["gamma"]["value"].as_f64().unwrap();
    assert!((g / 0.001 - 1.0).abs() < 0.001, "{g}");
    // Hand-computed: z = 1.95996, Gamma (1.313 -+ 0.196) / 1.313 x 1e-3.
    let lo = l["gamma"]["low"].as_f64().unwrap();
    let hi = l["gamma"]["high"].as_f64().unwrap();
    let half = 1.959964 * 0.1 / 1.313 * g;
    assert!(
        (g - lo - half).abs() < 1e-3 * half && (hi - g - half).abs() < 1e-3 * half,
        "{lo} {hi}"
    );
    let mut args = vec![
        "theory",
        "loss",
        "--target-arw",
        "2.562e-4",
        "--power-w",
        "0.2",
    ];
    args.extend(cavity);
    let t = json_of(dir.path(), &args);
    let g = t["target"]["loss_for_target"].as_f64().unwrap();
    assert!((g / 0.001 - 1.0).abs() < 0.002, "{g}");
}
