//! Where ASTERIX bytes come from: raw files of concatenated blocks, pcap/pcapng captures, and
//! live UDP. Each source yields datagrams — (receive time, source address, payload) — to a
//! callback; the codec then decodes each payload.
//!
//! Raw files are framed here, block by block, so that one corrupt LEN loses only the bytes
//! up to the next plausible block (resynchronisation), not the rest of the file.
//!
//! ```no_run
//! use std::ops::ControlFlow;
//! use survfuse_asterix::source::{open, SourceOptions};
//! let mut src = open("recording.pcap", &SourceOptions::default()).unwrap();
//! let stats = src.run(&mut |d| {
//!     println!("{} bytes at {:?}", d.payload.len(), d.receive_time_s);
//!     ControlFlow::Continue(())
//! }).unwrap();
//! println!("{} datagrams", stats.datagrams);
//! ```

pub mod framed;
pub mod lines;
mod pcap;
mod raw;
mod udp;
mod window;

use std::collections::BTreeMap;
use std::net::SocketAddr;
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};

pub use framed::{Detection, FileFraming, Framing, PayloadFraming};
pub use lines::{Lines, line_name};
pub use pcap::{PcapSource, ethernet_udp as pcap_udp_of_ethernet};
pub use raw::RawFileSource;
pub use udp::{Ipv4Net, UdpSource, UdpSpec, interface_ipv4, set_multicast_if};

/// One datagram handed out by a source.
#[derive(Debug, Clone, Copy)]
pub struct DatagramRef<'a> {
    /// The line it came in on, when several inputs are read as one ([`Lines`]); 0 otherwise.
    pub line: usize,
    /// 0-based index of the datagram (pcap packet, raw block, UDP datagram).
    pub index: u64,
    /// Offset in the file of the payload's first byte, for file sources.
    pub file_offset: Option<u64>,
    /// Receive (capture) time, seconds since the Unix epoch, when the source knows it.
    pub receive_time_s: Option<f64>,
    /// Time of day the recording framing stamped the frame with (FINAL, GPS), seconds.
    pub recorded_time_of_day_s: Option<f64>,
    /// Sender address, when known.
    pub source: Option<SocketAddr>,
    /// Destination address, when known.
    pub destination: Option<SocketAddr>,
    /// The ASTERIX bytes.
    pub payload: &'a [u8],
}

/// A problem a source met: what and where. The source skipped the affected bytes.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SourceIssue {
    /// Kind, for counting: `resync`, `truncated`, `non_udp`, `fragment`, …
    pub kind: &'static str,
    /// Human-readable text naming the place.
    pub message: String,
}

/// Counters of a source run.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct SourceStats {
    /// Datagrams handed out.
    pub datagrams: u64,
    /// Payload bytes handed out.
    pub bytes: u64,
    /// Input bytes skipped (resynchronisation, truncated tails, unusable packets).
    pub skipped_bytes: u64,
    /// Packets or frames that were not usable ASTERIX/UDP, by kind.
    pub skipped: BTreeMap<&'static str, u64>,
    /// The first issues, with their place (at most [`SourceStats::MAX_ISSUES`] kept).
    pub issues: Vec<SourceIssue>,
    /// Issues in all, including the ones not kept.
    pub issue_count: u64,
    /// The input's framing and why it was chosen (files), for summaries.
    pub framing: String,
    /// Datagrams by payload framing (`plain`, `oradis`) for captures and live UDP.
    pub payload_framings: BTreeMap<&'static str, u64>,
    /// True when the framing was to be detected and none fitted (the input was then read as
    /// plain blocks with resynchronisation).
    pub framing_unknown: bool,
}

impl SourceStats {
    /// How many issues are kept verbatim.
    pub const MAX_ISSUES: usize = 100;

    pub(crate) fn issue(&mut self, kind: &'static str, message: String) {
        *self.skipped.entry(kind).or_default() += 1;
        self.issue_count += 1;
        if self.issues.len() < Self::MAX_ISSUES {
            self.issues.push(SourceIssue { kind, message });
        }
    }

