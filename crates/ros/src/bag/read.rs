//! Reading MCAP files as a stream, a chunk at a time, with damage confined to the chunk it
//! is in.
//!
//! Hand-written on mcap's sans-io `LinearReader` (which hands out whole chunks) because
//! mcap's own message readers end at the first error, and a bag with one bad chunk would
//! lose every chunk after it; and because mcap's record parser reserves what a length prefix
//! inside a record claims before it reads, which [`parse_record`] checks first.

use std::collections::BTreeMap;
use std::fs::File;
use std::ops::ControlFlow;

use super::{BagError, BagMessage, BagTopic, ReadSummary};
use crate::msgdef;

/// The longest MCAP record the reader takes: a chunk (compressed, and again decompressed),
/// or a message outside chunks. A length field above it is damage, not a record: without a
/// bound, a corrupt length would make the reader allocate whatever it says. rosbag2 writes
/// chunks of 768 KiB, survfuse 1 MiB; only a single message larger than this (a raw point
/// cloud, say) would need more.
pub const RECORD_LENGTH_LIMIT: usize = 256 << 20;

/// What one read builds up over the files of a bag.
#[derive(Default)]
pub(super) struct ReadState {
    topics: Vec<BagTopic>,
    by_key: BTreeMap<(String, String), usize>,
    pub(super) summary: ReadSummary,
}

impl ReadState {
    /// The topic index of a channel, adding the topic when it is new.
    fn topic_of(&mut self, ch: &mcap::Channel<'_>) -> usize {
        let (type_name, enc, schema) = match &ch.schema {
            Some(s) => (s.name.clone(), s.encoding.clone(), s.data.to_vec()),
            None => (String::new(), String::new(), Vec::new()),
        };
        let key = (ch.topic.clone(), type_name.clone());
        if let Some(&i) = self.by_key.get(&key) {
            return i;
        }
        let short = type_name.replace("/msg/", "/");
        let type_hash = msgdef::type_hash(&short).unwrap_or_default();
        self.topics.push(BagTopic {
            name: ch.topic.clone(),
            type_name,
            message_encoding: ch.message_encoding.clone(),
            schema_encoding: enc,
            schema,
            metadata: ch.metadata.clone(),
            type_hash,
        });
        self.by_key.insert(key, self.topics.len() - 1);
        self.topics.len() - 1
    }

    /// Notes damage that a tolerant read went past (the first one is named).
    fn damage(&mut self, at: String) {
        if self.summary.damaged.is_none() {
            self.summary.damaged = Some(at);
        }
    }
}

/// `None` if `file` does not start with the MCAP magic; else its footer, if it ends with one
/// and the magic (the writer finished it). Reads only the first and the last bytes.
pub(super) fn footer_of(
    file: &mut File,
    len: u64,
) -> std::io::Result<Option<Option<mcap::records::Footer>>> {
    use std::io::{Read, Seek, SeekFrom};
    let mut head = [0u8; 8];
    if len < 8 {
        return Ok(None);
    }
    file.read_exact(&mut head)?;
    if head != *mcap::MAGIC {
        return Ok(None);
    }
    // header magic + footer record (1 + 8 + 20 bytes) + end magic, as `mcap::read::footer`
    // wants them: the head of the file and its last 37 bytes
    const TAIL: u64 = 37;
    let footer = if len >= 8 + TAIL {
        file.seek(SeekFrom::Start(len - TAIL))?;
        let mut buf = head.to_vec();
        buf.resize(8 + TAIL as usize, 0);
        file.read_exact(&mut buf[8..])?;
        mcap::read::footer(&buf).ok()
    } else {
        None
    };
    file.seek(SeekFrom::Start(0))?;
    Ok(Some(footer))
}

/// The summary section's bytes (empty when the footer does not point at a plausible one).
pub(super) fn summary_of(
    file: &mut File,
    len: u64,
    footer: &mcap::records::Footer,
) -> std::io::Result<Vec<u8>> {
    use std::io::{Read, Seek, SeekFrom};
    let Some(range) = summary_range(len, footer) else {
        return Ok(Vec::new());
    };
    let mut buf = vec![0u8; range.len()];
    file.seek(SeekFrom::Start(range.start as u64))?;
    file.read_exact(&mut buf)?;
    file.seek(SeekFrom::Start(0))?;
    Ok(buf)
}

