//! Stable property tests of the IMU parsers (ROS 1 bags, MCAP, sqlite3 bags, the CDR and
//! ROS 1 `sensor_msgs/Imu` decoders): the committed fuzz corpus and random mutations of it
//! never panic; every refusal is a typed [`gyronoise_imu::ImuError`] with a message. The
//! same harnesses drive the cargo-fuzz targets (fuzz/README.md).

#[path = "../../../fuzz/harness/imu.rs"]
mod harness;
#[path = "../../../fuzz/harness/mutate.rs"]
mod mutate;

use std::panic::{catch_unwind, AssertUnwindSafe};

/// Runs `f` on the corpus of `target` and `n` mutations; on a panic, names the input.
fn never_panics(target: &str, n: usize, seed: u64, f: fn(&std::path::Path, &[u8]) -> Vec<String>) {
    let dir = tempfile::tempdir().unwrap();
    let seeds = mutate::corpus(target);
    let (mut refused, mut total) = (0usize, 0usize);
    for (k, input) in mutate::cases(&seeds, n, seed).iter().enumerate() {
        let r = catch_unwind(AssertUnwindSafe(|| f(dir.path(), input)));
        match r {
            Ok(errors) => {
                total += 1;
                refused += usize::from(!errors.is_empty());
                assert!(
                    errors.iter().all(|e| !e.is_empty()),
                    "an empty error message"
                );
            }
            Err(p) => {
                let out = std::env::temp_dir().join(format!("{target}-crash-{k}"));
                let _ = std::fs::write(&out, input);
                panic!(
                    "{target}: case {k} panicked (input saved to {}, {} bytes: {:?}): {}",
                    out.display(),
                    input.len(),
                    String::from_utf8_lossy(&input[..input.len().min(120)]),
                    p.downcast_ref::<String>()
                        .map(String::as_str)
                        .or_else(|| p.downcast_ref::<&str>().copied())
                        .unwrap_or("(no message)")
                );
            }
        }
    }
    // The mutations reach both outcomes: some inputs parse, most are refused.
    assert!(
        refused > 0 && refused < total,
        "{target}: {refused} of {total} refused"
    );
}

#[test]
fn ros1_bag_never_panics() {
    never_panics("ros1", 1500, 11, harness::ros1);
}

#[test]
fn mcap_never_panics() {
    never_panics("mcap", 1500, 12, harness::mcap);
}

#[test]
fn db3_never_panics() {
    never_panics("db3", 400, 13, harness::db3);
}

#[test]
fn message_decoders_never_panic() {
    never_panics("message", 5000, 14, |_, b| harness::message(b));
}
