//! ROS 2 MCAP files: topics from the summary section, messages streamed through the
//! `mcap` crate's sans-io linear reader (one buffered pass, chunk by chunk; no memory map
//! of the data), and a writer for tests and benchmarks.

use std::collections::{BTreeMap, HashMap};
use std::fs::File;
use std::io::{BufReader, BufWriter, Read};
use std::path::Path;

use mcap::records::{op, Record};
use mcap::sans_io::linear_reader::{LinearReadEvent, LinearReader};

use crate::bag::{is_imu_type, TopicInfo};
use crate::error::{ImuError, Result};
use crate::msg::{decode_cdr, encode_cdr, ImuLog, ImuSample};
use crate::Progress;

fn fmt_err(path: &Path, e: impl std::fmt::Display) -> ImuError {
    ImuError::Format {
        path: path.to_path_buf(),
        reason: format!("MCAP: {e}"),
    }
}

/// Streams every record of the file to `on_record(opcode, body)`.
fn stream(
    path: &Path,
    progress: &mut dyn FnMut(u64, u64),
    on_record: &mut dyn FnMut(u8, &[u8]) -> Result<()>,
) -> Result<()> {
    let io = |source| ImuError::Io {
        path: path.to_path_buf(),
        source,
    };
    let f = File::open(path).map_err(io)?;
    let len = f.metadata().map_err(io)?.len();
    let mut r = BufReader::with_capacity(1 << 20, f);
    // No record is longer than the file: a damaged length is refused by the reader
    // before it allocates.
    let limit = usize::try_from(len).unwrap_or(usize::MAX);
    let mut reader = LinearReader::new_with_options(
        mcap::sans_io::linear_reader::LinearReaderOptions::default()
            .with_record_length_limit(limit),
    );
    // The mcap reader (0.24) trusts a record length inside a chunk that exceeds the chunk
    // and then subtracts past zero (a panic in debug builds): a damaged file must be an
    // error naming it, never a crash, so the pass runs under `catch_unwind`. `done` is
    // read afterwards to say where.
    let mut done = 0u64;
    let pass = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| -> Result<()> {
        let mut last = 0u64;
        while let Some(event) = reader.next_event() {
            match event.map_err(|e| fmt_err(path, e))? {
                LinearReadEvent::ReadRequest(need) => {
                    // A damaged length field asks for more than the file holds: offer no
                    // more than is left (at most 16 MiB at a time), so the reader meets the
                    // end of the file and says so instead of allocating the claimed size.
                    let left = usize::try_from(len.saturating_sub(done)).unwrap_or(usize::MAX);
                    let want = need.min(left.max(1)).min(1 << 24);
                    let n = r.read(reader.insert(want)).map_err(io)?;
                    reader.notify_read(n);
                    done += n as u64;
                    if done - last > 1 << 22 {
                        progress(done, len);
                        last = done;
                    }
                }
                LinearReadEvent::Record { opcode, data } => on_record(opcode, data)?,
            }
        }
        Ok(())
    }));
    match pass {
        Ok(r) => r?,
        Err(_) => return Err(fmt_err(path, format!("damaged record before byte {done}"))),
    }
    progress(len, len);
    Ok(())
}

/// The topics of an MCAP file: from its summary section when it has one (read from the
/// end of the file), else from a pass over the file.
///
/// # Errors
/// I/O and format errors naming the file.
pub fn topics(path: &Path) -> Result<Vec<TopicInfo>> {
    let io = |source| ImuError::Io {
        path: path.to_path_buf(),
        source,
    };
    let f = File::open(path).map_err(io)?;
    // SAFETY: the map is only read, for the summary at the end of the file; a file
    // truncated meanwhile makes the read fail, as with read(2).
    let map = unsafe { memmap2::Mmap::map(&f) }.map_err(io)?;
    if let Ok(Some(summary)) = mcap::Summary::read(&map) {
        let counts = summary.stats.as_ref().map(|s| &s.channel_message_counts);
        let mut out: Vec<TopicInfo> = summary
            .channels
            .values()
            .map(|c| TopicInfo {
                name: c.topic.clone(),
                msg_type: c
                    .schema
                    .as_ref()
                    .map(|s| s.name.clone())
                    .unwrap_or_else(|| "(no schema)".into()),
                count: counts.map(|m| m.get(&c.id).copied().unwrap_or(0)),
            })
            .collect();
        out.sort_by(|a, b| a.name.cmp(&b.name));
        return Ok(out);
    }
    drop(map);
    let mut schemas: HashMap<u16, String> = HashMap::new();
    let mut chans: Vec<(u16, String, u16)> = Vec::new();
    stream(path, &mut |_, _| {}, &mut |opcode, data| {
        if opcode == op::SCHEMA || opcode == op::CHANNEL {
            match mcap::parse_record(opcode, data).map_err(|e| fmt_err(path, e))? {
                Record::Schema { header, .. } => {
                    schemas.insert(header.id, header.name);
                }
                Record::Channel(c) => chans.push((c.id, c.topic, c.schema_id)),
                _ => {}
            }
        }
        Ok(())
    })?;
    let mut out: Vec<TopicInfo> = Vec::new();
    for (_, topic, sid) in chans {
        if !out.iter().any(|t| t.name == topic) {
            out.push(TopicInfo {
                name: topic,
                msg_type: schemas.get(&sid).cloned().unwrap_or_default(),
                count: None,
            });
        }
    }
    Ok(out)
}

