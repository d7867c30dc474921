//! End-to-end tests of the `gyronoise` command.

use assert_cmd::Command;
use predicates::prelude::*;
use serde_json::Value;
use std::path::{Path, PathBuf};

mod common;
use common::{bad, counts_file, gyronoise};

fn examples() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples")
}

fn json_of(cmd: &mut Command) -> Value {
    let out = cmd
        .arg("--json")
        .assert()
        .success()
        .get_output()
        .stdout
        .clone();
    serde_json::from_slice(&out).unwrap()
}

#[test]
fn sweep_table_reproduces_published_b0() {
    let v = json_of(
        gyronoise()
            .arg("sweep")
            .arg(examples().join("gyro1-table1.csv")),
    );
    let c = &v["campaigns"];
    assert_eq!(c.as_array().unwrap().len(), 3);
    for (i, b0) in [14.1329, 13.0650, 14.1519].iter().enumerate() {
        assert!((c[i]["b0"].as_f64().unwrap() - b0).abs() < 1.5e-4);
    }
    assert!((c[0]["runs"][0]["b1_over_p"].as_f64().unwrap() - 17.2744).abs() < 1.5e-4);
    assert!((c[0]["error"].as_f64().unwrap() - 0.17398).abs() < 1.5e-5);
    for key in ["b0_stderr", "b1", "b1_stderr", "r_squared"] {
        assert!(c[0][key].is_number(), "{key}");
    }
    for key in [
        "current_ma",
        "intensity",
        "a1",
        "a1_fit",
        "b1_over_p",
        "quantum_share",
    ] {
        assert!(c[0]["runs"][0][key].is_number(), "{key}");
    }
    assert_eq!(v["units"]["a1"], "1e-8 deg^2/h");
}

#[test]
fn allan_json_and_csv() {
    let d = tempfile::tempdir().unwrap();
    let f = counts_file(d.path(), "r.txt", 20e-8, 4096, 1);
    let v = json_of(
        gyronoise()
            .args(["allan", "--input", "counts", "--scale-factor", "2208000"])
            .arg(&f),
    );
    assert_eq!(v["estimator"], "oavar");
    assert_eq!(v["n_samples"], 4096);
    let pts = v["points"].as_array().unwrap();
    assert_eq!(pts.len(), 12); // m = 1 .. 2048
    assert_eq!(pts[0]["n_terms"], 4095);
    for key in ["m", "tau_s", "variance", "deviation", "n_terms"] {
        assert!(pts[3][key].is_number(), "{key}");
    }
    gyronoise()
        .args([
            "allan",
            "--input",
            "counts",
            "--scale-factor",
            "2208000",
            "--csv",
        ])
        .args(["--estimator", "classical", "--taus", "1,2,10"])
        .arg(&f)
        .assert()
        .success()
        .stdout(predicate::str::starts_with(
            "m,tau_s,variance,deviation,n_terms\n1,1,",
        ))
        .stdout(predicate::str::contains("\n10,10,"));
}

