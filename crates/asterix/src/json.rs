//! JSON-lines output of decoded records: one object per record, the place first
//! (`datagram`, `offset`, `receive_time_s`, `recorded_time_of_day_s`, `source`), then `category` and every item
//! keyed by its name (`"I040"`), fields in SI units with the unit in the name, codes by
//! their mnemonic.
//!
//! The bytes are serde_json's (`serde_json::to_string` of a [`Line`] gives the same line;
//! the tests check it on random and real records), written by a serde serializer of our own
//! into a `Vec<u8>`. Why not serde_json itself: a decoded record is mostly keys (about 70 per
//! record), and serde_json scans every key byte by byte through its escape table and hands
//! each fragment and quote to an `io::Write`. Here a string that needs no escaping (every
//! key, nearly every value) is checked in one pass and copied once.
//!
//! ```
//! use survfuse_asterix::json::{Place, write_line};
//! use survfuse_asterix::{Record, cat034::Cat034Record, item::DataSourceId};
//! let r = Record::Cat034(Cat034Record { i010: Some(DataSourceId { sac: 1, sic: 2 }), ..Default::default() });
//! let mut out = Vec::new();
//! write_line(&mut out, &Place { datagram: 0, offset: 3, receive_time_s: None, recorded_time_of_day_s: None, source: None }, &r).unwrap();
//! assert_eq!(String::from_utf8(out).unwrap(), "{\"datagram\":0,\"offset\":3,\"category\":34,\"I010\":{\"sac\":1,\"sic\":2}}\n");
//! ```

use std::net::SocketAddr;

use serde::ser::{
    SerializeMap, SerializeSeq, SerializeStruct, SerializeStructVariant, SerializeTuple,
    SerializeTupleStruct, SerializeTupleVariant, Serializer,
};

use super::Record;
use super::item::Key;

/// Where a record came from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Place {
    /// Datagram (packet, block) index.
    pub datagram: u64,
    /// Byte offset of the record.
    pub offset: u64,
    /// Receive time, Unix seconds, if known.
    pub receive_time_s: Option<f64>,
    /// Time of day the recording framing stamped the frame with (FINAL, GPS), seconds.
    pub recorded_time_of_day_s: Option<f64>,
    /// Sender, if known.
    pub source: Option<SocketAddr>,
}

/// One output line: the place, then the record's entries (what [`write_line`] writes).
pub struct Line<'a> {
    /// Where the record came from.
    pub place: &'a Place,
    /// The record.
    pub record: &'a Record,
}

impl serde::Serialize for Line<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut m = s.serialize_map(None)?;
        m.serialize_entry(&Key("datagram"), &self.place.datagram)?;
        m.serialize_entry(&Key("offset"), &self.place.offset)?;
        if let Some(t) = self.place.receive_time_s {
            m.serialize_entry(&Key("receive_time_s"), &t)?;
        }
        if let Some(t) = self.place.recorded_time_of_day_s {
            m.serialize_entry(&Key("recorded_time_of_day_s"), &t)?;
        }
        if let Some(a) = &self.place.source {
            m.serialize_entry(&Key("source"), &a.to_string())?;
        }
        m.serialize_entry(&Key("category"), &self.record.category())?;
        self.record.serialize_entries(&mut m)?;
        m.end()
    }
}

/// Appends one record as a JSON line (the object and `\n`). On error (only a `Serialize`
/// implementation can fail) `out` is left as it was.
pub fn write_line(out: &mut Vec<u8>, place: &Place, record: &Record) -> Result<(), Error> {
    let start = out.len();
    let result =
        serde::Serialize::serialize(&Line { place, record }, &mut JsonOut { out: &mut *out });
    match result {
        Ok(()) => {
            out.push(b'\n');
            Ok(())
        }
        Err(e) => {
            out.truncate(start);
            Err(e)
        }
    }
}

/// Appends `value` as JSON, byte for byte as `serde_json::to_writer` would write it.
pub fn write_value<T: serde::Serialize + ?Sized>(
    out: &mut Vec<u8>,
    value: &T,
) -> Result<(), Error> {
    value.serialize(&mut JsonOut { out })
}

