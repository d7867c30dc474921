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
use crate::le::{le_u16, le_u32, le_u64};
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
    // Chunks are emitted whole and opened by `chunk_records`: the mcap reader (0.24)
    // spun forever on an LZ4 chunk whose frame ends before its claimed uncompressed size
    // (its decompress loop made no progress) and trusted an in-chunk record length that
    // exceeds the chunk; and the crate is built without its decompressors here (one LZ4
    // decoder, lz4_flex), so chunks are ours to open.
    let mut reader = LinearReader::new_with_options(
        mcap::sans_io::linear_reader::LinearReaderOptions::default()
            .with_record_length_limit(limit)
            .with_emit_chunks(true),
    );
    // A damaged file must be an error naming it, never a crash, whatever the mcap crate
    // meets in the records it still parses, so the pass runs under `catch_unwind`.
    // `done` is read afterwards to say where.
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
                LinearReadEvent::Record { opcode, data } if opcode == op::CHUNK => {
                    chunk_records(data, &mut |o, d| on_record(o, d))
                        .map_err(|e| e.in_file(path, done))?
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

/// Why a chunk could not be opened.
enum ChunkError {
    Damaged(String),
    Record(ImuError),
}

impl ChunkError {
    fn in_file(self, path: &Path, before: u64) -> ImuError {
        match self {
            ChunkError::Damaged(why) => {
                fmt_err(path, format!("damaged chunk before byte {before}: {why}"))
            }
            ChunkError::Record(e) => e,
        }
    }
}

/// Opens a Chunk record (MCAP spec "Chunk (op=0x06)": message_start_time u64,
/// message_end_time u64, uncompressed_size u64, uncompressed_crc u32, compression
/// string, compressed_size u64, records) and streams the records inside it, one at a
/// time, to `on_record`: memory is one record, whatever size the chunk claims.
fn chunk_records(
    data: &[u8],
    on_record: &mut dyn FnMut(u8, &[u8]) -> Result<()>,
) -> std::result::Result<(), ChunkError> {
    let bad = |why: String| ChunkError::Damaged(why);
    let header = || bad("shorter than its header".into());
    let uncompressed = le_u64(data, 16).ok_or_else(header)?;
    let name_len = le_u32(data, 28).ok_or_else(header)? as usize;
    let name_end = 32usize
        .checked_add(name_len)
        .filter(|&e| e <= data.len())
        .ok_or_else(header)?;
    let compression = std::str::from_utf8(&data[32..name_end])
        .map_err(|_| bad("compression name is not UTF-8".into()))?
        .to_string();
    let compressed = le_u64(data, name_end).ok_or_else(header)?;
    let body = &data[name_end + 8..];
    if compressed > body.len() as u64 {
        return Err(bad(format!(
            "claims {compressed} compressed bytes, {} present",
            body.len()
        )));
    }
    let body = &body[..compressed as usize];
    let src: Box<dyn Read + '_> = match compression.as_str() {
        "" => Box::new(body),
        // MCAP's LZ4 chunks are LZ4 frames (spec, "Chunk": "lz4" is the frame format).
        "lz4" => Box::new(lz4_flex::frame::FrameDecoder::new(body)),
        "zstd" => Box::new(
            zstd::stream::read::Decoder::with_buffer(body)
                .map_err(|e| bad(format!("zstd: {e}")))?,
        ),
        other => return Err(bad(format!("unknown compression {other:?}"))),
    };
    // Never more than the chunk says it holds.
    let mut src = src.take(uncompressed);
    let mut record = Vec::new();
    let mut head = [0u8; 9];
    loop {
        let got = read_full(&mut src, &mut head).map_err(|e| bad(e.to_string()))?;
        if got == 0 {
            let short = src.limit();
            return match short {
                0 => Ok(()),
                _ => Err(bad(format!(
                    "holds {} bytes uncompressed, claims {uncompressed}",
                    uncompressed - short
                ))),
            };
        }
        if got < head.len() {
            return Err(bad("ends inside a record header".into()));
        }
        let len = le_u64(&head, 1).expect("a 9-byte header");
        record.clear();
        // Grows as the bytes arrive: a damaged length reserves nothing.
        let n = (&mut src)
            .take(len)
            .read_to_end(&mut record)
            .map_err(|e| bad(e.to_string()))?;
        if (n as u64) < len {
            return Err(bad(format!(
                "a record claims {len} bytes, {n} present (opcode {:#04x})",
                head[0]
            )));
        }
        on_record(head[0], &record).map_err(ChunkError::Record)?;
    }
}

