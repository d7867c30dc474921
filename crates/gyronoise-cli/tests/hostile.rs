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

/// IMU samples at 100 Hz: white gyro and accelerometer noise, the stamps given.
fn imu_samples(stamps_ns: &[i64]) -> Vec<gyronoise_imu::ImuSample> {
    let z = common::normals(6 * stamps_ns.len(), 11);
    stamps_ns
        .iter()
        .enumerate()
        .map(|(k, &t)| gyronoise_imu::ImuSample {
            stamp_ns: 1_600_000_000_000_000_000 + t,
            gyro: [0, 1, 2].map(|i| 1e-2 * z[6 * k + i]),
            accel: [0, 1, 2].map(|i| 1e-2 * z[6 * k + 3 + i]),
        })
        .collect()
}

fn regular_stamps(n: usize, step_ns: i64) -> Vec<i64> {
    (0..n as i64).map(|k| k * step_ns).collect()
}

/// Writes `s` as a ROS 1 bag, an MCAP bag and a ROS 2 sqlite3 bag in `dir`.
fn three_bags(dir: &Path, s: &[gyronoise_imu::ImuSample]) -> [std::path::PathBuf; 3] {
    let bag = dir.join("run.bag");
    gyronoise_imu::ros1::write_bag(
        &bag,
        "/imu",
        "imu",
        s.iter().copied(),
        gyronoise_imu::ros1::Compression::None,
        1 << 16,
    )
    .unwrap();
    let mcap = dir.join("run.mcap");
    gyronoise_imu::mcap_io::write_mcap(&mcap, "/imu", "imu", s.iter().copied(), None).unwrap();
    let db3 = dir.join("rosbag2");
    gyronoise_imu::db3::write_db3_bag(&db3, "/imu", "imu", s.iter().copied()).unwrap();
    [bag, mcap, db3]
}

/// A NaN or infinite sample in any bag format is refused as text and binary input
/// refuse it, naming the message and field (a ROS 2 bag's NaN once gave exit 0, "0
/// gaps" and an ARW 28 % low).
#[test]
fn non_finite_samples_are_refused_in_every_reader() {
    let d = tempfile::tempdir().unwrap();
    for (bad_value, shown) in [
        (f64::NAN, "NaN"),
        (f64::INFINITY, "inf"),
        (-1e200, "-1e200"),
    ] {
        let mut s = imu_samples(&regular_stamps(4096, 10_000_000));
        s[99].gyro[1] = bad_value;
        for p in three_bags(d.path(), &s) {
            let out = gyronoise()
                .arg("imu")
                .arg(&p)
                .assert()
                .code(2)
                .get_output()
                .clone();
            let e = String::from_utf8_lossy(&out.stderr);
            assert!(
                e.contains("message 100 on /imu, angular_velocity.y")
                    && e.contains("non-finite value")
                    && e.contains(shown),
                "{}: {e}",
                p.display()
            );
        }
        std::fs::remove_dir_all(d.path().join("rosbag2")).unwrap();
    }
    // The same value in a text log and a CSV with a time column: refused too.
    std::fs::write(d.path().join("r.txt"), "1\n2\nnan\n3\n").unwrap();
    bad(
        &["allan", "r.txt", "--input", "rate"],
        d.path(),
        &["r.txt: line 3", "non-finite"],
    );
    let mut csv = String::from("t,gx\n");
    for k in 0..200 {
        let v = if k == 50 {
            "inf".to_string()
        } else {
            format!("{}", 0.1 * (k % 7) as f64)
        };
        csv += &format!("{},{v}\n", k as f64 * 0.01);
    }
    std::fs::write(d.path().join("t.csv"), csv).unwrap();
    bad(
        &["imu", "t.csv", "--time-column", "t", "--gyro", "gx"],
        d.path(),
        &["t.csv: line 52", "non-finite"],
    );
}

