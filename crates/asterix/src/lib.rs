#![doc = include_str!("../README.md")]
//!
//! ## Encoding
//!
//! A record encodes to its bytes with the shortest FSPEC; [`write_block`] wraps records in a
//! data block, which decodes back to the same record:
//!
//! ```
//! use survfuse_asterix::{Decoder, Record, write_block};
//! use survfuse_asterix::cat034::{Cat034Record, MessageType};
//! use survfuse_asterix::item::{DataSourceId, TimeOfDay};
//!
//! let marker = Cat034Record {
//!     i010: Some(DataSourceId { sac: 1, sic: 2 }),
//!     i000: Some(MessageType { message_type: MessageType::NORTH_MARKER }),
//!     i030: Some(TimeOfDay { time_of_day_s: 3600.5 }),
//!     ..Default::default()
//! };
//! let mut bytes = Vec::new();
//! write_block(34, &mut bytes, |out| marker.encode(out)).unwrap();
//!
//! let mut decoder = Decoder::default();
//! let mut seen = Vec::new();
//! decoder.decode(&bytes, 0, |r| seen.push(r.record.clone()), |e| panic!("{e}"));
//! assert_eq!(seen, vec![Record::Cat034(marker)]);
//! assert_eq!(decoder.stats.records_total(), 1);
//! ```
#![warn(missing_docs)]
// Numeric code indexes several arrays by the same index; iterator chains would obscure it.
#![allow(clippy::needless_range_loop)]
#![cfg_attr(not(test), warn(clippy::unwrap_used, clippy::expect_used))]

pub mod bds;
pub mod cat001;
pub mod cat002;
pub mod cat021;
pub mod cat021v0;
pub mod cat034;
pub mod cat048;
pub mod cat062;
pub mod cat063;
pub mod cat065;
mod declare;
pub mod error;
mod field;
pub mod framing;
pub mod item;
pub mod json;
pub mod redundancy;
pub mod source;
#[cfg(feature = "synth")]
pub mod synth;

use std::collections::BTreeMap;

pub use error::{DecodeError, EncodeError};
use framing::{Blocks, RawRecord, Uap};

/// The UAP of a category this codec knows, or `None`.
/// (For CAT001 this is the plot UAP; [`cat001::uap_of`] picks a record's.)
#[inline]
pub fn uap_for(category: u8) -> Option<&'static Uap> {
    match category {
        1 => Some(cat001::uap()),
        2 => Some(cat002::uap()),
        21 => Some(cat021::uap()),
        34 => Some(cat034::uap()),
        48 => Some(cat048::uap()),
        62 => Some(cat062::uap()),
        63 => Some(cat063::uap()),
        65 => Some(cat065::uap()),
        _ => None,
    }
}

/// A CAT021 edition (the UAPs that differ).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Cat021Edition {
    /// Editions 2.1–2.7 (the 2.6 UAP).
    V2,
    /// Edition 0.26 (0.23 reads the same for the items typed).
    V026,
}

impl Cat021Edition {
    /// As written on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Cat021Edition::V2 => "2.6",
            Cat021Edition::V026 => "0.26",
        }
    }
}

/// Which edition blocks are read with: per category and data source, per category, or
/// chosen per source from the first block (`auto`, the default: the edition under which
/// every record of the block parses exactly and has a data source and a time of day, 2.x
/// when both do).
///
/// Parsed from `CAT=EDITION` or `CAT@SAC/SIC=EDITION`, e.g. `21=0.26`, `21@20/5=0.26`,
/// `21=auto`. Only CAT021 has editions with different UAPs here.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Editions {
    /// CAT021 for every source (None: auto).
    pub cat021: Option<Cat021Edition>,
    /// CAT021 for one source.
    pub cat021_by_source: BTreeMap<item::DataSourceId, Cat021Edition>,
    /// What `auto` chose per source (and why: the reason is the same for all).
    pub chosen: BTreeMap<item::DataSourceId, Cat021Edition>,
}