/// Reads until `buf` is full or the end: the bytes read.
fn read_full(r: &mut dyn Read, buf: &mut [u8]) -> std::io::Result<usize> {
    let mut at = 0;
    while at < buf.len() {
        match r.read(&mut buf[at..]) {
            Ok(0) => break,
            Ok(n) => at += n,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            Err(e) => return Err(e),
        }
    }
    Ok(at)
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
    if let Some(mut out) = summary_section(path)
        .map_err(io)?
        .and_then(|summary| summary_topics(&summary))
    {
        out.sort_by(|a, b| a.name.cmp(&b.name));
        return Ok(out);
    }
    let mut schemas: HashMap<u16, String> = HashMap::new();
    let mut chans: Vec<(u16, String, u16)> = Vec::new();
    stream(path, &mut |_, _| {}, &mut |opcode, data| {
        if opcode == op::SCHEMA || opcode == op::CHANNEL {
            match parse_checked(opcode, data).map_err(|e| fmt_err(path, e))? {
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

/// Walks the length-prefixed fields of a Schema or Channel record body (MCAP format
/// spec, "Schema (op=0x03)" and "Channel (op=0x04)") and refuses one whose claimed length
/// exceeds what is left of the record. The `mcap` crate reserves a string's claimed
/// length (up to 4 GiB) before it reads it (still in 0.26: its `McapString` reads with
/// binrw 0.15's `count`, which calls `reserve_exact(len)` on the claimed length before
/// `take(len).read_to_end`); a damaged file must be refused before that.
fn check_lengths(opcode: u8, data: &[u8]) -> std::result::Result<(), String> {
    // (fixed bytes before the first prefixed field, prefixed fields that follow)
    let (fixed, fields) = match opcode {
        op::SCHEMA => (2, 3),  // id; name, encoding, data
        op::CHANNEL => (4, 3), // id, schema_id; topic, message_encoding, metadata
        _ => return Ok(()),
    };
    let mut at = fixed;
    for k in 0..fields {
        let len = le_u32(data, at)
            .ok_or_else(|| format!("record opcode {opcode:#04x} ends inside field {}", k + 1))?
            as usize;
        at += 4;
        if len > data.len() - at {
            return Err(format!(
                "record opcode {opcode:#04x}: field {} claims {len} bytes, {} left",
                k + 1,
                data.len() - at
            ));
        }
        at += len;
    }
    Ok(())
}

fn parse_checked(opcode: u8, data: &[u8]) -> std::result::Result<Record<'_>, String> {
    check_lengths(opcode, data)?;
    mcap::parse_record(opcode, data).map_err(|e| e.to_string())
}

/// The summary section of an MCAP file, read with `read(2)` from the end of the file
/// (Footer record -> summary_start, up to the footer); `None` when the file
/// has no summary (no footer, summary_start 0, or one that points outside the file).
/// Read, not memory-mapped: a file truncated or damaged meanwhile gives a short read (an
/// error or `None`), where a map would raise SIGBUS on the missing pages.
fn summary_section(path: &Path) -> std::io::Result<Option<Vec<u8>>> {
    use std::io::{Seek, SeekFrom};
    // File end: Footer record (opcode 1 + length 8 + body 20) then the 8-byte magic.
    const MAGIC: &[u8] = b"\x89MCAP0\r\n";
    const TAIL: u64 = 29 + 8;
    let mut f = File::open(path)?;
    let n = f.metadata()?.len();
    if n < 8 + TAIL {
        return Ok(None);
    }
    let mut tail = [0u8; TAIL as usize];
    f.seek(SeekFrom::Start(n - TAIL))?;
    f.read_exact(&mut tail)?;
    if &tail[29..] != MAGIC || tail[0] != op::FOOTER {
        return Ok(None);
    }
    let start = le_u64(&tail, 9).expect("a 29-byte footer");
    let end = n - TAIL;
    if start == 0 || start > end {
        return Ok(None);
    }
    let Ok(len) = usize::try_from(end - start) else {
        return Ok(None);
    };
    f.seek(SeekFrom::Start(start))?;
    // Grows as the bytes arrive (the length is bounded by the file's size above, and a
    // file that shrank meanwhile just ends early).
    let mut summary = Vec::new();
    let got = (&mut f).take(len as u64).read_to_end(&mut summary)?;
    if got < len {
        return Err(std::io::Error::new(
            std::io::ErrorKind::UnexpectedEof,
            format!("the file ended inside its summary section ({got} of {len} bytes)"),
        ));
    }
    Ok(Some(summary))
}

/// The topics listed in a summary section (its Schema, Channel and Statistics
/// records, [`summary_section`]), or `None` when it is not usable
/// (then the caller makes a pass over the data). The crate's `Summary::read` is not used:
/// it parses every summary record with the unchecked lengths `check_lengths` guards
/// against.
fn summary_topics(map: &[u8]) -> Option<Vec<TopicInfo>> {
    let end = map.len();
    let mut schemas: HashMap<u16, String> = HashMap::new();
    let mut chans: Vec<(u16, String, u16)> = Vec::new();
    let mut counts: Option<HashMap<u16, u64>> = None;
    let mut at = 0;
    while at < end {
        let opcode = map[at];
        let len = usize::try_from(le_u64(map, at + 1)?).ok()?;
        let body = map.get(at + 9..(at + 9).checked_add(len)?)?;
        at += 9 + len;
        match opcode {
            op::SCHEMA | op::CHANNEL => match parse_checked(opcode, body).ok()? {
                Record::Schema { header, .. } => {
                    schemas.insert(header.id, header.name);
                }
                Record::Channel(c) => chans.push((c.id, c.topic, c.schema_id)),
                _ => {}
            },
            op::STATISTICS => {
                // message_count u64, schema_count u16, channel_count, attachment_count,
                // metadata_count, chunk_count u32, start and end times u64 (42 bytes), then
                // channel_message_counts: a byte length u32 and (u16, u64) entries.
                let map_len = le_u32(body, 42)? as usize;
                let entries = body.get(46..46usize.checked_add(map_len)?)?;
                let mut m = HashMap::new();
                for e in entries.chunks(10) {
                    if e.len() != 10 {
                        return None;
                    }
                    m.insert(le_u16(e, 0)?, le_u64(e, 2)?);
                }
                counts = Some(m);
            }
            _ => {}
        }
    }
    if chans.is_empty() {
        return None;
    }
    Some(
        chans
            .into_iter()
            .map(|(id, topic, sid)| TopicInfo {
                name: topic,
                msg_type: schemas
                    .get(&sid)
                    .cloned()
                    .unwrap_or_else(|| "(no schema)".into()),
                count: counts.as_ref().map(|m| m.get(&id).copied().unwrap_or(0)),
            })
            .collect(),
    )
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
                let ch = le_u16(data, 0).expect("checked length");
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
                match parse_checked(opcode, data).map_err(|e| fmt_err(path, e))? {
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