/// Reads the messages of `topic` into `log`, in file order.
///
/// # Errors
/// I/O, format and message errors naming the file.
pub fn read(path: &Path, topic: &str, log: &mut ImuLog, progress: Progress<'_>) -> Result<()> {
    let mut schemas: HashMap<u16, String> = HashMap::new();
    let mut wanted: Vec<u16> = Vec::new();
    stream(path, progress, &mut |opcode, data| {
        match opcode {
            op::MESSAGE => {
                // Message record: channel_id u16, sequence u32, log_time u64,
                // publish_time u64, then the message (MCAP spec).
                if data.len() < 22 {
                    return Err(fmt_err(path, "message record shorter than its header"));
                }
                let ch = u16::from_le_bytes([data[0], data[1]]);
                if wanted.contains(&ch) {
                    let (s, frame) =
                        decode_cdr(&data[22..]).map_err(|reason| ImuError::Message {
                            path: path.to_path_buf(),
                            topic: topic.to_string(),
                            index: log.len() as u64 + 1,
                            reason,
                        })?;
                    if log.is_empty() {
                        log.frame_id = frame;
                    }
                    log.push(&s);
                }
            }
            op::SCHEMA | op::CHANNEL => {
                match mcap::parse_record(opcode, data).map_err(|e| fmt_err(path, e))? {
                    Record::Schema { header, .. } => {
                        schemas.insert(header.id, header.name);
                    }
                    Record::Channel(c) => {
                        let ty = schemas.get(&c.schema_id).map(String::as_str).unwrap_or("");
                        if c.topic == topic && is_imu_type(ty) && c.message_encoding == "cdr" {
                            wanted.push(c.id);
                        }
                    }
                    _ => {}
                }
            }
            _ => {}
        }
        Ok(())
    })
}

/// Writes an MCAP file with one `sensor_msgs/msg/Imu` topic in CDR, as rosbag2 does
/// (profile `ros2`, schema encoding `ros2msg`), for tests and benchmarks. Log time =
/// header stamp. `compression`: None, or the `mcap` crate's zstd/lz4 chunks.
///
/// # Errors
/// The writer's errors, as text.
pub fn write_mcap(
    path: &Path,
    topic: &str,
    frame_id: &str,
    samples: impl IntoIterator<Item = ImuSample>,
    compression: Option<mcap::Compression>,
) -> std::result::Result<(), String> {
    let f = File::create(path).map_err(|e| e.to_string())?;
    let mut w = mcap::WriteOptions::new()
        .profile("ros2")
        .compression(compression)
        .create(BufWriter::with_capacity(1 << 20, f))
        .map_err(|e| e.to_string())?;
    let schema = w
        .add_schema(
            "sensor_msgs/msg/Imu",
            "ros2msg",
            b"std_msgs/Header header\ngeometry_msgs/Quaternion orientation\n",
        )
        .map_err(|e| e.to_string())?;
    let ch = w
        .add_channel(schema, topic, "cdr", &BTreeMap::new())
        .map_err(|e| e.to_string())?;
    let mut buf = Vec::new();
    for (seq, s) in samples.into_iter().enumerate() {
        encode_cdr(&s, frame_id, &mut buf);
        let t = s.stamp_ns as u64;
        w.write_to_known_channel(
            &mcap::records::MessageHeader {
                channel_id: ch,
                sequence: seq as u32,
                log_time: t,
                publish_time: t,
            },
            &buf,
        )
        .map_err(|e| e.to_string())?;
    }
    w.finish().map_err(|e| e.to_string())?;
    Ok(())
}
