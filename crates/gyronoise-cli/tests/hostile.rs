//! Hostile input and faults: nothing clobbered, nothing misread, nothing lost. One test
//! per defect class.

use std::path::Path;

mod common;
use common::{bad, gyronoise};

fn rate_file(dir: &Path, name: &str, n: usize) -> std::path::PathBuf {
    let text: String = common::normals(n, 7)
        .iter()
        .map(|z| format!("{z}\n"))
        .collect();
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn output_onto_the_input_is_refused_and_the_input_kept() {
    let d = tempfile::tempdir().unwrap();
    let input = rate_file(d.path(), "run.txt", 200);
    let before = std::fs::read(&input).unwrap();
    bad(
        &["allan", "run.txt", "--input", "rate", "-o", "run.txt"],
        d.path(),
        &["run.txt", "the output is the input"],
    );
    #[cfg(unix)]
    {
        std::os::unix::fs::symlink("run.txt", d.path().join("alias.txt")).unwrap();
        bad(
            &["allan", "run.txt", "--input", "rate", "-o", "alias.txt"],
            d.path(),
            &["the output is the input"],
        );
    }
    assert_eq!(std::fs::read(&input).unwrap(), before);
}

#[test]
fn output_folder_checked_before_the_computation() {
    let d = tempfile::tempdir().unwrap();
    rate_file(d.path(), "run.txt", 200);
    bad(
        &[
            "allan",
            "run.txt",
            "--input",
            "rate",
            "--plot",
            "missing/fig.svg",
        ],
        d.path(),
        &["--plot", "missing", "does not exist"],
    );
    bad(
        &["allan", "run.txt", "--input", "rate", "-o", "missing/t.csv"],
        d.path(),
        &["--output", "does not exist"],
    );
    // Nothing printed: the check came first.
    let out = gyronoise()
        .current_dir(d.path())
        .args(["allan", "run.txt", "--input", "rate", "-o", "missing/t.csv"])
        .output()
        .unwrap();
    assert!(out.stdout.is_empty());
}

#[test]
fn a_figure_that_fails_never_loses_the_table() {
    let d = tempfile::tempdir().unwrap();
    // Constant rate: every variance is exactly zero, which a log axis cannot show.
    std::fs::write(d.path().join("flat.txt"), "5\n".repeat(300)).unwrap();
    let out = gyronoise()
        .current_dir(d.path())
        .args([
            "allan", "flat.txt", "--input", "rate", "--plot", "f.svg", "--csv",
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1), "{out:?}");
    let table = String::from_utf8_lossy(&out.stdout);
    assert!(table.lines().count() > 3, "table lost: {table:?}");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("results were written"), "{err}");
    assert!(!d.path().join("f.svg").exists());
}

