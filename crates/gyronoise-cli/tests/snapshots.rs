//! Snapshots of every renderer format: the text table, CSV and JSON of `allan`, `fit`,
//! `sweep` and `theory`, on the data shipped in `examples/`. The README promises
//! byte-identical output; a change here must be a decision, accepted with
//! `INSTA_UPDATE=always cargo test -p gyronoise-cli --test snapshots` (or `cargo insta
//! review`) and explained in the commit.

use assert_cmd::Command;
use std::path::PathBuf;

fn repo_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Runs `gyronoise ARGS` from the repository root (paths in the output stay relative) and
/// returns its standard output.
fn run(args: &[&str]) -> String {
    let out = Command::new(assert_cmd::cargo::cargo_bin("gyronoise"))
        .current_dir(repo_root())
        .env_remove("GYRONOISE_STORE")
        .env("NO_COLOR", "1")
        .args(args)
        .assert()
        .success()
        .get_output()
        .stdout
        .clone();
    String::from_utf8(out).expect("output is UTF-8")
}

const FORMATS: [(&str, &[&str]); 3] = [("table", &[]), ("csv", &["--csv"]), ("json", &["--json"])];

/// One snapshot per format of one command.
fn snapshot_formats(name: &str, args: &[&str]) {
    for (format, flag) in FORMATS {
        let mut all: Vec<&str> = args.to_vec();
        all.extend_from_slice(flag);
        insta::assert_snapshot!(format!("{name}_{format}"), run(&all));
    }
}

const RUN: [&str; 9] = [
    "examples/sweep/exp1_0p6.txt",
    "--input",
    "counts",
    "--scale-factor",
    "35328000",
    "--tau0",
    "1",
    "--threads",
    "2",
];

#[test]
fn allan_formats() {
    let mut args = vec!["allan"];
    args.extend_from_slice(&RUN);
    args.extend_from_slice(&["--taus", "octave"]);
    snapshot_formats("allan", &args);
}

#[test]
fn fit_formats() {
    let mut args = vec!["fit"];
    args.extend_from_slice(&RUN);
    args.extend_from_slice(&["--taus", "octave", "--bootstrap-replicates", "50"]);
    snapshot_formats("fit", &args);
}

#[test]
fn sweep_formats() {
    snapshot_formats("sweep", &["sweep", "examples/gyro1-table1.csv"]);
}

#[test]
fn theory_formats() {
    snapshot_formats(
        "theory_quantum",
        &[
            "theory",
            "quantum",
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
        ],
    );
    snapshot_formats(
        "theory_lock_in",
        &[
            "theory",
            "lock-in",
            "--lock-in-threshold",
            "0.1",
            "--scale-factor",
            "1.38e5",
            "--dither-amplitude",
            "100",
        ],
    );
}
