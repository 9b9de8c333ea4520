//! CAT034, monoradar service messages (EUROCONTROL ASTERIX Part 2b, edition 1.29): north
//! markers, sector crossings, system status, and the radar's own position (I034/120), from
//! which a reader can learn where each radar is.
//!
//! ```
//! use survfuse_asterix::cat034::Position3d;
//! use survfuse_asterix::item::Item;
//! let p = Position3d { height_m: 512.0, latitude_deg: 40.5, longitude_deg: -3.25 };
//! let mut bytes = Vec::new();
//! p.encode(&mut bytes).unwrap();
//! let back = Position3d::decode(&bytes).unwrap();
//! assert!((back.latitude_deg - 40.5).abs() < 180.0 / 8_388_608.0);
//! ```

use serde::Serialize;
use serde::ser::{SerializeMap, Serializer};

use super::cat021::POSITION_LSB_DEG;
use super::declare::{asterix_record, item};
use super::error::EncodeError;
use super::framing::Uap;
use super::item::{DataSourceId, Item, NM_M, TURN_RAD, TimeOfDay, be, field, put_be};

asterix_record! {
    /// A CAT034 record.
    pub struct Cat034Record: category 34 {
        /// Data source identifier.
        1 "I010" i010: DataSourceId,
        /// Message type.
        2 "I000" i000: MessageType,
        /// Time of day.
        3 "I030" i030: TimeOfDay,
        /// Sector number (azimuth).
        4 "I020" i020: SectorNumber,
        /// Antenna rotation period.
        5 "I041" i041: AntennaRotationPeriod,
        /// System configuration and status.
        6 "I050" i050: SystemConfiguration,
        /// System processing mode.
        7 "I060" i060: SystemProcessingMode,
        /// Message count values.
        8 "I070" i070: MessageCounts,
        /// 3D position of the data source.
        11 "I120" i120: Position3d,
        /// Collimation error.
        12 "I090" i090: CollimationError,
    }
    /// The CAT034 UAP, FRN 1–14.
    uap UAP: [Option<ItemDef>; 14] = "I034" [
        010: 2, 000: 1, 030: 3, 020: 1, 041: 2, 050: (1 - - 1 1 2), 060: (1 - - 1 1 1),
        070: [2], 100: 8, 110: 1, 120: 8, 090: 2, RE: ex, SP: ex,
    ];
}

/// The UAP as a slice.
pub fn uap() -> &'static Uap {
    &UAP
}

item! {
    /// I034/000 and I002/000 message type.
    pub struct MessageType: fixed 1, "I034/000" {
        /// CAT034: 1 north marker, 2 sector crossing, 3 geographical filtering, 4 jamming
        /// strobe, 5 solar storm, 6 SSR jamming strobe, 7 Mode S jamming strobe. CAT002:
        /// 1 north marker, 2 sector crossing, 3 south marker, 8 activation of blind-zone
        /// filtering, 9 stop of blind-zone filtering.
        message_type: u8 = code(8/1),
    }

    /// LSB of I034/020: 360°/2⁸.
    pub const SECTOR_LSB_RAD: f64 = TURN_RAD / 256.0;

    /// I034/020 sector number, as the azimuth of the sector's start.
    pub struct SectorNumber: fixed 1, "I034/020" {
        /// Azimuth, LSB 360°/2⁸.
        azimuth_rad: f64 = angle(8/1, SECTOR_LSB_RAD),
    }

    /// LSB of I034/041: 1/128 s.
    pub const ROTATION_PERIOD_LSB_S: f64 = 1.0 / 128.0;

    /// I034/041 antenna rotation period, LSB 1/128 s.
    pub struct AntennaRotationPeriod: fixed 2, "I034/041" {
        /// Rotation period.
        period_s: f64 = unsigned(16/1, ROTATION_PERIOD_LSB_S),
    }

    /// One counter of I034/070.
    pub struct MessageCount: fixed 2, "I034/070" {
        /// TYP: counter type (1 no detection, 2 single PSR, 3 single SSR, …).
        typ: u8 = code(16/12),
        /// COUNT, 11 bits.
        count: u16 = code(11/1),
    }

    /// I034/070 message count values.
    pub struct MessageCounts(pub Vec<MessageCount>): repetitive 2, "I034/070", "more than 255 counters";

    /// LSB of I034/120 height: 1 m.
    pub const POSITION_3D_HEIGHT_LSB_M: f64 = 1.0;

    /// I034/120 3D position of the data source (WGS-84).
    pub struct Position3d: fixed 8, "I034/120" {
        /// Height of the antenna above the ellipsoid (MSL in practice), LSB 1 m, signed 16 bits.
        height_m: f64 = signed(64/49, POSITION_3D_HEIGHT_LSB_M),
        /// Latitude, LSB 180/2²³ °.
        latitude_deg: f64 = signed(48/25, POSITION_LSB_DEG),
        /// Longitude, LSB 180/2²³ °.
        longitude_deg: f64 = signed(24/1, POSITION_LSB_DEG),
    }

    /// LSB of I034/090 range error: 1/128 NM.
    pub const COLLIMATION_RANGE_LSB_M: f64 = NM_M / 128.0;
    /// LSB of I034/090 azimuth error: 360°/2¹⁴.
    pub const COLLIMATION_AZIMUTH_LSB_RAD: f64 = TURN_RAD / 16384.0;

    /// I034/090 collimation error.
    pub struct CollimationError: fixed 2, "I034/090" {
        /// Range error, LSB 1/128 NM, signed 8 bits.
        range_error_m: f64 = signed(16/9, COLLIMATION_RANGE_LSB_M),
        /// Azimuth error, LSB 360°/2¹⁴, signed 8 bits.
        azimuth_error_rad: f64 = signed(8/1, COLLIMATION_AZIMUTH_LSB_RAD),
    }
}

