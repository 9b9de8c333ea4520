//! rosbag2 bags in MCAP: the folder layout (`<name>_0.mcap` + `metadata.yaml`, format
//! version 9) that `ros2 bag`, the Python `rosbags` package and Foxglove open, written and
//! read with the `mcap` crate.
//!
//! What we write, as rosbag2 (Jazzy) does: MCAP profile `ros2`; one schema per message type
//! named `pkg/msg/Type` with encoding `ros2msg` (the `.msg` text, then for each dependency a
//! line of 80 `=`, `MSG: pkg/Type` and its text); channels with message encoding `cdr` and
//! metadata `offered_qos_profiles` (YAML); zstd-compressed chunks with message indexes, chunk
//! indexes, statistics and CRCs; an MCAP metadata record `rosbag2` holding the bag
//! information; and `metadata.yaml` with the type description hashes (RIHS01).
//!
//! Crash safety: chunks are written as they fill and at least every `flush_interval` (the
//! recorder's parameter), so a writer killed mid-way leaves a file whose completed chunks a
//! tolerant read ([`BagReader::read`] with `tolerant`, or `survfuse bag recover`) gets back.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};

use serde_yaml_ng::Value;

use crate::msgdef;
use crate::topics::TopicQos;

mod read;
use read::{McapFile, ReadState, footer_of, read_stream, summary_of};
pub use read::{RECORD_LENGTH_LIMIT, read_mcap};

/// Bag errors; each names the file.
#[derive(Debug, thiserror::Error)]
pub enum BagError {
    /// I/O.
    #[error("{path}: {source}")]
    Io {
        /// File or folder.
        path: String,
        /// Cause.
        #[source]
        source: std::io::Error,
    },
    /// Not an MCAP file, or damaged.
    #[error("{path}: {reason}")]
    Format {
        /// File.
        path: String,
        /// What is wrong.
        reason: String,
    },
    /// A bag we cannot use (sqlite3 storage, no files, bad metadata.yaml).
    #[error("{path}: {reason}")]
    Unsupported {
        /// File or folder.
        path: String,
        /// Why.
        reason: String,
    },
    /// Writing failed.
    #[error("{path}: writing: {reason}")]
    Write {
        /// File.
        path: String,
        /// Cause.
        reason: String,
    },
}

fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> BagError + '_ {
    move |source| BagError::Io {
        path: path.display().to_string(),
        source,
    }
}

/// ROS 2's "infinite" duration as rosbag2 writes it into QoS profiles.
const INFINITE_SEC: i64 = 9_223_372_036;
const INFINITE_NSEC: i64 = 854_775_807;

/// The offered QoS profile of a topic, as a rosbag2 v9 QoS list (one publisher).
pub fn qos_profiles(q: TopicQos) -> Value {
    let inf = || {
        let mut m = serde_yaml_ng::Mapping::new();
        m.insert("sec".into(), INFINITE_SEC.into());
        m.insert("nsec".into(), INFINITE_NSEC.into());
        Value::Mapping(m)
    };
    let mut m = serde_yaml_ng::Mapping::new();
    m.insert("history".into(), "keep_last".into());
    m.insert("depth".into(), (q.depth as u64).into());
    m.insert("reliability".into(), "reliable".into());
    m.insert(
        "durability".into(),
        if q.latched {
            "transient_local"
        } else {
            "volatile"
        }
        .into(),
    );
    m.insert("deadline".into(), inf());
    m.insert("lifespan".into(), inf());
    m.insert("liveliness".into(), "automatic".into());
    m.insert("liveliness_lease_duration".into(), inf());
    m.insert("avoid_ros_namespace_conventions".into(), false.into());
    Value::Sequence(vec![Value::Mapping(m)])
}

/// A topic of a bag.
#[derive(Debug, Clone, PartialEq)]
pub struct BagTopic {
    /// Topic name.
    pub name: String,
    /// Type, `pkg/msg/Type`.
    pub type_name: String,
    /// Message encoding (`cdr`).
    pub message_encoding: String,
    /// Schema encoding (`ros2msg`, `ros2idl`), empty without a schema.
    pub schema_encoding: String,
    /// Schema text.
    pub schema: Vec<u8>,
    /// Channel metadata (`offered_qos_profiles`, …).
    pub metadata: BTreeMap<String, String>,
    /// RIHS01 type hash, empty if unknown.
    pub type_hash: String,
}