/// Heavy jitter on the stamps (10 ms +- 4 ms) is jitter, not gaps: tau0 is 10 ms and
/// no gap is reported, in a bag and in a CSV with a time column (it was read as 1392
/// gaps and tau0 = 9.551 ms).
#[test]
fn stamp_jitter_is_not_read_as_gaps() {
    let d = tempfile::tempdir().unwrap();
    let u = common::normals(20_000, 5);
    // Uniform +-4 ms from the normals' fractional parts.
    let stamps: Vec<i64> = (0..20_000i64)
        .map(|k| {
            let f = (u[k as usize] * 1e4).rem_euclid(1.0);
            k * 10_000_000 + ((f * 2.0 - 1.0) * 4e6) as i64
        })
        .collect();
    let s = imu_samples(&stamps);
    let [bag, _, _] = three_bags(d.path(), &s);
    let mut csv = String::from("t,gx\n");
    for x in &s {
        csv += &format!(
            "{:.6},{}\n",
            (x.stamp_ns - s[0].stamp_ns) as f64 * 1e-9,
            x.gyro[0]
        );
    }
    std::fs::write(d.path().join("t.csv"), csv).unwrap();
    let csv_args = ["--time-column", "t", "--gyro", "gx", "--gyro-unit", "rad/s"];
    for (input, extra) in [(&bag, &[][..]), (&d.path().join("t.csv"), &csv_args[..])] {
        let out = gyronoise()
            .arg("imu")
            .arg(input)
            .args(extra)
            .arg("--json")
            .assert()
            .success()
            .get_output()
            .clone();
        let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        let tau0 = j["clock"]["tau0_s"].as_f64().unwrap();
        assert!(
            (tau0 / 0.01 - 1.0).abs() < 1e-5,
            "{}: {tau0}",
            input.display()
        );
        assert_eq!(j["clock"]["gaps"], 0, "{}", input.display());
    }
}

/// A rate that changes within the record (100 Hz, then 200 Hz, or back) is refused,
/// naming where, never averaged into one tau0 (it was analysed at 7.5 ms).
#[test]
fn rate_changes_are_refused_never_averaged() {
    let d = tempfile::tempdir().unwrap();
    let mut up: Vec<i64> = regular_stamps(3000, 10_000_000);
    let end = *up.last().unwrap();
    up.extend((1..=3000).map(|k| end + k * 5_000_000));
    let mut down: Vec<i64> = regular_stamps(3000, 5_000_000);
    let end = *down.last().unwrap();
    down.extend((1..=3000).map(|k| end + k * 10_000_000));
    for (name, stamps) in [("up", &up), ("down", &down)] {
        let dir = d.path().join(name);
        std::fs::create_dir_all(&dir).unwrap();
        let s = imu_samples(stamps);
        for p in three_bags(&dir, &s) {
            bad(
                &["imu", p.to_str().unwrap()],
                &dir,
                &["the sampling rate changes here", "cut the record"],
            );
        }
        let mut csv = String::from("t,gx\n");
        for x in &s {
            csv += &format!(
                "{:.6},{}\n",
                (x.stamp_ns - s[0].stamp_ns) as f64 * 1e-9,
                x.gyro[0]
            );
        }
        std::fs::write(dir.join("t.csv"), csv).unwrap();
        bad(
            &["imu", "t.csv", "--time-column", "t", "--gyro", "gx"],
            &dir,
            &["t.csv: line", "the sampling rate changes here", "Hz"],
        );
    }
}

/// The same run twice in a manifest (also one file under several intensities) is
/// refused naming both runs and lines: it counted twice and halved b0's standard error.
#[test]
fn a_run_listed_twice_is_refused_naming_both() {
    let d = tempfile::tempdir().unwrap();
    let m = common::sweep_manifest(d.path(), &common::TWO_CAMPAIGNS[..1], 1024, false);
    let mut text = std::fs::read_to_string(&m).unwrap();
    text += "\n[[run]]\ncampaign = \"exp1\"\ncurrent_ma = 0.8\nintensity = 0.9\nfile = \"runs/c0_r1.txt\"\n";
    std::fs::write(&m, &text).unwrap();
    let first = text.lines().position(|l| l == "[[run]]").unwrap() + 1;
    let lines: Vec<usize> = text
        .lines()
        .enumerate()
        .filter(|(_, l)| *l == "[[run]]")
        .map(|(i, _)| i + 1)
        .collect();
    assert_eq!(lines[0], first);
    bad(
        &["sweep", "manifest.toml"],
        d.path(),
        &[
            &format!(
                "run 4 (line {}) reads the same data as run 2 (line {})",
                lines[3], lines[1]
            ),
            "runs/c0_r1.txt",
        ],
    );
}