#[cfg(unix)]
#[test]
fn outputs_keep_mode_follow_links_and_write_devices() {
    use std::os::unix::fs::PermissionsExt;
    let d = tempfile::tempdir().unwrap();
    rate_file(d.path(), "run.txt", 200);
    let t = d.path().join("t.csv");
    std::fs::write(&t, "old").unwrap();
    std::fs::set_permissions(&t, std::fs::Permissions::from_mode(0o600)).unwrap();
    std::os::unix::fs::symlink("t.csv", d.path().join("link.csv")).unwrap();
    let args = ["allan", "run.txt", "--input", "rate", "--csv", "-o"];
    for target in ["link.csv", "/dev/null", "/dev/stdout"] {
        gyronoise()
            .current_dir(d.path())
            .args(args)
            .arg(target)
            .assert()
            .success();
    }
    assert!(std::fs::read_to_string(&t).unwrap().contains("tau"));
    assert_eq!(
        std::fs::metadata(&t).unwrap().permissions().mode() & 0o777,
        0o600
    );
    assert!(std::fs::symlink_metadata(d.path().join("link.csv"))
        .unwrap()
        .file_type()
        .is_symlink());
    assert!(!std::fs::metadata("/dev/null").unwrap().is_file());
    // No temporary file left behind.
    let names: Vec<_> = std::fs::read_dir(d.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(names.iter().all(|n| !n.ends_with(".tmp")), "{names:?}");
}

#[test]
fn os_errors_said_once_naming_the_users_path() {
    let d = tempfile::tempdir().unwrap();
    let out = gyronoise()
        .current_dir(d.path())
        .args(["allan", "nope.txt", "--input", "rate"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.matches("No such file").count(), 1, "{err}");
    assert!(err.contains("nope.txt"), "{err}");
}

#[cfg(unix)]
#[test]
fn interrupted_simulation_leaves_no_temporary_file() {
    let d = tempfile::tempdir().unwrap();
    let bin = assert_cmd::cargo::cargo_bin("gyronoise");
    let mut child = std::process::Command::new(bin)
        .current_dir(d.path())
        .args([
            "simulate",
            "run",
            "--out",
            "big.f64",
            "--arw",
            "0.01",
            "--samples",
            "400000000",
            "--format",
            "f64",
            "--output",
            "rate",
        ])
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    // Wait until the temporary file exists, then interrupt.
    let t0 = std::time::Instant::now();
    loop {
        let n = std::fs::read_dir(d.path()).unwrap().count();
        if n > 0 || t0.elapsed().as_secs() > 20 {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    std::thread::sleep(std::time::Duration::from_millis(200));
    // SAFETY: kill(2) on our own child.
    unsafe {
        libc::kill(child.id() as i32, libc::SIGINT);
    }
    let status = child.wait().unwrap();
    assert!(!status.success());
    let left: Vec<_> = std::fs::read_dir(d.path()).unwrap().collect();
    assert!(left.is_empty(), "{left:?}");
}

#[test]
fn simulation_larger_than_the_free_space_is_refused() {
    let d = tempfile::tempdir().unwrap();
    bad(
        &[
            "simulate",
            "run",
            "--out",
            "huge.f64",
            "--arw",
            "0.01",
            "--samples",
            "500000000000000",
            "--format",
            "f64",
            "--output",
            "rate",
        ],
        d.path(),
        &["--samples", "free"],
    );
    assert_eq!(std::fs::read_dir(d.path()).unwrap().count(), 0);
}

#[test]
fn limits_threads_and_bootstrap_replicates() {
    let d = tempfile::tempdir().unwrap();
    rate_file(d.path(), "run.txt", 300);
    bad(
        &["--threads", "10000", "allan", "run.txt", "--input", "rate"],
        d.path(),
        &["--threads", "10000", "at most 1024"],
    );
    for n in ["0", "2", "29"] {
        bad(
            &[
                "fit",
                "run.txt",
                "--input",
                "rate",
                "--bootstrap-replicates",
                n,
            ],
            d.path(),
            &["--bootstrap-replicates", "at least 30"],
        );
    }
    // A fit's work grows faster than the square of its taus: every tau of a long record
    // is refused before anything is computed (10 000 taus ran for minutes).
    rate_file(d.path(), "long.txt", 5000);
    bad(
        &["fit", "long.txt", "--input", "rate", "--taus", "all"],
        d.path(),
        &["--taus = all", "at most 2000 taus", "gives 2500"],
    );
}

fn sweep_csv(dir: &Path, rows: &str) {
    std::fs::write(
        dir.join("s.csv"),
        format!("campaign,current_ma,intensity,a1\n{rows}"),
    )
    .unwrap();
}

#[test]
fn sweeps_need_three_distinct_intensities_and_sane_values() {
    let d = tempfile::tempdir().unwrap();
    sweep_csv(d.path(), "x,0.4,0.3,25\nx,0.4,0.3,25\nx,0.6,0.5,21\n");
    bad(
        &["sweep", "s.csv"],
        d.path(),
        &["\"x\"", "2 distinct intensities among 3 runs", "0.3 V"],
    );
    sweep_csv(d.path(), "x,nan,0.3,25\nx,0.6,0.5,21\nx,0.8,0.7,20\n");
    bad(&["sweep", "s.csv"], d.path(), &["s.csv:2: column 2", "nan"]);
    sweep_csv(d.path(), "x,0.4,0.3,-25\nx,0.6,0.5,21\nx,0.8,0.7,20\n");
    bad(&["sweep", "s.csv"], d.path(), &["a1", "not negative"]);
}

#[test]
fn control_characters_in_names_are_escaped() {
    let d = tempfile::tempdir().unwrap();
    let name = "a\u{1b}]0;owned\u{7}b";
    sweep_csv(
        d.path(),
        &format!("{name},0.4,0.3,25\n{name},0.6,0.5,21\n{name},0.8,0.7,20\n"),
    );
    for flags in [&[][..], &["--csv"][..]] {
        let out = gyronoise()
            .current_dir(d.path())
            .args(["sweep", "s.csv"])
            .args(flags)
            .output()
            .unwrap();
        assert!(out.status.success(), "{out:?}");
        let text = String::from_utf8(out.stdout).unwrap();
        assert!(
            !text.contains('\u{1b}') && !text.contains('\u{7}'),
            "{text:?}"
        );
        assert!(text.contains("a\\u{1b}]0;owned\\u{7}b"), "{text}");
    }
}

#[test]
fn text_misreads_are_errors_with_line_and_column() {
    let d = tempfile::tempdir().unwrap();
    std::fs::write(d.path().join("comma.txt"), "1,5\n2,25\n3,5\n").unwrap();
    bad(
        &["allan", "comma.txt", "--input", "rate"],
        d.path(),
        &["comma.txt:1", "--decimal-comma"],
    );
    let out = gyronoise()
        .current_dir(d.path())
        .args([
            "allan",
            "comma.txt",
            "--input",
            "rate",
            "--decimal-comma",
            "--json",
        ])
        .output()
        .unwrap();
    assert!(out.status.success(), "{out:?}");
    std::fs::write(d.path().join("typo.txt"), "1.5x\n2\n3\n").unwrap();
    bad(
        &["allan", "typo.txt", "--input", "rate"],
        d.path(),
        &["typo.txt:1: column 1", "1.5x"],
    );
    std::fs::write(d.path().join("ragged.csv"), "1.0,2\n3,4,5\n").unwrap();
    bad(
        &["allan", "ragged.csv", "--input", "rate"],
        d.path(),
        &["ragged.csv:2", "3 cell(s)"],
    );
}

#[test]
fn binary_on_standard_input() {
    let bytes: Vec<u8> = common::normals(512, 3)
        .iter()
        .flat_map(|v| v.to_le_bytes())
        .collect();
    let out = gyronoise()
        .args(["allan", "-", "--format", "f64", "--input", "rate"])
        .write_stdin(bytes)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8_lossy(&out.stdout).contains("N = 512"));
}
