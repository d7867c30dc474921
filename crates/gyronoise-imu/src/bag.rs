//! Which bag a path is, its topics, and reading one IMU topic from it.

use std::path::{Path, PathBuf};

use serde::Serialize;

use crate::error::{ImuError, Result};
use crate::msg::ImuLog;
use crate::Progress;

/// One topic of a bag.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct TopicInfo {
    /// Topic name.
    pub name: String,
    /// Message type, as the bag spells it (`sensor_msgs/Imu`, `sensor_msgs/msg/Imu`).
    pub msg_type: String,
    /// Messages on it, when the bag's index says.
    pub count: Option<u64>,
}

/// Is this the type name of `sensor_msgs/Imu` (ROS 1 or ROS 2 spelling)?
pub fn is_imu_type(t: &str) -> bool {
    t == "sensor_msgs/Imu" || t == "sensor_msgs/msg/Imu"
}

/// The storage of a bag.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum BagKind {
    /// A ROS 1 bag, format 2.0.
    Ros1(PathBuf),
    /// ROS 2 MCAP files (a bag folder may hold several, in order).
    Mcap(Vec<PathBuf>),
    /// ROS 2 sqlite3 files.
    Db3(Vec<PathBuf>),
}

impl BagKind {
    /// Recognises `path`: a `.bag`, `.mcap` or `.db3` file (by its first bytes where
    /// the format has a magic), or a ROS 2 bag folder (its `metadata.yaml` lists the
    /// files; without one, the folder's `.mcap` / `.db3` files in name order).
    ///
    /// # Errors
    /// [`ImuError::Io`], or [`ImuError::Format`] for a path that is no bag.
    pub fn detect(path: &Path) -> Result<BagKind> {
        let io = |source| ImuError::Io {
            path: path.to_path_buf(),
            source,
        };
        let meta = std::fs::metadata(path).map_err(io)?;
        if meta.is_dir() {
            return detect_folder(path);
        }
        let mut head = [0u8; 16];
        let n = {
            use std::io::Read;
            let mut f = std::fs::File::open(path).map_err(io)?;
            f.read(&mut head).map_err(io)?
        };
        let head = &head[..n];
        if head.starts_with(b"#ROSBAG V2.0") {
            return Ok(BagKind::Ros1(path.to_path_buf()));
        }
        if head.starts_with(b"#ROSBAG V") {
            return Err(ImuError::Format {
                path: path.to_path_buf(),
                reason: format!(
                    "ROS bag format {} is not supported (only 2.0, ROS 1 since 2010); \
                     migrate it with `rosbag fix`",
                    String::from_utf8_lossy(&head[9..]).trim()
                ),
            });
        }
        if head.starts_with(b"\x89MCAP") {
            return Ok(BagKind::Mcap(vec![path.to_path_buf()]));
        }
        if head.starts_with(b"SQLite format 3") {
            return Ok(BagKind::Db3(vec![path.to_path_buf()]));
        }
        Err(ImuError::Format {
            path: path.to_path_buf(),
            reason: "not a ROS bag (no ROS 1 bag, MCAP or sqlite3 header); a CSV needs \
                     --gyro/--accel columns"
                .into(),
        })
    }
}

fn detect_folder(dir: &Path) -> Result<BagKind> {
    let meta = dir.join("metadata.yaml");
    let mut files: Vec<PathBuf> = Vec::new();
    if let Ok(text) = std::fs::read_to_string(&meta) {
        // rosbag2's metadata.yaml: `relative_file_paths:` followed by `- name` items.
        let mut in_list = false;
        for line in text.lines() {
            let t = line.trim();
            if t.starts_with("relative_file_paths:") {
                in_list = true;
                continue;
            }
            if in_list {
                if let Some(item) = t.strip_prefix("- ") {
                    files.push(dir.join(item.trim().trim_matches('"').trim_matches('\'')));
                } else if !t.is_empty() {
                    in_list = false;
                }
            }
        }
    }
    if files.is_empty() {
        let rd = std::fs::read_dir(dir).map_err(|source| ImuError::Io {
            path: dir.to_path_buf(),
            source,
        })?;
        files = rd
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|e| e == "mcap" || e == "db3"))
            .collect();
        files.sort();
    }
    let bad = |reason: String| ImuError::Format {
        path: dir.to_path_buf(),
        reason,
    };
    if files.is_empty() {
        return Err(bad(
            "a folder but no ROS 2 bag: no metadata.yaml listing files and no .mcap or .db3 file"
                .into(),
        ));
    }
    let all = |ext: &str| {
        files
            .iter()
            .all(|p| p.extension().is_some_and(|e| e == ext))
    };
    if all("mcap") {
        Ok(BagKind::Mcap(files))
    } else if all("db3") {
        Ok(BagKind::Db3(files))
    } else {
        Err(bad(format!(
            "the bag's files are neither all .mcap nor all .db3: {}",
            files
                .iter()
                .map(|p| p.display().to_string())
                .collect::<Vec<_>>()
                .join(", ")
        )))
    }
}