/// Intensities and currents outside what a detector and a discharge give are refused,
/// every value in exponent notation (1e-160 V printed `b0 = 26.18 +- NaN` with exit 0;
/// 1e300 mA was printed with 301 digits; a negative current was taken).
#[test]
fn absurd_intensities_and_currents_are_refused() {
    let d = tempfile::tempdir().unwrap();
    for (rows, needles) in [
        (
            "x,0.4,1e-160,25\nx,0.6,0.5,21\nx,0.8,0.7,20\n",
            &["intensity = 1e-160", "from 1e-30 to 1e30 V"][..],
        ),
        (
            "x,0.4,1e-200,25\nx,0.6,0.5,21\nx,0.8,0.7,20\n",
            &["intensity = 1e-200"][..],
        ),
        (
            "x,1e300,0.3,25\nx,0.6,0.5,21\nx,0.8,0.7,20\n",
            &["current_ma = 1e300", "positive and at most 1e6 mA"][..],
        ),
        (
            "x,-0.4,0.3,25\nx,0.6,0.5,21\nx,0.8,0.7,20\n",
            &["current_ma = -0.4", "positive"][..],
        ),
    ] {
        sweep_csv(d.path(), rows);
        let out = gyronoise()
            .current_dir(d.path())
            .args(["sweep", "s.csv"])
            .assert()
            .code(2)
            .get_output()
            .clone();
        let e = String::from_utf8_lossy(&out.stderr);
        for n in needles {
            assert!(e.contains(n), "{rows}: {e}");
        }
        assert!(!e.contains("00000000000"), "{e}");
    }
}

/// A confidence level outside 0.5 .. 1 - 1e-9 is refused with the usable range: at
/// 0.9999999999999999 the upper tail rounded to 0 and ci_low printed 0; at 0.001 the
/// interval started at the estimate.
#[test]
fn confidence_levels_outside_the_usable_range_are_refused() {
    let d = tempfile::tempdir().unwrap();
    rate_file(d.path(), "run.txt", 1024);
    for c in ["0.9999999999999999", "0.001", "1", "0"] {
        bad(
            &["allan", "run.txt", "--input", "rate", "--confidence", c],
            d.path(),
            &["--confidence", "from 0.5 to 0.999999999"],
        );
    }
    gyronoise()
        .current_dir(d.path())
        .args([
            "allan",
            "run.txt",
            "--input",
            "rate",
            "--confidence",
            "0.999999999",
        ])
        .assert()
        .success();
}

/// A blank line between data lines is refused naming it (it was dropped, shifting the
/// time base by one sample); blank lines before and after the data are not data.
#[test]
fn a_blank_line_inside_the_data_is_refused() {
    let d = tempfile::tempdir().unwrap();
    let good: String = (0..64).map(|k| format!("{}\n", (k % 5) as f64)).collect();
    std::fs::write(d.path().join("b.txt"), format!("\n# head\n\n{good}\n\n")).unwrap();
    gyronoise()
        .current_dir(d.path())
        .args(["allan", "b.txt", "--input", "rate"])
        .assert()
        .success();
    let text = format!("1\n2\n \n3\n{good}");
    std::fs::write(d.path().join("b.txt"), text).unwrap();
    bad(
        &["allan", "b.txt", "--input", "rate"],
        d.path(),
        &[
            "b.txt: line 3",
            "blank line between data lines",
            "line 4",
            "nan",
        ],
    );
}

