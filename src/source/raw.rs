//! Raw files of concatenated ASTERIX data blocks (`.ast`, `.raw`, `.bin`), with
//! resynchronisation after a corrupt block header.

use std::ops::ControlFlow;
use std::path::Path;

use super::{DatagramRef, DatagramSource, SourceError, SourceStats};
use crate::asterix::framing::RawRecord;

/// A raw ASTERIX file held in memory; each data block is handed out as one datagram.
#[derive(Debug)]
pub struct RawFileSource {
    name: String,
    data: Vec<u8>,
}

impl RawFileSource {
    /// A source over `data`, read from `path`.
    pub fn new(path: &Path, data: Vec<u8>) -> Self {
        RawFileSource {
            name: path.display().to_string(),
            data,
        }
    }

    /// A source over bytes already in memory.
    pub fn from_bytes(name: &str, data: Vec<u8>) -> Self {
        RawFileSource {
            name: name.to_string(),
            data,
        }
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
        Some(self.data.len() as u64)
    }

    fn run(
        &mut self,
        f: &mut dyn FnMut(DatagramRef<'_>) -> ControlFlow<()>,
    ) -> Result<SourceStats, SourceError> {
        let mut stats = SourceStats::default();
        let data = &self.data[..];
        let mut pos = 0usize;
        let mut index = 0u64;
        while pos < data.len() {
            let rest = &data[pos..];
            let len = match rest {
                [_, hi, lo, ..] => u16::from_be_bytes([*hi, *lo]) as usize,
                _ => 0,
            };
            if len >= 3 && len <= rest.len() {
                let d = DatagramRef {
                    index,
                    file_offset: Some(pos as u64),
                    receive_time_s: None,
                    source: None,
                    destination: None,
                    payload: &rest[..len],
                };
                index += 1;
                stats.datagrams += 1;
                stats.bytes += len as u64;
                pos += len;
                if f(d).is_break() {
                    break;
                }
                continue;
            }
            // Corrupt or truncated header: look for the next plausible block.
            let found = (pos + 1..data.len()).find(|&p| plausible_block(&data[p..]).is_some());
            let next = found.unwrap_or(data.len());
            let reason = if rest.len() < 3 {
                format!("{} bytes left, fewer than a block header", rest.len())
            } else if len < 3 {
                format!("block LEN {len} is shorter than its header")
            } else {
                format!("block LEN {len} exceeds the {} bytes left", rest.len())
            };
            let kind = if found.is_some() {
                "resync"
            } else {
                "truncated"
            };
            stats.issue(
                kind,
                format!(
                    "{}: byte {pos}: {reason}; skipped {} bytes{}",
                    self.name,
                    next - pos,
                    if found.is_some() {
                        " to the next plausible block"
                    } else {
                        " to the end"
                    }
                ),
            );
            stats.skipped_bytes += (next - pos) as u64;
            pos = next;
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