impl BagTopic {
    /// The topic of one of our message types (`Type` of `survfuse_msgs`, or `pkg/Type`).
    pub fn ours(topic: &str, type_name: &str, qos: TopicQos) -> Result<Self, BagError> {
        let full = if type_name.contains('/') {
            type_name.replace("/msg/", "/")
        } else {
            format!("survfuse_msgs/{type_name}")
        };
        let bad = |e: msgdef::MsgError| BagError::Unsupported {
            path: topic.to_string(),
            reason: e.to_string(),
        };
        let schema = msgdef::schema_text(&full).map_err(bad)?;
        let hash = msgdef::type_hash(&full).map_err(bad)?;
        let qos_yaml = serde_yaml_ng::to_string(&qos_profiles(qos)).unwrap_or_default();
        Ok(BagTopic {
            name: topic.to_string(),
            type_name: msgdef::ros2_type_name(&full),
            message_encoding: "cdr".into(),
            schema_encoding: "ros2msg".into(),
            schema: schema.into_bytes(),
            metadata: BTreeMap::from([(
                "offered_qos_profiles".to_string(),
                qos_yaml.trim_end().to_string(),
            )]),
            type_hash: hash,
        })
    }

    /// The type as `pkg/Type` (our message-definition form).
    pub fn short_type(&self) -> String {
        self.type_name.replace("/msg/", "/")
    }
}

/// Options of a bag writer.
#[derive(Debug, Clone)]
pub struct WriterOptions {
    /// Target uncompressed chunk size, bytes.
    pub chunk_size: u64,
    /// zstd level (0: the library default).
    pub compression_level: u32,
}

impl Default for WriterOptions {
    fn default() -> Self {
        WriterOptions {
            chunk_size: 1 << 20,
            compression_level: 0,
        }
    }
}

struct Channel {
    id: u16,
    topic: BagTopic,
    count: u64,
}

/// Writes a rosbag2 bag folder.
pub struct BagWriter {
    dir: PathBuf,
    file_name: String,
    path: PathBuf,
    mcap: Option<mcap::Writer<BufWriter<File>>>,
    channels: Vec<Channel>,
    by_name: BTreeMap<String, usize>,
    bounds: Option<(u64, u64)>,
    sequence: u32,
    custom: BTreeMap<String, String>,
    /// The first write error, if any.
    failed: Option<String>,
}

/// What a finished bag holds.
#[derive(Debug, Clone, PartialEq)]
pub struct BagSummary {
    /// The bag folder.
    pub dir: PathBuf,
    /// The MCAP file.
    pub file: PathBuf,
    /// Messages per topic.
    pub counts: BTreeMap<String, u64>,
    /// First and last log time, ns.
    pub bounds: Option<(u64, u64)>,
}

impl BagWriter {
    /// Creates the bag folder `dir` (it must not exist, or be empty) and its
    /// `<folder name>_0.mcap`.
    pub fn create(dir: &Path, options: &WriterOptions) -> Result<Self, BagError> {
        if dir.exists() {
            let empty = std::fs::read_dir(dir)
                .map_err(io_err(dir))?
                .next()
                .is_none();
            if !empty {
                return Err(BagError::Unsupported {
                    path: dir.display().to_string(),
                    reason: "exists and is not empty (a bag is written into a new folder)".into(),
                });
            }
        }
        std::fs::create_dir_all(dir).map_err(io_err(dir))?;
        let base = dir
            .file_name()
            .map(|n| n.to_string_lossy().to_string())
            .filter(|n| !n.is_empty())
            .unwrap_or_else(|| "bag".into());
        let file_name = format!("{base}_0.mcap");
        let path = dir.join(&file_name);
        let f = File::create(&path).map_err(io_err(&path))?;
        let w = mcap::WriteOptions::new()
            .profile("ros2")
            .library(format!("survfuse {}", env!("CARGO_PKG_VERSION")))
            .compression(Some(mcap::Compression::Zstd))
            .compression_level(options.compression_level)
            .chunk_size(Some(options.chunk_size))
            .create(BufWriter::with_capacity(1 << 20, f))
            .map_err(|e| BagError::Write {
                path: path.display().to_string(),
                reason: e.to_string(),
            })?;
        Ok(BagWriter {
            dir: dir.to_path_buf(),
            file_name,
            path,
            mcap: Some(w),
            channels: Vec::new(),
            by_name: BTreeMap::new(),
            bounds: None,
            sequence: 0,
            custom: BTreeMap::new(),
            failed: None,
        })
    }