/// Where the summary section lies in a file of `len` bytes: after the header, before the
/// footer, at most [`RECORD_LENGTH_LIMIT`] long.
fn summary_range(len: u64, footer: &mcap::records::Footer) -> Option<std::ops::Range<usize>> {
    let end = len.checked_sub(37)?;
    let start = footer.summary_start;
    if start < 8 || start >= end || end - start > RECORD_LENGTH_LIMIT as u64 {
        return None;
    }
    Some(usize::try_from(start).ok()?..usize::try_from(end).ok()?)
}

/// One MCAP file as [`read_stream`] needs it described.
pub(super) struct McapFile<'a> {
    /// For messages.
    pub(super) name: &'a str,
    /// Bytes.
    pub(super) len: u64,
    /// It has its footer.
    pub(super) complete: bool,
    /// Its summary section (empty if none).
    pub(super) summary: &'a [u8],
}

/// Channels as the data section defines them, and, for channels whose defining chunk is
/// damaged, as the summary section repeats them.
#[derive(Default)]
struct Channels {
    data: mcap::read::ChannelAccumulator<'static>,
    summary: mcap::read::ChannelAccumulator<'static>,
}

impl Channels {
    /// The schemas and channels of a summary section; a summary that does not parse is
    /// read as far as it does (it is only a fallback).
    fn from_summary(summary: &[u8]) -> Self {
        let mut c = Channels::default();
        let mut rest = summary;
        while let Ok(Some((op, body))) = next_record(&mut rest) {
            let r = match op {
                mcap::records::op::SCHEMA | mcap::records::op::CHANNEL => {
                    match parse_record(op, body) {
                        Ok(mcap::records::Record::Schema { header, data }) => {
                            c.summary.add_schema_from_slice(header, &data).is_ok()
                        }
                        Ok(mcap::records::Record::Channel(ch)) => c.summary.add_channel(ch).is_ok(),
                        _ => false,
                    }
                }
                _ => true,
            };
            if !r {
                break;
            }
        }
        c
    }

    /// Adds a channel of the data section; when its schema's record was in a damaged chunk,
    /// the summary's copy of that schema stands in.
    fn add_channel(&mut self, c: mcap::records::Channel) -> Result<(), mcap::McapError> {
        match self.data.add_channel(c.clone()) {
            Err(mcap::McapError::UnknownSchema(..)) => {
                let schema = self
                    .summary
                    .get(c.id)
                    .and_then(|s| s.schema.clone())
                    .filter(|s| s.id == c.schema_id);
                let Some(schema) = schema else {
                    return Err(mcap::McapError::UnknownSchema(c.topic, c.schema_id));
                };
                self.data.add_schema_from_slice(
                    mcap::records::SchemaHeader {
                        id: schema.id,
                        name: schema.name.clone(),
                        encoding: schema.encoding.clone(),
                    },
                    &schema.data,
                )?;
                self.data.add_channel(c)
            }
            r => r,
        }
    }

    fn get(&self, id: u16) -> Option<std::sync::Arc<mcap::Channel<'static>>> {
        self.data.get(id).or_else(|| self.summary.get(id))
    }
}

/// Reads one MCAP file held in memory, as [`BagReader::read`](super::BagReader::read) reads
/// each file of a bag (the fuzz target's entry point, and the tests').
pub fn read_mcap(
    bytes: &[u8],
    tolerant: bool,
    mut each: impl FnMut(&[BagTopic], BagMessage) -> ControlFlow<()>,
) -> Result<ReadSummary, BagError> {
    if !bytes.starts_with(mcap::MAGIC) {
        return Err(BagError::Format {
            path: "<memory>".into(),
            reason: "not an MCAP file (bad magic)".into(),
        });
    }
    let footer = mcap::read::footer(bytes).ok();
    let summary = footer
        .as_ref()
        .and_then(|f| summary_range(bytes.len() as u64, f))
        .and_then(|r| bytes.get(r))
        .unwrap_or_default();
    let file = McapFile {
        name: "<memory>",
        len: bytes.len() as u64,
        complete: footer.is_some(),
        summary,
    };
    let mut state = ReadState::default();
    // one file: whether `each` stopped early makes no difference here
    let _flow = read_stream(bytes, &file, tolerant, &mut state, &mut each)?;
    Ok(state.summary)
}