impl MessageType {
    /// North marker (CAT034 and CAT002).
    pub const NORTH_MARKER: u8 = 1;
    /// Sector crossing (CAT034 and CAT002).
    pub const SECTOR_CROSSING: u8 = 2;
}

/// A subfield of I034/050 or I034/060 (both COM, -, -, PSR, SSR, MDS): its mnemonic, its
/// flag in the primary subfield, its octets, and its bits by mnemonic, most significant first
/// (`""` for spare bits, left out of the JSON form).
struct Subfield {
    name: &'static str,
    flag: u8,
    octets: usize,
    bits: &'static [(&'static str, u32)],
}

/// The bits of a PSR or SSR status subfield (I034/050).
const SENSOR_STATUS: &[(&str, u32)] = &[("ant", 1), ("chab", 2), ("ovl", 1), ("msc", 1), ("", 3)];

/// The subfields of I034/050 (edition 1.29).
static I050: [Subfield; 4] = [
    Subfield {
        name: "com",
        flag: 0x80,
        octets: 1,
        bits: &[
            ("nogo", 1),
            ("rdpc", 1),
            ("rdpr", 1),
            ("ovlrdp", 1),
            ("ovlxmt", 1),
            ("msc", 1),
            ("tsv", 1),
            ("", 1),
        ],
    },
    Subfield {
        name: "psr",
        flag: 0x10,
        octets: 1,
        bits: SENSOR_STATUS,
    },
    Subfield {
        name: "ssr",
        flag: 0x08,
        octets: 1,
        bits: SENSOR_STATUS,
    },
    Subfield {
        name: "mds",
        flag: 0x04,
        octets: 2,
        bits: &[
            ("ant", 1),
            ("chab", 2),
            ("ovlsur", 1),
            ("msc", 1),
            ("scf", 1),
            ("dlf", 1),
            ("ovlscf", 1),
            ("ovldlf", 1),
            ("", 7),
        ],
    },
];

/// The subfields of I034/060 (edition 1.29).
static I060: [Subfield; 4] = [
    Subfield {
        name: "com",
        flag: 0x80,
        octets: 1,
        bits: &[("", 1), ("redrdp", 3), ("redxmt", 3), ("", 1)],
    },
    Subfield {
        name: "psr",
        flag: 0x10,
        octets: 1,
        bits: &[("pol", 1), ("redrad", 3), ("stc", 2), ("", 2)],
    },
    Subfield {
        name: "ssr",
        flag: 0x08,
        octets: 1,
        bits: &[("redrad", 3), ("", 5)],
    },
    Subfield {
        name: "mds",
        flag: 0x04,
        octets: 1,
        bits: &[("redrad", 3), ("clu", 1), ("", 4)],
    },
];

/// The raw subfields of an item of `subfields`.
fn split(bytes: &[u8], subfields: &[Subfield; 4]) -> Result<[Option<u64>; 4], &'static str> {
    let (&primary, mut rest) = bytes.split_first().ok_or("empty compound item")?;
    if primary & 1 != 0 {
        return Err("primary subfield extends beyond its definition");
    }
    let mut out = [None; 4];
    for (value, sub) in out.iter_mut().zip(subfields) {
        if primary & sub.flag != 0 {
            let (bytes, tail) = rest
                .split_at_checked(sub.octets)
                .ok_or("subfield missing")?;
            *value = Some(be(bytes));
            rest = tail;
        }
    }
    let defined = subfields.iter().fold(1, |m, sub| m | sub.flag);
    if primary & !defined != 0 {
        return Err("undefined subfield flagged");
    }
    Ok(out)
}