/// Why a value could not be written.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct Error(String);

impl serde::ser::Error for Error {
    fn custom<T: std::fmt::Display>(msg: T) -> Self {
        Error(msg.to_string())
    }
}

impl From<Error> for std::io::Error {
    fn from(e: Error) -> Self {
        std::io::Error::other(e)
    }
}

/// The `serialize_<integer>` methods of a serializer, one body for all.
macro_rules! integers {
    ($($method:ident: $ty:ty),* $(,)? => |$ser:ident, $v:ident| $body:expr) => {
        $(
            fn $method(self, $v: $ty) -> Result<(), Error> {
                let $ser = self;
                $body
            }
        )*
    };
}

/// A serializer's states for sequences and maps: all the one type.
macro_rules! states {
    ($state:ty) => {
        type SerializeSeq = $state;
        type SerializeTuple = $state;
        type SerializeTupleStruct = $state;
        type SerializeTupleVariant = $state;
        type SerializeMap = $state;
        type SerializeStruct = $state;
        type SerializeStructVariant = $state;
    };
}

/// The methods both serializers share, writing into `self.out`: a char and a unit variant
/// as strings, a newtype struct as what it wraps.
macro_rules! as_text {
    () => {
        fn serialize_char(self, v: char) -> Result<(), Error> {
            write_str(self.out, v.encode_utf8(&mut [0; 4]));
            Ok(())
        }
        fn serialize_unit_variant(
            self,
            _name: &'static str,
            _index: u32,
            variant: &'static str,
        ) -> Result<(), Error> {
            write_str(self.out, variant);
            Ok(())
        }
        fn serialize_newtype_struct<T: serde::Serialize + ?Sized>(
            self,
            _name: &'static str,
            value: &T,
        ) -> Result<(), Error> {
            value.serialize(self)
        }
    };
}

/// The serializer's methods that open a sequence or a map, one per line: `name(argument
/// types) -> state = open, close;`, or for a variant, wrapped in an object named after it,
/// `variant name -> state = open, close;`.
macro_rules! opens {
    ($( $method:ident ( $($arg:ty),* ) -> $state:ident = $open:literal, $close:literal; )*) => {
        $(
            fn $method(self, $(_: $arg),*) -> Result<Self::$state, Error> {
                Ok(self.open($open, $close))
            }
        )*
    };
    ($( variant $method:ident -> $state:ident = $open:literal, $close:literal; )*) => {
        $(
            fn $method(
                self,
                _name: &'static str,
                _index: u32,
                variant: &'static str,
                _len: usize,
            ) -> Result<Self::$state, Error> {
                Ok(self.open_variant(variant, $open, $close))
            }
        )*
    };
}

/// The methods of the key serializer that reject their value (a key must be a string), one
/// per line: `name(argument types) -> output;`.
macro_rules! not_a_key {
    ($( $method:ident $(<$t:ident>)? ( $($arg:ty),* ) -> $out:ty; )*) => {
        $(
            fn $method $(<$t: serde::Serialize + ?Sized>)? (self, $(_: $arg),*) -> Result<$out, Error> {
                Err(key_must_be_a_string())
            }
        )*
    };
}

/// The serializer: compact JSON appended to a `Vec<u8>`, with serde_json's conventions
/// (non-finite floats as `null`, unit variants as strings, other variants as one-entry
/// objects, bytes as arrays of numbers, numeric and boolean map keys quoted).
struct JsonOut<'v> {
    out: &'v mut Vec<u8>,
}

/// serde_json's escape classes: 0 none, else the character after the backslash (`u` for
/// `\u00XX`).
static ESCAPE: [u8; 256] = {
    let mut t = [0u8; 256];
    let mut i = 0;
    while i < 0x20 {
        t[i] = b'u';
        i += 1;
    }
    t[0x08] = b'b';
    t[0x09] = b't';
    t[0x0A] = b'n';
    t[0x0C] = b'f';
    t[0x0D] = b'r';
    t[b'"' as usize] = b'"';
    t[b'\\' as usize] = b'\\';
    t
};