/// A missing file is said to be missing, whatever the flags (`--columns all` said
/// "standard input and pipes cannot be read ahead").
#[test]
fn a_missing_file_is_said_missing() {
    let d = tempfile::tempdir().unwrap();
    bad(
        &[
            "allan",
            "missing.csv",
            "--columns",
            "all",
            "--input",
            "rate",
        ],
        d.path(),
        &["missing.csv", "No such file"],
    );
}

fn table_store(dir: &Path) -> std::path::PathBuf {
    let db = dir.join("s.sqlite");
    let table = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/gyro1-table1.csv");
    gyronoise()
        .env_remove("GYRONOISE_STORE")
        .args(["store", "--store"])
        .arg(&db)
        .arg("add")
        .arg(&table)
        .args(["--gyro", "G1", "--date", "2008-04-15"])
        .assert()
        .success();
    db
}

/// An output that is one of the store's side files (-wal, -shm, -journal) is refused,
/// as the store itself is: SQLite removes them on close, and a writer's un-checkpointed
/// log would be lost to the other readers.
#[test]
fn store_side_files_are_refused_as_outputs() {
    let d = tempfile::tempdir().unwrap();
    table_store(d.path());
    for suffix in ["-wal", "-shm", "-journal"] {
        for args in [
            &["list"][..],
            &["show", "2008-04"],
            &["trend", "--gyro", "G1"],
            &["export", "--json"],
        ] {
            let mut a = vec!["store", "--store", "s.sqlite"];
            a.extend_from_slice(args);
            let o = format!("s.sqlite{suffix}");
            a.extend_from_slice(&["-o", &o]);
            bad(&a, d.path(), &[&o, "one of the store's own files"]);
        }
        // Also through another spelling of the folder.
        let o = format!(
            "./../{}/s.sqlite{suffix}",
            d.path().file_name().unwrap().to_str().unwrap()
        );
        bad(
            &["store", "--store", "s.sqlite", "list", "-o", &o],
            d.path(),
            &["one of the store's own files"],
        );
    }
}

/// The reading commands open the store read-only: an empty file is refused and left
/// empty (it was given a 53 KB schema), and the store is not written.
#[test]
fn reading_commands_never_write_the_store() {
    let d = tempfile::tempdir().unwrap();
    std::fs::write(d.path().join("e.sqlite"), b"").unwrap();
    for args in [
        &["list"][..],
        &["check"],
        &["export", "--json"],
        &["trend", "--gyro", "G1"],
    ] {
        let mut a = vec!["store", "--store", "e.sqlite"];
        a.extend_from_slice(args);
        bad(&a, d.path(), &["e.sqlite", "empty file"]);
        assert_eq!(
            std::fs::metadata(d.path().join("e.sqlite")).unwrap().len(),
            0
        );
    }
    let db = table_store(d.path());
    let before = std::fs::read(&db).unwrap();
    for args in [
        &["list"][..],
        &["check"],
        &["export", "--json"],
        &["trend", "--gyro", "G1"],
    ] {
        gyronoise()
            .current_dir(d.path())
            .env_remove("GYRONOISE_STORE")
            .args(["store", "--store", "s.sqlite"])
            .args(args)
            .assert()
            .success();
    }
    assert_eq!(std::fs::read(&db).unwrap(), before);
    assert!(!d.path().join("s.sqlite-wal").exists());
}

/// A gyro-only IMU (an all-zero accelerometer) is analysed on its gyro: the constant
/// axes are skipped with a warning (they failed the whole log).
#[test]
fn constant_axes_are_skipped_with_a_warning() {
    let d = tempfile::tempdir().unwrap();
    let mut s = imu_samples(&regular_stamps(8192, 10_000_000));
    for x in s.iter_mut() {
        x.accel = [0.0; 3];
    }
    let [bag, _, _] = three_bags(d.path(), &s);
    let out = gyronoise()
        .arg("imu")
        .arg(&bag)
        .arg("--json")
        .assert()
        .success()
        .get_output()
        .clone();
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(e.contains("accel axis x holds 0 in every sample"), "{e}");
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let axes = j["axes"].as_array().unwrap();
    assert_eq!(axes.len(), 3);
    assert!(axes.iter().all(|a| a["sensor"] == "gyro"));
}
