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
use super::error::EncodeError;
use super::framing::{Format, ItemDef, Uap};
use super::item::{
    DataSourceId, Item, NM_M, TURN_RAD, TimeOfDay, asterix_record, be, field, fixed, put_be,
    q_angle, q_signed, q_unsigned, signed,
};

const fn d(name: &'static str, format: Format) -> Option<ItemDef> {
    Some(ItemDef { name, format })
}

static I050_SUBS: [Option<Format>; 6] = [
    Some(Format::Fixed(1)),
    None,
    None,
    Some(Format::Fixed(1)),
    Some(Format::Fixed(1)),
    Some(Format::Fixed(2)),
];
static I060_SUBS: [Option<Format>; 6] = [
    Some(Format::Fixed(1)),
    None,
    None,
    Some(Format::Fixed(1)),
    Some(Format::Fixed(1)),
    Some(Format::Fixed(1)),
];

/// The CAT034 UAP, FRN 1–14.
pub static UAP: [Option<ItemDef>; 14] = [
    d("I034/010", Format::Fixed(2)),
    d("I034/000", Format::Fixed(1)),
    d("I034/030", Format::Fixed(3)),
    d("I034/020", Format::Fixed(1)),
    d("I034/041", Format::Fixed(2)),
    d("I034/050", Format::Compound(&I050_SUBS)),
    d("I034/060", Format::Compound(&I060_SUBS)),
    d("I034/070", Format::Repetitive(2)),
    d("I034/100", Format::Fixed(8)),
    d("I034/110", Format::Fixed(1)),
    d("I034/120", Format::Fixed(8)),
    d("I034/090", Format::Fixed(2)),
    d("I034/RE", Format::Explicit),
    d("I034/SP", Format::Explicit),
];

/// The UAP as a slice.
pub fn uap() -> &'static Uap {
    &UAP
}

asterix_record! {
    /// A CAT034 record.
    pub struct Cat034Record: category 34, uap UAP {
        1 "I010" /// Data source identifier.
        i010: DataSourceId,
        2 "I000" /// Message type.
        i000: MessageType,
        3 "I030" /// Time of day.
        i030: TimeOfDay,
        4 "I020" /// Sector number (azimuth).
        i020: SectorNumber,
        5 "I041" /// Antenna rotation period.
        i041: AntennaRotationPeriod,
        6 "I050" /// System configuration and status.
        i050: SystemConfiguration,
        7 "I060" /// System processing mode.
        i060: SystemProcessingMode,
        8 "I070" /// Message count values.
        i070: MessageCounts,
        11 "I120" /// 3D position of the data source.
        i120: Position3d,
        12 "I090" /// Collimation error.
        i090: CollimationError,
    }
}

/// I034/000 message type.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct MessageType {
    /// 1 north marker, 2 sector crossing, 3 geographical filtering, 4 jamming strobe,
    /// 5 solar storm, 6 SSR jamming strobe, 7 Mode S jamming strobe.
    pub message_type: u8,
}

impl MessageType {
    /// North marker message.
    pub const NORTH_MARKER: u8 = 1;
    /// Sector crossing message.
    pub const SECTOR_CROSSING: u8 = 2;
}

impl Item for MessageType {
    #[inline]
    fn decode(bytes: &[u8]) -> Result<Self, &'static str> {
        Ok(MessageType {
            message_type: fixed::<1>(bytes)?[0],
        })
    }
    fn encode(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        out.push(self.message_type);
        Ok(())
    }
}

/// LSB of I034/020: 360°/2⁸.
pub const SECTOR_LSB_RAD: f64 = TURN_RAD / 256.0;

/// I034/020 sector number, as the azimuth of the sector's start.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct SectorNumber {
    /// Azimuth, LSB 360°/2⁸.
    pub azimuth_rad: f64,
}

