//! # gyronoise-imu
//!
//! The IMU front door of gyronoise: `sensor_msgs/Imu` from ROS 1 bags (format 2.0) and
//! ROS 2 bags (MCAP or sqlite3 storage), six axes on one sampling clock taken from the
//! header stamps, their Allan analysis and noise-model fit per axis, and the
//! navigation-filter (Kalibr) parameters with standard errors.
//!
//! Heavy dependencies (mcap, sqlite) live here, out of the core crate. Readers stream:
//! the memory a log costs is one time array and six `f64` arrays ([`ImuLog`]), never the
//! bag.
#![deny(missing_docs)]

pub mod analysis;
pub mod bag;
pub mod db3;
pub mod error;
pub mod kalibr;
mod le;
pub mod mcap_io;
pub mod msg;
pub mod ros1;

pub use analysis::{analyze_log, AxisAnalysis, SiTerms};
pub use bag::{list_topics, read_imu, BagKind, TopicInfo};
pub use error::{ImuError, Result};
pub use msg::{ImuLog, ImuSample};

/// The progress callback of the readers: `(done, total)`, in bytes of the file for MCAP
/// and ROS 1, in messages for sqlite3 (total 0 when unknown).
pub type Progress<'a> = &'a mut dyn FnMut(u64, u64);
