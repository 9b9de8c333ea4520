//! The declaration macros of the category modules: every data item, UAP and record is one
//! table, from which its struct, decode, encode, JSON form, random values and docs follow.
//!
//! - `item!` declares items whose subfields are bit fields at fixed places (the shape of most
//!   ASTERIX items), one line per subfield: its field, its type, its bits as the EUROCONTROL
//!   editions number them (`32/17`: bits 32 to 17, `16`: bit 16 alone, bit 1 the least
//!   significant; in an extended or compound item per octet, `2: 8/6` being bits 8 to 6 of
//!   the second octet or subfield) and how they read.
//! - `asterix_record!` declares a category's record (one `Option` per typed item, by FRN)
//!   and its UAP, the structure of every item seven FRNs to a line as the FSPEC flags them.
//!
//! A subfield reads as one of:
//!
//! | kind | field type | decodes to | encodes |
//! |---|---|---|---|
//! | `code(bits)` | `u8`, `u16`, `i8`, [`Mode3ACode`](crate::item::Mode3ACode) | the raw bits | the low bits of the value |
//! | `spare(bits)` | `u8` | the raw bits, kept for exact round trips | the same; random values leave them 0 |
//! | `number(bits)` | `u8`, `u16` | the raw bits | the value, or [`EncodeError::OutOfRange`](crate::EncodeError::OutOfRange) past the field |
//! | `unsigned(bits, LSB)` | `f64` | raw × LSB | value / LSB rounded, range-checked |
//! | `signed(bits, LSB)` | `f64` | two's complement × LSB | the same, signed |
//! | `angle(bits, LSB)` | `f64` | raw × LSB | value / LSB rounded, modulo a full turn |
//!
//! ```text
//! item! {
//!     /// I048/040 measured position: slant range and azimuth from the radar.
//!     pub struct MeasuredPolar: fixed 4, "I048/040" {
//!         /// Slant range, LSB 1/256 NM (7.234 m), below 256 NM.
//!         rho_m: f64 = unsigned(32/17, RHO_LSB_M),
//!         /// Azimuth from north, clockwise, LSB 360°/2¹⁶, in `[0, 2π)`.
//!         theta_rad: f64 = angle(16/1, THETA_LSB_RAD),
//!     }
//! }
//! ```
//!
//! The structure is `fixed N` (N octets), `extended N` (an FX chain, N octets typed; the
//! struct also gets `extents`, the octets received, which an encoder writes at least, and
//! `further`, the octets beyond N kept as received) or `compound N` (a one-octet primary
//! subfield flagging up to N one-octet subfields, each an `Option`, a flagged subfield that
//! is not declared being an error); a repetitive item,
//! `pub struct Name(pub Vec<Element>): repetitive N, "name", "too many";`, is a REP octet
//! then elements of N octets, each an [`Item`](crate::item::Item). The string names the
//! item in encoding errors. Debug, Clone, Copy, PartialEq, Default and Serialize are
//! derived, and Eq when every subfield is an integer.

use super::framing::Uap;

/// A subfield's raw bits as a value of its field type, and back.
pub(crate) trait Raw: Copy {
    /// The value of raw bits (already shifted down and masked to the field).
    fn from_raw(raw: u64) -> Self;
    /// The value's bits.
    fn to_raw(self) -> u64;
}

/// [`Raw`] for the integer field types: the bits as the integer (`i8` as two's complement).
macro_rules! raw_integers {
    ($($ty:ty => $unsigned:ty),*) => {
        $(
            impl Raw for $ty {
                #[inline(always)]
                fn from_raw(raw: u64) -> Self {
                    raw as $unsigned as $ty
                }
                #[inline(always)]
                fn to_raw(self) -> u64 {
                    u64::from(self as $unsigned)
                }
            }
        )*
    };
}

raw_integers!(u8 => u8, u16 => u16, i8 => u8);

/// The mask of a `width`-bit field.
#[inline(always)]
pub(crate) const fn mask(width: u32) -> u64 {
    if width >= 64 {
        u64::MAX
    } else {
        (1u64 << width) - 1
    }
}