#[test]
fn fit_recovers_a1_with_uncertainty() {
    let d = tempfile::tempdir().unwrap();
    let f = counts_file(d.path(), "r.txt", 20e-8, 65536, 2);
    let v = json_of(
        gyronoise()
            .args(["fit", "--input", "counts", "--scale-factor", "2208000"])
            .args(["--terms", "a0,a1,a2"])
            .arg(&f),
    );
    let a1 = &v["coefficients"]["a1"];
    let (val, se) = (
        a1["value"].as_f64().unwrap(),
        a1["stderr"].as_f64().unwrap(),
    );
    assert!(
        a1["resolved"].as_bool().unwrap(),
        "a1 not resolved: {}",
        serde_json::to_string_pretty(&v).unwrap()
    );
    assert!((val - 20e-8).abs() < 4.0 * se, "a1 = {val} ± {se}");
    assert!(se < 0.1 * val);
    let arw = v["terms"]["arw_deg_per_sqrt_h"]["value"].as_f64().unwrap();
    assert!((arw - 20e-8f64.sqrt()).abs() < 0.05 * arw);
    assert!(v["terms"]["quantization_deg"].is_object());
    assert!(v["tau_range_s"].as_array().unwrap().len() == 2);
    // a0 is zero in truth: it must not be claimed as resolved.
    assert!(!v["coefficients"]["a0"]["resolved"].as_bool().unwrap());
    // One verdict per physical term; an unresolved term carries its 95 % upper bound,
    // value + 1.96 se in its IEEE unit; a resolved one none.
    let b = &v["terms"]["bias_instability_deg_per_h"];
    assert_eq!(b["resolved"], false);
    assert_eq!(b["verdict"], v["coefficients"]["a0"]["verdict"]);
    assert!(
        ["zero", "bound"].contains(&b["verdict"].as_str().unwrap()),
        "{b}"
    );
    let want = b["value"].as_f64().unwrap() + 1.959964 * b["stderr"].as_f64().unwrap();
    assert!(
        (b["upper_95"].as_f64().unwrap() / want - 1.0).abs() < 1e-5,
        "{b}"
    );
    let n = &v["terms"]["arw_deg_per_sqrt_h"];
    assert_eq!(
        (n["resolved"].as_bool(), n["verdict"].as_str()),
        (Some(true), Some("resolved"))
    );
    assert!(n.get("upper_95").is_none(), "{n}");
    // Counts input: GLS, and a2 held at the counting value of one count.
    assert_eq!(v["weighting"], "gls");
    assert!(v["coefficients"]["a2"]["fixed"].as_bool().unwrap());
    let q = 180.0 / std::f64::consts::PI / 2208000.0;
    let a2 = v["coefficients"]["a2"]["value"].as_f64().unwrap();
    assert!((a2 / (q * q / 4.0) - 1.0).abs() < 1e-9, "a2 = {a2}");
    assert!(v["counting_model"]["a2_fixed"].as_bool().unwrap());
    // The readable table marks both.
    gyronoise()
        .args(["fit", "--input", "counts", "--scale-factor", "2208000"])
        .args(["--terms", "a0,a1,a2"])
        .arg(&f)
        .assert()
        .success()
        .stdout(predicate::str::contains(
            "warning: a0 (bias instability B) is not resolved",
        ))
        .stdout(predicate::str::contains("fixed (counting)"))
        .stdout(predicate::str::is_match(r"B < [0-9.e-]+ deg/h \(95 %\)").unwrap());
    // --quantization fit fits it; --weighting uncertainty is the independent-point fit.
    let v = json_of(
        gyronoise()
            .args(["fit", "--input", "counts", "--scale-factor", "2208000"])
            .args(["--terms", "a0,a1,a2", "--quantization", "fit"])
            .args(["--weighting", "uncertainty", "--uncertainty", "independent"])
            .arg(&f),
    );
    assert!(!v["coefficients"]["a2"]["fixed"].as_bool().unwrap());
    assert_eq!(v["weighting"], "uncertainty");
    assert!(v["counting_model"].is_null());
}

#[test]
fn manifest_sweep_runs_the_whole_chain() {
    let d = tempfile::tempdir().unwrap();
    let (b0, b1) = (14e-8, 3.8e-8);
    let ps = [0.22, 0.36, 0.44, 0.57];
    let mut m = String::from(
        "[defaults]\ninput = \"counts\"\nscale_factor = 2208000\ntau0_s = 1.0\nformat = \"text\"\ncolumn = 1\n",
    );
    for (i, p) in ps.iter().enumerate() {
        let name = format!("run{i}.txt");
        counts_file(d.path(), &name, b0 + b1 / p, 32768, 10 + i as u64);
        m.push_str(&format!(
            "[[run]]\ncampaign = \"exp1\"\ncurrent_ma = {}\nintensity = {p}\nfile = \"{name}\"\n",
            0.3 + 0.1 * i as f64
        ));
    }
    std::fs::write(d.path().join("manifest.toml"), m).unwrap();
    let v = json_of(
        gyronoise()
            .args(["sweep", "--terms", "a1,a2"])
            .arg(d.path().join("manifest.toml")),
    );
    let c = &v["campaigns"][0];
    assert_eq!(c["runs"].as_array().unwrap().len(), 4);
    let b0_fit = c["b0"].as_f64().unwrap();
    let b0_se = c["b0_stderr"].as_f64().unwrap();
    assert!(
        (b0_fit - 14.0).abs() < 5.0 * b0_se + 1.0,
        "b0 {b0_fit} ± {b0_se}"
    );
    assert!(c["runs"][0]["a1_stderr"].is_number());
    assert!(c["runs"][0]["file"].is_string());
}

#[test]
fn theory_quantum_worked_example() {
    let v = json_of(gyronoise().args([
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
        "--frequency",
        "4.74e14",
    ]));
    let arw = v["arw_deg_per_sqrt_h"].as_f64().unwrap();
    assert_eq!(format!("{arw:.2e}"), "2.56e-4");
    assert_eq!(
        format!("{:.2}", v["a1_1e8_deg2_per_h"].as_f64().unwrap()),
        "6.56"
    );
    let v = json_of(gyronoise().args([
        "theory",
        "lock-in",
        "--lock-in-threshold",
        "0.1",
        "--scale-factor",
        "1.38e5",
        "--dither-frequency",
        "400",
        "--crossing-acceleration",
        "251327.41",
    ]));
    assert!(v["arw_deg_per_sqrt_h"].as_f64().unwrap() > 0.0);
    assert!(v["a1_1e8_deg2_per_h"].is_number());
}

