//! CAT021 edition 0.26, the pre-2010 ADS-B layout (EUROCONTROL ASTERIX Part 12, edition
//! 0.26; 0.23 differs only in I021/130 and the last FRNs), still found in recordings. Its
//! UAP differs from 2.x from FRN 2 on, so a 0.26 block read as 2.x is garbage that can still
//! "parse": the edition is chosen per block by [`super::Editions`] (`--edition 21=0.26`, or
//! `auto`, which keeps the reading under which every record has a data source and a time of
//! day).

use serde::Serialize;

use super::cat021::{FlightLevel, GeometricHeight};
use super::cat062::Wgs84Position;
use super::error::EncodeError;
use super::framing::{Format, ItemDef, Uap};
use super::item::{
    AircraftAddress, Callsign, DataSourceId, Item, NM_M, TURN_RAD, TimeOfDay, asterix_record, be,
    field, fixed, put_be, q_angle, q_signed, signed,
};

const fn d(name: &'static str, format: Format) -> Option<ItemDef> {
    Some(ItemDef { name, format })
}

/// The CAT021 edition 0.26 UAP, FRN 1–35.
pub static UAP: [Option<ItemDef>; 35] = [
    d("I021/010", Format::Fixed(2)),
    d("I021/040", Format::Fixed(2)),
    d("I021/030", Format::Fixed(3)),
    d("I021/130", Format::Fixed(8)),
    d("I021/080", Format::Fixed(3)),
    d("I021/140", Format::Fixed(2)),
    d("I021/090", Format::Fixed(2)),
    d("I021/210", Format::Fixed(1)),
    d("I021/230", Format::Fixed(2)),
    d("I021/145", Format::Fixed(2)),
    d("I021/150", Format::Fixed(2)),
    d("I021/151", Format::Fixed(2)),
    d("I021/152", Format::Fixed(2)),
    d("I021/155", Format::Fixed(2)),
    d("I021/157", Format::Fixed(2)),
    d("I021/160", Format::Fixed(4)),
    d("I021/165", Format::Extended),
    d("I021/170", Format::Fixed(6)),
    d("I021/095", Format::Fixed(1)),
    d("I021/032", Format::Fixed(1)),
    d("I021/200", Format::Fixed(1)),
    d("I021/020", Format::Fixed(1)),
    d(
        "I021/220",
        Format::Compound(&[
            Some(Format::Fixed(2)),
            Some(Format::Fixed(2)),
            Some(Format::Fixed(2)),
            Some(Format::Fixed(1)),
        ]),
    ),
    d("I021/146", Format::Fixed(2)),
    d("I021/148", Format::Fixed(2)),
    d(
        "I021/110",
        Format::Compound(&[Some(Format::Extended), Some(Format::Repetitive(15))]),
    ),
    d("I021/070", Format::Fixed(2)),
    d("I021/131", Format::Fixed(1)),
    None,
    None,
    None,
    None,
    None,
    d("I021/RE", Format::Explicit),
    d("I021/SP", Format::Explicit),
];

/// The UAP as a slice.
pub fn uap() -> &'static Uap {
    &UAP
}

asterix_record! {
    /// A CAT021 edition 0.26 record.
    pub struct Cat021LegacyRecord: category 21, uap UAP {
        1 "I010" /// Data source identifier.
        i010: DataSourceId,
        3 "I030" /// Time of day.
        i030: TimeOfDay,
        4 "I130" /// Position in WGS-84.
        i130: Wgs84Position,
        5 "I080" /// Target address.
        i080: AircraftAddress,
        6 "I140" /// Geometric altitude.
        i140: GeometricHeight,
        11 "I145" /// Flight level.
        i145: FlightLevel,
        16 "I160" /// Ground vector.
        i160: GroundVector,
        18 "I170" /// Target identification.
        i170: Callsign,
    }
}

/// I021/160 (edition 0.26) ground vector.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct GroundVector {
    /// Ground speed, LSB 2⁻¹⁴ NM/s (two's complement).
    pub ground_speed_mps: f64,
    /// Track angle from true north, clockwise, LSB 360°/2¹⁶.
    pub track_angle_rad: f64,
}

const GS_LSB_MPS: f64 = NM_M / 16384.0;
const TA_LSB_RAD: f64 = TURN_RAD / 65536.0;

impl Item for GroundVector {
    #[inline]
    fn decode(bytes: &[u8]) -> Result<Self, &'static str> {
        let v = be(&fixed::<4>(bytes)?);
        Ok(GroundVector {
            ground_speed_mps: signed(field(v, 16, 16), 16) as f64 * GS_LSB_MPS,
            track_angle_rad: field(v, 0, 16) as f64 * TA_LSB_RAD,
        })
    }
    fn encode(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        let gs = q_signed(
            "I021/160",
            "ground_speed_mps",
            self.ground_speed_mps,
            GS_LSB_MPS,
            16,
        )?;
        let ta = q_angle(
            "I021/160",
            "track_angle_rad",
            self.track_angle_rad,
            TA_LSB_RAD,
            16,
        )?;
        put_be(out, gs << 16 | ta, 4);
        Ok(())
    }
}

impl Cat021LegacyRecord {
    /// The same report in the 2.x record (what the chain reads ADS-B from): position as
    /// I131, time of day as the time of applicability for position (I071), no quality
    /// indicators (0.26 has a figure of merit, not NACp).
    pub fn to_v2(&self) -> super::cat021::Cat021Record {
        use super::cat021::{self, Cat021Record};
        Cat021Record {
            i010: self.i010,
            i071: self.i030,
            i131: self.i130.map(|p| cat021::HighResPosition {
                latitude_deg: p.lat_deg,
                longitude_deg: p.lon_deg,
            }),
            i080: self.i080,
            i140: self.i140,
            i145: self.i145,
            i160: self.i160.map(|v| cat021::GroundVector {
                re: 0,
                ground_speed_mps: v.ground_speed_mps.abs(),
                track_angle_rad: v.track_angle_rad,
            }),
            i170: self.i170,
            ..Default::default()
        }
    }
}

/// Whether a record reads as a sensible ADS-B report: a data source and a time of day.
pub(crate) fn plausible(r: &Cat021LegacyRecord) -> bool {
    r.i010.is_some() && r.i030.is_some_and(|t| t.time_of_day_s < 86_400.0 + 3600.0)
}