/// Whether bit fields (`(shift, width)`) lie within `bits` bits and do not overlap: checked
/// when compiling every item.
pub(crate) const fn fields_fit(fields: &[(u32, u32)], bits: u32) -> bool {
    let mut seen = 0u64;
    let mut i = 0;
    while i < fields.len() {
        let (shift, width) = fields[i];
        if width == 0 || shift + width > bits {
            return false;
        }
        let m = mask(width) << shift;
        if seen & m != 0 {
            return false;
        }
        seen |= m;
        i += 1;
    }
    true
}

/// Whether entry `frn` of `uap` is an item whose name ends as `key` does (`"I040"` for
/// `I048/040`): checked when compiling every record row.
pub(crate) const fn uap_names(uap: &Uap, frn: usize, key: &str) -> bool {
    if frn == 0 || frn > uap.len() {
        return false;
    }
    let Some(def) = &uap[frn - 1] else {
        return false;
    };
    let (name, key) = (def.name.as_bytes(), key.as_bytes());
    // `I048/040` against `I040`, `I048/SP` against `SP`
    let tail = match key {
        [b'I', rest @ ..] if !rest.is_empty() && rest[0].is_ascii_digit() => rest,
        _ => key,
    };
    if name.len() != 5 + tail.len() {
        return false;
    }
    let mut i = 0;
    while i < tail.len() {
        if name[5 + i] != tail[i] {
            return false;
        }
        i += 1;
    }
    true
}

/// The structure of a UAP entry from its short form: `2` fixed, `fx` extended, `ex`
/// explicit, `rfx` repetitive one-octet FX chain, `[8]` repetitive, `[3 fx]` repetitive
/// FX-chained elements of 3 octets, `(2 - fx [6])` compound with its subfields (`-` unused),
/// `(1 * 31)` compound of 31 one-octet subfields.
macro_rules! uap_format {
    (fx) => {
        $crate::framing::Format::Extended
    };
    (ex) => {
        $crate::framing::Format::Explicit
    };
    (rfx) => {
        $crate::framing::Format::RepetitiveFx
    };
    ([$n:literal]) => {
        $crate::framing::Format::Repetitive($n)
    };
    ([$n:literal fx]) => {
        $crate::framing::Format::RepetitiveFxN($n)
    };
    (($sub:tt * $n:literal)) => {
        $crate::framing::Format::Compound(&[Some($crate::declare::uap_format!($sub)); $n])
    };
    (($($sub:tt)*)) => {
        $crate::framing::Format::Compound(&[$($crate::declare::uap_subfield!($sub)),*])
    };
    ($n:literal) => {
        $crate::framing::Format::Fixed($n)
    };
}

/// A compound item's subfield in a UAP: `-` unused, else its structure.
macro_rules! uap_subfield {
    (-) => {
        None
    };
    ($sub:tt) => {
        Some($crate::declare::uap_format!($sub))
    };
}

/// A UAP entry: `-` a spare FRN, else `item: structure`.
macro_rules! uap_entry {
    ($prefix:literal, -) => {
        None
    };
    ($prefix:literal, $item:tt : $format:tt) => {
        Some($crate::framing::ItemDef {
            name: concat!($prefix, "/", stringify!($item)),
            format: $crate::declare::uap_format!($format),
        })
    };
}

/// The place of a subfield written `hi/lo` (bits hi to lo) or `hi` (one bit): its shift
/// above bit 1 and its width, `(shift, width)`.
macro_rules! at {
    ($hi:literal) => {
        ($hi - 1, 1)
    };
    ($hi:literal $lo:literal) => {
        ($lo - 1, $hi + 1 - $lo)
    };
}

/// A subfield's value from its raw bits `$raw` (`$width` wide).
macro_rules! decode_field {
    (code, $ty:ty, $raw:expr, $width:expr) => {
        <$ty as $crate::declare::Raw>::from_raw($raw)
    };
    (spare, $ty:ty, $raw:expr, $width:expr) => {
        <$ty as $crate::declare::Raw>::from_raw($raw)
    };
    (number, $ty:ty, $raw:expr, $width:expr) => {
        <$ty as $crate::declare::Raw>::from_raw($raw)
    };
    (unsigned, $ty:ty, $raw:expr, $width:expr, $lsb:expr) => {
        $raw as f64 * $lsb
    };
    (angle, $ty:ty, $raw:expr, $width:expr, $lsb:expr) => {
        $raw as f64 * $lsb
    };
    (signed, $ty:ty, $raw:expr, $width:expr, $lsb:expr) => {
        $crate::field::signed($raw, $width) as f64 * $lsb
    };
}

