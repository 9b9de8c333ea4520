//! Building blocks shared by the category modules: the [`Item`] trait, LSB quantization,
//! bit access, and the items common to several categories (data source, time of day,
//! aircraft address, callsign, Mode 3/A code).
//!
//! Rounding rule of every encoder: a value is divided by its LSB and rounded to the nearest
//! integer, halves away from zero (`f64::round`); a value outside the field's range is an
//! [`EncodeError::OutOfRange`], never silently clamped; angles in `[0, 360°)` fields wrap
//! modulo a full turn. Decoding then encoding a decoded value gives back the same raw bits,
//! since `raw × LSB / LSB` is within a rounding error of `raw`.

use serde::ser::{Serialize, SerializeMap, Serializer};

use super::error::EncodeError;

/// Metres per nautical mile (exact).
pub const NM_M: f64 = 1852.0;
/// Metres per foot (exact).
pub const FT_M: f64 = 0.3048;
/// Metres per flight level (100 ft).
pub const FL_M: f64 = 30.48;
/// Metres per second per knot.
pub const KT_MPS: f64 = 1852.0 / 3600.0;
/// Radians per degree.
pub const DEG_RAD: f64 = std::f64::consts::PI / 180.0;
/// A full turn in radians.
pub const TURN_RAD: f64 = std::f64::consts::TAU;

/// A typed data item: decodes from, and encodes to, exactly its bytes.
pub trait Item: Sized {
    /// Decodes the item from exactly its bytes (the framing layer has checked the length).
    /// The error is a short reason, wrapped by the caller with place and FRN.
    fn decode(bytes: &[u8]) -> Result<Self, &'static str>;
    /// Appends the item's bytes.
    fn encode(&self, out: &mut Vec<u8>) -> Result<(), EncodeError>;
}

/// Exactly `N` bytes, or the reason why not.
#[inline]
pub(crate) fn fixed<const N: usize>(bytes: &[u8]) -> Result<[u8; N], &'static str> {
    bytes
        .try_into()
        .map_err(|_| "item length differs from its definition")
}

/// Big-endian unsigned value of up to 8 bytes.
#[inline]
pub(crate) fn be(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0u64, |acc, b| (acc << 8) | u64::from(*b))
}

/// Appends the low `n` bytes of `v`, big-endian: the building block of an item written as raw
/// bytes ([`RawItem`]).
#[inline]
pub fn put_be(out: &mut Vec<u8>, v: u64, n: usize) {
    for i in (0..n).rev() {
        out.push((v >> (8 * i)) as u8);
    }
}

/// Two's-complement value of the low `bits` bits of `v`.
#[inline]
pub(crate) fn signed(v: u64, bits: u32) -> i64 {
    let shift = 64 - bits;
    ((v << shift) as i64) >> shift
}

/// `bits`-wide field of `v` starting `shift` bits above the LSB.
#[inline]
pub(crate) fn field(v: u64, shift: u32, bits: u32) -> u64 {
    (v >> shift) & ((1u64 << bits) - 1)
}

/// Raw integer for `value` in units of `lsb`, checked against `[min_raw, max_raw]`.
pub(crate) fn quantize(
    item: &'static str,
    field: &'static str,
    value: f64,
    lsb: f64,
    min_raw: i64,
    max_raw: i64,
) -> Result<i64, EncodeError> {
    if !value.is_finite() {
        return Err(EncodeError::NotFinite { item, field });
    }
    let raw = (value / lsb).round();
    if raw < min_raw as f64 || raw > max_raw as f64 {
        return Err(EncodeError::OutOfRange {
            item,
            field,
            value,
            min: min_raw as f64 * lsb,
            max: max_raw as f64 * lsb,
        });
    }
    Ok(raw as i64)
}

/// Raw unsigned field of `bits` bits for `value`.
pub(crate) fn q_unsigned(
    item: &'static str,
    field: &'static str,
    value: f64,
    lsb: f64,
    bits: u32,
) -> Result<u64, EncodeError> {
    quantize(item, field, value, lsb, 0, (1i64 << bits) - 1).map(|r| r as u64)
}