/// The topics of a bag, with their types (and message counts when indexed).
///
/// # Errors
/// As [`BagKind::detect`] and the readers.
pub fn list_topics(path: &Path) -> Result<Vec<TopicInfo>> {
    match BagKind::detect(path)? {
        BagKind::Ros1(p) => crate::ros1::topics(&p),
        BagKind::Mcap(files) => merge(files.iter().map(|p| crate::mcap_io::topics(p))),
        BagKind::Db3(files) => merge(files.iter().map(|p| crate::db3::topics(p))),
    }
}

fn merge(parts: impl Iterator<Item = Result<Vec<TopicInfo>>>) -> Result<Vec<TopicInfo>> {
    let mut all: Vec<TopicInfo> = Vec::new();
    for part in parts {
        for t in part? {
            match all.iter_mut().find(|a| a.name == t.name) {
                Some(a) => {
                    a.count = match (a.count, t.count) {
                        (Some(x), Some(y)) => Some(x + y),
                        _ => None,
                    }
                }
                None => all.push(t),
            }
        }
    }
    Ok(all)
}

/// The topic to read: `wanted` when it is an IMU topic, else the only IMU topic when
/// none is named; otherwise [`ImuError::Topic`] listing the topics.
pub(crate) fn choose(path: &Path, wanted: Option<&str>, topics: &[TopicInfo]) -> Result<String> {
    let err = || ImuError::Topic {
        path: path.to_path_buf(),
        wanted: wanted.map(str::to_string),
        topics: topics.to_vec(),
    };
    match wanted {
        Some(w) => topics
            .iter()
            .find(|t| t.name == w && is_imu_type(&t.msg_type))
            .map(|t| t.name.clone())
            .ok_or_else(err),
        None => {
            let imu: Vec<&TopicInfo> = topics.iter().filter(|t| is_imu_type(&t.msg_type)).collect();
            match imu.as_slice() {
                [one] => Ok(one.name.clone()),
                _ => Err(err()),
            }
        }
    }
}

/// Reads the `sensor_msgs/Imu` messages of `topic` (or of the bag's only IMU topic when
/// `None`), in the order they were recorded, keeping only the header stamps and the six
/// axes.
///
/// # Errors
/// [`ImuError::Topic`] listing the bag's topics when the topic is not an IMU topic of
/// the bag; [`ImuError::Message`] for a message that does not decode; I/O and format
/// errors naming the file.
pub fn read_imu(path: &Path, topic: Option<&str>, progress: Progress<'_>) -> Result<ImuLog> {
    let kind = BagKind::detect(path)?;
    let topics = list_topics(path)?;
    let topic = choose(path, topic, &topics)?;
    let mut log = ImuLog::new(&topic);
    match kind {
        BagKind::Ros1(p) => crate::ros1::read(&p, &topic, &mut log, progress)?,
        BagKind::Mcap(files) => {
            for p in files {
                crate::mcap_io::read(&p, &topic, &mut log, progress)?;
            }
        }
        BagKind::Db3(files) => {
            for p in files {
                crate::db3::read(&p, &topic, &mut log, progress)?;
            }
        }
    }
    check_values(path, &log)?;
    Ok(log)
}

/// Refuses a NaN, infinite or absurd sample of any axis under the core's one rule for
/// sample values ([`gyronoise::read::sample_allowed`]), as text and binary input
/// refuse it: a bag's NaN once entered the analysis with exit 0 and an ARW 28 % low.
fn check_values(path: &Path, log: &ImuLog) -> Result<()> {
    let source = path.display().to_string();
    let name = |k: usize| format!("message {} on {}", k + 1, log.topic);
    for (field, arrays) in [
        ("angular_velocity", &log.gyro),
        ("linear_acceleration", &log.accel),
    ] {
        for (axis, v) in ["x", "y", "z"].iter().zip(arrays.iter()) {
            gyronoise::read::check_samples(v, &source, &format!("{field}.{axis}"), &name)?;
        }
    }
    Ok(())
}