#[inline(always)]
fn write_str(out: &mut Vec<u8>, s: &str) {
    let bytes = s.as_bytes();
    out.reserve(bytes.len() + 2);
    out.push(b'"');
    if needs_escape(bytes) {
        write_escaped(out, bytes);
    } else {
        out.extend_from_slice(bytes);
    }
    out.push(b'"');
}

/// Whether any byte is `"`, `\\` or a control character (for a constant key, inlined,
/// this folds away).
#[inline(always)]
fn needs_escape(bytes: &[u8]) -> bool {
    bytes.iter().any(|&b| ESCAPE[b as usize] != 0)
}

#[cold]
fn write_escaped(out: &mut Vec<u8>, bytes: &[u8]) {
    const HEX: &[u8; 16] = b"0123456789abcdef";
    let mut run = 0;
    for (i, &b) in bytes.iter().enumerate() {
        let e = ESCAPE[b as usize];
        if e == 0 {
            continue;
        }
        out.extend_from_slice(&bytes[run..i]);
        run = i + 1;
        if e == b'u' {
            out.extend_from_slice(&[
                b'\\',
                b'u',
                b'0',
                b'0',
                HEX[(b >> 4) as usize],
                HEX[(b & 0xF) as usize],
            ]);
        } else {
            out.extend_from_slice(&[b'\\', e]);
        }
    }
    out.extend_from_slice(&bytes[run..]);
}

fn write_int<I: itoa::Integer>(out: &mut Vec<u8>, v: I) {
    out.extend_from_slice(itoa::Buffer::new().format(v).as_bytes());
}

#[inline]
fn write_f64(out: &mut Vec<u8>, v: f64) {
    // most of a record's numbers sit on a grid of 1/256 or coarser (times of day are
    // multiples of 1/128 s): below 2^26 such a number's exact decimal expansion is also its
    // shortest round-trip form (any shorter decimal is at least 1e-8 away, more than half an
    // ULP), which is what zmij writes; written here with integer arithmetic
    let scaled = v * 256.0;
    if v != 0.0 && scaled == scaled.trunc() && scaled.abs() < (1u64 << 34) as f64 {
        write_dyadic(out, scaled as i64);
        return;
    }
    if v.is_finite() {
        out.extend_from_slice(zmij::Buffer::new().format_finite(v).as_bytes());
    } else {
        out.extend_from_slice(b"null");
    }
}

/// The 256 fractions `r / 256` after the point, to eight digits (1/256 = 0.00390625), with
/// how many to keep (no trailing zeros; one `0` for an integer).
static FRACTIONS: [([u8; 8], u8); 256] = {
    let mut t = [([b'0'; 8], 1u8); 256];
    let mut r = 1;
    while r < 256 {
        let mut frac = r as u32 * 390_625;
        let mut digits = [b'0'; 8];
        let mut i = 8;
        while i > 0 {
            i -= 1;
            digits[i] = b'0' + (frac % 10) as u8;
            frac /= 10;
        }
        let mut keep = 8;
        while digits[keep - 1] == b'0' {
            keep -= 1;
        }
        t[r] = (digits, keep as u8);
        r += 1;
    }
    t
};

/// Writes `k / 256` (`k ≠ 0`, `|k| < 2^34`) as zmij would: `-`, the integer part, `.`, the
/// fraction's digits without trailing zeros (`.0` for an integer).
#[inline]
fn write_dyadic(out: &mut Vec<u8>, k: i64) {
    if k < 0 {
        out.push(b'-');
    }
    let k = k.unsigned_abs();
    write_int(out, k >> 8);
    out.push(b'.');
    let (digits, keep) = &FRACTIONS[(k & 0xFF) as usize];
    // a fixed-size copy, then the trailing zeros cut
    out.extend_from_slice(digits);
    out.truncate(out.len() - (8 - *keep as usize));
}

fn write_f32(out: &mut Vec<u8>, v: f32) {
    if v.is_finite() {
        out.extend_from_slice(zmij::Buffer::new().format_finite(v).as_bytes());
    } else {
        out.extend_from_slice(b"null");
    }
}

