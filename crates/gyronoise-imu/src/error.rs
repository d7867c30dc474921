//! Errors of the IMU readers.

use std::path::PathBuf;

use crate::bag::TopicInfo;

/// Errors of this crate.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ImuError {
    /// An I/O error.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// A file that is not the bag format it claims to be, or is damaged.
    #[error("{}: {reason}", path.display())]
    Format {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// A message that cannot be decoded as `sensor_msgs/Imu`.
    #[error("{}: message {index} on {topic}: {reason}", path.display())]
    Message {
        /// The file.
        path: PathBuf,
        /// The topic.
        topic: String,
        /// 1-based index of the message among the topic's messages.
        index: u64,
        /// What is wrong.
        reason: String,
    },
    /// The topic asked for is not a `sensor_msgs/Imu` topic of the bag, or none was given
    /// and the bag has not exactly one.
    #[error("{}: {}", path.display(), topic_message(wanted.as_deref(), topics))]
    Topic {
        /// The bag.
        path: PathBuf,
        /// The topic asked for.
        wanted: Option<String>,
        /// The bag's topics.
        topics: Vec<TopicInfo>,
    },
    /// An error of the core library (timestamps, fit).
    #[error(transparent)]
    Core(#[from] gyronoise::Error),
}

/// Shorthand for results of this crate.
pub type Result<T, E = ImuError> = std::result::Result<T, E>;

fn topic_message(wanted: Option<&str>, topics: &[TopicInfo]) -> String {
    let list = if topics.is_empty() {
        "the bag has no topics".to_string()
    } else {
        let rows: Vec<String> = topics
            .iter()
            .map(|t| match t.count {
                Some(n) => format!("  {} ({}, {n} messages)", t.name, t.msg_type),
                None => format!("  {} ({})", t.name, t.msg_type),
            })
            .collect();
        format!("the bag's topics:\n{}", rows.join("\n"))
    };
    let imu: Vec<&str> = topics
        .iter()
        .filter(|t| crate::bag::is_imu_type(&t.msg_type))
        .map(|t| t.name.as_str())
        .collect();
    match wanted {
        None if imu.is_empty() => format!("no sensor_msgs/Imu topic in the bag; {list}"),
        None => format!(
            "{} sensor_msgs/Imu topics: name one with --topic; {list}",
            imu.len()
        ),
        Some(w) => match topics.iter().find(|t| t.name == w) {
            Some(t) => format!(
                "topic {w} has type {}, not sensor_msgs/Imu; {list}",
                t.msg_type
            ),
            None => format!("no topic {w} in the bag; {list}"),
        },
    }
}