#[test]
fn output_file_is_written_atomically() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("sweep.json");
    std::fs::write(&out, "old").unwrap();
    gyronoise()
        .arg("sweep")
        .arg(examples().join("gyro1-table1.csv"))
        .arg("--json")
        .arg("-o")
        .arg(&out)
        .assert()
        .success()
        .stdout("");
    let v: Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert!(v["campaigns"].is_array());
    // A failing run leaves the old file in place.
    std::fs::write(&out, "old").unwrap();
    gyronoise()
        .arg("sweep")
        .arg(d.path().join("missing.csv"))
        .arg("-o")
        .arg(&out)
        .assert()
        .code(2);
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "old");
    assert_eq!(std::fs::read_dir(d.path()).unwrap().count(), 1);
}

// ---- Bad input: exit code 2 and a message naming file/line/column or flag/value. ----

fn file(dir: &Path, name: &str, text: &str) {
    std::fs::write(dir.join(name), text).unwrap();
}

#[test]
fn bad_non_numeric_cell() {
    let d = tempfile::tempdir().unwrap();
    file(d.path(), "a.csv", "t,rate\n0,1\n1,abc\n2,3\n");
    bad(
        &["allan", "a.csv", "--column", "rate"],
        d.path(),
        &["a.csv:3: column 2", "\"abc\""],
    );
}

#[test]
fn bad_missing_column() {
    let d = tempfile::tempdir().unwrap();
    file(d.path(), "a.txt", "1\n3\n5\n");
    bad(
        &["allan", "a.txt", "--column", "2"],
        d.path(),
        &["a.txt:1", "no column 2"],
    );
    file(d.path(), "h.csv", "x,y\n1,2\n");
    bad(
        &["allan", "h.csv", "--column", "z"],
        d.path(),
        &["h.csv", "\"z\"", "x, y"],
    );
}

#[test]
fn bad_empty_file() {
    let d = tempfile::tempdir().unwrap();
    file(d.path(), "e.txt", "# only a comment\n\n");
    bad(&["allan", "e.txt"], d.path(), &["e.txt", "no data"]);
}

#[test]
fn bad_nan_and_inf() {
    let d = tempfile::tempdir().unwrap();
    file(d.path(), "n.txt", "1\n2\nNaN\n4\n");
    // NaN is a gap only for the gap-tolerant OAVAR (issue 3); elsewhere it is refused.
    bad(
        &["allan", "n.txt", "--estimator", "avar"],
        d.path(),
        &["n.txt:3: column 1", "NaN"],
    );
    bad(&["fit", "n.txt"], d.path(), &["n.txt:3: column 1", "NaN"]);
    file(d.path(), "i.txt", "1\n-inf\n");
    bad(&["fit", "i.txt"], d.path(), &["i.txt:2: column 1", "-inf"]);
    let mut b = Vec::new();
    for v in [1.0f64, f64::INFINITY] {
        b.extend(v.to_le_bytes());
    }
    std::fs::write(d.path().join("b.f64"), b).unwrap();
    bad(
        &["allan", "b.f64", "--format", "f64"],
        d.path(),
        &["b.f64", "sample 2", "byte offset 8"],
    );
}

#[test]
fn bad_tau0() {
    let d = tempfile::tempdir().unwrap();
    file(d.path(), "a.txt", "1\n2\n3\n");
    bad(
        &["allan", "a.txt", "--tau0", "0"],
        d.path(),
        &["--tau0", "0"],
    );
    bad(
        &["allan", "a.txt", "--tau0", "-1"],
        d.path(),
        &["--tau0", "-1"],
    );
}

#[test]
fn bad_scale_factor() {
    let d = tempfile::tempdir().unwrap();
    file(d.path(), "a.txt", "1\n2\n3\n");
    bad(
        &["allan", "a.txt", "--input", "counts", "--scale-factor", "0"],
        d.path(),
        &["--scale-factor", "0"],
    );
    bad(
        &["allan", "a.txt", "--input", "counts"],
        d.path(),
        &["--scale-factor", "missing"],
    );
}

#[test]
fn bad_too_few_samples_for_tau() {
    let d = tempfile::tempdir().unwrap();
    file(d.path(), "a.txt", "1\n2\n3\n4\n5\n6\n");
    bad(
        &["allan", "a.txt", "--taus", "1,4"],
        d.path(),
        &["too few samples", "tau = 4"],
    );
    file(d.path(), "one.txt", "1\n");
    bad(&["allan", "one.txt"], d.path(), &["too few samples"]);
    bad(&["fit", "a.txt"], d.path(), &["too few samples"]);
}

#[test]
fn bad_manifest_missing_file() {
    let d = tempfile::tempdir().unwrap();
    file(
        d.path(),
        "m.toml",
        "[defaults]\ninput = \"rate\"\ntau0_s = 1.0\n[[run]]\ncampaign = \"a\"\ncurrent_ma = 0.5\nintensity = 0.3\nfile = \"runs/nope.txt\"\n",
    );
    bad(
        &["sweep", "m.toml"],
        d.path(),
        &["m.toml", "run 1", "runs/nope.txt", "not found"],
    );
}

