//! CAT021 edition 0.26, the pre-2010 ADS-B layout (EUROCONTROL ASTERIX Part 12, edition
//! 0.26; 0.23 differs only in I021/130 and the last FRNs), still found in recordings. Its
//! UAP differs from 2.x from FRN 2 on, so a 0.26 block read as 2.x is garbage that can still
//! "parse": the edition is chosen per block by [`super::Editions`] (`--edition 21=0.26`, or
//! `auto`, which keeps the reading under which every record has a data source and a time of
//! day).

use super::cat021::{FlightLevel, GeometricHeight};
use super::cat062::Wgs84Position;
use super::declare::{asterix_record, item};
use super::framing::Uap;
use super::item::{AircraftAddress, Callsign, DataSourceId, NM_M, TURN_RAD, TimeOfDay};

asterix_record! {
    /// A CAT021 edition 0.26 record.
    pub struct Cat021LegacyRecord: category 21 {
        /// Data source identifier.
        1 "I010" i010: DataSourceId,
        /// Time of day.
        3 "I030" i030: TimeOfDay,
        /// Position in WGS-84.
        4 "I130" i130: Wgs84Position,
        /// Target address.
        5 "I080" i080: AircraftAddress,
        /// Geometric altitude.
        6 "I140" i140: GeometricHeight,
        /// Flight level.
        10 "I145" i145: FlightLevel,
        /// Ground vector.
        16 "I160" i160: GroundVector,
        /// Target identification.
        18 "I170" i170: Callsign,
    }
    /// The CAT021 edition 0.26 UAP, FRN 1–35.
    uap UAP: [Option<ItemDef>; 35] = "I021" [
        010: 2, 040: 2, 030: 3, 130: 8, 080: 3, 140: 2, 090: 2,
        210: 1, 230: 2, 145: 2, 150: 2, 151: 2, 152: 2, 155: 2,
        157: 2, 160: 4, 165: fx, 170: 6, 095: 1, 032: 1, 200: 1,
        020: 1, 220: (2 2 2 1), 146: 2, 148: 2, 110: (fx [15]), 070: 2, 131: 1,
        -, -, -, -, -, RE: ex, SP: ex,
    ];
}

/// The UAP as a slice.
pub fn uap() -> &'static Uap {
    &UAP
}

item! {
    /// LSB of I021/160 (edition 0.26) ground speed: 2⁻¹⁴ NM/s.
    const GS_LSB_MPS: f64 = NM_M / 16384.0;
    /// LSB of I021/160 (edition 0.26) track angle: 360°/2¹⁶.
    const TA_LSB_RAD: f64 = TURN_RAD / 65536.0;

    /// I021/160 (edition 0.26) ground vector.
    pub struct GroundVector: fixed 4, "I021/160" {
        /// Ground speed, LSB 2⁻¹⁴ NM/s (two's complement).
        ground_speed_mps: f64 = signed(32/17, GS_LSB_MPS),
        /// Track angle from true north, clockwise, LSB 360°/2¹⁶.
        track_angle_rad: f64 = angle(16/1, TA_LSB_RAD),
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