impl Item for SectorNumber {
    #[inline]
    fn decode(bytes: &[u8]) -> Result<Self, &'static str> {
        Ok(SectorNumber {
            azimuth_rad: f64::from(fixed::<1>(bytes)?[0]) * SECTOR_LSB_RAD,
        })
    }
    fn encode(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        out.push(q_angle(
            "I034/020",
            "azimuth_rad",
            self.azimuth_rad,
            SECTOR_LSB_RAD,
            8,
        )? as u8);
        Ok(())
    }
}

/// I034/041 antenna rotation period, LSB 1/128 s.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct AntennaRotationPeriod {
    /// Rotation period.
    pub period_s: f64,
}

impl Item for AntennaRotationPeriod {
    #[inline]
    fn decode(bytes: &[u8]) -> Result<Self, &'static str> {
        Ok(AntennaRotationPeriod {
            period_s: be(&fixed::<2>(bytes)?) as f64 / 128.0,
        })
    }
    fn encode(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        put_be(
            out,
            q_unsigned("I034/041", "period_s", self.period_s, 1.0 / 128.0, 16)?,
            2,
        );
        Ok(())
    }
}

/// Splits a compound item of the I034/050 and I034/060 shape (COM, -, -, PSR, SSR, MDS)
/// into its subfields.
fn split_050_060(bytes: &[u8], mds_len: usize) -> Result<[Option<&[u8]>; 4], &'static str> {
    let (&primary, mut rest) = bytes.split_first().ok_or("empty compound item")?;
    if primary & 1 != 0 {
        return Err("primary subfield extends beyond its definition");
    }
    let mut out = [None; 4];
    for (slot, (mask, len)) in [(0x80, 1), (0x10, 1), (0x08, 1), (0x04, mds_len)]
        .iter()
        .enumerate()
    {
        if primary & mask != 0 {
            if rest.len() < *len {
                return Err("subfield missing");
            }
            let (sub, tail) = rest.split_at(*len);
            out[slot] = Some(sub);
            rest = tail;
        }
    }
    if primary & 0x60 != 0 || primary & 0x02 != 0 {
        return Err("undefined subfield flagged");
    }
    Ok(out)
}

fn join_050_060(subs: [Option<&[u8]>; 4], out: &mut Vec<u8>) {
    let mut primary = 0u8;
    for (mask, s) in [0x80, 0x10, 0x08, 0x04].iter().zip(subs.iter()) {
        if s.is_some() {
            primary |= mask;
        }
    }
    out.push(primary);
    for s in subs.iter().flatten() {
        out.extend_from_slice(s);
    }
}

/// I034/050 system configuration and status. Subfields are kept as raw bits (exact round
/// trip) and serialized by mnemonic.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct SystemConfiguration {
    /// COM: common part.
    pub com: Option<u8>,
    /// PSR status.
    pub psr: Option<u8>,
    /// SSR status.
    pub ssr: Option<u8>,
    /// Mode S status (2 octets).
    pub mds: Option<u16>,
}

impl SystemConfiguration {
    /// COM/NOGO: 1 system inhibited.
    pub fn nogo(&self) -> Option<u8> {
        self.com.map(|c| c >> 7)
    }
}

impl Item for SystemConfiguration {
    #[inline]
    fn decode(bytes: &[u8]) -> Result<Self, &'static str> {
        let [com, psr, ssr, mds] = split_050_060(bytes, 2)?;
        Ok(SystemConfiguration {
            com: com.map(|s| s[0]),
            psr: psr.map(|s| s[0]),
            ssr: ssr.map(|s| s[0]),
            mds: mds.map(|s| be(s) as u16),
        })
    }
    fn encode(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        let (c, p, s, m) = (
            self.com.map(|v| [v]),
            self.psr.map(|v| [v]),
            self.ssr.map(|v| [v]),
            self.mds.map(u16::to_be_bytes),
        );
        join_050_060(
            [
                c.as_ref().map(|v| &v[..]),
                p.as_ref().map(|v| &v[..]),
                s.as_ref().map(|v| &v[..]),
                m.as_ref().map(|v| &v[..]),
            ],
            out,
        );
        Ok(())
    }
}