#[test]
fn bad_sweep_too_few_runs() {
    let d = tempfile::tempdir().unwrap();
    file(
        d.path(),
        "s.csv",
        "campaign,current_ma,intensity,a1\nx,0.4,0.3,25\nx,0.6,0.5,21\n",
    );
    bad(
        &["sweep", "s.csv"],
        d.path(),
        &["\"x\"", "2 run(s)", "at least 3"],
    );
}

/// `sweep --csv` writes a table that the sweep reader takes back: a campaign with a comma,
/// a quote and a `#` is quoted (a `#` cell too, since the reader skips `#` lines).
#[test]
fn sweep_csv_output_reads_back_as_a_sweep_table() {
    let d = tempfile::tempdir().unwrap();
    file(
        d.path(),
        "s.csv",
        "campaign,current_ma,intensity,a1\n\"#1, \"\"a\"\"\",0.4,0.3,25\n\"#1, \"\"a\"\"\",0.6,0.5,21\n\"#1, \"\"a\"\"\",0.8,0.7,20\n",
    );
    let out = gyronoise()
        .current_dir(d.path())
        .args(["sweep", "s.csv", "--csv"])
        .assert()
        .success()
        .get_output()
        .stdout
        .clone();
    let text = String::from_utf8(out).unwrap();
    assert!(text.contains("\n\"#1, \"\"a\"\"\",0.400000,"), "{text}");
    std::fs::write(d.path().join("back.csv"), &text).unwrap();
    let runs = gyronoise::sweep::read_sweep_csv(&d.path().join("back.csv")).unwrap();
    assert_eq!(runs.len(), 3);
    assert!(runs.iter().all(|r| r.campaign == "#1, \"a\""));
    let a1: Vec<f64> = runs.iter().map(|r| r.a1).collect();
    assert_eq!(a1, [25.0, 21.0, 20.0]);
}

#[test]
fn bad_sweep_intensity() {
    let d = tempfile::tempdir().unwrap();
    file(
        d.path(),
        "s.csv",
        "campaign,current_ma,intensity,a1\nx,0.4,0.3,25\nx,0.6,-0.5,21\nx,0.8,0.7,20\n",
    );
    bad(
        &["sweep", "s.csv"],
        d.path(),
        &["s.csv:3: column 3", "intensity", "positive"],
    );
}

#[test]
fn bad_flag_values() {
    let d = tempfile::tempdir().unwrap();
    file(d.path(), "a.txt", "1\n2\n3\n");
    bad(
        &["allan", "a.txt", "--taus", "weekly"],
        d.path(),
        &["--taus", "weekly"],
    );
    bad(
        &["allan", "a.txt", "--estimator", "foo"],
        d.path(),
        &["--estimator", "foo"],
    );
    bad(
        &["allan", "a.txt", "--unit", "furlong"],
        d.path(),
        &["--unit", "furlong"],
    );
    bad(
        &["fit", "a.txt", "--nonneg", "maybe"],
        d.path(),
        &["--nonneg", "maybe"],
    );
    bad(
        &["fit", "a.txt", "--terms", "a9"],
        d.path(),
        &["--terms", "a9"],
    );
    bad(
        &["fit", "a.txt", "--quantization", "guess"],
        d.path(),
        &["--quantization", "guess"],
    );
    bad(
        &["fit", "a.txt", "--weighting", "heavy"],
        d.path(),
        &["--weighting", "heavy"],
    );
    bad(&["allan", "nofile.txt"], d.path(), &["nofile.txt"]);
}

#[test]
fn shipped_example_sweep_is_what_the_simulator_makes() {
    // The command of examples/sweep/REGENERATE.sh, into a fresh folder.
    let d = tempfile::tempdir().unwrap();
    gyronoise()
        .args(["simulate", "sweep", "--out"])
        .arg(d.path())
        .args(["--campaign", "exp1", "--b0", "14.0", "--b1", "3.8"])
        .args(["--intensities", "0.2189,0.3601,0.4426,0.5717,0.6808"])
        .args([
            "--currents",
            "0.35,0.5,0.6,0.8,1.0",
            "--samples",
            "65536",
            "--tau0",
            "1",
        ])
        .args([
            "--scale-factor",
            "1.38e5",
            "--resolution",
            "256",
            "--bias",
            "10",
        ])
        .args(["--bias-instability", "0.0005", "--seed", "11"])
        .assert()
        .success();
    let script = std::fs::read_to_string(examples().join("sweep/REGENERATE.sh")).unwrap();
    assert!(script.contains("--seed 11") && script.contains("--samples 65536"));
    for name in [
        "exp1_0p35.txt",
        "exp1_0p5.txt",
        "exp1_0p6.txt",
        "exp1_0p8.txt",
        "exp1_1p0.txt",
    ] {
        let shipped = std::fs::read(examples().join("sweep").join(name)).unwrap();
        let made = std::fs::read(d.path().join(name)).unwrap();
        assert!(
            shipped == made,
            "{name} differs from the simulator's output"
        );
    }
    // And the README's first command runs on it.
    let v = json_of(
        gyronoise()
            .arg("sweep")
            .arg(examples().join("sweep/manifest.toml")),
    );
    let b0 = v["campaigns"][0]["b0"].as_f64().unwrap();
    let (lo, hi) = (
        v["campaigns"][0]["b0_ci95"][0].as_f64().unwrap(),
        v["campaigns"][0]["b0_ci95"][1].as_f64().unwrap(),
    );
    assert!(
        lo < 14.0 && 14.0 < hi,
        "true b0 = 14 outside {lo} .. {hi} (b0 = {b0})"
    );
}