/// Raw two's-complement field of `bits` bits for `value` (returned masked to `bits`).
pub(crate) fn q_signed(
    item: &'static str,
    field: &'static str,
    value: f64,
    lsb: f64,
    bits: u32,
) -> Result<u64, EncodeError> {
    let half = 1i64 << (bits - 1);
    quantize(item, field, value, lsb, -half, half - 1).map(|r| (r as u64) & ((1u64 << bits) - 1))
}

/// Raw field of `bits` bits for an angle that wraps modulo a full turn.
pub(crate) fn q_angle(
    item: &'static str,
    field: &'static str,
    value_rad: f64,
    lsb_rad: f64,
    bits: u32,
) -> Result<u64, EncodeError> {
    if !value_rad.is_finite() {
        return Err(EncodeError::NotFinite { item, field });
    }
    let raw = (value_rad / lsb_rad).round() as i64;
    Ok(raw.rem_euclid(1i64 << bits) as u64)
}

/// Most extents an extended item may have here.
pub(crate) const MAX_EXTENTS: usize = 16;

/// The octets of an extended (FX-chained) item, read with their FX bits stripped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Extents<'a> {
    bytes: &'a [u8],
    /// Number of octets present.
    pub len: usize,
}

impl<'a> Extents<'a> {
    /// A view of an FX chain; more than [`MAX_EXTENTS`] octets is an error.
    #[inline]
    pub fn read(bytes: &'a [u8]) -> Result<Self, &'static str> {
        if bytes.is_empty() || bytes.len() > MAX_EXTENTS {
            return Err("extended item with more than 16 extents");
        }
        Ok(Extents {
            bytes,
            len: bytes.len(),
        })
    }

    /// Data octet `i` (FX cleared), zero if absent.
    #[inline]
    pub fn get(&self, i: usize) -> u64 {
        self.bytes.get(i).map_or(0, |b| u64::from(b & 0xFE))
    }
}

impl Extents<'_> {
    /// Writes `octets[..n]` with FX set on all but the last, where `n` is the larger of
    /// `min_len` and one past the last non-zero octet (at least 1).
    pub fn write(octets: &[u8], min_len: usize, out: &mut Vec<u8>) {
        let last_nonzero = octets
            .iter()
            .rposition(|o| o & 0xFE != 0)
            .map_or(1, |i| i + 1);
        let n = last_nonzero.max(min_len).clamp(1, octets.len().max(1));
        for (i, o) in octets.iter().take(n).enumerate() {
            out.push(if i + 1 < n { (o & 0xFE) | 1 } else { o & 0xFE });
        }
    }
}

/// Extents of an extended item beyond the ones an edition defines, kept as received (FX
/// cleared) so that round trips are exact. Inline, no allocation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Further {
    len: u8,
    octets: [u8; MAX_EXTENTS - 1],
}

impl Further {
    /// The octets of `e` from index `from`.
    #[inline]
    pub(crate) fn of(e: &Extents<'_>, from: usize) -> Self {
        let mut f = Further::default();
        if e.len > from {
            for (i, o) in e.bytes.iter().skip(from).enumerate() {
                f.octets[i] = o & 0xFE;
                f.len = (i + 1) as u8;
            }
        }
        f
    }

    /// The octets.
    pub fn as_slice(&self) -> &[u8] {
        &self.octets[..self.len as usize]
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }
}

impl Serialize for Further {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(&hex(self.as_slice()))
    }
}

/// A map key known when compiling (`"I040"`): serialized as its string, always inlined, so
/// that the JSON-lines writer's check for characters to escape folds away.
#[derive(Debug, Clone, Copy)]
pub struct Key(pub &'static str);

impl Serialize for Key {
    #[inline(always)]
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.0)
    }
}

/// Formats bytes as upper-case hex.
pub fn hex(bytes: &[u8]) -> String {
    const DIGITS: &[u8; 16] = b"0123456789ABCDEF";
    let mut s = String::with_capacity(bytes.len() * 2);
    for b in bytes {
        s.push(DIGITS[(b >> 4) as usize] as char);
        s.push(DIGITS[(b & 15) as usize] as char);
    }
    s
}