fn bits_map<S: Serializer>(
    s: S,
    v: u64,
    width: u32,
    names: &[(&str, u32)],
) -> Result<S::Ok, S::Error> {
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

struct Bits<'a>(u64, u32, &'a [(&'a str, u32)]);

impl Serialize for Bits<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        bits_map(s, self.0, self.1, self.2)
    }
}

const SENSOR_BITS: &[(&str, u32)] = &[("ant", 1), ("chab", 2), ("ovl", 1), ("msc", 1), ("", 3)];

impl Serialize for SystemConfiguration {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut m = s.serialize_map(None)?;
        if let Some(c) = self.com {
            let names = &[
                ("nogo", 1),
                ("rdpc", 1),
                ("rdpr", 1),
                ("ovlrdp", 1),
                ("ovlxmt", 1),
                ("msc", 1),
                ("tsv", 1),
                ("", 1),
            ];
            m.serialize_entry("com", &Bits(u64::from(c), 8, names))?;
        }
        if let Some(p) = self.psr {
            m.serialize_entry("psr", &Bits(u64::from(p), 8, SENSOR_BITS))?;
        }
        if let Some(p) = self.ssr {
            m.serialize_entry("ssr", &Bits(u64::from(p), 8, SENSOR_BITS))?;
        }
        if let Some(p) = self.mds {
            let names = &[
                ("ant", 1),
                ("chab", 2),
                ("ovlsur", 1),
                ("msc", 1),
                ("scf", 1),
                ("dlf", 1),
                ("ovlscf", 1),
                ("ovldlf", 1),
                ("", 7),
            ];
            m.serialize_entry("mds", &Bits(u64::from(p), 16, names))?;
        }
        m.end()
    }
}

/// I034/060 system processing mode; subfields raw, serialized by mnemonic.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct SystemProcessingMode {
    /// COM: common part.
    pub com: Option<u8>,
    /// PSR processing mode.
    pub psr: Option<u8>,
    /// SSR processing mode.
    pub ssr: Option<u8>,
    /// Mode S processing mode.
    pub mds: Option<u8>,
}

impl Item for SystemProcessingMode {
    #[inline]
    fn decode(bytes: &[u8]) -> Result<Self, &'static str> {
        let [com, psr, ssr, mds] = split_050_060(bytes, 1)?;
        Ok(SystemProcessingMode {
            com: com.map(|s| s[0]),
            psr: psr.map(|s| s[0]),
            ssr: ssr.map(|s| s[0]),
            mds: mds.map(|s| s[0]),
        })
    }
    fn encode(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        let subs = [self.com, self.psr, self.ssr, self.mds].map(|v| v.map(|b| [b]));
        join_050_060(
            [
                subs[0].as_ref().map(|v| &v[..]),
                subs[1].as_ref().map(|v| &v[..]),
                subs[2].as_ref().map(|v| &v[..]),
                subs[3].as_ref().map(|v| &v[..]),
            ],
            out,
        );
        Ok(())
    }
}

impl Serialize for SystemProcessingMode {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut m = s.serialize_map(None)?;
        if let Some(c) = self.com {
            m.serialize_entry(
                "com",
                &Bits(
                    u64::from(c),
                    8,
                    &[("", 1), ("redrdp", 3), ("redxmt", 3), ("", 1)],
                ),
            )?;
        }
        if let Some(p) = self.psr {
            m.serialize_entry(
                "psr",
                &Bits(
                    u64::from(p),
                    8,
                    &[("pol", 1), ("redrad", 3), ("stc", 2), ("", 2)],
                ),
            )?;
        }
        if let Some(p) = self.ssr {
            m.serialize_entry("ssr", &Bits(u64::from(p), 8, &[("redrad", 3), ("", 5)]))?;
        }
        if let Some(p) = self.mds {
            m.serialize_entry(
                "mds",
                &Bits(u64::from(p), 8, &[("redrad", 3), ("clu", 1), ("", 4)]),
            )?;
        }
        m.end()
    }
}

