//! Files of ASTERIX data blocks — plain (`.ast`, `.raw`, `.bin`) or in a recording framing
//! (FINAL, GPS, ORADIS: [`super::framed`]) — read as a stream through a sliding window, frame
//! by frame, with resynchronisation after a corrupt frame or block header.

use std::io::Read;
use std::ops::ControlFlow;

use super::framed::{FileFraming, FrameAt, chain, frame_at};
use super::window::Window;
use super::{DatagramRef, DatagramSource, SourceError, SourceStats};

/// The longest frame: a block (LEN ≤ 65 535) and its framing, or two of them (what
/// resynchronisation looks at past a candidate position).
const MAX_FRAME: usize = 2 * (65_536 + 16);
/// Bytes kept ahead of the read position: a whole frame beyond any position
/// resynchronisation looks at.
const LOOKAHEAD: usize = 2 * MAX_FRAME;

/// A file of data blocks read as a stream; each frame's payload (for plain files, each data
/// block) is handed out as one datagram.
pub struct RawFileSource {
    name: String,
    window: Window,
    size: Option<u64>,
    framing: FileFraming,
    framing_note: String,
    recognised: bool,
}

impl RawFileSource {
    /// A source over `reader`, named `name` in messages; `size` (if known) feeds progress.
    pub fn new(name: &str, reader: Box<dyn Read + Send>, size: Option<u64>) -> Self {
        Self::with_framing(
            name,
            reader,
            size,
            FileFraming::Raw,
            FileFraming::Raw.describe().to_string(),
            true,
        )
    }

    /// A source over `reader` in `framing`; `note` (what the framing is and why it was
    /// chosen) goes into the run's [`SourceStats::framing`].
    pub fn with_framing(
        name: &str,
        reader: Box<dyn Read + Send>,
        size: Option<u64>,
        framing: FileFraming,
        note: String,
        recognised: bool,
    ) -> Self {
        RawFileSource {
            name: name.to_string(),
            window: Window::new(reader),
            size,
            framing,
            framing_note: note,
            recognised,
        }
    }

    /// A source over bytes already in memory.
    pub fn from_bytes(name: &str, data: Vec<u8>) -> Self {
        let size = Some(data.len() as u64);
        Self::new(name, Box::new(std::io::Cursor::new(data)), size)
    }
}

impl DatagramSource for RawFileSource {
    fn name(&self) -> &str {
        &self.name
    }

    fn size_hint(&self) -> Option<u64> {
        self.size
    }

    fn run(
        &mut self,
        f: &mut dyn FnMut(DatagramRef<'_>) -> ControlFlow<()>,
    ) -> Result<SourceStats, SourceError> {
        let mut stats = SourceStats {
            framing: self.framing_note.clone(),
            framing_unknown: !self.recognised,
            ..SourceStats::default()
        };
        let io = |source| SourceError::Io {
            path: self.name.clone().into(),
            source,
        };
        let framing = self.framing;
        let w = &mut self.window;
        let mut index = 0u64;
        let header = framing.file_header();
        if header > 0 {
            w.fill(header).map_err(io)?;
            let n = w.data().len().min(header);
            if n < header {
                stats.issue(
                    "truncated",
                    format!(
                        "{}: {n} bytes, fewer than the {header}-byte file header of {}",
                        self.name,
                        framing.describe()
                    ),
                );
                stats.skipped_bytes += n as u64;
            }
            w.consume(n);
        }
        loop {
            w.fill(LOOKAHEAD).map_err(io)?;
            let rest = w.data();
            if rest.is_empty() {
                break;
            }
            let pos = w.offset();
            let reason = match frame_at(framing, rest) {
                FrameAt::Frame(fr) => {
                    let d = DatagramRef {
                        line: 0,
                        index,
                        file_offset: Some(pos + fr.header as u64),
                        receive_time_s: None,
                        recorded_time_of_day_s: fr.time_of_day_s,
                        source: None,
                        destination: None,
                        payload: &rest[fr.header..fr.header + fr.payload],
                    };
                    index += 1;
                    stats.datagrams += 1;
                    stats.bytes += fr.payload as u64;
                    let flow = f(d);
                    w.consume(fr.len());
                    if flow.is_break() {
                        break;
                    }
                    continue;
                }
                FrameAt::NeedMore(n) => format!(
                    "{} bytes left, fewer than the {n} the {} there needs",
                    rest.len(),
                    frame_name(framing)
                ),
                FrameAt::Invalid(why) => why.to_string(),
            };
            // Corrupt or truncated frame: look for the next plausible one, a window at a
            // time (a position is only judged with a whole frame's worth of bytes after it).
            let mut skipped = 1u64;
            w.consume(1);
            let found = loop {
                w.fill(LOOKAHEAD).map_err(io)?;
                let data = w.data();
                let eof = w.eof();
                let limit = if eof {
                    data.len()
                } else {
                    data.len().saturating_sub(MAX_FRAME).max(1)
                };
                if let Some(p) =
                    (0..limit.min(data.len())).find(|&p| resumes(framing, &data[p..], eof))
                {
                    skipped += p as u64;
                    w.consume(p);
                    break true;
                }
                let n = limit.min(data.len());
                skipped += n as u64;
                w.consume(n);
                if w.eof() && w.data().is_empty() {
                    break false;
                }
            };
            stats.issue(
                if found { "resync" } else { "truncated" },
                format!(
                    "{}: byte {pos}: {reason}; skipped {skipped} bytes{}",
                    self.name,
                    if found {
                        format!(" to the next plausible {}", frame_name(framing))
                    } else {
                        " to the end".to_string()
                    }
                ),
            );
            stats.skipped_bytes += skipped;
        }
        Ok(stats)
    }
}

fn frame_name(framing: FileFraming) -> &'static str {
    match framing {
        FileFraming::Raw => "data block",
        FileFraming::Final => "FINAL frame",
        FileFraming::Gps => "GPS frame",
        FileFraming::Oradis => "ORADIS frame",
    }
}