    /// A write error, with its causes (the I/O error under mcap's: "No space left on
    /// device"); once one write has failed, later errors name that first one, the cause.
    fn werr(&mut self, e: impl std::fmt::Display) -> BagError {
        let reason = e.to_string();
        let reason = match &self.failed {
            Some(first) => format!("{first} (then: {reason})"),
            None => {
                self.failed = Some(reason.clone());
                reason
            }
        };
        BagError::Write {
            path: self.path.display().to_string(),
            reason,
        }
    }

    fn mcap_err(&mut self, e: mcap::McapError) -> BagError {
        let mut text = e.to_string();
        let mut cause = std::error::Error::source(&e);
        while let Some(c) = cause {
            text.push_str(": ");
            text.push_str(&c.to_string());
            cause = c.source();
        }
        self.werr(text)
    }

    /// Adds a topic; returns its handle for [`BagWriter::write`]. Adding a topic again
    /// returns the same handle.
    pub fn add_topic(&mut self, topic: BagTopic) -> Result<usize, BagError> {
        if let Some(&i) = self.by_name.get(&topic.name) {
            return Ok(i);
        }
        let w = self.mcap.as_mut().ok_or_else(|| BagError::Write {
            path: String::new(),
            reason: "finished".into(),
        })?;
        let schema_id = if topic.schema_encoding.is_empty() {
            Ok(0)
        } else {
            w.add_schema(&topic.type_name, &topic.schema_encoding, &topic.schema)
        };
        let id = schema_id.and_then(|sid| {
            w.add_channel(sid, &topic.name, &topic.message_encoding, &topic.metadata)
        });
        let id = id.map_err(|e| self.mcap_err(e))?;
        self.by_name.insert(topic.name.clone(), self.channels.len());
        self.channels.push(Channel {
            id,
            topic,
            count: 0,
        });
        Ok(self.channels.len() - 1)
    }

    /// Writes one serialized message on topic handle `topic`.
    pub fn write(
        &mut self,
        topic: usize,
        log_time_ns: u64,
        publish_time_ns: u64,
        data: &[u8],
    ) -> Result<(), BagError> {
        let Some(c) = self.channels.get_mut(topic) else {
            return Err(BagError::Write {
                path: self.path.display().to_string(),
                reason: format!("no topic handle {topic}"),
            });
        };
        c.count += 1;
        let header = mcap::records::MessageHeader {
            channel_id: c.id,
            sequence: self.sequence,
            log_time: log_time_ns,
            publish_time: publish_time_ns,
        };
        self.sequence = self.sequence.wrapping_add(1);
        self.bounds = Some(match self.bounds {
            None => (log_time_ns, log_time_ns),
            Some((a, b)) => (a.min(log_time_ns), b.max(log_time_ns)),
        });
        let r = match self.mcap.as_mut() {
            Some(w) => w.write_to_known_channel(&header, data),
            None => return Err(self.werr("finished")),
        };
        r.map_err(|e| self.mcap_err(e))
    }

    /// Ends the current chunk and pushes it to the file (a crash after this loses nothing
    /// written before).
    pub fn flush(&mut self) -> Result<(), BagError> {
        let r = match self.mcap.as_mut() {
            Some(w) => w.flush(),
            None => return Ok(()),
        };
        r.map_err(|e| self.mcap_err(e))
    }

    /// Sets an entry of the bag's `custom_data` (metadata.yaml), such as the parameters the
    /// recording was made with.
    pub fn set_custom(&mut self, key: &str, value: &str) {
        self.custom.insert(key.to_string(), value.to_string());
    }

