//! CAT062, SDPS system track messages (EUROCONTROL ASTERIX Part 9, editions 1.18 and 1.20,
//! which share one structure). Typed: what a consumer of system tracks uses — data source,
//! time of track, WGS-84 and Cartesian position, velocity, track number, Mode 3/A, measured
//! flight level, and of I062/380 the target address and identification; every other item
//! and subfield is walked by its structure and kept raw.

use serde::Serialize;

use super::cat048::FL_LSB_M;
use super::declare::{asterix_record, item};
use super::error::EncodeError;
use super::framing::{Uap, item_len};
use super::item::{AircraftAddress, Callsign, DataSourceId, Item, Mode3ACode, TimeOfDay, hex};

pub use super::cat021::ServiceId;

asterix_record! {
    /// A CAT062 record (one system track).
    pub struct Cat062Record: category 62 {
        /// Data source identifier (the SDPS).
        1 "I010" i010: DataSourceId,
        /// Service identification.
        3 "I015" i015: ServiceId,
        /// Time of track information.
        4 "I070" i070: TimeOfDay,
        /// Calculated position, WGS-84.
        5 "I105" i105: Wgs84Position,
        /// Calculated position, Cartesian (system plane).
        6 "I100" i100: CartesianPosition,
        /// Calculated velocity, Cartesian.
        7 "I185" i185: CartesianVelocity,
        /// Track Mode 3/A code.
        9 "I060" i060: TrackMode3A,
        /// Aircraft derived data (address and identification typed).
        11 "I380" i380: AircraftDerived,
        /// Track number.
        12 "I040" i040: SystemTrackNumber,
        /// Measured flight level.
        17 "I136" i136: MeasuredFlightLevel,
    }
    /// The CAT062 UAP, FRN 1–35.
    uap UAP: [Option<ItemDef>; 35] = "I062" [
        010: 2, -, 015: 1, 070: 3, 105: 8, 100: 6, 185: 4,
        210: 2, 060: 2, 245: 7,
        380: (3 6 2 2 2 2 2 fx [15] 2 2 7 2 2 2 2 2 2 1 8 1 6 2 1 [8] 2 2 2),
        040: 2, 080: fx, 290: (1 1 1 1 2 1 1 1 1 1),
        200: 1, 295: (1 * 31), 136: 2, 130: 2, 135: 2, 220: 2,
        390: (2 7 4 1 4 1 4 4 3 2 2 [4] 6 1 7 7 2 7),
        270: fx, 300: 1, 110: (1 4 6 2 2 1 1), 120: 2, 510: [3 fx],
        500: (4 2 4 1 1 2 2 1), 340: (2 4 2 2 2 1),
        -, -, -, -, -, RE: ex, SP: ex,
    ];
}

/// The UAP as a slice.
pub fn uap() -> &'static Uap {
    &UAP
}

item! {
    /// LSB of I062/105: 180°/2²⁵.
    pub const WGS84_LSB_DEG: f64 = 180.0 / 33_554_432.0;

    /// I062/105 calculated position in WGS-84.
    pub struct Wgs84Position: fixed 8, "I062/105" {
        /// Latitude, LSB 180°/2²⁵.
        lat_deg: f64 = signed(64/33, WGS84_LSB_DEG),
        /// Longitude, LSB 180°/2²⁵.
        lon_deg: f64 = signed(32/1, WGS84_LSB_DEG),
    }

    /// LSB of I062/100: 0.5 m.
    pub const CARTESIAN_LSB_M: f64 = 0.5;

    /// I062/100 calculated position in the SDPS's Cartesian system plane, LSB 0.5 m.
    pub struct CartesianPosition: fixed 6, "I062/100" {
        /// X (east), m.
        x_m: f64 = signed(48/25, CARTESIAN_LSB_M),
        /// Y (north), m.
        y_m: f64 = signed(24/1, CARTESIAN_LSB_M),
    }

    /// LSB of I062/185: 0.25 m/s.
    pub const VELOCITY_LSB_MPS: f64 = 0.25;

    /// I062/185 calculated velocity in the Cartesian system plane, LSB 0.25 m/s.
    pub struct CartesianVelocity: fixed 4, "I062/185" {
        /// Vx (east), m/s.
        vx_mps: f64 = signed(32/17, VELOCITY_LSB_MPS),
        /// Vy (north), m/s.
        vy_mps: f64 = signed(16/1, VELOCITY_LSB_MPS),
    }

    /// I062/060 track Mode 3/A code.
    pub struct TrackMode3A: fixed 2, "I062/060" {
        /// V: 1 code not validated.
        v: u8 = code(16),
        /// G: 1 garbled.
        g: u8 = code(15),
        /// CH: 1 Mode 3/A has changed.
        ch: u8 = code(14),
        /// The code, four octal digits.
        mode_3a: Mode3ACode = code(12/1),
    }

    /// I062/040 track number.
    pub struct SystemTrackNumber: fixed 2, "I062/040" {
        /// The number, 0–65535.
        track_number: u16 = code(16/1),
    }

    /// I062/136 measured flight level, LSB 1/4 FL.
    pub struct MeasuredFlightLevel: fixed 2, "I062/136" {
        /// Pressure altitude (flight level × 100 ft in metres).
        pressure_altitude_m: f64 = signed(16/1, FL_LSB_M),
    }
}