/// Parses upper- or lower-case hex; `None` on odd length or a non-hex digit.
pub fn parse_hex(s: &str) -> Option<Vec<u8>> {
    if !s.len().is_multiple_of(2) {
        return None;
    }
    (0..s.len())
        .step_by(2)
        .map(|i| u8::from_str_radix(s.get(i..i + 2)?, 16).ok())
        .collect()
}

/// An item kept as raw bytes: present in the record, not decoded by this codec.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RawItem {
    /// Field reference number.
    pub frn: u8,
    /// The item's bytes, exactly as received.
    pub bytes: Vec<u8>,
}

impl Serialize for RawItem {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut m = s.serialize_map(Some(1))?;
        m.serialize_entry("raw_hex", &hex(&self.bytes))?;
        m.end()
    }
}

/// Data source identifier (I021/010, I034/010, I048/010): SAC and SIC.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Default, serde::Serialize)]
pub struct DataSourceId {
    /// System area code.
    pub sac: u8,
    /// System identification code.
    pub sic: u8,
}

impl std::fmt::Display for DataSourceId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.sac, self.sic)
    }
}

impl Item for DataSourceId {
    #[inline]
    fn decode(bytes: &[u8]) -> Result<Self, &'static str> {
        let [sac, sic] = fixed::<2>(bytes)?;
        Ok(DataSourceId { sac, sic })
    }
    fn encode(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        out.extend_from_slice(&[self.sac, self.sic]);
        Ok(())
    }
}

/// LSB of the 3-octet times of day: 1/128 s.
pub const TOD_LSB_S: f64 = 1.0 / 128.0;

/// A 3-octet time of day, seconds since midnight UTC, LSB 1/128 s (I048/140, I034/030,
/// I021/071, 072, 073, 075, 077).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct TimeOfDay {
    /// Seconds since midnight UTC, in `[0, 131072)` (values ≥ 86400 are sent by some
    /// systems around midnight; they are kept as received).
    pub time_of_day_s: f64,
}

impl Item for TimeOfDay {
    #[inline]
    fn decode(bytes: &[u8]) -> Result<Self, &'static str> {
        let b = fixed::<3>(bytes)?;
        Ok(TimeOfDay {
            time_of_day_s: be(&b) as f64 * TOD_LSB_S,
        })
    }
    fn encode(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        let raw = q_unsigned(
            "time of day",
            "time_of_day_s",
            self.time_of_day_s,
            TOD_LSB_S,
            24,
        )?;
        put_be(out, raw, 3);
        Ok(())
    }
}

/// 24-bit ICAO aircraft address (I021/080, I048/220); serialized as 6 hex digits.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Default)]
pub struct AircraftAddress(pub u32);

impl std::fmt::Display for AircraftAddress {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{:06X}", self.0)
    }
}

impl Serialize for AircraftAddress {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        // as Display writes it, without the formatting machinery (decode's JSON hot path)
        const DIGITS: &[u8; 16] = b"0123456789ABCDEF";
        let v = self.0;
        if v > 0xFF_FFFF {
            return s.collect_str(self);
        }
        let text: [u8; 6] = std::array::from_fn(|i| DIGITS[((v >> (20 - 4 * i)) & 15) as usize]);
        s.serialize_str(std::str::from_utf8(&text).map_err(serde::ser::Error::custom)?)
    }
}

impl Item for AircraftAddress {
    #[inline]
    fn decode(bytes: &[u8]) -> Result<Self, &'static str> {
        Ok(AircraftAddress(be(&fixed::<3>(bytes)?) as u32))
    }
    fn encode(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        if self.0 > 0xFF_FFFF {
            return Err(EncodeError::OutOfRange {
                item: "aircraft address",
                field: "address",
                value: f64::from(self.0),
                min: 0.0,
                max: f64::from(0xFF_FFFFu32),
            });
        }
        put_be(out, u64::from(self.0), 3);
        Ok(())
    }
}

/// An 8-character identification in the ICAO 6-bit alphabet (I021/170, I048/240),
/// kept as its raw 48 bits so that round trips are exact.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct Callsign(pub [u8; 6]);