/// A `{` or `[` being filled: writes the separators.
struct Compound<'s, 'v> {
    ser: &'s mut JsonOut<'v>,
    first: bool,
    /// Closing bytes: `]`, `}`, or `}}` / `]}` for a variant wrapped in an object.
    close: &'static [u8],
}

impl Compound<'_, '_> {
    #[inline(always)]
    fn separate(&mut self) {
        if self.first {
            self.first = false;
        } else {
            self.ser.out.push(b',');
        }
    }
}

impl<'s, 'v> JsonOut<'v> {
    fn open(&'s mut self, open: u8, close: &'static [u8]) -> Compound<'s, 'v> {
        self.out.push(open);
        Compound {
            ser: self,
            first: true,
            close,
        }
    }

    fn open_variant(
        &'s mut self,
        variant: &str,
        open: u8,
        close: &'static [u8],
    ) -> Compound<'s, 'v> {
        self.out.push(b'{');
        write_str(self.out, variant);
        self.out.push(b':');
        self.open(open, close)
    }
}

impl<'s, 'v> Serializer for &'s mut JsonOut<'v> {
    type Ok = ();
    type Error = Error;
    states!(Compound<'s, 'v>);

    fn serialize_bool(self, v: bool) -> Result<(), Error> {
        self.out
            .extend_from_slice(if v { b"true" } else { b"false" });
        Ok(())
    }
    integers!(
        serialize_i8: i8, serialize_i16: i16, serialize_i32: i32, serialize_i64: i64,
        serialize_i128: i128, serialize_u16: u16, serialize_u32: u32, serialize_u64: u64,
        serialize_u128: u128 => |ser, v| {
            write_int(ser.out, v);
            Ok(())
        }
    );
    #[inline(always)]
    fn serialize_u8(self, v: u8) -> Result<(), Error> {
        // most are one-bit flags
        if v < 10 {
            self.out.push(b'0' + v);
        } else {
            write_int(self.out, v);
        }
        Ok(())
    }
    fn serialize_f32(self, v: f32) -> Result<(), Error> {
        write_f32(self.out, v);
        Ok(())
    }
    fn serialize_f64(self, v: f64) -> Result<(), Error> {
        write_f64(self.out, v);
        Ok(())
    }
    as_text!();
    fn serialize_str(self, v: &str) -> Result<(), Error> {
        write_str(self.out, v);
        Ok(())
    }
    fn serialize_bytes(self, v: &[u8]) -> Result<(), Error> {
        let mut seq = self.open(b'[', b"]");
        for &b in v {
            seq.separate();
            write_int(seq.ser.out, b);
        }
        SerializeSeq::end(seq)
    }
    fn serialize_none(self) -> Result<(), Error> {
        self.serialize_unit()
    }
    fn serialize_some<T: serde::Serialize + ?Sized>(self, value: &T) -> Result<(), Error> {
        value.serialize(self)
    }
    fn serialize_unit(self) -> Result<(), Error> {
        self.out.extend_from_slice(b"null");
        Ok(())
    }
    fn serialize_unit_struct(self, _name: &'static str) -> Result<(), Error> {
        self.serialize_unit()
    }
    fn serialize_newtype_variant<T: serde::Serialize + ?Sized>(
        self,
        _name: &'static str,
        _index: u32,
        variant: &'static str,
        value: &T,
    ) -> Result<(), Error> {
        self.out.push(b'{');
        write_str(self.out, variant);
        self.out.push(b':');
        value.serialize(&mut *self)?;
        self.out.push(b'}');
        Ok(())
    }
    opens! {
        serialize_seq(Option<usize>) -> SerializeSeq = b'[', b"]";
        serialize_tuple(usize) -> SerializeTuple = b'[', b"]";
        serialize_tuple_struct(&'static str, usize) -> SerializeTupleStruct = b'[', b"]";
        serialize_map(Option<usize>) -> SerializeMap = b'{', b"}";
        serialize_struct(&'static str, usize) -> SerializeStruct = b'{', b"}";
    }
    opens! {
        variant serialize_tuple_variant -> SerializeTupleVariant = b'[', b"]}";
        variant serialize_struct_variant -> SerializeStructVariant = b'{', b"}}";
    }
    fn collect_str<T: std::fmt::Display + ?Sized>(self, value: &T) -> Result<(), Error> {
        use std::fmt::Write as _;
        struct Raw<'a>(&'a mut Vec<u8>);
        impl std::fmt::Write for Raw<'_> {
            fn write_str(&mut self, s: &str) -> std::fmt::Result {
                self.0.extend_from_slice(s.as_bytes());
                Ok(())
            }
        }
        // formatted in place, escaped afterwards only if it has to be
        let start = self.out.len();
        self.out.push(b'"');
        write!(Raw(self.out), "{value}")
            .map_err(|_| Error("a Display implementation failed".into()))?;
        if needs_escape(&self.out[start + 1..]) {
            let text = self.out.split_off(start + 1);
            write_escaped(self.out, &text);
        }
        self.out.push(b'"');
        Ok(())
    }
}

impl SerializeSeq for Compound<'_, '_> {
    type Ok = ();
    type Error = Error;
    fn serialize_element<T: serde::Serialize + ?Sized>(&mut self, value: &T) -> Result<(), Error> {
        self.separate();
        value.serialize(&mut *self.ser)
    }
    #[inline(always)]
    fn end(self) -> Result<(), Error> {
        match self.close {
            [b] => self.ser.out.push(*b),
            close => self.ser.out.extend_from_slice(close),
        }
        Ok(())
    }
}

/// The tuple forms write what a sequence writes.
macro_rules! as_seq {
    ($($trait:ident :: $method:ident),*) => {
        $(
            impl $trait for Compound<'_, '_> {
                type Ok = ();
                type Error = Error;
                fn $method<T: serde::Serialize + ?Sized>(&mut self, value: &T) -> Result<(), Error> {
                    SerializeSeq::serialize_element(self, value)
                }
                #[inline(always)]
                fn end(self) -> Result<(), Error> {
                    SerializeSeq::end(self)
                }
            }
        )*
    };
}

as_seq!(
    SerializeTuple::serialize_element,
    SerializeTupleStruct::serialize_field,
    SerializeTupleVariant::serialize_field
);

/// `"key":` (after a `,` unless first): one copy of constant length once inlined.
#[inline(always)]
fn write_key(c: &mut Compound<'_, '_>, key: &str) {
    if needs_escape(key.as_bytes()) {
        c.separate();
        write_str(c.ser.out, key);
        c.ser.out.push(b':');
        return;
    }
    let key = key.as_bytes();
    let out = &mut *c.ser.out;
    let comma = usize::from(!c.first);
    c.first = false;
    if key.len() <= 28 {
        // `,"key":` built on the stack from the constant key, then one copy
        let mut token = [0u8; 32];
        token[0] = b',';
        token[1] = b'"';
        token[2..2 + key.len()].copy_from_slice(key);
        token[2 + key.len()] = b'"';
        token[3 + key.len()] = b':';
        out.extend_from_slice(&token[1 - comma..4 + key.len()]);
    } else {
        if comma == 1 {
            out.push(b',');
        }
        out.push(b'"');
        out.extend_from_slice(key);
        out.extend_from_slice(b"\":");
    }
}

impl SerializeMap for Compound<'_, '_> {
    type Ok = ();
    type Error = Error;
    // inlined like the struct fields: a record's item keys are constants too
    #[inline(always)]
    fn serialize_entry<K: serde::Serialize + ?Sized, V: serde::Serialize + ?Sized>(
        &mut self,
        key: &K,
        value: &V,
    ) -> Result<(), Error> {
        self.serialize_key(key)?;
        value.serialize(&mut *self.ser)
    }
    #[inline(always)]
    fn serialize_key<T: serde::Serialize + ?Sized>(&mut self, key: &T) -> Result<(), Error> {
        self.separate();
        key.serialize(MapKey { out: self.ser.out })?;
        self.ser.out.push(b':');
        Ok(())
    }
    fn serialize_value<T: serde::Serialize + ?Sized>(&mut self, value: &T) -> Result<(), Error> {
        value.serialize(&mut *self.ser)
    }
    #[inline(always)]
    fn end(self) -> Result<(), Error> {
        SerializeSeq::end(self)
    }
}

/// The struct forms write a key and a value.
macro_rules! as_struct {
    ($($trait:ident),*) => {
        $(
            impl $trait for Compound<'_, '_> {
                type Ok = ();
                type Error = Error;
                // inlined into every derived `serialize`, where the key is a constant: its
                // check folds away and its copy becomes a few moves
                #[inline(always)]
                fn serialize_field<T: serde::Serialize + ?Sized>(
                    &mut self,
                    key: &'static str,
                    value: &T,
                ) -> Result<(), Error> {
                    write_key(self, key);
                    value.serialize(&mut *self.ser)
                }
                #[inline(always)]
                fn end(self) -> Result<(), Error> {
                    SerializeSeq::end(self)
                }
            }
        )*
    };
}

as_struct!(SerializeStruct, SerializeStructVariant);

/// A map key: strings as they are; integers, booleans and chars quoted (as serde_json does);
/// anything else is an error.
struct MapKey<'a> {
    out: &'a mut Vec<u8>,
}

fn key_must_be_a_string() -> Error {
    Error("key must be a string".into())
}

impl MapKey<'_> {
    fn quoted_int<I: itoa::Integer>(self, v: I) -> Result<(), Error> {
        self.out.push(b'"');
        write_int(self.out, v);
        self.out.push(b'"');
        Ok(())
    }
}