/// I062/380 aircraft derived data: the whole compound item kept as received, with its
/// target address (subfield 1, ADR) and identification (subfield 2, ID) typed.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct AircraftDerived {
    /// ADR: the 24-bit target address.
    pub address: Option<AircraftAddress>,
    /// ID: the target identification.
    pub identification: Option<Callsign>,
    /// The item's bytes.
    pub bytes: Vec<u8>,
}

impl Serialize for AircraftDerived {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let mut m = s.serialize_map(None)?;
        if let Some(a) = &self.address {
            m.serialize_entry("ADR", a)?;
        }
        if let Some(c) = &self.identification {
            m.serialize_entry("ID", c)?;
        }
        m.serialize_entry("raw_hex", &hex(&self.bytes))?;
        m.end()
    }
}

impl Item for AircraftDerived {
    fn decode(bytes: &[u8]) -> Result<Self, &'static str> {
        // The record walk checked the structure; the primary subfield's first octet flags
        // ADR (bit 8) and ID (bit 7), which come first and in this order.
        let Some(Some(def)) = UAP.get(10) else {
            return Err("I062/380 missing from the UAP");
        };
        if item_len(def.format, bytes) != Ok(bytes.len()) {
            return Err("I062/380 structure");
        }
        let mut primary = 0;
        while bytes.get(primary).ok_or("I062/380 primary subfield")? & 1 == 1 {
            primary += 1;
        }
        primary += 1;
        let flags = bytes[0];
        let mut pos = primary;
        let address = if flags & 0x80 != 0 {
            let a = AircraftAddress::decode(bytes.get(pos..pos + 3).ok_or("I062/380 ADR")?)?;
            pos += 3;
            Some(a)
        } else {
            None
        };
        let identification = if flags & 0x40 != 0 {
            Some(Callsign::decode(
                bytes.get(pos..pos + 6).ok_or("I062/380 ID")?,
            )?)
        } else {
            None
        };
        Ok(AircraftDerived {
            address,
            identification,
            bytes: bytes.to_vec(),
        })
    }
    fn encode(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        out.extend_from_slice(&self.bytes);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn aircraft_derived_address_and_identification() {
        // primary: ADR and ID; address 3C660C; "DLH65A  "
        let bytes = [0xC0, 0x3C, 0x66, 0x0C, 0x10, 0xC2, 0x36, 0xD4, 0x18, 0x20];
        let a = AircraftDerived::decode(&bytes).unwrap();
        assert_eq!(a.address.unwrap().to_string(), "3C660C");
        assert_eq!(a.identification.unwrap().to_string(), "DLH65A  ");
        let mut out = Vec::new();
        a.encode(&mut out).unwrap();
        assert_eq!(out, bytes);
        // a subfield after ADR only (MHG): address typed, no identification
        let a = AircraftDerived::decode(&[0xA0, 1, 2, 3, 0, 9]).unwrap();
        assert_eq!(a.address, Some(AircraftAddress(0x010203)));
        assert_eq!(a.identification, None);
    }

    #[test]
    fn positions_and_velocity_are_signed() {
        let p = Wgs84Position::decode(&[0xFF, 0xFF, 0xFF, 0xFF, 0, 0, 0, 1]).unwrap();
        assert_eq!(p.lat_deg, -WGS84_LSB_DEG);
        assert_eq!(p.lon_deg, WGS84_LSB_DEG);
        let v = CartesianVelocity::decode(&[0xFF, 0xFC, 0, 8]).unwrap();
        assert_eq!((v.vx_mps, v.vy_mps), (-1.0, 2.0));
        let c = CartesianPosition::decode(&[0xFF, 0xFF, 0xFE, 0, 0, 3]).unwrap();
        assert_eq!((c.x_m, c.y_m), (-1.0, 1.5));
    }
}