    /// Messages written so far.
    pub fn message_count(&self) -> u64 {
        self.channels.iter().map(|c| c.count).sum()
    }

    fn info(&self) -> Value {
        let (start, end) = self.bounds.unwrap_or((0, 0));
        let duration = end - start;
        let total = self.message_count();
        let topics: Vec<Value> = self
            .channels
            .iter()
            .map(|c| {
                let qos = c
                    .topic
                    .metadata
                    .get("offered_qos_profiles")
                    .and_then(|t| serde_yaml_ng::from_str::<Value>(t).ok())
                    .filter(|v| v.is_sequence())
                    .unwrap_or(Value::Sequence(Vec::new()));
                yaml_map(vec![
                    (
                        "topic_metadata",
                        yaml_map(vec![
                            ("name", c.topic.name.clone().into()),
                            ("type", c.topic.type_name.clone().into()),
                            (
                                "serialization_format",
                                c.topic.message_encoding.clone().into(),
                            ),
                            ("offered_qos_profiles", qos),
                            ("type_description_hash", c.topic.type_hash.clone().into()),
                        ]),
                    ),
                    ("message_count", c.count.into()),
                ])
            })
            .collect();
        let start_v = || yaml_map(vec![("nanoseconds_since_epoch", start.into())]);
        let dur_v = || yaml_map(vec![("nanoseconds", duration.into())]);
        yaml_map(vec![
            ("version", 9u64.into()),
            ("storage_identifier", "mcap".into()),
            ("duration", dur_v()),
            ("starting_time", start_v()),
            ("message_count", total.into()),
            ("topics_with_message_count", Value::Sequence(topics)),
            ("compression_format", "".into()),
            ("compression_mode", "".into()),
            (
                "relative_file_paths",
                Value::Sequence(vec![self.file_name.clone().into()]),
            ),
            (
                "files",
                Value::Sequence(vec![yaml_map(vec![
                    ("path", self.file_name.clone().into()),
                    ("starting_time", start_v()),
                    ("duration", dur_v()),
                    ("message_count", total.into()),
                ])]),
            ),
            (
                "custom_data",
                if self.custom.is_empty() {
                    Value::Null
                } else {
                    Value::Mapping(
                        self.custom
                            .iter()
                            .map(|(k, v)| (Value::from(k.as_str()), Value::from(v.as_str())))
                            .collect(),
                    )
                },
            ),
            ("ros_distro", "survfuse".into()),
        ])
    }

    /// Finishes the MCAP file (summary, footer) and writes `metadata.yaml`.
    pub fn finish(mut self) -> Result<BagSummary, BagError> {
        let info = self.info();
        let info_text = serde_yaml_ng::to_string(&info).map_err(|e| self.werr(e))?;
        let Some(mut w) = self.mcap.take() else {
            return Err(self.werr("finished twice"));
        };
        let r = w
            .write_metadata(&mcap::records::Metadata {
                name: "rosbag2".into(),
                metadata: BTreeMap::from([
                    ("serialized_metadata".to_string(), info_text.clone()),
                    ("ROS_DISTRO".to_string(), "survfuse".to_string()),
                ]),
            })
            .and_then(|_| w.finish().map(|_| ()));
        r.map_err(|e| self.mcap_err(e))?;
        drop(w);
        let doc = yaml_map(vec![("rosbag2_bagfile_information", info)]);
        let text = serde_yaml_ng::to_string(&doc).map_err(|e| self.werr(e))?;
        let meta = self.dir.join("metadata.yaml");
        let tmp = self.dir.join("metadata.yaml.tmp");
        std::fs::write(&tmp, text).map_err(io_err(&tmp))?;
        std::fs::rename(&tmp, &meta).map_err(io_err(&meta))?;
        Ok(BagSummary {
            dir: self.dir.clone(),
            file: self.path.clone(),
            counts: self
                .channels
                .iter()
                .map(|c| (c.topic.name.clone(), c.count))
                .collect(),
            bounds: self.bounds,
        })
    }
}