#[test]
fn simulate_run_reads_back() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("r.i32");
    gyronoise()
        .args(["simulate", "run", "--out"])
        .arg(&out)
        .args(["--arw", "0.0045", "--samples", "20000", "--tau0", "0.01"])
        .args([
            "--scale-factor",
            "1.38e5",
            "--resolution",
            "16",
            "--bias",
            "10",
            "--seed",
            "3",
        ])
        .args(["--format", "i32"])
        .assert()
        .success();
    assert_eq!(std::fs::metadata(&out).unwrap().len(), 80_000);
    let v = json_of(
        gyronoise()
            .args([
                "fit", "--format", "i32", "--input", "counts", "--tau0", "0.01",
            ])
            .args(["--scale-factor", "2208000", "--terms", "a1,a2"])
            .arg(&out),
    );
    let arw = v["terms"]["arw_deg_per_sqrt_h"]["value"].as_f64().unwrap();
    assert!((arw / 0.0045 - 1.0).abs() < 0.1, "ARW {arw}");
    bad(
        &["simulate", "run", "--out", "x", "--arw", "-1"],
        d.path(),
        &["--arw", "-1"],
    );
    bad(
        &["simulate", "run", "--out", "x", "--tau0", "0"],
        d.path(),
        &["--tau0"],
    );
}

#[test]
fn simulate_run_sensor_stages() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("mems.txt");
    let args = [
        "--arw",
        "0.3",
        "--tau0",
        "0.01",
        "--samples",
        "20000",
        "--bandwidth",
        "25",
        "--decimation",
        "4",
        "--lsb",
        "15",
        "--markov",
        "100:2",
        "--sine",
        "20:0.5:30",
        "--sine",
        "5:3",
        "--spikes",
        "1800:1e-3",
        "--output",
        "ideal-rate",
    ];
    let run = |p: &Path| {
        gyronoise()
            .args(["simulate", "run", "--out"])
            .arg(p)
            .args(args)
            .assert()
            .success();
        std::fs::read_to_string(p).unwrap()
    };
    let text = run(&out);
    let again = run(&d.path().join("again.txt"));
    assert_eq!(text, again, "same seed, same output");
    let v: Vec<f64> = text.lines().map(|l| l.parse().unwrap()).collect();
    assert_eq!(v.len(), 20000);
    // On the LSB grid except the spikes (1800 = 120 LSB, so all of them).
    assert!(v
        .iter()
        .all(|x| ((x / 15.0).round() * 15.0 - x).abs() < 1e-9));
    for (flag, value) in [
        ("--markov", "1"),
        ("--markov", "1:-2"),
        ("--sine", "1:x"),
        ("--bandwidth", "0"),
        ("--lsb", "-1"),
        ("--decimation", "0"),
        ("--moving-average", "0"),
        ("--spikes", "10:2"),
    ] {
        bad(
            &["simulate", "run", "--out", "x", "--arw", "1", flag, value],
            d.path(),
            &[flag, value],
        );
    }
}

fn refdata(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../gyronoise/tests/data")
        .join(p)
}

#[test]
fn stability_family_matches_stable32_from_the_cli() {
    // PHASE.DAT (phase, tau0 = 1) in the unitless mode against Stable32's octave tables.
    let phase = refdata("phasedat/PHASE.DAT");
    for (est, m, dev) in [
        ("oadev", 4, 1.4479e-01),
        ("mdev", 1, 2.922319e-01),
        ("hdev", 1, 2.943883e-01),
    ] {
        let v = json_of(
            gyronoise()
                .args([
                    "allan",
                    "--input",
                    "angle",
                    "--unit",
                    "none",
                    "--estimator",
                    est,
                ])
                .arg(&phase),
        );
        let p = v["points"]
            .as_array()
            .unwrap()
            .iter()
            .find(|p| p["m"] == m)
            .unwrap()
            .clone();
        let got = p["deviation"].as_f64().unwrap();
        assert!(
            (got / dev - 1.0).abs() < 2e-4,
            "{est} m={m}: {got} vs {dev}"
        );
        assert!(p["edf"].is_number() && p["alpha"].is_number(), "{est}");
        assert!(p["ci_low"].as_f64().unwrap() < got && got < p["ci_high"].as_f64().unwrap());
        assert_eq!(v["units"]["deviation"], "1");
    }
    let v = json_of(
        gyronoise()
            .args([
                "allan",
                "--input",
                "angle",
                "--unit",
                "none",
                "--estimator",
                "tdev",
            ])
            .arg(&phase),
    );
    assert_eq!(v["units"]["deviation"], "s");
    // Theo1: m is the averaging factor, tau is 0.75 m tau0.
    let v = json_of(
        gyronoise()
            .args([
                "allan",
                "--input",
                "angle",
                "--unit",
                "none",
                "--estimator",
                "theo1",
            ])
            .arg(&phase),
    );
    let p = &v["points"][0];
    assert_eq!(p["m"], 2);
    assert_eq!(p["tau_s"], 1.5);
    bad(
        &["allan", "x", "--estimator", "oadev", "--bias-correction"],
        Path::new("."),
        &["--bias-correction", "oavar"],
    );
}