impl Editions {
    /// Adds one `CAT[@SAC/SIC]=EDITION` setting.
    pub fn set(&mut self, spec: &str) -> Result<(), String> {
        let (lhs, ed) = spec
            .split_once('=')
            .ok_or_else(|| format!("'{spec}': expected CAT=EDITION or CAT@SAC/SIC=EDITION"))?;
        let (cat, source) = match lhs.split_once('@') {
            Some((c, s)) => (c, Some(s)),
            None => (lhs, None),
        };
        let cat: u8 = cat
            .trim()
            .parse()
            .map_err(|_| format!("'{spec}': category '{cat}' is not a number"))?;
        if cat != 21 {
            return Err(format!(
                "'{spec}': only CAT021 has editions with different UAPs here (CAT{cat:03} is read with one UAP)"
            ));
        }
        let edition = match ed.trim() {
            "auto" => None,
            e if e.starts_with("0.2") => Some(Cat021Edition::V026),
            e if e.starts_with("2.") => Some(Cat021Edition::V2),
            e => {
                return Err(format!(
                    "'{spec}': unknown CAT021 edition '{e}' (0.23, 0.26, 2.1–2.7 or auto)"
                ));
            }
        };
        match source {
            None => self.cat021 = edition,
            Some(s) => {
                let (sac, sic) = s
                    .split_once('/')
                    .and_then(|(a, b)| Some((a.trim().parse().ok()?, b.trim().parse().ok()?)))
                    .ok_or_else(|| format!("'{spec}': source '{s}' is not SAC/SIC"))?;
                let id = item::DataSourceId { sac, sic };
                match edition {
                    Some(e) => {
                        self.cat021_by_source.insert(id, e);
                    }
                    None => {
                        self.cat021_by_source.remove(&id);
                    }
                }
            }
        }
        Ok(())
    }

    /// Parses several settings.
    pub fn parse<'a>(specs: impl IntoIterator<Item = &'a str>) -> Result<Self, String> {
        let mut e = Editions::default();
        for s in specs {
            e.set(s)?;
        }
        Ok(e)
    }
}

/// The data source of the record at the start of `data`, if it begins with I010 (FRN 1 in
/// every UAP here).
fn leading_source(data: &[u8]) -> Option<item::DataSourceId> {
    let first = *data.first()?;
    if first & 0x80 == 0 {
        return None;
    }
    let mut fspec = 1;
    while data.get(fspec - 1)? & 1 == 1 {
        fspec += 1;
    }
    Some(item::DataSourceId {
        sac: *data.get(fspec)?,
        sic: *data.get(fspec + 1)?,
    })
}

/// Whether every record of a CAT021 block payload parses exactly under `edition` and reads
/// as a report (a data source and a time of day).
fn cat021_block_reads_as(payload: &[u8], edition: Cat021Edition) -> bool {
    let mut pos = 0;
    let mut n = 0;
    while pos < payload.len() {
        let rest = &payload[pos..];
        let ok = match edition {
            Cat021Edition::V2 => cat021::Cat021Record::decode_bytes(rest, pos).map(|(r, len)| {
                let timed = r.i071.or(r.i073).or(r.i075).or(r.i077).is_some();
                (r.i010.is_some() && timed, len)
            }),
            Cat021Edition::V026 => cat021v0::Cat021LegacyRecord::decode_bytes(rest, pos)
                .map(|(r, len)| (cat021v0::plausible(&r), len)),
        };
        match ok {
            Ok((true, len)) => {
                pos += len;
                n += 1;
            }
            _ => return false,
        }
    }
    n > 0
}

/// The UAP of the record of `category` at the start of `data`: [`uap_for`], except that
/// CAT001 picks plot or track by the record's I020 TYP.
pub fn uap_for_record(category: u8, data: &[u8]) -> Option<&'static Uap> {
    if category == 1 {
        return Some(cat001::uap_of(data));
    }
    uap_for(category)
}

/// The categories this codec decodes.
pub const CATEGORIES: [u8; 8] = [1, 2, 21, 34, 48, 62, 63, 65];