/// One counter of I034/070.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct MessageCount {
    /// TYP: counter type (1 no detection, 2 single PSR, 3 single SSR, …).
    pub typ: u8,
    /// COUNT, 11 bits.
    pub count: u16,
}

/// I034/070 message count values.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize)]
#[serde(transparent)]
pub struct MessageCounts(pub Vec<MessageCount>);

impl Item for MessageCounts {
    #[inline]
    fn decode(bytes: &[u8]) -> Result<Self, &'static str> {
        let (&rep, rest) = bytes.split_first().ok_or("empty repetitive item")?;
        if rest.len() != rep as usize * 2 {
            return Err("repetition count disagrees with the item length");
        }
        Ok(MessageCounts(
            rest.chunks_exact(2)
                .map(|c| {
                    let v = be(c);
                    MessageCount {
                        typ: field(v, 11, 5) as u8,
                        count: field(v, 0, 11) as u16,
                    }
                })
                .collect(),
        ))
    }
    fn encode(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        let rep = u8::try_from(self.0.len()).map_err(|_| EncodeError::BadRawItem {
            item: "I034/070",
            reason: "more than 255 counters",
        })?;
        out.push(rep);
        for c in &self.0 {
            put_be(
                out,
                u64::from(c.typ & 0x1F) << 11 | u64::from(c.count & 0x7FF),
                2,
            );
        }
        Ok(())
    }
}

/// I034/120 3D position of the data source (WGS-84).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct Position3d {
    /// Height of the antenna above the ellipsoid (MSL in practice), LSB 1 m, signed 16 bits.
    pub height_m: f64,
    /// Latitude, LSB 180/2²³ °.
    pub latitude_deg: f64,
    /// Longitude, LSB 180/2²³ °.
    pub longitude_deg: f64,
}

impl Item for Position3d {
    #[inline]
    fn decode(bytes: &[u8]) -> Result<Self, &'static str> {
        let v = be(&fixed::<8>(bytes)?);
        Ok(Position3d {
            height_m: signed(field(v, 48, 16), 16) as f64,
            latitude_deg: signed(field(v, 24, 24), 24) as f64 * POSITION_LSB_DEG,
            longitude_deg: signed(field(v, 0, 24), 24) as f64 * POSITION_LSB_DEG,
        })
    }
    fn encode(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        const N: &str = "I034/120";
        let h = q_signed(N, "height_m", self.height_m, 1.0, 16)?;
        let lat = q_signed(N, "latitude_deg", self.latitude_deg, POSITION_LSB_DEG, 24)?;
        let lon = q_signed(N, "longitude_deg", self.longitude_deg, POSITION_LSB_DEG, 24)?;
        put_be(out, h << 48 | lat << 24 | lon, 8);
        Ok(())
    }
}

/// I034/090 collimation error.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct CollimationError {
    /// Range error, LSB 1/128 NM, signed 8 bits.
    pub range_error_m: f64,
    /// Azimuth error, LSB 360°/2¹⁴, signed 8 bits.
    pub azimuth_error_rad: f64,
}

impl Item for CollimationError {
    #[inline]
    fn decode(bytes: &[u8]) -> Result<Self, &'static str> {
        let [r, a] = fixed::<2>(bytes)?;
        Ok(CollimationError {
            range_error_m: f64::from(r as i8) * NM_M / 128.0,
            azimuth_error_rad: f64::from(a as i8) * TURN_RAD / 16384.0,
        })
    }
    fn encode(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        const N: &str = "I034/090";
        out.push(q_signed(N, "range_error_m", self.range_error_m, NM_M / 128.0, 8)? as u8);
        out.push(q_signed(
            N,
            "azimuth_error_rad",
            self.azimuth_error_rad,
            TURN_RAD / 16384.0,
            8,
        )? as u8);
        Ok(())
    }
}