    /// Whether any input was lost (skipped bytes or unusable packets other than the ones
    /// deliberately filtered out).
    pub fn lost_data(&self) -> bool {
        self.skipped_bytes > 0
            || self
                .skipped
                .iter()
                .any(|(k, n)| *n > 0 && !k.starts_with("filtered"))
    }
}

/// Errors that stop a source.
#[derive(Debug, thiserror::Error)]
pub enum SourceError {
    /// The file could not be read.
    #[error("{path}: {source}")]
    Io {
        /// File.
        path: PathBuf,
        /// Cause.
        #[source]
        source: std::io::Error,
    },
    /// The capture's global header is unusable.
    #[error("{path}: not a readable capture: {reason}")]
    BadCapture {
        /// File.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// Socket errors.
    #[error("UDP {addr}: {source}")]
    Socket {
        /// Address.
        addr: String,
        /// Cause.
        #[source]
        source: std::io::Error,
    },
    /// A malformed input specification.
    #[error("bad input '{input}': {reason}")]
    BadSpec {
        /// The specification given.
        input: String,
        /// What is wrong.
        reason: String,
    },
}

/// Options shared by the sources.
#[derive(Debug, Clone, Default)]
pub struct SourceOptions {
    /// Keep only UDP datagrams to this destination port (pcap).
    pub port: Option<u16>,
    /// For live UDP: stop after this long without data (None: run until stopped).
    pub idle_timeout_s: Option<f64>,
    /// The framing (default: detected from the content).
    pub framing: Framing,
    /// Live UDP: senders taken besides those the address's `allow=` names (empty: all).
    pub allow_from: Vec<Ipv4Net>,
}

impl SourceOptions {
    /// The payload framing UDP datagrams are read with: forced by `oradis`/`raw`, else
    /// detected per datagram.
    pub fn payload_framing(&self) -> Option<PayloadFraming> {
        match self.framing {
            Framing::Oradis => Some(PayloadFraming::Oradis),
            Framing::Raw => Some(PayloadFraming::Plain),
            _ => None,
        }
    }
}

/// A source of datagrams.
pub trait DatagramSource: Send {
    /// The input's name (file path or UDP address) for messages.
    fn name(&self) -> &str;
    /// Total size in bytes when known (files), for progress bars.
    fn size_hint(&self) -> Option<u64> {
        None
    }
    /// Whether the source is live (a socket): its datagrams come in real time, and several
    /// lines of it are taken as they arrive rather than merged by time.
    fn is_live(&self) -> bool {
        false
    }
    /// Hands every datagram to `f` until the input ends or `f` breaks.
    /// `progress` (if any) gets the bytes consumed so far.
    fn run(
        &mut self,
        f: &mut dyn FnMut(DatagramRef<'_>) -> ControlFlow<()>,
    ) -> Result<SourceStats, SourceError>;
}

/// The kind of a file, from its first bytes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FileKind {
    /// Classic libpcap.
    Pcap,
    /// pcapng.
    PcapNg,
    /// Raw concatenated ASTERIX blocks.
    Raw,
}

/// Detects pcap, pcapng or raw from the magic number.
pub fn detect(head: &[u8]) -> FileKind {
    match head {
        [0xD4, 0xC3, 0xB2, 0xA1, ..]
        | [0xA1, 0xB2, 0xC3, 0xD4, ..]
        | [0x4D, 0x3C, 0xB2, 0xA1, ..]
        | [0xA1, 0xB2, 0x3C, 0x4D, ..] => FileKind::Pcap,
        [0x0A, 0x0D, 0x0D, 0x0A, ..] => FileKind::PcapNg,
        _ => FileKind::Raw,
    }
}

/// Opens `input`: `udp://ADDR:PORT[?iface=NAME_OR_ADDR]`, or a file path (pcap, pcapng or
/// raw ASTERIX, detected from the content).
pub fn open(input: &str, options: &SourceOptions) -> Result<Box<dyn DatagramSource>, SourceError> {
    if let Some(rest) = input.strip_prefix("udp://") {
        let mut spec = UdpSpec::parse(rest).map_err(|reason| SourceError::BadSpec {
            input: input.to_string(),
            reason,
        })?;
        spec.allow.extend(options.allow_from.iter().copied());
        if matches!(
            options.framing,
            Framing::Final | Framing::Gps | Framing::Pcap
        ) {
            return Err(SourceError::BadSpec {
                input: input.to_string(),
                reason: format!(
                    "framing {} is a file format; live UDP takes auto, raw or oradis",
                    options.framing
                ),
            });
        }
        return Ok(Box::new(
            UdpSource::bind(spec, options.idle_timeout_s)?
                .with_payload_framing(options.payload_framing()),
        ));
    }
    if !options.allow_from.is_empty() {
        return Err(SourceError::BadSpec {
            input: input.to_string(),
            reason: "a sender allow-list is for live UDP input (udp://…)".into(),
        });
    }
    open_file(Path::new(input), options)
}

/// Opens a file source: a capture (pcap, pcapng) from its magic number, else a file of data
/// blocks in the framing of `options` or, by default, the one detected from its first bytes
/// ([`framed::detect`]); the file is then read as a stream (memory does not grow with its
/// length).
pub fn open_file(
    path: &Path,
    options: &SourceOptions,
) -> Result<Box<dyn DatagramSource>, SourceError> {
    let io = |source| SourceError::Io {
        path: path.to_path_buf(),
        source,
    };
    let mut file = std::fs::File::open(path).map_err(io)?;
    let size = file.metadata().ok().map(|m| m.len());
    let mut head = vec![0u8; DETECT_BYTES];
    let n = read_head(&mut file, &mut head).map_err(io)?;
    head.truncate(n);
    let eof = n < DETECT_BYTES;
    let kind = detect(&head);
    let name = path.display().to_string();
    let capture = matches!(kind, FileKind::Pcap | FileKind::PcapNg);
    let (file_framing, note, recognised) = match (options.framing, capture) {
        (Framing::Pcap, false) => {
            return Err(SourceError::BadCapture {
                path: path.to_path_buf(),
                reason: "--framing pcap given, but the file has no pcap or pcapng magic number"
                    .into(),
            });
        }
        (Framing::Final | Framing::Gps, true) => {
            return Err(SourceError::BadSpec {
                input: name,
                reason: format!(
                    "framing {} is a recording file format, but this file is a capture (use auto, pcap, or oradis for ORADIS inside the UDP payloads)",
                    options.framing
                ),
            });
        }
        (Framing::Auto | Framing::Pcap | Framing::Oradis, true) => (None, String::new(), true),
        (Framing::Raw | Framing::Final | Framing::Gps | Framing::Oradis, _) => {
            let ff = match options.framing {
                Framing::Final => FileFraming::Final,
                Framing::Gps => FileFraming::Gps,
                Framing::Oradis => FileFraming::Oradis,
                _ => FileFraming::Raw,
            };
            let note = format!("{} (--framing {})", ff.describe(), options.framing);
            (Some(ff), note, true)
        }
        (Framing::Auto, false) => {
            let d = framed::detect(&head, eof);
            (
                Some(d.framing),
                format!("detected {}", d.reason),
                d.recognised,
            )
        }
    };
    let reader: Box<dyn std::io::Read + Send> =
        Box::new(std::io::Read::chain(std::io::Cursor::new(head), file));
    Ok(match file_framing {
        None => Box::new(PcapSource::new(
            &name,
            reader,
            size,
            options.port,
            options.payload_framing(),
        )?),
        Some(ff) => Box::new(RawFileSource::with_framing(
            &name, reader, size, ff, note, recognised,
        )),
    })
}

/// Bytes of a file's start that framing detection looks at.
const DETECT_BYTES: usize = 256 << 10;

/// Reads up to `buf.len()` bytes (fewer only at the end of the input).
fn read_head(r: &mut impl std::io::Read, buf: &mut [u8]) -> std::io::Result<usize> {
    let mut n = 0;
    while n < buf.len() {
        match r.read(&mut buf[n..]) {
            Ok(0) => break,
            Ok(k) => n += k,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            Err(e) => return Err(e),
        }
    }
    Ok(n)
}