/// A typed record of one of the supported categories.
#[derive(Debug, Clone, PartialEq)]
#[allow(clippy::large_enum_variant)]
pub enum Record {
    /// Legacy monoradar plot.
    Cat001Plot(cat001::Cat001PlotRecord),
    /// Legacy monoradar track.
    Cat001Track(cat001::Cat001TrackRecord),
    /// Legacy monoradar service message.
    Cat002(cat002::Cat002Record),
    /// ADS-B target report.
    Cat021(cat021::Cat021Record),
    /// ADS-B target report, edition 0.26.
    Cat021Legacy(cat021v0::Cat021LegacyRecord),
    /// Monoradar service message.
    Cat034(cat034::Cat034Record),
    /// Monoradar target report.
    Cat048(cat048::Cat048Record),
    /// SDPS system track.
    Cat062(cat062::Cat062Record),
    /// SDPS sensor status.
    Cat063(cat063::Cat063Record),
    /// SDPS service status.
    Cat065(cat065::Cat065Record),
}

/// Calls `$body` with `$r` bound to the inner record of every variant.
macro_rules! each_record {
    ($e:expr, $r:ident => $body:expr) => {
        match $e {
            Record::Cat001Plot($r) => $body,
            Record::Cat001Track($r) => $body,
            Record::Cat002($r) => $body,
            Record::Cat021($r) => $body,
            Record::Cat021Legacy($r) => $body,
            Record::Cat034($r) => $body,
            Record::Cat048($r) => $body,
            Record::Cat062($r) => $body,
            Record::Cat063($r) => $body,
            Record::Cat065($r) => $body,
        }
    };
}

impl Record {
    /// Decodes a checked raw record.
    pub fn decode(raw: &RawRecord<'_>) -> Result<Self, DecodeError> {
        Record::decode_bytes(raw.category, raw.bytes, raw.offset).map(|(r, _)| r)
    }

    /// Checks and decodes the record of `category` at the start of `data` in one pass;
    /// returns it and its length.
    #[inline]
    pub fn decode_bytes(
        category: u8,
        data: &[u8],
        offset: usize,
    ) -> Result<(Self, usize), DecodeError> {
        // the record of type `$ty` at the start of `data` as `Record::$variant`, and its length
        macro_rules! as_record {
            ($ty:ty, $variant:ident) => {
                <$ty>::decode_bytes(data, offset).map(|(r, n)| (Record::$variant(r), n))
            };
        }
        match category {
            1 if cat001::is_track(data) == Some(true) => {
                as_record!(cat001::Cat001TrackRecord, Cat001Track)
            }
            1 => as_record!(cat001::Cat001PlotRecord, Cat001Plot),
            2 => as_record!(cat002::Cat002Record, Cat002),
            62 => as_record!(cat062::Cat062Record, Cat062),
            63 => as_record!(cat063::Cat063Record, Cat063),
            65 => as_record!(cat065::Cat065Record, Cat065),
            21 => as_record!(cat021::Cat021Record, Cat021),
            34 => as_record!(cat034::Cat034Record, Cat034),
            48 => as_record!(cat048::Cat048Record, Cat048),
            _ => Err(DecodeError::InvalidItem {
                offset,
                category,
                frn: 0,
                item: "record",
                reason: "category not supported",
            }),
        }
    }

    /// As [`Record::decode_bytes`], into `self` (reusing its storage when it already holds
    /// a record of `category`).
    #[inline]
    pub fn decode_into(
        &mut self,
        category: u8,
        data: &[u8],
        offset: usize,
    ) -> Result<usize, DecodeError> {
        match (category, &mut *self) {
            (21, Record::Cat021(r)) => return r.decode_into(data, offset),
            (34, Record::Cat034(r)) => return r.decode_into(data, offset),
            (48, Record::Cat048(r)) => return r.decode_into(data, offset),
            (62, Record::Cat062(r)) => return r.decode_into(data, offset),
            (1, Record::Cat001Plot(r)) if cat001::is_track(data) != Some(true) => {
                return r.decode_into(data, offset);
            }
            _ => {}
        }
        let (record, len) = Record::decode_bytes(category, data, offset)?;
        *self = record;
        Ok(len)
    }

