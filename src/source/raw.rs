//! Raw files of concatenated ASTERIX data blocks (`.ast`, `.raw`, `.bin`), read as a stream
//! through a sliding window, with resynchronisation after a corrupt block header.

use std::io::Read;
use std::ops::ControlFlow;

use super::window::Window;
use super::{DatagramRef, DatagramSource, SourceError, SourceStats};
use crate::asterix::framing::RawRecord;

/// Bytes kept ahead of the read position: a whole block (LEN ≤ 65 535) beyond any position
/// resynchronisation looks at.
const LOOKAHEAD: usize = 2 * 65_536;

/// A raw ASTERIX input read as a stream; each data block is handed out as one datagram.
pub struct RawFileSource {
    name: String,
    window: Window,
    size: Option<u64>,
}

impl RawFileSource {
    /// A source over `reader`, named `name` in messages; `size` (if known) feeds progress.
    pub fn new(name: &str, reader: Box<dyn Read + Send>, size: Option<u64>) -> Self {
        RawFileSource {
            name: name.to_string(),
            window: Window::new(reader),
            size,
        }
    }

    /// A source over bytes already in memory.
    pub fn from_bytes(name: &str, data: Vec<u8>) -> Self {
        let size = Some(data.len() as u64);
        Self::new(name, Box::new(std::io::Cursor::new(data)), size)
    }
}

/// Length of a plausible block at the start of `data`: LEN fits, and for a known category
/// every record parses and the records fill the block exactly.
pub(crate) fn plausible_block(data: &[u8]) -> Option<usize> {
    let [cat, hi, lo, ..] = *data else {
        return None;
    };
    let len = u16::from_be_bytes([hi, lo]) as usize;
    if len < 4 || len > data.len() {
        return None;
    }
    let uap = crate::asterix::uap_for(cat)?;
    let mut pos = 3;
    while pos < len {
        let rec = RawRecord::parse(cat, uap, &data[pos..len], pos).ok()?;
        pos += rec.bytes.len();
    }
    Some(len)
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
        let mut stats = SourceStats::default();
        let io = |source| SourceError::Io {
            path: self.name.clone().into(),
            source,
        };
        let w = &mut self.window;
        let mut index = 0u64;
        loop {
            w.fill(LOOKAHEAD).map_err(io)?;
            let rest = w.data();
            if rest.is_empty() {
                break;
            }
            let pos = w.offset();
            let len = match rest {
                [_, hi, lo, ..] => u16::from_be_bytes([*hi, *lo]) as usize,
                _ => 0,
            };
            if len >= 3 && len <= rest.len() {
                let d = DatagramRef {
                    index,
                    file_offset: Some(pos),
                    receive_time_s: None,
                    source: None,
                    destination: None,
                    payload: &rest[..len],
                };
                index += 1;
                stats.datagrams += 1;
                stats.bytes += len as u64;
                let flow = f(d);
                w.consume(len);
                if flow.is_break() {
                    break;
                }
                continue;
            }
            // Corrupt or truncated header: look for the next plausible block, a window at a
            // time (a position is only judged with a whole block's worth of bytes after it).
            let reason = if rest.len() < 3 {
                format!("{} bytes left, fewer than a block header", rest.len())
            } else if len < 3 {
                format!("block LEN {len} is shorter than its header")
            } else {
                format!("block LEN {len} exceeds the {} bytes left", rest.len())
            };
            let mut skipped = 1u64;
            w.consume(1);
            let found = loop {
                w.fill(LOOKAHEAD).map_err(io)?;
                let data = w.data();
                let limit = if w.eof() {
                    data.len()
                } else {
                    data.len().saturating_sub(65_536).max(1)
                };
                if let Some(p) =
                    (0..limit.min(data.len())).find(|&p| plausible_block(&data[p..]).is_some())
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
                        " to the next plausible block"
                    } else {
                        " to the end"
                    }
                ),
            );
            stats.skipped_bytes += skipped;
        }
        Ok(stats)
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
