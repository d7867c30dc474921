//! End-to-end tests of `gyronoise plot …`, the `--plot` flags and `gyronoise report`.

mod common;

use common::{bad, gyronoise};
use predicates::prelude::*;
use std::path::{Path, PathBuf};

fn examples() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples")
}

const K: &str = "2208000";

/// Width and height of a PNG file, decoding the whole image.
fn png_size(path: &Path) -> (u32, u32) {
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    (info.width, info.height)
}

fn svg_text(path: &Path) -> String {
    let s = std::fs::read_to_string(path).unwrap();
    assert!(s.starts_with("<svg"), "{}", &s[..s.len().min(80)]);
    assert!(s.trim_end().ends_with("</svg>"));
    s
}

/// Only the expected files are in `dir` (no temporary files left behind).
fn only_files(dir: &Path, names: &[&str]) {
    let mut found: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    found.sort();
    let mut want: Vec<String> = names.iter().map(|s| s.to_string()).collect();
    want.sort();
    assert_eq!(found, want);
}

#[test]
fn allan_and_fit_plot_flags_write_figures_and_still_print() {
    let d = tempfile::tempdir().unwrap();
    let f = common::counts_file(d.path(), "r.txt", 20e-8, 8192, 1);
    let png = d.path().join("allan.png");
    gyronoise()
        .args(["allan", "--input", "counts", "--scale-factor", K])
        .arg(&f)
        .arg("--plot")
        .arg(&png)
        .args(["--size", "800x600"])
        .assert()
        .success()
        .stdout(predicate::str::contains("m  tau_s"));
    assert_eq!(png_size(&png), (800, 600));

    let svg = d.path().join("fit.svg");
    gyronoise()
        .args([
            "fit",
            "--input",
            "counts",
            "--scale-factor",
            K,
            "--terms",
            "a0,a1,a2",
        ])
        .arg(&f)
        .arg("--plot")
        .arg(&svg)
        .assert()
        .success()
        .stdout(predicate::str::contains("a1 = "));
    let s = svg_text(&svg);
    assert!(s.contains(r#"width="1200" height="800""#));
    // The model's terms are drawn: the ARW asymptote is labelled.
    assert!(s.contains("N ("), "no ARW asymptote label");
    only_files(d.path(), &["r.txt", "allan.png", "fit.svg"]);
}

#[test]
fn sweep_plot_flag_from_a_table() {
    let d = tempfile::tempdir().unwrap();
    let png = d.path().join("sweep.PNG");
    gyronoise()
        .arg("sweep")
        .arg(examples().join("gyro1-table1.csv"))
        .arg("--plot")
        .arg(&png)
        .assert()
        .success()
        .stdout(predicate::str::contains("campaign"));
    assert_eq!(png_size(&png), (1200, 800));
}

#[test]
fn plot_subcommands() {
    let d = tempfile::tempdir().unwrap();
    let f = common::counts_file(d.path(), "r.txt", 20e-8, 8192, 2);
    let out = d.path().join("a.svg");
    gyronoise()
        .args([
            "plot",
            "allan",
            "--input",
            "counts",
            "--scale-factor",
            K,
            "--fit",
        ])
        .arg(&f)
        .arg("-o")
        .arg(&out)
        .args(["--title", "Run <1> & co"])
        .assert()
        .success()
        .stdout("");
    let s = svg_text(&out);
    assert!(s.contains("Run &lt;1&gt; &amp; co"), "title not escaped");

    let out = d.path().join("s.png");
    gyronoise()
        .args(["plot", "sweep"])
        .arg(examples().join("gyro1-table1.csv"))
        .arg("-o")
        .arg(&out)
        .args(["--size", "900x700"])
        .assert()
        .success();
    assert_eq!(png_size(&out), (900, 700));

    let md = tempfile::tempdir().unwrap();
    let m = common::sweep_manifest(md.path(), &common::TWO_CAMPAIGNS, 4096, false);
    let out = d.path().join("o.svg");
    gyronoise()
        .args(["plot", "allan-sweep", "--terms", "a1,a2"])
        .arg(&m)
        .arg("-o")
        .arg(&out)
        .assert()
        .success();
    let s = svg_text(&out);
    assert!(s.contains("exp1, I = 0.35 mA") && s.contains("exp2, I = 1 mA"));
    gyronoise()
        .args([
            "plot",
            "allan-sweep",
            "--terms",
            "a1,a2",
            "--campaign",
            "exp2",
        ])
        .arg(&m)
        .arg("-o")
        .arg(&out)
        .assert()
        .success();
    let s = svg_text(&out);
    assert!(!s.contains("exp1, I") && s.contains("exp2, I = 0.4 mA"));
    let out = d.path().join("ms.png");
    gyronoise()
        .args(["plot", "sweep", "--terms", "a1,a2"])
        .arg(&m)
        .arg("-o")
        .arg(&out)
        .assert()
        .success();
    assert_eq!(png_size(&out), (1200, 800));
}

#[test]
fn bad_figure_flags_exit_2_naming_flag_and_value() {
    let d = tempfile::tempdir().unwrap();
    common::counts_file(d.path(), "r.txt", 20e-8, 1024, 3);
    let table = examples().join("gyro1-table1.csv");
    let table = table.to_str().unwrap();
    bad(
        &["allan", "r.txt", "--plot", "x.png", "--size", "10x"],
        d.path(),
        &["--size", "10x"],
    );
    bad(
        &["allan", "r.txt", "--plot", "x.png", "--size", "100x100"],
        d.path(),
        &["--size", "100x100", "300"],
    );
    bad(
        &["allan", "r.txt", "--plot", "x.pdf"],
        d.path(),
        &["--plot", "x.pdf", ".svg"],
    );
    bad(
        &["sweep", table, "--plot", "noext"],
        d.path(),
        &["--plot", "noext"],
    );
    bad(
        &["plot", "sweep", table, "-o", "x.jpg"],
        d.path(),
        &["--output", "x.jpg"],
    );
    bad(
        &["plot", "sweep", table, "-o", "x.svg", "--size", "axb"],
        d.path(),
        &["--size", "axb"],
    );
    // --size needs --plot (clap's usage error, also code 2).
    bad(
        &["allan", "r.txt", "--size", "800x600"],
        d.path(),
        &["--plot"],
    );
    // Nothing was written.
    only_files(d.path(), &["r.txt"]);
    // Data a figure cannot show: a constant rate has zero deviation everywhere.
    std::fs::write(d.path().join("c.txt"), "5\n".repeat(64)).unwrap();
    bad(
        &["plot", "allan", "c.txt", "-o", "c.svg"],
        d.path(),
        &["nothing to plot"],
    );
    only_files(d.path(), &["r.txt", "c.txt"]);
}

/// Every flag is checked before the manifest is read (the second argument stage): a bad
/// per-run flag is named even when the manifest does not exist, and nothing is written.
#[test]
fn per_run_flags_are_checked_before_the_manifest_is_read() {
    let d = tempfile::tempdir().unwrap();
    let replicates = ["--bootstrap-replicates", "5"];
    for args in [
        &["plot", "sweep", "absent.toml", "-o", "x.svg"][..],
        &["plot", "allan-sweep", "absent.toml", "-o", "x.svg"],
        &["report", "absent.toml", "-o", "r.html"],
    ] {
        let args: Vec<&str> = args.iter().chain(&replicates).copied().collect();
        bad(&args, d.path(), &["--bootstrap-replicates", "5"]);
    }
    only_files(d.path(), &[]);
}

#[test]
fn unknown_campaign_is_refused() {
    let d = tempfile::tempdir().unwrap();
    let m = common::sweep_manifest(d.path(), &common::TWO_CAMPAIGNS, 1024, false);
    bad(
        &[
            "plot",
            "allan-sweep",
            m.to_str().unwrap(),
            "--campaign",
            "exp9",
            "-o",
            "x.svg",
        ],
        d.path(),
        &["--campaign", "exp9", "exp1, exp2"],
    );
}

#[test]
fn report_is_self_contained_and_reproducible() {
    let d = tempfile::tempdir().unwrap();
    let m = common::sweep_manifest(d.path(), &common::TWO_CAMPAIGNS, 4096, true);
    let out = d.path().join("report.html");
    let run = |epoch: Option<&str>| {
        let mut c = gyronoise();
        c.arg("report").arg(&m).args(["--terms", "a1,a2"]);
        match epoch {
            Some(e) => c.env("SOURCE_DATE_EPOCH", e),
            None => c.arg("--no-timestamp"),
        };
        c.arg("-o").arg(&out).assert().success().stdout("");
        std::fs::read_to_string(&out).unwrap()
    };
    let a = run(None);
    let b = run(None);
    assert_eq!(a, b, "the same inputs give the same report");
    assert!(a.starts_with("<!DOCTYPE html>"));
    for needle in [
        "id=\"run-table\"",
        "id=\"table2\"",
        "id=\"fig-sweep\"",
        "id=\"quantum-table\"",
        "id=\"fig-run-6\"",
        "id=\"input-files\"",
        "a1 = b0 + b1/P",
        "gyronoise report ",
        " --terms a1,a2",
        env!("CARGO_PKG_VERSION"),
    ] {
        assert!(a.contains(needle), "report lacks {needle}");
    }
    assert!(!a.contains("generated"));
    for forbidden in ["<script", "<link", "<img", "<iframe", "@import", " src="] {
        assert!(!a.contains(forbidden), "report contains {forbidden}");
    }
    let c = run(Some("0"));
    assert!(c.contains("1970-01-01 00:00:00 UTC"));
    // To standard output without -o.
    gyronoise()
        .arg("report")
        .arg(&m)
        .args(["--terms", "a1,a2", "--no-timestamp"])
        .assert()
        .success()
        .stdout(predicate::str::starts_with("<!DOCTYPE html>"));
}
