//! The building blocks of the items: the [`Item`] trait, bit access, LSB quantization, FX
//! extents, repetitions, raw items and JSON keys. The `item!` and `asterix_record!` tables of
//! [`crate::declare`] expand into calls of these; [`crate::item`] re-exports the public ones.

use serde::ser::{Serialize, SerializeMap, Serializer};

use super::error::EncodeError;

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

/// A field being encoded, named for the errors: its item and its own name. Its methods give
/// the raw bits of a value in units of an LSB, checked against the field's range.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Quantity {
    /// The item, as errors name it (`"I048/040"`).
    pub item: &'static str,
    /// The field (`"rho_m"`).
    pub field: &'static str,
}

impl Quantity {
    /// Raw integer for `value` in units of `lsb`, checked against `[min_raw, max_raw]`.
    fn quantize(
        self,
        value: f64,
        lsb: f64,
        min_raw: i64,
        max_raw: i64,
    ) -> Result<i64, EncodeError> {
        let Quantity { item, field } = self;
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
    pub fn unsigned(self, value: f64, lsb: f64, bits: u32) -> Result<u64, EncodeError> {
        self.quantize(value, lsb, 0, (1i64 << bits) - 1)
            .map(|r| r as u64)
    }

    /// Raw two's-complement field of `bits` bits for `value` (returned masked to `bits`).
    pub fn signed(self, value: f64, lsb: f64, bits: u32) -> Result<u64, EncodeError> {
        let half = 1i64 << (bits - 1);
        self.quantize(value, lsb, -half, half - 1)
            .map(|r| (r as u64) & ((1u64 << bits) - 1))
    }

    /// Raw field of `bits` bits for an angle that wraps modulo a full turn.
    pub fn angle(self, value_rad: f64, lsb_rad: f64, bits: u32) -> Result<u64, EncodeError> {
        if !value_rad.is_finite() {
            let Quantity { item, field } = self;
            return Err(EncodeError::NotFinite { item, field });
        }
        let raw = (value_rad / lsb_rad).round() as i64;
        Ok(raw.rem_euclid(1i64 << bits) as u64)
    }
}

/// The field `field` of item `item`, to quantize a value of.
pub(crate) const fn q(item: &'static str, field: &'static str) -> Quantity {
    Quantity { item, field }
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
    /// Writes the octets `typed` then `further`, FX set on all but the last written, up to
    /// the larger of `min_len` and one past the last non-zero octet (at least 1).
    pub fn write(typed: &[u8], further: &[u8], min_len: usize, out: &mut Vec<u8>) {
        let octets = || typed.iter().chain(further).map(|o| o & 0xFE);
        let last_nonzero = octets()
            .enumerate()
            .filter(|&(_, o)| o != 0)
            .last()
            .map_or(1, |(i, _)| i + 1);
        let n = last_nonzero
            .max(min_len)
            .clamp(1, (typed.len() + further.len()).max(1));
        for (i, o) in octets().take(n).enumerate() {
            out.push(if i + 1 < n { o | 1 } else { o });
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

/// The elements of a repetitive item: a REP octet, then REP elements of `size` octets.
#[inline]
pub(crate) fn repetitions(
    bytes: &[u8],
    size: usize,
) -> Result<std::slice::ChunksExact<'_, u8>, &'static str> {
    let (&rep, rest) = bytes.split_first().ok_or("empty repetitive item")?;
    if rest.len() != rep as usize * size {
        return Err("repetition count disagrees with the item length");
    }
    Ok(rest.chunks_exact(size))
}

/// Appends the REP octet of a repetitive item of `n` elements; more than 255 is a
/// [`EncodeError::BadRawItem`] of `item` saying `too_many`.
pub(crate) fn put_rep(
    out: &mut Vec<u8>,
    n: usize,
    item: &'static str,
    too_many: &'static str,
) -> Result<(), EncodeError> {
    let rep = u8::try_from(n).map_err(|_| EncodeError::BadRawItem {
        item,
        reason: too_many,
    })?;
    out.push(rep);
    Ok(())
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

pub(crate) fn is_zero_u8(v: &u8) -> bool {
    *v == 0
}

/// JSON key of an item: `I048/030` → `I030`, `I048/SP` → `SP`.
pub fn json_key(name: &str) -> String {
    match name.get(5..) {
        Some(tail) if tail.starts_with(|c: char| c.is_ascii_digit()) => format!("I{tail}"),
        Some(tail) => tail.to_string(),
        None => name.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::item::TURN_RAD;

    #[test]
    fn quantization_rounds_and_checks_range() {
        let f = q("t", "f");
        assert_eq!(f.unsigned(1.0 / 256.0, 1.0 / 128.0, 8), Ok(1));
        assert_eq!(f.signed(-1.0, 0.25, 8), Ok(0xFC));
        assert!(f.signed(40.0, 0.25, 8).is_err());
        assert!(f.unsigned(f64::NAN, 1.0, 8).is_err());
        assert_eq!(f.angle(-TURN_RAD / 4.0, TURN_RAD / 65536.0, 16), Ok(49152));
        assert_eq!(signed(0x3FFC, 14), -4);
    }

    #[test]
    fn extents_write_shortest_but_keep_min() {
        let mut out = Vec::new();
        Extents::write(&[0xA0, 0, 0], &[], 1, &mut out);
        assert_eq!(out, vec![0xA0]);
        out.clear();
        Extents::write(&[0xA0, 0, 0], &[], 2, &mut out);
        assert_eq!(out, vec![0xA1, 0x00]);
        out.clear();
        Extents::write(&[0, 0, 0x40], &[], 1, &mut out);
        assert_eq!(out, vec![0x01, 0x01, 0x40]);
        out.clear();
        Extents::write(&[0x80], &[0, 0x10, 0], 1, &mut out);
        assert_eq!(out, vec![0x81, 0x01, 0x10]);
    }
}