#[test]
fn gaps_are_skipped_by_oavar_and_refused_elsewhere() {
    let gap = refdata("gradev/y_gap.dat");
    let out = gyronoise()
        .args(["allan", "--input", "angle", "--unit", "none", "--json"])
        .arg(&gap)
        .assert()
        .success()
        .get_output()
        .clone();
    assert!(String::from_utf8_lossy(&out.stderr).contains("missing sample(s) skipped"));
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(v["points"][0]["n_terms"].as_u64().unwrap() < 998);
    let d = tempfile::tempdir().unwrap();
    bad(
        &[
            "allan",
            gap.to_str().unwrap(),
            "--input",
            "angle",
            "--unit",
            "none",
            "--estimator",
            "mdev",
        ],
        d.path(),
        &["NaN"],
    );
}

#[test]
fn outliers_are_flagged_removed_or_kept() {
    let d = tempfile::tempdir().unwrap();
    let make = |name: &str, spikes: Option<&str>| {
        let p = d.path().join(name);
        let mut c = gyronoise();
        c.args(["simulate", "run", "--out"]).arg(&p).args([
            "--arw",
            "0.3",
            "--tau0",
            "0.01",
            "--samples",
            "40000",
            "--bandwidth",
            "25",
            "--decimation",
            "4",
            "--lsb",
            "12",
            "--output",
            "ideal-rate",
            "--seed",
            "4",
        ]);
        if let Some(s) = spikes {
            c.args(["--spikes", s]);
        }
        c.assert().success();
        p
    };
    let spiky = make("spiky.txt", Some("1800:1e-3"));
    let clean = make("clean.txt", None);
    let read = ["--input", "rate", "--unit", "deg/h", "--tau0", "0.01"];
    let fit = |p: &Path, extra: &[&str]| {
        json_of(
            gyronoise()
                .arg("fit")
                .arg(p)
                .args(read)
                .args(["--uncertainty", "independent"])
                .args(extra),
        )
    };
    // N as reported (the record is filtered: a Markov nuisance may carry part of the
    // white level, and N is the total).
    let resolved = |v: &Value| {
        v["terms"]["arw_deg_per_sqrt_h"]["resolved"]
            .as_bool()
            .unwrap()
    };
    let c = fit(&clean, &[]);
    assert!(c.get("outliers").is_none());
    assert!(resolved(&c));
    let f = fit(&spiky, &[]);
    let o = &f["outliers"];
    assert_eq!(o["policy"], "flag");
    let n = o["outliers"].as_array().unwrap().len();
    assert!(n >= 3, "{o}");
    assert!(o["outliers"][0]["index"].as_u64().is_some());
    assert!(o["outliers"][0]["time_s"].as_f64().is_some());
    // Judged by their effect: the spikes raise the white level by about 10 % (below),
    // far beyond N's error, so N (and a1, its one verdict) is withheld with verdict
    // `outliers`, its shift given beside it.
    let n_term = &f["terms"]["arw_deg_per_sqrt_h"];
    assert!(!resolved(&f));
    assert_eq!(n_term["verdict"], "outliers", "{n_term}");
    assert_eq!(f["coefficients"]["a1"]["resolved"], false);
    assert_eq!(f["coefficients"]["a1"]["verdict"], "outliers");
    assert!(n_term["upper_95"].as_f64().is_some(), "{n_term}");
    let e = &n_term["outlier_effect"];
    assert_eq!(e["moved"], true, "{e}");
    assert!(
        e["shift"].as_f64().unwrap().abs() > e["tolerance"].as_f64().unwrap(),
        "{e}"
    );
    // No term is resolved that the outliers moved.
    for (k, t) in f["terms"].as_object().unwrap() {
        if t["outlier_effect"]["moved"] == true {
            assert_eq!(t["resolved"], false, "{k}");
        }
    }
    // The library's warning names the setting neutrally; the CLI says it as the flags.
    let warnings = f["warnings"].to_string();
    assert!(
        warnings.contains("judged by their effect")
            && warnings.contains("--outliers remove fits the record without them")
            && warnings.contains("--outliers keep as it is")
            && !warnings.contains('`'),
        "{warnings}"
    );
    let r = fit(&spiky, &["--outliers", "remove"]);
    assert_eq!(r["outliers"]["policy"], "remove");
    assert!(resolved(&r));
    // The cleaned record's white level is the clean one's, within a few percent.
    let a1 = |v: &Value| {
        v["terms"]["arw_deg_per_sqrt_h"]["value"]
            .as_f64()
            .unwrap()
            .powi(2)
    };
    assert!(
        (a1(&r) / a1(&c) - 1.0).abs() < 0.05,
        "{} {}",
        a1(&r),
        a1(&c)
    );
    let k = fit(&spiky, &["--outliers", "keep"]);
    // keep does not screen at all (outliers::screen): no outlier report.
    assert!(k.get("outliers").is_none(), "{}", k["outliers"]);
    // Spikes of size s with probability p per sample add white rate noise of level
    // p s^2 tau0 (deg^2/h) to a1: 1e-3 x 1800^2 x 0.01 s = 9.0e-3.
    let added = 1e-3 * 1800f64.powi(2) * 0.01 / 3600.0;
    let raised = a1(&k) - a1(&c);
    assert!(
        raised > 0.5 * added && raised < 1.5 * added,
        "the spikes raise the white level by {raised}, expected about {added}"
    );
    gyronoise()
        .arg("allan")
        .arg(&spiky)
        .args(read)
        .assert()
        .success()
        .stderr(predicate::str::contains("outlier run(s)"));
    let spiky_s = spiky.to_str().unwrap();
    let mut args = vec!["fit", spiky_s];
    args.extend(read);
    args.extend(["--outliers", "drop"]);
    bad(&args, d.path(), &["--outliers", "drop"]);
}