/// Streams the messages of one MCAP file from `src` (`len` bytes, `complete` if it has its
/// footer) into `each`.
///
/// The record loop is ours, on mcap's sans-io `LinearReader` with chunks handed out whole,
/// because mcap's message readers end at the first error: a bag with one bad chunk would
/// lose every chunk after it. Here a chunk is decompressed and CRC-checked before any of its
/// messages goes out, and a bad one is skipped (tolerant) or named (strict); chunks are
/// independent, so the next one reads as if nothing had happened. Only damage to the record
/// structure (a record cut short, a length field beyond [`RECORD_LENGTH_LIMIT`]) ends the
/// read, since nothing marks where the next record would start.
pub(super) fn read_stream(
    mut src: impl std::io::Read,
    file: &McapFile<'_>,
    tolerant: bool,
    state: &mut ReadState,
    each: &mut dyn FnMut(&[BagTopic], BagMessage) -> ControlFlow<()>,
) -> Result<ControlFlow<()>, BagError> {
    use mcap::records::op;
    use mcap::sans_io::{LinearReadEvent, LinearReader, LinearReaderOptions};
    let (fp, len, complete) = (file.name, file.len, file.complete);
    let fail = |reason: String| BagError::Format {
        path: fp.to_string(),
        reason,
    };
    if !complete && !tolerant {
        return Err(fail(format!(
            "incomplete MCAP file ({len} bytes, no footer: the writer did not finish); \
             `survfuse bag recover` gets back its complete chunks"
        )));
    }
    let mut reader = LinearReader::new_with_options(
        LinearReaderOptions::default()
            .with_emit_chunks(true)
            .with_skip_end_magic(true)
            .with_record_length_limit(RECORD_LENGTH_LIMIT),
    );
    let mut channels = Channels::from_summary(file.summary);
    let chunk_starts = chunk_starts(file.summary);
    let mut offset: u64 = mcap::MAGIC.len() as u64;
    let mut chunks = 0u64;
    let mut in_file = 0u64;
    let mut batch: Vec<BagMessage> = Vec::new();
    let mut data_end = false;
    while let Some(event) = reader.next_event() {
        let (opcode, data) = match event {
            Ok(LinearReadEvent::ReadRequest(need)) => {
                // at most 1 MiB at a time: the buffer grows with the bytes that are there,
                // not with what a (possibly corrupt) length field announces
                let buf = reader.insert(need.clamp(1, 1 << 20));
                let n = loop {
                    match src.read(buf) {
                        Ok(n) => break n,
                        Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
                        Err(e) => return Err(fail(format!("reading at byte {offset}: {e}"))),
                    }
                };
                reader.notify_read(n);
                continue;
            }
            Ok(LinearReadEvent::Record { opcode, data }) => (opcode, data),
            Err(e) => {
                let reason = format!(
                    "{} (record at byte {offset}, after {in_file} messages of this file)",
                    mcap_reason(&e)
                );
                if tolerant {
                    state.damage(format!("{fp}: {reason}"));
                    return Ok(ControlFlow::Continue(()));
                }
                return Err(fail(reason));
            }
        };
        let at = offset;
        offset += 9 + data.len() as u64;
        batch.clear();
        let r = match opcode {
            op::CHUNK => {
                chunks += 1;
                chunk_messages(data, &mut channels, state, &mut batch)
            }
            op::SCHEMA | op::CHANNEL | op::MESSAGE => parse_record(opcode, data).and_then(|r| {
                link(r, &mut channels, state, &mut batch).map_err(|e| mcap_reason(&e))
            }),
            // the summary that follows repeats what the data section said
            op::DATA_END => {
                data_end = true;
                break;
            }
            // other records are skipped, as the format wants of records a reader does not
            // use — but not a chunk whose opcode was damaged (its messages would be lost
            // without a word), nor opcode 0, which no record has
            _ if chunk_starts.contains(&at) => Err(format!(
                "opcode 0x{opcode:02x} where the summary's chunk index has a chunk"
            )),
            0 => Err("opcode 0x00, which no record has".to_string()),
            _ => continue,
        };
        if let Err(e) = r {
            // a chunk is skipped whole; outside chunks nothing checks the bytes, so a record
            // that does not parse is damage, but its length still leads to the next one
            let reason = if opcode == op::CHUNK {
                format!("chunk {chunks} at byte {at}: {e}")
            } else {
                format!("record at byte {at}: {e}")
            };
            if !tolerant {
                return Err(fail(reason));
            }
            if opcode == op::CHUNK || chunk_starts.contains(&at) {
                state.summary.skipped_chunks += 1;
            }
            state.damage(format!("{fp}: {reason}"));
            continue;
        }
        for m in batch.drain(..) {
            in_file += 1;
            state.summary.messages += 1;
            if each(&state.topics, m).is_break() {
                return Ok(ControlFlow::Break(()));
            }
        }
    }
    if !complete {
        state.damage(format!(
            "{fp}: incomplete MCAP file (no footer); every complete chunk was read"
        ));
    } else if !data_end && !tolerant {
        return Err(fail("the data section has no end record".into()));
    }
    Ok(ControlFlow::Continue(()))
}