fn yaml_map(entries: Vec<(&str, Value)>) -> Value {
    let mut m = serde_yaml_ng::Mapping::new();
    for (k, v) in entries {
        m.insert(k.into(), v);
    }
    Value::Mapping(m)
}

/// One message read from a bag.
#[derive(Debug, Clone, PartialEq)]
pub struct BagMessage {
    /// Index into the reader's topics.
    pub topic: usize,
    /// Log (receive) time, ns since the epoch.
    pub log_time_ns: u64,
    /// Publish time, ns.
    pub publish_time_ns: u64,
    /// The serialized message (CDR with its encapsulation header).
    pub data: Vec<u8>,
}

/// How a read ended.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ReadSummary {
    /// Messages delivered.
    pub messages: u64,
    /// Set when a tolerant read met damage: where and why (the first place).
    pub damaged: Option<String>,
    /// Damaged chunks a tolerant read skipped (the chunks after them were read).
    pub skipped_chunks: u64,
}

/// Reads a bag: a rosbag2 folder (with or without `metadata.yaml`) or a bare `.mcap` file.
#[derive(Debug, Clone)]
pub struct BagReader {
    /// What was opened.
    pub path: PathBuf,
    /// The MCAP files, in order.
    pub files: Vec<PathBuf>,
    /// Message counts per topic from `metadata.yaml`, when there is one.
    pub metadata_counts: Option<BTreeMap<String, u64>>,
    /// `custom_data` of `metadata.yaml` (survfuse records its reference point and date there).
    pub custom_data: BTreeMap<String, String>,
}

