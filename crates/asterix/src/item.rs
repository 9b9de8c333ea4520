//! Building blocks shared by the category modules: the [`Item`] trait, LSB quantization,
//! bit access, and the items common to several categories (data source, time of day,
//! aircraft address, callsign, Mode 3/A code).
//!
//! Rounding rule of every encoder: a value is divided by its LSB and rounded to the nearest
//! integer, halves away from zero (`f64::round`); a value outside the field's range is an
//! [`EncodeError::OutOfRange`], never silently clamped; angles in `[0, 360°)` fields wrap
//! modulo a full turn. Decoding then encoding a decoded value gives back the same raw bits,
//! since `raw × LSB / LSB` is within a rounding error of `raw`.

use serde::ser::{Serialize, Serializer};

use super::declare::{Raw, item};
use super::error::EncodeError;
pub use super::field::{Further, Item, Key, RawItem, hex, json_key, parse_hex, put_be};
pub(crate) use super::field::{be, field, fixed, is_zero_u8, q};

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

item! {
    /// Data source identifier (I001/010, I002/010, I021/010, I034/010, I048/010, I062/010,
    /// I063/010 and I063/050, I065/010): SAC and SIC.
    #[derive(Hash, PartialOrd, Ord)]
    pub struct DataSourceId: fixed 2, "data source" {
        /// System area code.
        sac: u8 = code(16/9),
        /// System identification code.
        sic: u8 = code(8/1),
    }
}

impl std::fmt::Display for DataSourceId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.sac, self.sic)
    }
}

/// LSB of the 3-octet times of day: 1/128 s.
pub const TOD_LSB_S: f64 = 1.0 / 128.0;

item! {
    /// A 3-octet time of day, seconds since midnight UTC, LSB 1/128 s (I048/140, I034/030,
    /// I002/030, I021/071, 072, 073, 075, 077 and 0.26's I021/030, I062/070, I063/030,
    /// I065/030).
    pub struct TimeOfDay: fixed 3, "time of day" {
        /// Seconds since midnight UTC, in `[0, 131072)` (values ≥ 86400 are sent by some
        /// systems around midnight; they are kept as received).
        time_of_day_s: f64 = unsigned(24/1, TOD_LSB_S),
    }
}

/// 24-bit ICAO aircraft address (I021/080, I048/220, I062/380 ADR); serialized as 6 hex digits.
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

/// An 8-character identification in the ICAO 6-bit alphabet (I021/170, I048/240, I062/380 ID),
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

item! {
    /// Track number with 4 spare bits (I021/161, I048/161).
    pub struct TrackNumber: fixed 2, "track number" {
        /// Track number, 0–4095.
        track_number: u16 = number(12/1),
        /// The 4 spare bits as received (zero per the specification), kept for exact round trips.
        #[serde(skip_serializing_if = "is_zero_u8")]
        spare: u8 = spare(16/13),
    }
}

impl Raw for Mode3ACode {
    #[inline(always)]
    fn from_raw(raw: u64) -> Self {
        Mode3ACode(raw as u16)
    }
    #[inline(always)]
    fn to_raw(self) -> u64 {
        u64::from(self.0)
    }
}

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
}