/// ICAO 6-bit code → character: code 0 (sent by transponders with no identification set)
/// reads as a space, as other decoders show it; other undefined codes as '?'.
fn icao_char(code: u8) -> char {
    match code {
        1..=26 => (b'A' + code - 1) as char,
        0 | 32 => ' ',
        48..=57 => (b'0' + code - 48) as char,
        _ => '?',
    }
}

impl Callsign {
    /// The 8 characters, undefined codes shown as `?`.
    pub fn chars(&self) -> [char; 8] {
        let v = be(&self.0);
        std::array::from_fn(|i| icao_char(field(v, 42 - 6 * i as u32, 6) as u8))
    }

    /// Encodes up to 8 characters of `A`–`Z`, `0`–`9` and space, padded with spaces.
    pub fn from_text(text: &str) -> Option<Self> {
        if text.len() > 8 {
            return None;
        }
        let mut v = 0u64;
        let mut chars = text.bytes();
        for _ in 0..8 {
            let code = match chars.next().unwrap_or(b' ') {
                c @ b'A'..=b'Z' => c - b'A' + 1,
                c @ b'0'..=b'9' => c - b'0' + 48,
                b' ' => 32,
                _ => return None,
            };
            v = (v << 6) | u64::from(code);
        }
        let mut out = [0u8; 6];
        for (i, o) in out.iter_mut().enumerate() {
            *o = (v >> (40 - 8 * i)) as u8;
        }
        Some(Callsign(out))
    }

    /// The identification with trailing spaces removed.
    pub fn trimmed(&self) -> String {
        self.to_string().trim_end().to_string()
    }
}

impl std::fmt::Display for Callsign {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        for c in self.chars() {
            std::fmt::Write::write_char(f, c)?;
        }
        Ok(())
    }
}

impl Serialize for Callsign {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut text = [0u8; 32];
        let mut n = 0;
        for c in self.chars() {
            n += c.encode_utf8(&mut text[n..]).len();
        }
        s.serialize_str(std::str::from_utf8(&text[..n]).map_err(serde::ser::Error::custom)?)
    }
}

impl Item for Callsign {
    #[inline]
    fn decode(bytes: &[u8]) -> Result<Self, &'static str> {
        Ok(Callsign(fixed::<6>(bytes)?))
    }
    fn encode(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        out.extend_from_slice(&self.0);
        Ok(())
    }
}

/// A Mode 3/A code: four octal digits ABCD packed in 12 bits; serialized as `"7000"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Default)]
pub struct Mode3ACode(pub u16);

impl Mode3ACode {
    /// From an octal text such as `"7000"`.
    pub fn from_octal(text: &str) -> Option<Self> {
        if text.len() != 4 {
            return None;
        }
        u16::from_str_radix(text, 8).ok().map(Mode3ACode)
    }
}

impl std::fmt::Display for Mode3ACode {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{:04o}", self.0 & 0o7777)
    }
}

impl Serialize for Mode3ACode {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let v = self.0 & 0o7777;
        let text: [u8; 4] = std::array::from_fn(|i| b'0' + ((v >> (9 - 3 * i)) & 7) as u8);
        s.serialize_str(std::str::from_utf8(&text).map_err(serde::ser::Error::custom)?)
    }
}

/// Track number with 4 spare bits (I021/161, I048/161).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
pub struct TrackNumber {
    /// Track number, 0–4095.
    pub track_number: u16,
    /// The 4 spare bits as received (zero per the specification), kept for exact round trips.
    #[serde(skip_serializing_if = "is_zero_u8")]
    pub spare: u8,
}

pub(crate) fn is_zero_u8(v: &u8) -> bool {
    *v == 0
}

impl Item for TrackNumber {
    #[inline]
    fn decode(bytes: &[u8]) -> Result<Self, &'static str> {
        let v = be(&fixed::<2>(bytes)?);
        Ok(TrackNumber {
            track_number: field(v, 0, 12) as u16,
            spare: field(v, 12, 4) as u8,
        })
    }
    fn encode(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        if self.track_number > 0xFFF {
            return Err(EncodeError::OutOfRange {
                item: "track number",
                field: "track_number",
                value: f64::from(self.track_number),
                min: 0.0,
                max: 4095.0,
            });
        }
        let v = (u64::from(self.spare & 0xF) << 12) | u64::from(self.track_number);
        put_be(out, v, 2);
        Ok(())
    }
}