/// Appends an item of `subfields` with these raw values.
fn join(values: [Option<u64>; 4], subfields: &[Subfield; 4], out: &mut Vec<u8>) {
    let present = || {
        values
            .iter()
            .zip(subfields)
            .filter_map(|(v, sub)| v.map(|v| (v, sub)))
    };
    out.push(present().fold(0, |p, (_, sub)| p | sub.flag));
    for (v, sub) in present() {
        put_be(out, v, sub.octets);
    }
}

/// The JSON form: each present subfield as a map of its named bits.
fn serialize_subfields<S: Serializer>(
    values: [Option<u64>; 4],
    subfields: &[Subfield; 4],
    s: S,
) -> Result<S::Ok, S::Error> {
    let mut m = s.serialize_map(None)?;
    for (v, sub) in values.iter().zip(subfields) {
        if let Some(v) = *v {
            m.serialize_entry(sub.name, &Bits(v, 8 * sub.octets as u32, sub.bits))?;
        }
    }
    m.end()
}

/// Random raw values of `subfields`, present or not by one draw, spare bits 0.
#[cfg(feature = "synth")]
fn synth_subfields(draw: &mut dyn FnMut() -> u64, subfields: &[Subfield; 4]) -> [Option<u64>; 4] {
    let present = draw();
    let mut i = 0;
    subfields.each_ref().map(|sub| {
        i += 1;
        let mut shift = 8 * sub.octets as u32;
        let named = sub.bits.iter().fold(0, |m, (name, bits)| {
            shift -= bits;
            if name.is_empty() {
                m
            } else {
                m | (((1u64 << bits) - 1) << shift)
            }
        });
        (present >> (i - 1) & 1 == 1).then(|| draw() & named)
    })
}

/// The named bits of a raw subfield, serialized as a map.
struct Bits(u64, u32, &'static [(&'static str, u32)]);

impl Serialize for Bits {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let Bits(v, width, names) = *self;
        let mut m = s.serialize_map(Some(names.len()))?;
        let mut shift = width;
        for (name, bits) in names {
            shift -= bits;
            if !name.is_empty() {
                m.serialize_entry(name, &field(v, shift, *bits))?;
            }
        }
        m.end()
    }
}

/// Declares an item of the I034/050 shape: its struct of raw subfields and its codec over
/// [`Subfield`] tables.
macro_rules! subfields_item {
    (
        $(#[$meta:meta])*
        pub struct $name:ident by $table:ident {
            $( $(#[$fmeta:meta])* $field:ident : $ty:ty ),* $(,)?
        }
    ) => {
        $(#[$meta])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
        pub struct $name {
            $( $(#[$fmeta])* pub $field: Option<$ty>, )*
        }

        impl $name {
            fn values(&self) -> [Option<u64>; 4] {
                [$( self.$field.map(u64::from) ),*]
            }

            fn from_values([$($field),*]: [Option<u64>; 4]) -> Self {
                $name { $( $field: $field.map(|v| v as $ty), )* }
            }

            /// A random value (spare bits 0).
            #[cfg(feature = "synth")]
            pub(crate) fn synth(draw: &mut dyn FnMut() -> u64) -> Self {
                Self::from_values(synth_subfields(draw, &$table))
            }
        }

        impl Item for $name {
            #[inline]
            fn decode(bytes: &[u8]) -> Result<Self, &'static str> {
                split(bytes, &$table).map(Self::from_values)
            }
            fn encode(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
                join(self.values(), &$table, out);
                Ok(())
            }
        }

        impl Serialize for $name {
            fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                serialize_subfields(self.values(), &$table, s)
            }
        }
    };
}

subfields_item! {
    /// I034/050 system configuration and status. Subfields are kept as raw bits (exact round
    /// trip) and serialized by mnemonic.
    pub struct SystemConfiguration by I050 {
        /// COM: common part.
        com: u8,
        /// PSR status.
        psr: u8,
        /// SSR status.
        ssr: u8,
        /// Mode S status (2 octets).
        mds: u16,
    }
}

impl SystemConfiguration {
    /// COM/NOGO: 1 system inhibited.
    pub fn nogo(&self) -> Option<u8> {
        self.com.map(|c| c >> 7)
    }
}

subfields_item! {
    /// I034/060 system processing mode; subfields raw, serialized by mnemonic.
    pub struct SystemProcessingMode by I060 {
        /// COM: common part.
        com: u8,
        /// PSR processing mode.
        psr: u8,
        /// SSR processing mode.
        ssr: u8,
        /// Mode S processing mode.
        mds: u8,
    }
}
