//! Parser harnesses of the IMU crate (bags and messages), shared by the cargo-fuzz
//! targets (`fuzz/`) and the stable property tests of
//! `crates/gyronoise-imu/tests/parsers_never_panic.rs` (included there with `#[path]`).
//!
//! Each bag harness writes the input as one bag file in `dir` and goes through the
//! public door (`list_topics`, `read_imu`) and the format's own reader of the topic the
//! test writers use, so a message that does not decode is reached even when the topic
//! list is damaged.

use std::path::Path;

use gyronoise_imu::msg::{decode_cdr, decode_ros1};
use gyronoise_imu::{list_topics, read_imu, ImuLog};

/// The topic of the seed bags (`bag_bench write` and the tests' writers).
pub const TOPIC: &str = "/imu/data";

fn check_log(log: &ImuLog) {
    assert_eq!(log.t_s.len(), log.gyro[0].len());
    assert!(log
        .gyro
        .iter()
        .chain(&log.accel)
        .all(|a| a.len() == log.len()));
}

fn bag(
    dir: &Path,
    name: &str,
    data: &[u8],
    direct: fn(&Path, &mut ImuLog) -> gyronoise_imu::Result<()>,
) -> Vec<String> {
    let p = dir.join(name);
    std::fs::write(&p, data).expect("write the fuzz input");
    let mut errors = Vec::new();
    match list_topics(&p) {
        Ok(_) => {}
        Err(e) => errors.push(e.to_string()),
    }
    for topic in [None, Some(TOPIC)] {
        match read_imu(&p, topic, &mut |_, _| {}) {
            Ok(log) => check_log(&log),
            Err(e) => errors.push(e.to_string()),
        }
    }
    let mut log = ImuLog::new(TOPIC);
    match direct(&p, &mut log) {
        Ok(()) => check_log(&log),
        Err(e) => errors.push(e.to_string()),
    }
    errors
}

/// A ROS 1 bag (format 2.0; chunks plain, bz2 or lz4).
pub fn ros1(dir: &Path, data: &[u8]) -> Vec<String> {
    bag(dir, "input.bag", data, |p, log| {
        gyronoise_imu::ros1::read(p, TOPIC, log, &mut |_, _| {})
    })
}

/// A ROS 2 MCAP file.
pub fn mcap(dir: &Path, data: &[u8]) -> Vec<String> {
    bag(dir, "input.mcap", data, |p, log| {
        gyronoise_imu::mcap_io::read(p, TOPIC, log, &mut |_, _| {})
    })
}

/// A ROS 2 sqlite3 bag file (`.db3`).
pub fn db3(dir: &Path, data: &[u8]) -> Vec<String> {
    bag(dir, "input.db3", data, |p, log| {
        gyronoise_imu::db3::read(p, TOPIC, log, &mut |_, _| {})
    })
}

/// One `sensor_msgs/Imu` message, as CDR (ROS 2) and as ROS 1 serialization.
pub fn message(data: &[u8]) -> Vec<String> {
    let mut errors = Vec::new();
    for decode in [decode_cdr, decode_ros1] {
        match decode(data) {
            Ok((s, _frame)) => {
                let mut log = ImuLog::new(TOPIC);
                log.push(&s);
                log.push(&s);
                assert_eq!(log.t_s, [0.0, 0.0]);
            }
            Err(e) => errors.push(e),
        }
    }
    errors
}