impl BagReader {
    /// Opens `path`; checks what it can without reading the messages.
    pub fn open(path: &Path) -> Result<Self, BagError> {
        let p = path.display().to_string();
        let meta = std::fs::metadata(path).map_err(io_err(path))?;
        if meta.is_file() {
            return Ok(BagReader {
                path: path.to_path_buf(),
                files: vec![path.to_path_buf()],
                metadata_counts: None,
                custom_data: BTreeMap::new(),
            });
        }
        let yaml = path.join("metadata.yaml");
        if yaml.exists() {
            let text = std::fs::read_to_string(&yaml).map_err(io_err(&yaml))?;
            let bad = |reason: String| BagError::Unsupported {
                path: yaml.display().to_string(),
                reason,
            };
            // a damaged metadata.yaml does not make the messages unreadable
            let hint = "; its .mcap files can still be read by naming one of them";

            let v: Value =
                serde_yaml_ng::from_str(&text).map_err(|e| bad(format!("not YAML: {e}{hint}")))?;
            let info = v
                .get("rosbag2_bagfile_information")
                .ok_or_else(|| bad(format!("no rosbag2_bagfile_information{hint}")))?;
            let storage = info
                .get("storage_identifier")
                .and_then(Value::as_str)
                .unwrap_or("");
            if storage != "mcap" {
                return Err(bad(format!(
                    "storage '{storage}': only mcap bags are read (convert with `ros2 bag convert`)"
                )));
            }
            let files: Vec<PathBuf> = info
                .get("relative_file_paths")
                .and_then(Value::as_sequence)
                .map(|s| {
                    s.iter()
                        .filter_map(Value::as_str)
                        .map(|f| path.join(Path::new(f).file_name().unwrap_or_default()))
                        .collect()
                })
                .unwrap_or_default();
            if files.is_empty() {
                return Err(bad(format!("relative_file_paths lists no file{hint}")));
            }
            for f in &files {
                if !f.exists() {
                    return Err(bad(format!(
                        "lists {}, which is missing{hint}",
                        f.display()
                    )));
                }
            }
            let counts = info
                .get("topics_with_message_count")
                .and_then(Value::as_sequence)
                .map(|s| {
                    s.iter()
                        .filter_map(|t| {
                            Some((
                                t.get("topic_metadata")?.get("name")?.as_str()?.to_string(),
                                t.get("message_count")?.as_u64()?,
                            ))
                        })
                        .collect()
                });
            let custom_data = info
                .get("custom_data")
                .and_then(Value::as_mapping)
                .map(|m| {
                    m.iter()
                        .filter_map(|(k, v)| {
                            let v = match v {
                                Value::String(s) => s.clone(),
                                Value::Number(n) => n.to_string(),
                                Value::Bool(b) => b.to_string(),
                                _ => return None,
                            };
                            Some((k.as_str()?.to_string(), v))
                        })
                        .collect()
                })
                .unwrap_or_default();
            return Ok(BagReader {
                path: path.to_path_buf(),
                files,
                metadata_counts: counts,
                custom_data,
            });
        }
        let mut files: Vec<PathBuf> = std::fs::read_dir(path)
            .map_err(io_err(path))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|f| f.extension().is_some_and(|x| x == "mcap"))
            .collect();
        files.sort();
        if files.is_empty() {
            return Err(BagError::Unsupported {
                path: p,
                reason: "a folder with neither metadata.yaml nor .mcap files".into(),
            });
        }
        Ok(BagReader {
            path: path.to_path_buf(),
            files,
            metadata_counts: None,
            custom_data: BTreeMap::new(),
        })
    }

    /// Reads every message in order, calling `each(topics, message)` (`topics` grows as
    /// channels appear). Strict: any damage is an error. Tolerant: a damaged chunk (bad CRC,
    /// undecodable) is skipped and reading goes on with the next one; reading stops where the
    /// file's record structure itself is broken (a record cut short by a crash, a length
    /// field that is not a record's). Either way the summary says where and why.
    ///
    /// The files are streamed ([`read_mcap`]): memory is bounded by the largest chunk, not by
    /// the size of the bag.
    pub fn read(
        &self,
        tolerant: bool,
        mut each: impl FnMut(&[BagTopic], BagMessage) -> ControlFlow<()>,
    ) -> Result<ReadSummary, BagError> {
        let mut state = ReadState::default();
        for f in &self.files {
            let fp = f.display().to_string();
            let mut file = File::open(f).map_err(io_err(f))?;
            let len = file.metadata().map_err(io_err(f))?.len();
            let Some(footer) = footer_of(&mut file, len).map_err(io_err(f))? else {
                return Err(BagError::Format {
                    path: fp,
                    reason: "not an MCAP file (bad magic)".into(),
                });
            };
            let summary = match &footer {
                Some(footer) => summary_of(&mut file, len, footer).map_err(io_err(f))?,
                None => Vec::new(),
            };
            let src = std::io::BufReader::with_capacity(1 << 16, file);
            let file = McapFile {
                name: &fp,
                len,
                complete: footer.is_some(),
                summary: &summary,
            };
            let flow = read_stream(src, &file, tolerant, &mut state, &mut each)?;
            if flow.is_break() {
                break;
            }
        }
        Ok(state.summary)
    }

    /// The topics and their message counts (reads the whole bag).
    pub fn topics(&self, tolerant: bool) -> Result<(Vec<BagTopic>, Vec<u64>), BagError> {
        let mut out = Vec::new();
        let mut counts: Vec<u64> = Vec::new();
        self.read(tolerant, |t, m| {
            if out.len() < t.len() {
                out = t.to_vec();
            }
            if counts.len() <= m.topic {
                counts.resize(m.topic + 1, 0);
            }
            counts[m.topic] += 1;
            ControlFlow::Continue(())
        })?;
        counts.resize(out.len(), 0);
        Ok((out, counts))
    }
}