/// Where the summary's chunk indexes say the chunks start (none without a summary).
fn chunk_starts(summary: &[u8]) -> std::collections::BTreeSet<u64> {
    let mut out = std::collections::BTreeSet::new();
    let mut rest = summary;
    while let Ok(Some((op, body))) = next_record(&mut rest) {
        if op == mcap::records::op::CHUNK_INDEX
            && let Ok(mcap::records::Record::ChunkIndex(c)) = mcap::parse_record(op, body)
        {
            out.insert(c.chunk_start_offset);
        }
    }
    out
}

/// Decompresses and checks one chunk record, then links its records; `out` gets its messages
/// only if the whole chunk is sound.
fn chunk_messages(
    record: &[u8],
    channels: &mut Channels,
    state: &mut ReadState,
    out: &mut Vec<BagMessage>,
) -> Result<(), String> {
    let (header, compressed) = match parse_record(mcap::records::op::CHUNK, record)? {
        mcap::records::Record::Chunk { header, data } => (header, data),
        _ => return Err("not a chunk".into()),
    };
    let size = usize::try_from(header.uncompressed_size)
        .ok()
        .filter(|&n| n <= RECORD_LENGTH_LIMIT)
        .ok_or_else(|| {
            format!(
                "declares {} bytes decompressed, beyond the reader's limit of {RECORD_LENGTH_LIMIT}",
                header.uncompressed_size
            )
        })?;
    let owned;
    let records: &[u8] = match header.compression.as_str() {
        "" => &compressed,
        "zstd" => {
            owned = zstd::bulk::decompress(&compressed, size)
                .map_err(|e| format!("zstd data does not decompress: {e}"))?;
            &owned
        }
        "lz4" => {
            use std::io::Read as _;
            let mut v = Vec::with_capacity(size);
            lz4::Decoder::new(&compressed[..])
                .and_then(|d| d.take(size as u64 + 1).read_to_end(&mut v))
                .map_err(|e| format!("lz4 data does not decompress: {e}"))?;
            owned = v;
            &owned
        }
        other => return Err(format!("compression '{other}' is not one MCAP defines")),
    };
    if records.len() != size {
        return Err(format!(
            "decompresses to {} bytes, its header says {size}",
            records.len()
        ));
    }
    if header.uncompressed_crc != 0 {
        let crc = crc32fast::hash(records);
        if crc != header.uncompressed_crc {
            return Err(mcap_reason(&mcap::McapError::BadChunkCrc {
                saved: header.uncompressed_crc,
                calculated: crc,
            }));
        }
    }
    let mut rest = records;
    while let Some((opcode, body)) = next_record(&mut rest)? {
        use mcap::records::op;
        if matches!(opcode, op::SCHEMA | op::CHANNEL | op::MESSAGE) {
            let r = parse_record(opcode, body)?;
            link(r, channels, state, out).map_err(|e| mcap_reason(&e))?;
        }
    }
    Ok(())
}

/// The next record of `rest` (opcode, u64 length, body), taking it off `rest`; `None` at
/// the end.
fn next_record<'a>(rest: &mut &'a [u8]) -> Result<Option<(u8, &'a [u8])>, String> {
    let (opcode, len) = match *rest {
        [] => return Ok(None),
        [op, l @ ..] if l.len() >= 8 => (
            *op,
            u64::from_le_bytes(l[..8].try_into().unwrap_or_default()),
        ),
        _ => return Err("ends inside a record header".into()),
    };
    let all: &'a [u8] = rest;
    let body = usize::try_from(len)
        .ok()
        .and_then(|n| all.get(9..9usize.checked_add(n)?))
        .ok_or("a record inside runs past its end")?;
    *rest = &all[9 + body.len()..];
    Ok(Some((opcode, body)))
}