/// JSON key of an item: `I048/030` → `I030`, `I048/SP` → `SP`.
pub fn json_key(name: &str) -> String {
    match name.get(5..) {
        Some(tail) if tail.starts_with(|c: char| c.is_ascii_digit()) => format!("I{tail}"),
        Some(tail) => tail.to_string(),
        None => name.to_string(),
    }
}

/// Defines a record struct of one category: one `Option` per typed item, FSPEC-gated, plus
/// the items kept raw; `decode` from a checked [`super::framing::RawRecord`], `encode` with
/// the shortest FSPEC, and a JSON form keyed by item (`"I040"`).
macro_rules! asterix_record {
    (
        $(#[$meta:meta])*
        pub struct $name:ident : category $cat:literal, uap $uap:path {
            $( $frn:literal $key:literal $(#[$fmeta:meta])* $field:ident : $ty:ty ),* $(,)?
        }
    ) => {
        $(#[$meta])*
        #[derive(Debug, Clone, PartialEq, Default)]
        pub struct $name {
            $( $(#[$fmeta])* pub $field: Option<$ty>, )*
            /// Items present in the record that are kept as raw bytes, in FRN order.
            pub raw_items: Vec<$crate::item::RawItem>,
        }

        impl $name {
            /// The category number.
            pub const CATEGORY: u8 = $cat;

            /// Decodes the typed items of a checked record; other items are kept raw.
            pub fn decode(
                record: &$crate::framing::RawRecord<'_>,
            ) -> Result<Self, $crate::DecodeError> {
                Self::decode_bytes(record.bytes, record.offset).map(|(r, _)| r)
            }

            /// Checks and decodes the record at the start of `data` (the rest of a block) in
            /// one pass; returns it and its length. `offset` is the place of `data[0]`.
            pub fn decode_bytes(
                data: &[u8],
                offset: usize,
            ) -> Result<(Self, usize), $crate::DecodeError> {
                let mut out = Self::default();
                let len = out.decode_into(data, offset)?;
                Ok((out, len))
            }

            /// As [`Self::decode_bytes`], into `self` (cleared first; its buffers are reused).
            /// On error `self` holds the items before the failing one.
            #[inline]
            pub fn decode_into(
                &mut self,
                data: &[u8],
                offset: usize,
            ) -> Result<usize, $crate::DecodeError> {
                $( self.$field = None; )*
                // Raw items reuse the buffers of the previous record's (a decoder decodes
                // every record into the same one): no allocation per item once warm.
                let mut raw = 0usize;
                let out = self;
                let walked = $crate::framing::walk_record($cat, &$uap, data, offset, |frn, def, item_offset, bytes| {
                    match frn {
                        $( $frn => {
                            out.$field = Some(
                                <$ty as $crate::item::Item>::decode(bytes).map_err(
                                    |reason| $crate::DecodeError::InvalidItem {
                                        offset: item_offset,
                                        category: $cat,
                                        frn,
                                        item: def.name,
                                        reason,
                                    },
                                )?,
                            );
                        } )*
                        _ => {
                            if let Some(r) = out.raw_items.get_mut(raw) {
                                r.frn = frn as u8;
                                r.bytes.clear();
                                r.bytes.extend_from_slice(bytes);
                            } else {
                                out.raw_items.push($crate::item::RawItem {
                                    frn: frn as u8,
                                    bytes: bytes.to_vec(),
                                });
                            }
                            raw += 1;
                        }
                    }
                    Ok(())
                });
                out.raw_items.truncate(raw);
                let (len, _) = walked?;
                Ok(len)
            }

            /// Appends the record (FSPEC and items, no block header).
            pub fn encode(&self, out: &mut Vec<u8>) -> Result<(), $crate::EncodeError> {
                let typed = [$( ($frn as usize, self.$field.is_some()) ),*];
                for raw in &self.raw_items {
                    let frn = raw.frn as usize;
                    let def = match $uap.get(frn.wrapping_sub(1)) {
                        Some(Some(def)) => def,
                        _ => return Err($crate::EncodeError::BadRawItem {
                            item: stringify!($name),
                            reason: "raw item FRN is not in the UAP",
                        }),
                    };
                    if typed.iter().any(|&(f, present)| f == frn && present) {
                        return Err($crate::EncodeError::BadRawItem {
                            item: def.name,
                            reason: "present both typed and raw",
                        });
                    }
                    if $crate::framing::item_len(def.format, &raw.bytes) != Ok(raw.bytes.len()) {
                        return Err($crate::EncodeError::BadRawItem {
                            item: def.name,
                            reason: "raw bytes do not match the item structure",
                        });
                    }
                }
                let frns = typed
                    .iter()
                    .filter(|&&(_, present)| present)
                    .map(|&(f, _)| f)
                    .chain(self.raw_items.iter().map(|r| r.frn as usize));
                $crate::framing::build_fspec(frns, out);
                let mut raw = self.raw_items.iter().peekable();
                let max_frn = $uap.len();
                for frn in 1..=max_frn {
                    match frn {
                        $( $frn => if let Some(v) = &self.$field {
                            $crate::item::Item::encode(v, out)?;
                        } )*
                        _ => {}
                    }
                    while let Some(r) = raw.next_if(|r| r.frn as usize <= frn) {
                        out.extend_from_slice(&r.bytes);
                    }
                }
                Ok(())
            }
        }

        impl $name {
            /// Writes the present items as entries of a JSON-like map (key `"I040"`, …), so a
            /// caller can put its own entries (place, time) in the same object.
            pub fn serialize_entries<M: serde::ser::SerializeMap>(&self, m: &mut M) -> Result<(), M::Error> {
                $( if let Some(v) = &self.$field { m.serialize_entry(&$crate::item::Key($key), v)?; } )*
                for r in &self.raw_items {
                    let name = $uap
                        .get((r.frn as usize).wrapping_sub(1))
                        .and_then(|d| d.as_ref())
                        .map_or("I???/???", |d| d.name);
                    m.serialize_entry(&$crate::item::json_key(name), r)?;
                }
                Ok(())
            }
        }

        impl serde::Serialize for $name {
            fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                use serde::ser::SerializeMap;
                let mut m = s.serialize_map(None)?;
                self.serialize_entries(&mut m)?;
                m.end()
            }
        }
    };
}

pub(crate) use asterix_record;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn callsign_alphabet() {
        // "DLH65A  " from the CAT048 sample (ICAO 6-bit)
        let c = Callsign([0x10, 0xC2, 0x36, 0xD4, 0x18, 0x20]);
        assert_eq!(c.to_string(), "DLH65A  ");
        assert_eq!(Callsign::from_text("DLH65A"), Some(c));
        assert_eq!(Callsign::from_text("dlh"), None);
    }

    #[test]
    fn quantization_rounds_and_checks_range() {
        assert_eq!(q_unsigned("t", "f", 1.0 / 256.0, 1.0 / 128.0, 8), Ok(1));
        assert_eq!(q_signed("t", "f", -1.0, 0.25, 8), Ok(0xFC));
        assert!(q_signed("t", "f", 40.0, 0.25, 8).is_err());
        assert!(q_unsigned("t", "f", f64::NAN, 1.0, 8).is_err());
        assert_eq!(
            q_angle("t", "f", -TURN_RAD / 4.0, TURN_RAD / 65536.0, 16),
            Ok(49152)
        );
        assert_eq!(signed(0x3FFC, 14), -4);
    }

    #[test]
    fn extents_write_shortest_but_keep_min() {
        let mut out = Vec::new();
        Extents::write(&[0xA0, 0, 0], 1, &mut out);
        assert_eq!(out, vec![0xA0]);
        out.clear();
        Extents::write(&[0xA0, 0, 0], 2, &mut out);
        assert_eq!(out, vec![0xA1, 0x00]);
        out.clear();
        Extents::write(&[0, 0, 0x40], 1, &mut out);
        assert_eq!(out, vec![0x01, 0x01, 0x40]);
    }
}