    /// The category number.
    pub fn category(&self) -> u8 {
        match self {
            Record::Cat001Plot(_) | Record::Cat001Track(_) => 1,
            Record::Cat002(_) => 2,
            Record::Cat021(_) | Record::Cat021Legacy(_) => 21,
            Record::Cat034(_) => 34,
            Record::Cat048(_) => 48,
            Record::Cat062(_) => 62,
            Record::Cat063(_) => 63,
            Record::Cat065(_) => 65,
        }
    }

    /// The data source identifier, if the record carries one.
    pub fn data_source(&self) -> Option<item::DataSourceId> {
        each_record!(self, r => r.i010)
    }

    /// The record's time of day, s, when it carries a full one: CAT048 I140, CAT021 its
    /// time of applicability for position (I071), else of message reception (I073), else of
    /// report transmission (I077); CAT034, CAT002, CAT063, CAT065 and CAT021 0.26 I030;
    /// CAT062 I070. CAT001 gives only a truncated time (None).
    pub fn time_of_day_s(&self) -> Option<f64> {
        let t = match self {
            Record::Cat048(r) => r.i140,
            Record::Cat021(r) => r.i071.or(r.i073).or(r.i077),
            Record::Cat021Legacy(r) => r.i030,
            Record::Cat034(r) => r.i030,
            Record::Cat002(r) => r.i030,
            Record::Cat062(r) => r.i070,
            Record::Cat063(r) => r.i030,
            Record::Cat065(r) => r.i030,
            Record::Cat001Plot(_) | Record::Cat001Track(_) => None,
        };
        t.map(|t| t.time_of_day_s).filter(|t| t.is_finite())
    }

    /// Gives a CAT001 record without I010 the data source carried over from an earlier
    /// record of its block ([`DecodedRecord::source`]); other records are left as they are.
    pub fn set_carried_data_source(&mut self, id: item::DataSourceId) {
        match self {
            Record::Cat001Plot(r) if r.i010.is_none() => r.i010 = Some(id),
            Record::Cat001Track(r) if r.i010.is_none() => r.i010 = Some(id),
            _ => {}
        }
    }

    /// Appends the record's bytes (FSPEC and items).
    pub fn encode(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        each_record!(self, r => r.encode(out))
    }
}

impl Record {
    /// Writes the record's items as entries of an enclosing map.
    pub fn serialize_entries<M: serde::ser::SerializeMap>(
        &self,
        m: &mut M,
    ) -> Result<(), M::Error> {
        each_record!(self, r => r.serialize_entries(m))
    }
}

impl serde::Serialize for Record {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        each_record!(self, r => r.serialize(s))
    }
}

/// Writes one data block: the CAT/LEN header, then whatever `fill` appends, then patches LEN.
/// On error `out` is left as it was.
pub fn write_block<F>(category: u8, out: &mut Vec<u8>, fill: F) -> Result<(), EncodeError>
where
    F: FnOnce(&mut Vec<u8>) -> Result<(), EncodeError>,
{
    let start = out.len();
    out.extend_from_slice(&[category, 0, 0]);
    if let Err(e) = fill(out) {
        out.truncate(start);
        return Err(e);
    }
    let len = out.len() - start;
    let Ok(len16) = u16::try_from(len) else {
        out.truncate(start);
        return Err(EncodeError::BlockTooLong { category, len });
    };
    out[start + 1..start + 3].copy_from_slice(&len16.to_be_bytes());
    Ok(())
}

/// A decoded record with its place. The record is the decoder's own, reused for the next
/// one: clone it to keep it.
#[derive(Debug, Clone, Copy)]
pub struct DecodedRecord<'a, 'r> {
    /// Offset of the record's first byte (from the decoder's base).
    pub offset: usize,
    /// The record's bytes.
    pub bytes: &'a [u8],
    /// The typed record.
    pub record: &'r Record,
    /// Its data source: its own I010, or for a CAT001 record without one, the last one
    /// given earlier in the same block.
    pub source: Option<item::DataSourceId>,
}