impl Serializer for MapKey<'_> {
    type Ok = ();
    type Error = Error;
    states!(serde::ser::Impossible<(), Error>);

    #[inline(always)]
    fn serialize_str(self, v: &str) -> Result<(), Error> {
        write_str(self.out, v);
        Ok(())
    }
    as_text!();
    fn serialize_bool(self, v: bool) -> Result<(), Error> {
        self.serialize_str(if v { "true" } else { "false" })
    }
    integers!(
        serialize_i8: i8, serialize_i16: i16, serialize_i32: i32, serialize_i64: i64,
        serialize_i128: i128, serialize_u8: u8, serialize_u16: u16, serialize_u32: u32,
        serialize_u64: u64, serialize_u128: u128 => |key, v| key.quoted_int(v)
    );
    not_a_key! {
        serialize_f32(f32) -> ();
        serialize_f64(f64) -> ();
        serialize_bytes(&[u8]) -> ();
        serialize_none() -> ();
        serialize_some<T>(&T) -> ();
        serialize_unit() -> ();
        serialize_unit_struct(&'static str) -> ();
        serialize_newtype_variant<T>(&'static str, u32, &'static str, &T) -> ();
        serialize_seq(Option<usize>) -> Self::SerializeSeq;
        serialize_tuple(usize) -> Self::SerializeTuple;
        serialize_tuple_struct(&'static str, usize) -> Self::SerializeTupleStruct;
        serialize_tuple_variant(&'static str, u32, &'static str, usize) -> Self::SerializeTupleVariant;
        serialize_map(Option<usize>) -> Self::SerializeMap;
        serialize_struct(&'static str, usize) -> Self::SerializeStruct;
        serialize_struct_variant(&'static str, u32, &'static str, usize) -> Self::SerializeStructVariant;
    }
    fn collect_str<T: std::fmt::Display + ?Sized>(self, value: &T) -> Result<(), Error> {
        write_str(self.out, &value.to_string());
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    //! Against serde_json, the reference for every byte.
    use super::*;
    use proptest::prelude::*;
    use std::collections::BTreeMap;

    fn ours<T: serde::Serialize + ?Sized>(v: &T) -> Result<String, Error> {
        let mut out = Vec::new();
        write_value(&mut out, v)?;
        Ok(String::from_utf8(out).expect("utf-8"))
    }

    fn same<T: serde::Serialize + ?Sized>(v: &T) {
        let reference = serde_json::to_string(v).expect("serde_json");
        assert_eq!(ours(v).expect("ours"), reference);
    }

    #[derive(serde::Serialize)]
    enum Shape {
        Unit,
        Newtype(u8),
        Tuple(i16, f32),
        Struct { a: Option<u64>, b: char },
    }

    #[derive(serde::Serialize)]
    struct Unit;

    #[derive(serde::Serialize)]
    struct Everything<'a> {
        t: bool,
        f: bool,
        i8: i8,
        i64: i64,
        i128: i128,
        u128: u128,
        f32_nan: f32,
        f64_inf: f64,
        f64_neg_zero: f64,
        tiny: f64,
        huge: f64,
        none: Option<u8>,
        unit: (),
        unit_struct: Unit,
        shapes: Vec<Shape>,
        #[serde(with = "serde_bytes_like")]
        bytes: &'a [u8],
        tuple: (u8, &'a str),
        empty: Vec<u8>,
        empty_map: BTreeMap<String, u8>,
        int_keys: BTreeMap<i32, &'a str>,
        bool_keys: BTreeMap<bool, u8>,
        #[serde(rename = "needs \"escaping\"\n")]
        renamed: u8,
        a_field_name_longer_than_the_stack_token: u8,
        display: DisplayOf,
    }

    struct DisplayOf(&'static str);
    impl serde::Serialize for DisplayOf {
        fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
            s.collect_str(&format_args!("{}\t{}", self.0, 42))
        }
    }

    mod serde_bytes_like {
        pub fn serialize<S: serde::Serializer>(b: &[u8], s: S) -> Result<S::Ok, S::Error> {
            s.serialize_bytes(b)
        }
    }

    #[test]
    fn every_shape_of_the_data_model_as_serde_json_writes_it() {
        same(&Everything {
            t: true,
            f: false,
            i8: -128,
            i64: i64::MIN,
            i128: i128::MIN,
            u128: u128::MAX,
            f32_nan: f32::NAN,
            f64_inf: f64::NEG_INFINITY,
            f64_neg_zero: -0.0,
            tiny: 1e-300,
            huge: 1.5e300,
            none: None,
            unit: (),
            unit_struct: Unit,
            shapes: vec![
                Shape::Unit,
                Shape::Newtype(7),
                Shape::Tuple(-3, 0.1),
                Shape::Struct {
                    a: Some(u64::MAX),
                    b: '"',
                },
                Shape::Struct { a: None, b: 'é' },
            ],
            bytes: &[0, 1, 255],
            tuple: (9, "a\\b\u{1}\u{7f}\u{1F600}"),
            empty: Vec::new(),
            empty_map: BTreeMap::new(),
            int_keys: [(-5, "x"), (12, "y")].into_iter().collect(),
            bool_keys: [(false, 0), (true, 1)].into_iter().collect(),
            renamed: 1,
            a_field_name_longer_than_the_stack_token: 2,
            display: DisplayOf("tab\\"),
        });
    }

    #[test]
    fn a_key_that_is_not_a_string_is_an_error_as_in_serde_json() {
        let m: BTreeMap<Vec<u8>, u8> = [(vec![1], 1)].into_iter().collect();
        assert!(serde_json::to_string(&m).is_err());
        assert_eq!(ours(&m), Err(Error("key must be a string".into())));
    }

    #[test]
    fn every_fraction_on_the_1_256_grid() {
        // the integer-arithmetic path against zmij's shortest form, for every fraction and
        // integer parts from 0 to beyond a day, both signs, and the grid's upper edge
        for int in (0..90_000u64).step_by(7).chain([(1 << 26) - 1]) {
            for r in 0..256u64 {
                let v = (int as f64) + r as f64 / 256.0;
                same(&v);
                same(&-v);
            }
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(2000))]

        #[test]
        fn any_string(s in any::<String>(), key in any::<String>()) {
            same(&s);
            let m: BTreeMap<String, String> = [(key, s.clone())].into_iter().collect();
            same(&m);
        }

        #[test]
        fn any_double(bits in any::<u64>()) {
            same(&f64::from_bits(bits));
        }

        #[test]
        fn any_double_on_a_coarse_grid(k in -(1i64 << 40)..(1i64 << 40), shift in 0u32..12) {
            same(&(k as f64 / (1u64 << shift) as f64));
        }

        #[test]
        fn any_float(bits in any::<u32>()) {
            same(&f32::from_bits(bits));
        }
    }
}