/// A subfield's raw bits (not yet shifted into place) from its value `$value`, or an
/// [`EncodeError`](crate::EncodeError) returned from the enclosing `encode`.
macro_rules! encode_field {
    (code, $item:literal, $field:ident, $value:expr, $width:expr) => {
        $crate::declare::Raw::to_raw($value) & $crate::declare::mask($width)
    };
    (spare, $item:literal, $field:ident, $value:expr, $width:expr) => {
        $crate::declare::Raw::to_raw($value) & $crate::declare::mask($width)
    };
    (number, $item:literal, $field:ident, $value:expr, $width:expr) => {{
        let raw = $crate::declare::Raw::to_raw($value);
        let max = $crate::declare::mask($width);
        if raw > max {
            return Err($crate::EncodeError::OutOfRange {
                item: $item,
                field: stringify!($field),
                value: raw as f64,
                min: 0.0,
                max: max as f64,
            });
        }
        raw
    }};
    (unsigned, $item:literal, $field:ident, $value:expr, $width:expr, $lsb:expr) => {
        $crate::field::q($item, stringify!($field)).unsigned($value, $lsb, $width)?
    };
    (signed, $item:literal, $field:ident, $value:expr, $width:expr, $lsb:expr) => {
        $crate::field::q($item, stringify!($field)).signed($value, $lsb, $width)?
    };
    (angle, $item:literal, $field:ident, $value:expr, $width:expr, $lsb:expr) => {
        $crate::field::q($item, stringify!($field)).angle($value, $lsb, $width)?
    };
}

/// A random value of a subfield on its grid from the draw `$raw` (for [`crate::synth`]):
/// spare bits stay 0.
#[cfg(feature = "synth")]
macro_rules! synth_field {
    (spare, $ty:ty, $raw:expr, $width:expr) => {{
        let _ = ($raw, $width);
        <$ty as $crate::declare::Raw>::from_raw(0)
    }};
    ($kind:ident, $ty:ty, $raw:expr, $width:expr $(, $lsb:expr)?) => {
        $crate::declare::decode_field!($kind, $ty, $raw, $width $(, $lsb)?)
    };
}

/// Whether a subfield kind is `spare`.
#[cfg(feature = "synth")]
macro_rules! is_spare {
    (spare) => {
        true
    };
    ($kind:ident) => {
        false
    };
}

/// `impl Eq` for an item whose subfield kinds are all integers.
macro_rules! eq_if_integers {
    ($name:ident;) => {
        impl Eq for $name {}
    };
    ($name:ident; code $($rest:ident)*) => {
        $crate::declare::eq_if_integers!($name; $($rest)*);
    };
    ($name:ident; spare $($rest:ident)*) => {
        $crate::declare::eq_if_integers!($name; $($rest)*);
    };
    ($name:ident; number $($rest:ident)*) => {
        $crate::declare::eq_if_integers!($name; $($rest)*);
    };
    ($name:ident; $float:ident $($rest:ident)*) => {};
}