/// Counters of a decoding run.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct DecodeStats {
    /// Datagrams (or file chunks) given to the decoder.
    pub datagrams: u64,
    /// Data blocks framed.
    pub blocks: u64,
    /// Bytes given to the decoder.
    pub bytes: u64,
    /// Records decoded, by category.
    pub records: [u64; 256],
    /// Blocks of categories this codec does not decode, skipped by length, by category.
    pub unknown_category_blocks: [u64; 256],
    /// Blocks skipped because `--category` filtered them out.
    pub filtered_blocks: u64,
    /// Blocks (or datagram tails) abandoned after an error.
    pub damaged_blocks: u64,
    /// Errors by kind ([`DecodeError::kind`]).
    pub errors: BTreeMap<&'static str, u64>,
}

impl Default for DecodeStats {
    fn default() -> Self {
        DecodeStats {
            datagrams: 0,
            blocks: 0,
            bytes: 0,
            records: [0; 256],
            unknown_category_blocks: [0; 256],
            filtered_blocks: 0,
            damaged_blocks: 0,
            errors: BTreeMap::new(),
        }
    }
}

impl DecodeStats {
    /// Records decoded, all categories.
    pub fn records_total(&self) -> u64 {
        self.records.iter().sum()
    }

    /// Errors, all kinds.
    pub fn errors_total(&self) -> u64 {
        self.errors.values().sum()
    }

    /// Records by category, only the non-zero ones.
    pub fn records_by_category(&self) -> BTreeMap<u8, u64> {
        nonzero(&self.records)
    }

    /// Unknown-category blocks by category, only the non-zero ones.
    pub fn unknown_by_category(&self) -> BTreeMap<u8, u64> {
        nonzero(&self.unknown_category_blocks)
    }

    /// Adds another run's counters.
    pub fn merge(&mut self, other: &DecodeStats) {
        self.datagrams += other.datagrams;
        self.blocks += other.blocks;
        self.bytes += other.bytes;
        for i in 0..256 {
            self.records[i] += other.records[i];
            self.unknown_category_blocks[i] += other.unknown_category_blocks[i];
        }
        self.filtered_blocks += other.filtered_blocks;
        self.damaged_blocks += other.damaged_blocks;
        for (k, v) in &other.errors {
            *self.errors.entry(k).or_default() += v;
        }
    }
}

fn nonzero(counts: &[u64; 256]) -> BTreeMap<u8, u64> {
    counts
        .iter()
        .enumerate()
        .filter(|(_, n)| **n > 0)
        .map(|(c, n)| (c as u8, *n))
        .collect()
}

/// Decoder over datagrams or files of concatenated blocks, with counters and an optional
/// category filter.
#[derive(Debug, Clone)]
pub struct Decoder {
    /// Counters so far.
    pub stats: DecodeStats,
    /// If non-empty, only these categories are decoded; other blocks are skipped and counted.
    pub categories: Vec<u8>,
    /// Editions to read blocks with (default: auto).
    pub editions: Editions,
    scratch: Record,
}

impl Default for Decoder {
    fn default() -> Self {
        Decoder::with_categories(Vec::new())
    }
}

impl Decoder {
    /// A decoder of only `categories` (all supported ones if empty).
    pub fn with_categories(categories: Vec<u8>) -> Self {
        Decoder {
            stats: DecodeStats::default(),
            categories,
            editions: Editions::default(),
            scratch: Record::Cat034(Default::default()),
        }
    }

