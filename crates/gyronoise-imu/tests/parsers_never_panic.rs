//! Stable property tests of the IMU parsers (ROS 1 bags, MCAP, sqlite3 bags, the CDR and
//! ROS 1 `sensor_msgs/Imu` decoders): the committed fuzz corpus and random mutations of it
//! never panic; every refusal is a typed [`gyronoise_imu::ImuError`] with a message. The
//! same harnesses drive the cargo-fuzz targets (fuzz/README.md).

#[path = "../../../fuzz/harness/imu.rs"]
mod harness;
#[path = "../../../fuzz/harness/mutate.rs"]
mod mutate;

#[path = "../../../fuzz/harness/never_panics.rs"]
mod never;
use never::never_panics;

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