/// A strong sinusoid (A = 0.01 deg/h at 1/3000 Hz on white rate noise): the explicit
/// eq. 1 fit is rejected and resolves nothing; `--terms` with `sine` fits it and
/// reports its parameters; the default term set adds it and says so.
#[test]
fn sinusoid_terms_from_the_cli() {
    let d = tempfile::tempdir().unwrap();
    let rec = d.path().join("sine.txt");
    gyronoise()
        .args(["simulate", "run", "--out"])
        .arg(&rec)
        .args(["--arw", "0.000447", "--samples", "131072", "--seed", "3"])
        .args(["--sine", "0.01:0.000333333", "--output", "ideal-rate"])
        .assert()
        .success();
    let fit = |terms: &str| {
        json_of(
            gyronoise()
                .args(["fit", "--terms", terms, "--uncertainty", "analytic"])
                .arg(&rec),
        )
    };
    // Over the whole range (`--range full`): under the automatic range the sinusoid's
    // taus would be left out instead (tests/regions.rs).
    let v = json_of(
        gyronoise()
            .args([
                "fit",
                "--terms",
                "a0,a1,a2,a3,a4",
                "--uncertainty",
                "analytic",
            ])
            .args(["--range", "full"])
            .arg(&rec),
    );
    assert_eq!(v["model_adequacy"]["verdict"], "rejected");
    for k in ["a0", "a1", "a2", "a3", "a4"] {
        assert!(!v["coefficients"][k]["resolved"].as_bool().unwrap(), "{k}");
    }
    assert!(v["sinusoid"].is_null());
    assert_eq!(v["added_terms"], serde_json::json!([]));

    let v = fit("a0,a1,a2,a3,a4,sine");
    assert_eq!(v["model_adequacy"]["verdict"], "adequate", "{v}");
    let s = &v["sinusoid"];
    assert!(s["resolved"].as_bool().unwrap(), "{s}");
    let (f0, se) = (
        s["f_hz"].as_f64().unwrap(),
        s["f_hz_stderr"].as_f64().unwrap(),
    );
    assert!((f0 - 1.0 / 3000.0).abs() < 3.0 * se, "{f0} ± {se}");
    assert!(v["coefficients"]["a1"]["resolved"].as_bool().unwrap());

    let v = fit("auto");
    assert_eq!(v["added_terms"], serde_json::json!(["sine"]), "{v}");
    assert!(v["sinusoid"]["added"].as_bool().unwrap());
    // The table shows the term and says it was added.
    gyronoise()
        .args(["fit", "--uncertainty", "analytic"])
        .arg(&rec)
        .assert()
        .success()
        .stdout(predicate::str::contains("sine f_0"))
        .stdout(predicate::str::contains("terms added to eq. 1"));
    // An unknown term names the option.
    gyronoise()
        .args(["fit", "--terms", "a1,bump"])
        .arg(&rec)
        .assert()
        .failure()
        .stderr(predicate::str::contains("markov, sine"));
}