/// Whether reading may resume at the start of `data`: a frame whose payload is whole data
/// blocks, at least one of a category the codec knows and all of those parsing (for plain
/// blocks: [`super::framed::plausible_block`]); a frame of unknown categories only when the next one
/// follows it, or the input ends with it.
fn resumes(framing: FileFraming, data: &[u8], eof: bool) -> bool {
    if framing == FileFraming::Raw {
        return super::framed::plausible_block(data).is_some();
    }
    let FrameAt::Frame(fr) = frame_at(framing, data) else {
        return false;
    };
    let c = chain(&data[fr.header..fr.header + fr.payload]);
    if !c.is_clean() {
        return false;
    }
    if c.good > 0 {
        return true;
    }
    let next = &data[fr.len()..];
    if next.is_empty() {
        return eof;
    }
    match frame_at(framing, next) {
        FrameAt::Frame(n) => chain(&next[n.header..n.header + n.payload]).is_clean(),
        FrameAt::NeedMore(_) => eof,
        FrameAt::Invalid(_) => false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn collect(data: Vec<u8>) -> (Vec<(u64, Vec<u8>)>, SourceStats) {
        let mut src = RawFileSource::from_bytes("t", data);
        let mut out = Vec::new();
        let stats = src
            .run(&mut |d| {
                out.push((d.file_offset.unwrap_or(0), d.payload.to_vec()));
                ControlFlow::Continue(())
            })
            .unwrap();
        (out, stats)
    }

    #[test]
    fn resyncs_after_corrupt_len() {
        let good = vec![34u8, 0, 7, 0xC0, 1, 2, 1];
        let mut data = good.clone();
        data.extend_from_slice(&[48, 0xFF, 0xFF, 0, 0]); // LEN far too large
        data.extend_from_slice(&good);
        let (blocks, stats) = collect(data);
        assert_eq!(blocks.len(), 2);
        assert_eq!(blocks[1].0, 12);
        assert_eq!(stats.skipped_bytes, 5);
        assert_eq!(stats.skipped.get("resync"), Some(&1));
    }

    #[test]
    fn truncated_tail_is_counted() {
        let mut data = vec![34u8, 0, 7, 0xC0, 1, 2, 1];
        data.extend_from_slice(&[48, 0, 30, 1]);
        let (blocks, stats) = collect(data);
        assert_eq!(blocks.len(), 1);
        assert_eq!(stats.skipped_bytes, 4);
        assert_eq!(stats.skipped.get("truncated"), Some(&1));
        assert!(stats.issues[0].message.contains("byte 7"));
    }
}