/// `mcap::parse_record`, after checking that every length prefix inside the record fits in
/// it: the parser (binrw) reserves what a string's length prefix says before reading the
/// string, so one damaged byte could make it ask for 4 GiB (found by the `bag_read` fuzz
/// target).
fn parse_record(opcode: u8, body: &[u8]) -> Result<mcap::records::Record<'_>, String> {
    use mcap::records::op;
    let mut c = Lengths { rest: body };
    let fits = match opcode {
        // id; name, encoding; data (u32-prefixed, like a string)
        op::SCHEMA => c.skip(2) && c.string() && c.string() && c.string(),
        // id, schema id; topic, message encoding; metadata map
        op::CHANNEL => c.skip(4) && c.string() && c.string() && c.map(),
        // start and end time, uncompressed size, CRC; compression
        op::CHUNK => c.skip(28) && c.string(),
        op::MESSAGE => true,
        // nothing else is parsed
        _ => return Err(format!("record opcode 0x{opcode:02x} is not parsed here")),
    };
    if !fits {
        return Err(format!(
            "a length inside a record (opcode 0x{opcode:02x}, {} bytes) runs past its end",
            body.len()
        ));
    }
    mcap::parse_record(opcode, body).map_err(|e| mcap_reason(&e))
}

/// A walk over the length-prefixed fields of a record.
struct Lengths<'a> {
    rest: &'a [u8],
}

impl Lengths<'_> {
    fn skip(&mut self, n: usize) -> bool {
        match self.rest.get(n..) {
            Some(r) => {
                self.rest = r;
                true
            }
            None => false,
        }
    }

    fn u32(&mut self) -> Option<usize> {
        let b: [u8; 4] = self.rest.get(..4)?.try_into().ok()?;
        self.rest = &self.rest[4..];
        usize::try_from(u32::from_le_bytes(b)).ok()
    }

    /// A u32 length, then that many bytes.
    fn string(&mut self) -> bool {
        self.u32().is_some_and(|n| self.skip(n))
    }

    /// A u32 byte length, then key and value strings filling it exactly.
    fn map(&mut self) -> bool {
        let Some(n) = self.u32() else {
            return false;
        };
        let Some(inner) = self.rest.get(..n) else {
            return false;
        };
        let mut m = Lengths { rest: inner };
        while !m.rest.is_empty() {
            if !(m.string() && m.string()) {
                return false;
            }
        }
        self.skip(n)
    }
}

/// Takes a schema or channel record into `channels`; a message record, linked to its
/// channel, into `out`.
fn link(
    record: mcap::records::Record<'_>,
    channels: &mut Channels,
    state: &mut ReadState,
    out: &mut Vec<BagMessage>,
) -> Result<(), mcap::McapError> {
    use mcap::records::Record;
    match record {
        Record::Schema { header, data } => channels.data.add_schema_from_slice(header, &data),
        Record::Channel(c) => channels.add_channel(c),
        Record::Message { header, data } => {
            let ch = channels
                .get(header.channel_id)
                .ok_or(mcap::McapError::UnknownChannel(
                    header.sequence,
                    header.channel_id,
                ))?;
            out.push(BagMessage {
                topic: state.topic_of(&ch),
                log_time_ns: header.log_time,
                publish_time_ns: header.publish_time,
                data: data.into_owned(),
            });
            Ok(())
        }
        _ => Ok(()),
    }
}

fn mcap_reason(e: &mcap::McapError) -> String {
    match e {
        mcap::McapError::BadMagic => "not an MCAP file (bad magic)".into(),
        mcap::McapError::UnexpectedEof => "the file ends inside a record (cut short)".into(),
        mcap::McapError::RecordTooLarge { opcode, len } => format!(
            "a record (opcode 0x{opcode:02x}) declares {len} bytes, beyond the reader's limit \
             of {RECORD_LENGTH_LIMIT}: a damaged length field"
        ),
        mcap::McapError::BadChunkCrc { saved, calculated } => {
            format!("a chunk's CRC does not match (saved {saved:08x}, computed {calculated:08x})")
        }
        other => other.to_string(),
    }
}
