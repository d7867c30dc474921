//! ROS 2 sqlite3 storage (`.db3`, rosbag2's default before Iron): the `topics` and
//! `messages` tables, messages streamed row by row in insertion order; and a writer of
//! a bag folder for tests.

use std::path::Path;

use rusqlite::{Connection, OpenFlags};

use crate::bag::TopicInfo;
use crate::error::{ImuError, Result};
use crate::msg::{decode_cdr, encode_cdr, ImuLog, ImuSample};
use crate::Progress;

fn db_err(path: &Path, e: rusqlite::Error) -> ImuError {
    ImuError::Format {
        path: path.to_path_buf(),
        reason: format!("sqlite3 bag: {e}"),
    }
}

fn open(path: &Path) -> Result<Connection> {
    Connection::open_with_flags(path, OpenFlags::SQLITE_OPEN_READ_ONLY).map_err(|e| db_err(path, e))
}

/// The topics of a `.db3` file, with their message counts.
///
/// # Errors
/// Format errors naming the file (not a rosbag2 database).
pub fn topics(path: &Path) -> Result<Vec<TopicInfo>> {
    let c = open(path)?;
    let mut st = c
        .prepare(
            "SELECT t.name, t.type, (SELECT count(*) FROM messages m WHERE m.topic_id = t.id) \
             FROM topics t ORDER BY t.name",
        )
        .map_err(|e| db_err(path, e))?;
    let rows = st
        .query_map([], |r| {
            Ok(TopicInfo {
                name: r.get(0)?,
                msg_type: r.get(1)?,
                count: Some(r.get::<_, i64>(2)? as u64),
            })
        })
        .map_err(|e| db_err(path, e))?;
    rows.collect::<std::result::Result<Vec<_>, _>>()
        .map_err(|e| db_err(path, e))
}

/// Reads the messages of `topic` into `log`, in insertion (receive) order.
///
/// # Errors
/// Format and message errors naming the file.
pub fn read(path: &Path, topic: &str, log: &mut ImuLog, progress: Progress<'_>) -> Result<()> {
    let c = open(path)?;
    let (id, total): (i64, i64) = c
        .query_row(
            "SELECT t.id, (SELECT count(*) FROM messages m WHERE m.topic_id = t.id) \
             FROM topics t WHERE t.name = ?1",
            [topic],
            |r| Ok((r.get(0)?, r.get(1)?)),
        )
        .map_err(|e| db_err(path, e))?;
    let mut st = c
        .prepare("SELECT data FROM messages WHERE topic_id = ?1 ORDER BY id")
        .map_err(|e| db_err(path, e))?;
    let mut rows = st.query([id]).map_err(|e| db_err(path, e))?;
    let mut n = 0u64;
    while let Some(row) = rows.next().map_err(|e| db_err(path, e))? {
        let data = row.get_ref(0).map_err(|e| db_err(path, e))?;
        let bytes = data.as_blob().map_err(|e| db_err(path, e.into()))?;
        let (s, frame) = decode_cdr(bytes).map_err(|reason| ImuError::Message {
            path: path.to_path_buf(),
            topic: topic.to_string(),
            index: log.len() as u64 + 1,
            reason,
        })?;
        if log.is_empty() {
            log.frame_id = frame;
        }
        log.push(&s);
        n += 1;
        if n.is_multiple_of(65536) {
            progress(n, total as u64);
        }
    }
    progress(n, total as u64);
    Ok(())
}

/// Writes a rosbag2 sqlite3 bag folder `dir` (`dir/<name>_0.db3` and `metadata.yaml`)
/// with one `sensor_msgs/msg/Imu` topic, for tests. Timestamp = header stamp.
///
/// # Errors
/// sqlite and I/O errors, as text.
pub fn write_db3_bag(
    dir: &Path,
    topic: &str,
    frame_id: &str,
    samples: impl IntoIterator<Item = ImuSample>,
) -> std::result::Result<(), String> {
    std::fs::create_dir_all(dir).map_err(|e| e.to_string())?;
    let name = dir
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "bag".into());
    let file = format!("{name}_0.db3");
    let mut c = Connection::open(dir.join(&file)).map_err(|e| e.to_string())?;
    c.execute_batch(
        "CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT NOT NULL, type TEXT NOT NULL, \
         serialization_format TEXT NOT NULL, offered_qos_profiles TEXT NOT NULL);
         CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER NOT NULL, \
         timestamp INTEGER NOT NULL, data BLOB NOT NULL);
         CREATE INDEX timestamp_idx ON messages (timestamp ASC);",
    )
    .map_err(|e| e.to_string())?;
    c.execute(
        "INSERT INTO topics VALUES (1, ?1, 'sensor_msgs/msg/Imu', 'cdr', '')",
        [topic],
    )
    .map_err(|e| e.to_string())?;
    let tx = c.transaction().map_err(|e| e.to_string())?;
    let mut count = 0u64;
    {
        let mut st = tx
            .prepare("INSERT INTO messages (topic_id, timestamp, data) VALUES (1, ?1, ?2)")
            .map_err(|e| e.to_string())?;
        let mut buf = Vec::new();
        for s in samples {
            encode_cdr(&s, frame_id, &mut buf);
            st.execute(rusqlite::params![s.stamp_ns, buf])
                .map_err(|e| e.to_string())?;
            count += 1;
        }
    }
    tx.commit().map_err(|e| e.to_string())?;
    let meta = format!(
        "rosbag2_bagfile_information:\n  version: 5\n  storage_identifier: sqlite3\n  \
         relative_file_paths:\n    - {file}\n  message_count: {count}\n  \
         topics_with_message_count:\n    - topic_metadata:\n        name: {topic}\n        \
         type: sensor_msgs/msg/Imu\n        serialization_format: cdr\n      \
         message_count: {count}\n"
    );
    std::fs::write(dir.join("metadata.yaml"), meta).map_err(|e| e.to_string())
}