/// Declares data items of bit fields (see the module docs), one after the other, with the
/// constants (their LSBs) among them.
macro_rules! item {
    () => {};
    (
        $(#[$meta:meta])*
        pub struct $name:ident(pub Vec<$element:ty>):
            repetitive $size:literal, $item:literal, $too_many:literal;
        $($rest:tt)*
    ) => {
        $(#[$meta])*
        #[derive(Debug, Clone, PartialEq, Eq, Default, serde::Serialize)]
        #[serde(transparent)]
        pub struct $name(pub Vec<$element>);

        impl $crate::field::Item for $name {
            #[inline]
            fn decode(bytes: &[u8]) -> Result<Self, &'static str> {
                $crate::field::repetitions(bytes, $size)?
                    .map(<$element as $crate::field::Item>::decode)
                    .collect::<Result<_, _>>()
                    .map($name)
            }
            fn encode(&self, out: &mut Vec<u8>) -> Result<(), $crate::EncodeError> {
                $crate::field::put_rep(out, self.0.len(), $item, $too_many)?;
                self.0.iter().try_for_each(|e| $crate::field::Item::encode(e, out))
            }
        }

        $crate::declare::item! { $($rest)* }
    };
    (
        $(#[$meta:meta])*
        $vis:vis const $const:ident : $ty:ty = $value:expr;
        $($rest:tt)*
    ) => {
        $(#[$meta])*
        $vis const $const: $ty = $value;
        $crate::declare::item! { $($rest)* }
    };
    (
        $(#[$meta:meta])*
        pub struct $name:ident : $structure:ident $n:literal, $item:literal { $($body:tt)* }
        $($rest:tt)*
    ) => {
        $crate::declare::item_of!($structure { $(#[$meta])* $name, $n, $item, $($body)* });
        $crate::declare::item! { $($rest)* }
    };
}

/// One item of [`item!`], by its structure.
macro_rules! item_of {
    (
        fixed {
            $(#[$meta:meta])* $name:ident, $len:literal, $item:literal,
            $(
                $(#[$fmeta:meta])*
                $field:ident : $ty:ty =
                    $kind:ident ( $hi:literal $(/ $lo:literal)? $(, $lsb:expr)? )
            ),* $(,)?
        }
    ) => {
        $(#[$meta])*
        #[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
        pub struct $name {
            $( $(#[$fmeta])* pub $field: $ty, )*
        }

        $crate::declare::eq_if_integers!($name; $($kind)*);

        const _: () = assert!(
            $len <= 8
                && $crate::declare::fields_fit(
                    &[$($crate::declare::at!($hi $($lo)?)),*],
                    8 * $len,
                ),
            concat!(stringify!($name), ": bit fields overlap or overrun the item"),
        );

        impl $crate::field::Item for $name {
            #[inline]
            fn decode(bytes: &[u8]) -> Result<Self, &'static str> {
                let v = $crate::field::be(&$crate::field::fixed::<$len>(bytes)?);
                Ok($name {
                    $( $field: {
                        let (shift, width) = $crate::declare::at!($hi $($lo)?);
                        let raw = $crate::field::field(v, shift, width);
                        $crate::declare::decode_field!($kind, $ty, raw, width $(, $lsb)?)
                    }, )*
                })
            }

            fn encode(&self, out: &mut Vec<u8>) -> Result<(), $crate::EncodeError> {
                let mut v = 0u64;
                $(
                    let (shift, width) = $crate::declare::at!($hi $($lo)?);
                    let value = self.$field;
                    v |= $crate::declare::encode_field!(
                        $kind, $item, $field, value, width $(, $lsb)?
                    ) << shift;
                )*
                $crate::field::put_be(out, v, $len);
                Ok(())
            }
        }

        #[cfg(feature = "synth")]
        impl $name {
            /// A random value on the item's grid, each field from one draw (spare bits 0).
            #[allow(dead_code)]
            pub(crate) fn synth(draw: &mut dyn FnMut() -> u64) -> Self {
                $name {
                    $( $field: {
                        let (_, width) = $crate::declare::at!($hi $($lo)?);
                        let raw = draw() & $crate::declare::mask(width);
                        $crate::declare::synth_field!($kind, $ty, raw, width $(, $lsb)?)
                    }, )*
                }
            }
        }
    };

    (
        extended {
            $(#[$meta:meta])* $name:ident, $n:literal, $item:literal,
            $(
                $(#[$fmeta:meta])*
                $field:ident : $ty:ty =
                    $kind:ident ( $oct:literal : $hi:literal $(/ $lo:literal)? )
            ),* $(,)?
        }
    ) => {
        $(#[$meta])*
        #[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
        pub struct $name {
            /// Number of octets received (an encoder writes at least this many).
            pub extents: u8,
            $( $(#[$fmeta])* pub $field: $ty, )*
            /// Octets beyond the ones typed here, kept as received (FX cleared).
            #[serde(skip_serializing_if = "crate::item::Further::is_empty")]
            pub further: $crate::field::Further,
        }

        $crate::declare::eq_if_integers!($name; $($kind)*);

        // the octets as one number of 8 N bits, the first octet the most significant
        const _: () = assert!(
            $n >= 1
                && $n <= $crate::field::MAX_EXTENTS
                && $crate::declare::fields_fit(
                    &[$({
                        let (shift, width) = $crate::declare::at!($hi $($lo)?);
                        (8 * ($n - $oct) + shift, width)
                    }),*],
                    8 * $n,
                ),
            concat!(stringify!($name), ": bit fields overlap or overrun the item"),
        );
        $( const _: () = assert!(
            $oct >= 1 && $oct <= $n && $crate::declare::at!($hi $($lo)?).0 > 0 && $hi <= 8,
            concat!(
                stringify!($name), "::", stringify!($field),
                ": not within octets 1–", stringify!($n), " or on an FX bit",
            ),
        ); )*

        impl $crate::field::Item for $name {
            #[inline]
            fn decode(bytes: &[u8]) -> Result<Self, &'static str> {
                let e = $crate::field::Extents::read(bytes)?;
                Ok($name {
                    extents: e.len as u8,
                    $( $field: {
                        let (shift, width) = $crate::declare::at!($hi $($lo)?);
                        let raw = $crate::field::field(e.get($oct - 1), shift, width);
                        $crate::declare::decode_field!($kind, $ty, raw, width)
                    }, )*
                    further: $crate::field::Further::of(&e, $n),
                })
            }

            fn encode(&self, out: &mut Vec<u8>) -> Result<(), $crate::EncodeError> {
                let mut o = [0u8; $n];
                $(
                    let (shift, width) = $crate::declare::at!($hi $($lo)?);
                    let value = self.$field;
                    o[$oct - 1] |=
                        ($crate::declare::encode_field!($kind, $item, $field, value, width) << shift)
                            as u8;
                )*
                let further = self.further.as_slice();
                $crate::field::Extents::write(&o, further, self.extents as usize, out);
                Ok(())
            }
        }

        #[cfg(feature = "synth")]
        impl $name {
            /// A random value with `extents` octets (1 to the number typed), each field of
            /// them from one draw (spare bits 0), the last octet never empty.
            #[allow(dead_code)]
            pub(crate) fn synth(draw: &mut dyn FnMut() -> u64, extents: usize) -> Self {
                let n = extents.clamp(1, $n);
                let mut v = $name {
                    extents: n as u8,
                    $( $field: if $oct <= n {
                        let (_, width) = $crate::declare::at!($hi $($lo)?);
                        let raw = draw() & $crate::declare::mask(width);
                        $crate::declare::synth_field!($kind, $ty, raw, width)
                    } else {
                        Default::default()
                    }, )*
                    further: Default::default(),
                };
                // a shorter chain would be written if the last octet had no bit set: set the
                // lowest bit of its first field that is not spare
                if true $( && ($oct != n || $crate::declare::Raw::to_raw(v.$field) == 0) )* {
                    let mut done = false;
                    $( if !done && $oct == n && !$crate::declare::is_spare!($kind) {
                        v.$field = <$ty as $crate::declare::Raw>::from_raw(1);
                        done = true;
                    } )*
                    let _ = done;
                }
                v
            }
        }
    };

    (
        compound {
            $(#[$meta:meta])* $name:ident, $n:literal, $item:literal,
            $(
                $(#[$fmeta:meta])*
                $field:ident : Option<$ty:ty> =
                    $kind:ident ( $sub:literal : $hi:literal $(/ $lo:literal)? $(, $lsb:expr)? )
            ),* $(,)?
        }
    ) => {
        $(#[$meta])*
        #[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
        pub struct $name {
            $(
                $(#[$fmeta])*
                #[serde(skip_serializing_if = "Option::is_none")]
                pub $field: Option<$ty>,
            )*
        }

        $crate::declare::eq_if_integers!($name; $($kind)*);

        $( const _: () = assert!(
            $n <= 7 && $sub >= 1 && $sub <= $n && $hi <= 8
                && $crate::declare::at!($hi $($lo)?).1 > 0,
            concat!(
                stringify!($name), "::", stringify!($field),
                ": beyond the primary subfield or its octet",
            ),
        ); )*

        impl $crate::field::Item for $name {
            #[inline]
            fn decode(bytes: &[u8]) -> Result<Self, &'static str> {
                let (&primary, rest) = bytes.split_first().ok_or("empty compound item")?;
                if primary & 1 != 0 {
                    return Err(concat!(
                        $item, " primary subfield extends beyond ", $n, " subfields"
                    ));
                }
                const DECLARED: u8 = 1 $( | 0x80 >> ($sub - 1) )*;
                // (no bits left when every subfield is declared)
                #[allow(clippy::bad_bit_mask)]
                let undeclared = primary & !DECLARED;
                if undeclared != 0 {
                    return Err("undefined subfield flagged");
                }
                let mut data = rest.iter();
                let mut next = || data.next().map(|&b| u64::from(b)).ok_or("subfield missing");
                Ok($name {
                    $( $field: if primary & (0x80 >> ($sub - 1)) != 0 {
                        let (shift, width) = $crate::declare::at!($hi $($lo)?);
                        let raw = $crate::field::field(next()?, shift, width);
                        Some($crate::declare::decode_field!($kind, $ty, raw, width $(, $lsb)?))
                    } else {
                        None
                    }, )*
                })
            }

            fn encode(&self, out: &mut Vec<u8>) -> Result<(), $crate::EncodeError> {
                let mut primary = 0u8;
                let mut subfields = [0u8; $n];
                let mut n = 0;
                $(
                    if let Some(value) = self.$field {
                        let (shift, width) = $crate::declare::at!($hi $($lo)?);
                        primary |= 0x80 >> ($sub - 1);
                        if let Some(s) = subfields.get_mut(n) {
                            *s = ($crate::declare::encode_field!(
                                $kind, $item, $field, value, width $(, $lsb)?
                            ) << shift) as u8;
                        }
                        n += 1;
                    }
                )*
                out.push(primary);
                out.extend(subfields.iter().take(n));
                Ok(())
            }
        }

        #[cfg(feature = "synth")]
        impl $name {
            /// A random value: each subfield present or not by one draw, then drawn itself.
            #[allow(dead_code)]
            pub(crate) fn synth(draw: &mut dyn FnMut() -> u64) -> Self {
                let present = draw();
                $name {
                    $( $field: (present >> ($sub - 1) & 1 == 1).then(|| {
                        let (_, width) = $crate::declare::at!($hi $($lo)?);
                        let raw = draw() & $crate::declare::mask(width);
                        $crate::declare::synth_field!($kind, $ty, raw, width $(, $lsb)?)
                    }), )*
                }
            }
        }
    };
}

/// Declares a category's record and UAP: one `Option` per typed item, FSPEC-gated, plus the
/// items kept raw; `decode` from a checked [`super::framing::RawRecord`], `encode` with the
/// shortest FSPEC, and a JSON form keyed by item (`"I040"`). Each row is `/// doc` then
/// `FRN "key" field: Type`, the key naming the UAP's entry at that FRN (checked when
/// compiling).
/// The UAP follows: `uap NAME: [Option<ItemDef>; N] = "I048" [entries]`, the entries in FRN
/// order, `-` for a spare FRN, else `item: structure` in the short forms of [`uap_format!`].
macro_rules! asterix_record {
    (
        $(#[$meta:meta])*
        pub struct $name:ident : category $cat:literal {
            $( $(#[$fmeta:meta])* $frn:literal $key:literal $field:ident : $ty:ty ),* $(,)?
        }
        $(#[$umeta:meta])*
        uap $uap:ident : [Option<ItemDef>; $n:literal] = $prefix:literal [
            $( $entry:tt $(: $format:tt)? ),* $(,)?
        ];
    ) => {
        $(#[$umeta])*
        pub static $uap: [Option<$crate::framing::ItemDef>; $n] = [
            $( $crate::declare::uap_entry!($prefix, $entry $(: $format)?) ),*
        ];

        $(#[$meta])*
        #[derive(Debug, Clone, PartialEq, Default)]
        pub struct $name {
            $( $(#[$fmeta])* pub $field: Option<$ty>, )*
            /// Items present in the record that are kept as raw bytes, in FRN order.
            pub raw_items: Vec<$crate::field::RawItem>,
        }

        $( const _: () = assert!(
            $crate::declare::uap_names(&$uap, $frn, $key),
            concat!(stringify!($name), ": FRN ", $frn, " is not ", $key, " in the UAP"),
        ); )*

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
                                <$ty as $crate::field::Item>::decode(bytes).map_err(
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
                                out.raw_items.push($crate::field::RawItem {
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
                            $crate::field::Item::encode(v, out)?;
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
                $( if let Some(v) = &self.$field { m.serialize_entry(&$crate::field::Key($key), v)?; } )*
                for r in &self.raw_items {
                    let name = $uap
                        .get((r.frn as usize).wrapping_sub(1))
                        .and_then(|d| d.as_ref())
                        .map_or("I???/???", |d| d.name);
                    m.serialize_entry(&$crate::field::json_key(name), r)?;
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

pub(crate) use {
    asterix_record, at, decode_field, encode_field, eq_if_integers, item, item_of, uap_entry,
    uap_format, uap_subfield,
};
#[cfg(feature = "synth")]
pub(crate) use {is_spare, synth_field};

#[cfg(test)]
mod tests {
    use super::*;
    use crate::EncodeError;
    use crate::item::Item;

    item! {
        /// Two octets: a flag, a code and a signed quantity.
        pub struct Fixed: fixed 2, "test/fixed" {
            /// Bit 16.
            flag: u8 = code(16),
            /// Bits 15/13.
            three: u8 = code(15/13),
            /// Bits 12/1, LSB 0.5.
            value: f64 = signed(12/1, 0.5),
        }

        /// Two typed octets of an FX chain.
        pub struct Chain: extended 2, "test/chain" {
            /// Octet 1, bits 8/6.
            a: u8 = code(1: 8/6),
            /// Octet 2, bit 8.
            b: u8 = number(2: 8),
        }

        /// Up to three one-octet subfields.
        pub struct Parts: compound 3, "test/parts" {
            /// Subfield 1.
            one: Option<u8> = code(1: 8/1),
            /// Subfield 3, an angle in 360°/2⁸.
            three: Option<f64> = angle(3: 8/1, 1.0),
        }
    }

    #[test]
    fn fixed_items_place_every_field() {
        // 1 010 111111111110: flag 1, three 2, value −2 × 0.5
        let f = Fixed::decode(&[0xAF, 0xFE]).unwrap();
        assert_eq!((f.flag, f.three, f.value), (1, 2, -1.0));
        let mut out = Vec::new();
        f.encode(&mut out).unwrap();
        assert_eq!(out, [0xAF, 0xFE]);
        let err = Fixed { value: 1024.0, ..f }.encode(&mut out).unwrap_err();
        assert!(matches!(
            err,
            EncodeError::OutOfRange {
                item: "test/fixed",
                field: "value",
                ..
            }
        ));
        assert!(Fixed::decode(&[0]).is_err());
    }

    #[test]
    fn extended_items_keep_their_extents_and_further_octets() {
        let c = Chain::decode(&[0xA1, 0x81, 0x42]).unwrap();
        assert_eq!((c.extents, c.a, c.b), (3, 5, 1));
        assert_eq!(c.further.as_slice(), [0x42]);
        let mut out = Vec::new();
        c.encode(&mut out).unwrap();
        assert_eq!(out, [0xA1, 0x81, 0x42]);
        // the shortest chain, unless more extents were received
        out.clear();
        Chain {
            extents: 1,
            a: 5,
            b: 0,
            ..c
        }
        .encode(&mut out)
        .unwrap();
        assert_eq!(out, [0xA1, 0x01, 0x42]);
        let err = Chain { b: 2, ..c }.encode(&mut out).unwrap_err();
        assert!(matches!(
            err,
            EncodeError::OutOfRange {
                field: "b",
                max: 1.0,
                ..
            }
        ));
    }

    #[test]
    fn compound_items_read_the_flagged_subfields() {
        let p = Parts::decode(&[0xA0, 7, 64]).unwrap();
        assert_eq!((p.one, p.three), (Some(7), Some(64.0)));
        let mut out = Vec::new();
        p.encode(&mut out).unwrap();
        assert_eq!(out, [0xA0, 7, 64]);
        assert_eq!(Parts::decode(&[0x20]), Err("subfield missing"));
        assert_eq!(Parts::decode(&[0x40, 1]), Err("undefined subfield flagged"));
        assert_eq!(
            Parts::decode(&[0x01]),
            Err("test/parts primary subfield extends beyond 3 subfields")
        );
    }

    #[test]
    fn layouts_are_checked() {
        assert!(fields_fit(&[(0, 8), (8, 8)], 16));
        assert!(!fields_fit(&[(0, 9), (8, 8)], 16));
        assert!(!fields_fit(&[(12, 8)], 16));
        assert!(uap_names(&crate::cat048::UAP, 4, "I040"));
        assert!(!uap_names(&crate::cat048::UAP, 4, "I042"));
        assert!(!uap_names(&crate::cat048::UAP, 29, "I040"));
    }
}