/// Every choice flag lists its values in the help; a value outside them is refused by
/// clap with exit 2, naming the flag and the value.
#[test]
fn help_lists_the_choices() {
    let help = |args: &[&str]| {
        let out = gyronoise()
            .args(args)
            .assert()
            .success()
            .get_output()
            .clone();
        // Lines are wrapped to the terminal's width: compare with single spaces.
        let text = String::from_utf8(out.stdout).unwrap();
        text.split_whitespace().collect::<Vec<_>>().join(" ")
    };
    let fit = help(&["fit", "-h"]);
    for list in [
        "[possible values: gls, uncertainty, none]",
        "[possible values: counting, fit]",
        "[possible values: true, false]",
        "[possible values: auto, full]",
        "[possible values: bootstrap, analytic, independent]",
        "[possible values: flag, remove, keep]",
        "[possible values: text, f64, f32, i32, i64]",
        "[possible values: counts, rate, angle]",
    ] {
        assert!(fit.contains(list), "fit -h lacks {list}:\n{fit}");
    }
    let allan = help(&["allan", "-h"]);
    assert!(allan.contains("oavar, avar, classical, mdev"), "{allan}");
    let long = help(&["fit", "--help"]);
    assert!(
        long.contains("gls:") && long.contains("bootstrap:"),
        "{long}"
    );
    assert!(help(&["simulate", "run", "-h"]).contains("counts, rate, ideal-rate"));
    assert!(help(&["imu", "-h"]).contains("[possible values: s, ms, us, ns]"));
    let d = tempfile::tempdir().unwrap();
    file(d.path(), "a.txt", "1\n2\n3\n");
    bad(
        &["allan", "a.txt", "--format", "f16"],
        d.path(),
        &["--format", "f16", "f64"],
    );
    bad(
        &["allan", "a.txt", "--input", "voltage"],
        d.path(),
        &["--input", "voltage"],
    );
    // The estimator's aliases and any case are accepted.
    file(d.path(), "b.txt", "1\n2\n3\n2\n1\n2\n3\n2\n1\n2\n");
    gyronoise()
        .current_dir(d.path())
        .args(["allan", "b.txt", "--estimator", "OADEV", "--taus", "1,2"])
        .assert()
        .success();
}

/// `gyronoise allan FILE --taus all --csv | head -2`: the reader closes the pipe after two
/// lines; the run ends quietly with 0 (ripgrep's choice), not with "Broken pipe" and 1.
/// The same for `imu --list-topics`-style `println!` paths is covered by every command
/// writing through one `emit`.
#[test]
fn a_closed_pipe_ends_quietly_with_zero() {
    use std::io::{BufRead, BufReader};
    use std::process::Stdio;
    let mut child = std::process::Command::new(assert_cmd::cargo::cargo_bin("gyronoise"))
        .arg("allan")
        .arg(examples().join("sweep/exp1_0p6.txt"))
        .args(["--tau0", "1", "--taus", "all", "--csv"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut lines = BufReader::new(child.stdout.take().unwrap()).lines();
    assert!(lines.next().unwrap().unwrap().starts_with("m,tau_s"));
    lines.next().unwrap().unwrap();
    drop(lines);
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8(out.stderr).unwrap();
    assert_eq!(out.status.code(), Some(0), "{err}");
    assert!(
        !err.contains("Broken pipe") && !err.contains("error"),
        "{err}"
    );
}

/// `--help` opens with what the tool does and ends with the exit codes; completions and
/// the man page are generated for every shell and command.
#[test]
fn help_completions_and_man_page() {
    let out = gyronoise().arg("--help").output().unwrap();
    let help = String::from_utf8(out.stdout).unwrap();
    assert!(
        help.starts_with("Gyro noise analysis: Allan variance"),
        "{help}"
    );
    assert!(
        help.contains("Exit codes:") && help.contains("  2  bad input"),
        "{help}"
    );
    for shell in ["bash", "zsh", "fish", "elvish", "powershell"] {
        let out = gyronoise().args(["completions", shell]).output().unwrap();
        assert!(out.status.success(), "{shell}");
        let text = String::from_utf8(out.stdout).unwrap();
        assert!(
            text.contains("gyronoise") && text.contains("allan"),
            "{shell}: {text}"
        );
    }
    gyronoise()
        .args(["completions", "tcsh"])
        .assert()
        .code(2)
        .stderr(predicate::str::contains("tcsh"));
    let out = gyronoise().arg("man").output().unwrap();
    assert!(out.status.success());
    let page = String::from_utf8(out.stdout).unwrap();
    assert!(
        page.starts_with(".ie \\n(.g .ds Aq") || page.contains(".TH gyronoise 1"),
        "{page}"
    );
    assert!(
        page.contains("Exit codes") && page.contains("allan"),
        "{page}"
    );
    let d = tempfile::tempdir().unwrap();
    gyronoise()
        .args(["man", "--dir"])
        .arg(d.path())
        .assert()
        .success();
    for page in [
        "gyronoise.1",
        "gyronoise-allan.1",
        "gyronoise-store-add.1",
        "gyronoise-imu.1",
    ] {
        assert!(d.path().join(page).exists(), "{page}");
    }
}