    /// Decodes every block of `data`. Offsets handed out are `base + position in data`.
    /// Each record goes to `on_record`; each error to `on_error`, after which the rest of its
    /// block (or, for framing errors, of `data`) is skipped. Never panics.
    pub fn decode<'a>(
        &mut self,
        data: &'a [u8],
        base: usize,
        mut on_record: impl FnMut(DecodedRecord<'a, '_>),
        mut on_error: impl FnMut(DecodeError),
    ) {
        self.stats.datagrams += 1;
        self.stats.bytes += data.len() as u64;
        for block in Blocks::with_base(data, base) {
            let block = match block {
                Ok(b) => b,
                Err(e) => {
                    self.count_error(&e);
                    on_error(e);
                    break;
                }
            };
            self.stats.blocks += 1;
            if !self.categories.is_empty() && !self.categories.contains(&block.category) {
                self.stats.filtered_blocks += 1;
                continue;
            }
            if uap_for(block.category).is_none() {
                self.stats.unknown_category_blocks[block.category as usize] += 1;
                continue;
            }
            let payload = block.payload();
            let legacy =
                block.category == 21 && self.cat021_edition(payload) == Cat021Edition::V026;
            let mut pos = 0;
            let mut carried = None;
            while pos < payload.len() {
                let rest = &payload[pos..];
                let at = block.offset + 3 + pos;
                let decoded = if legacy {
                    cat021v0::Cat021LegacyRecord::decode_bytes(rest, at).map(|(r, n)| {
                        self.scratch = Record::Cat021Legacy(r);
                        n
                    })
                } else {
                    self.scratch.decode_into(block.category, rest, at)
                };
                match decoded {
                    Ok(len) => {
                        self.stats.records[block.category as usize] += 1;
                        let own = self.scratch.data_source();
                        if own.is_some() {
                            carried = own;
                        }
                        on_record(DecodedRecord {
                            offset: block.offset + 3 + pos,
                            bytes: &rest[..len],
                            record: &self.scratch,
                            source: if block.category == 1 { carried } else { own },
                        });
                        pos += len;
                    }
                    Err(e) => {
                        self.count_error(&e);
                        on_error(e);
                        break;
                    }
                }
            }
        }
    }

    /// The CAT021 edition of a block, by its first record's data source.
    fn cat021_edition(&mut self, payload: &[u8]) -> Cat021Edition {
        let e = &mut self.editions;
        let source = leading_source(payload);
        if let Some(ed) = source.and_then(|s| e.cat021_by_source.get(&s)) {
            return *ed;
        }
        if let Some(ed) = e.cat021 {
            return ed;
        }
        if let Some(ed) = source.and_then(|s| e.chosen.get(&s)) {
            return *ed;
        }
        let ed = if cat021_block_reads_as(payload, Cat021Edition::V2) {
            Some(Cat021Edition::V2)
        } else if cat021_block_reads_as(payload, Cat021Edition::V026) {
            Some(Cat021Edition::V026)
        } else {
            None
        };
        if let (Some(s), Some(ed)) = (source, ed) {
            e.chosen.insert(s, ed);
        }
        ed.unwrap_or(Cat021Edition::V2)
    }

    fn count_error(&mut self, e: &DecodeError) {
        self.stats.damaged_blocks += 1;
        *self.stats.errors.entry(e.kind()).or_default() += 1;
    }
}

/// Seconds in a day.
pub const DAY_S: f64 = 86_400.0;

/// The time of day of the first record of `data` that has one ([`Record::time_of_day_s`]),
/// decoding no further than that record; None if no record before the first error has one.
pub fn first_time_of_day(data: &[u8]) -> Option<f64> {
    for block in Blocks::with_base(data, 0) {
        let Ok(block) = block else { return None };
        if uap_for(block.category).is_none() {
            continue;
        }
        let payload = block.payload();
        let mut pos = 0;
        while pos < payload.len() {
            let rest = &payload[pos..];
            let decoded =
                if block.category == 21 && !cat021_block_reads_as(payload, Cat021Edition::V2) {
                    cat021v0::Cat021LegacyRecord::decode_bytes(rest, 0)
                        .map(|(r, n)| (Record::Cat021Legacy(r), n))
                } else {
                    Record::decode_bytes(block.category, rest, 0)
                };
            let Ok((record, len)) = decoded else { break };
            if let Some(t) = record.time_of_day_s() {
                return Some(t);
            }
            pos += len;
        }
    }
    None
}

/// Decodes a datagram with a fresh decoder: records and errors to the two callbacks.
pub fn decode_datagram<'a>(
    data: &'a [u8],
    on_record: impl FnMut(DecodedRecord<'a, '_>),
    on_error: impl FnMut(DecodeError),
) -> DecodeStats {
    let mut d = Decoder::default();
    d.decode(data, 0, on_record, on_error);
    d.stats
}