/// Copies what can be read from a damaged bag `input` into a new bag folder `output`.
pub fn recover(input: &Path, output: &Path) -> Result<(BagSummary, ReadSummary), BagError> {
    let reader = BagReader::open(input)?;
    let mut writer = BagWriter::create(output, &WriterOptions::default())?;
    let mut handles: Vec<usize> = Vec::new();
    let mut failed: Option<BagError> = None;
    let read = reader.read(true, |topics, m| {
        while handles.len() < topics.len() {
            match writer.add_topic(topics[handles.len()].clone()) {
                Ok(h) => handles.push(h),
                Err(e) => {
                    failed = Some(e);
                    return ControlFlow::Break(());
                }
            }
        }
        if let Err(e) = writer.write(handles[m.topic], m.log_time_ns, m.publish_time_ns, &m.data) {
            failed = Some(e);
            return ControlFlow::Break(());
        }
        ControlFlow::Continue(())
    })?;
    if let Some(e) = failed {
        return Err(e);
    }
    Ok((writer.finish()?, read))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cdr;
    use crate::msg::{AsterixPacket, Header, Time};
    use crate::topics;

    fn packet(i: u32) -> AsterixPacket {
        AsterixPacket {
            header: Header {
                stamp: Time {
                    sec: 1_772_409_600 + i as i32,
                    nanosec: 0,
                },
                frame_id: String::new(),
            },
            source: "t".into(),
            sequence: i.into(),
            data: vec![34, 0, 3],
        }
    }

    fn write_bag(dir: &Path, n: u32, chunk: u64) -> BagSummary {
        let mut w = BagWriter::create(
            dir,
            &WriterOptions {
                chunk_size: chunk,
                ..Default::default()
            },
        )
        .unwrap();
        let t = w
            .add_topic(
                BagTopic::ours(
                    topics::PACKETS,
                    "AsterixPacket",
                    topics::qos_of(topics::PACKETS),
                )
                .unwrap(),
            )
            .unwrap();
        for i in 0..n {
            let b = cdr::encode(&packet(i)).unwrap();
            let ns = (1_772_409_600 + u64::from(i)) * 1_000_000_000;
            w.write(t, ns, ns, &b).unwrap();
        }
        w.finish().unwrap()
    }

    #[test]
    fn writes_and_reads_back() {
        let d = std::env::temp_dir().join(format!("survfuse-bag-unit-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        let s = write_bag(&d.join("b"), 500, 4096);
        assert_eq!(s.counts[topics::PACKETS], 500);
        let r = BagReader::open(&d.join("b")).unwrap();
        assert_eq!(r.metadata_counts.as_ref().unwrap()[topics::PACKETS], 500);
        let mut got = Vec::new();
        let sum = r
            .read(false, |t, m| {
                assert_eq!(t[m.topic].type_name, "survfuse_msgs/msg/AsterixPacket");
                got.push(cdr::decode::<AsterixPacket>(&m.data).unwrap());
                ControlFlow::Continue(())
            })
            .unwrap();
        assert_eq!(sum.messages, 500);
        assert_eq!(got[123], packet(123));
        // the bare file reads the same
        assert_eq!(
            BagReader::open(&s.file).unwrap().topics(false).unwrap().1,
            vec![500]
        );
        // cut short: strict read refuses, tolerant read gets the complete chunks
        let bytes = std::fs::read(&s.file).unwrap();
        let cut = d.join("cut.mcap");
        std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
        let r = BagReader::open(&cut).unwrap();
        let e = r.read(false, |_, _| ControlFlow::Continue(())).unwrap_err();
        assert!(e.to_string().contains("incomplete MCAP file"), "{e}");
        let mut n = 0u32;
        let sum = r
            .read(true, |_, m| {
                assert_eq!(cdr::decode::<AsterixPacket>(&m.data).unwrap(), packet(n));
                n += 1;
                ControlFlow::Continue(())
            })
            .unwrap();
        assert!(sum.damaged.is_some());
        assert!(n > 100 && n < 500, "{n}");
        // not an MCAP file at all
        let junk = d.join("junk.mcap");
        std::fs::write(&junk, b"PK\x03\x04 not a bag").unwrap();
        let e = BagReader::open(&junk)
            .unwrap()
            .read(true, |_, _| ControlFlow::Continue(()))
            .unwrap_err();
        assert!(e.to_string().contains("not an MCAP file"), "{e}");
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn refuses_a_non_empty_folder_and_sqlite_bags() {
        let d = std::env::temp_dir().join(format!("survfuse-bag-unit2-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        std::fs::write(d.join("x"), b"x").unwrap();
        assert!(BagWriter::create(&d, &WriterOptions::default()).is_err());
        std::fs::write(
            d.join("metadata.yaml"),
            "rosbag2_bagfile_information:\n  version: 5\n  storage_identifier: sqlite3\n",
        )
        .unwrap();
        let e = BagReader::open(&d).unwrap_err();
        assert!(e.to_string().contains("only mcap"), "{e}");
        let _ = std::fs::remove_dir_all(&d);
    }
}
