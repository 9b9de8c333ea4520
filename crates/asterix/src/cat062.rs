//! CAT062, SDPS system track messages (EUROCONTROL ASTERIX Part 9, editions 1.18 and 1.20,
//! which share one structure). Typed: what a consumer of system tracks uses — data source,
//! time of track, WGS-84 and Cartesian position, velocity, track number, Mode 3/A, measured
//! flight level, and of I062/380 the target address and identification; every other item
//! and subfield is walked by its structure and kept raw.

use serde::Serialize;

use super::error::EncodeError;
use super::framing::{Format, ItemDef, Uap, item_len};
use super::item::{
    AircraftAddress, Callsign, DataSourceId, FL_M, Item, Mode3ACode, TimeOfDay, asterix_record, be,
    field, fixed, hex, put_be, q_signed, signed,
};

const fn d(name: &'static str, format: Format) -> Option<ItemDef> {
    Some(ItemDef { name, format })
}

/// The CAT062 UAP, FRN 1–35.
pub static UAP: [Option<ItemDef>; 35] = [
    d("I062/010", Format::Fixed(2)),
    None,
    d("I062/015", Format::Fixed(1)),
    d("I062/070", Format::Fixed(3)),
    d("I062/105", Format::Fixed(8)),
    d("I062/100", Format::Fixed(6)),
    d("I062/185", Format::Fixed(4)),
    d("I062/210", Format::Fixed(2)),
    d("I062/060", Format::Fixed(2)),
    d("I062/245", Format::Fixed(7)),
    d(
        "I062/380",
        Format::Compound(&[
            Some(Format::Fixed(3)),
            Some(Format::Fixed(6)),
            Some(Format::Fixed(2)),
            Some(Format::Fixed(2)),
            Some(Format::Fixed(2)),
            Some(Format::Fixed(2)),
            Some(Format::Fixed(2)),
            Some(Format::Extended),
            Some(Format::Repetitive(15)),
            Some(Format::Fixed(2)),
            Some(Format::Fixed(2)),
            Some(Format::Fixed(7)),
            Some(Format::Fixed(2)),
            Some(Format::Fixed(2)),
            Some(Format::Fixed(2)),
            Some(Format::Fixed(2)),
            Some(Format::Fixed(2)),
            Some(Format::Fixed(2)),
            Some(Format::Fixed(1)),
            Some(Format::Fixed(8)),
            Some(Format::Fixed(1)),
            Some(Format::Fixed(6)),
            Some(Format::Fixed(2)),
            Some(Format::Fixed(1)),
            Some(Format::Repetitive(8)),
            Some(Format::Fixed(2)),
            Some(Format::Fixed(2)),
            Some(Format::Fixed(2)),
        ]),
    ),
    d("I062/040", Format::Fixed(2)),
    d("I062/080", Format::Extended),
    d(
        "I062/290",
        Format::Compound(&[
            Some(Format::Fixed(1)),
            Some(Format::Fixed(1)),
            Some(Format::Fixed(1)),
            Some(Format::Fixed(1)),
            Some(Format::Fixed(2)),
            Some(Format::Fixed(1)),
            Some(Format::Fixed(1)),
            Some(Format::Fixed(1)),
            Some(Format::Fixed(1)),
            Some(Format::Fixed(1)),
        ]),
    ),
    d("I062/200", Format::Fixed(1)),
    d(
        "I062/295",
        Format::Compound(&[
            Some(Format::Fixed(1)),
            Some(Format::Fixed(1)),
            Some(Format::Fixed(1)),
            Some(Format::Fixed(1)),
            Some(Format::Fixed(1)),
            Some(Format::Fixed(1)),
            Some(Format::Fixed(1)),
            Some(Format::Fixed(1)),
            Some(Format::Fixed(1)),
            Some(Format::Fixed(1)),
            Some(Format::Fixed(1)),
            Some(Format::Fixed(1)),
            Some(Format::Fixed(1)),
            Some(Format::Fixed(1)),
            Some(Format::Fixed(1)),
            Some(Format::Fixed(1)),
            Some(Format::Fixed(1)),
            Some(Format::Fixed(1)),
            Some(Format::Fixed(1)),
            Some(Format::Fixed(1)),
            Some(Format::Fixed(1)),
            Some(Format::Fixed(1)),
            Some(Format::Fixed(1)),
            Some(Format::Fixed(1)),
            Some(Format::Fixed(1)),
            Some(Format::Fixed(1)),
            Some(Format::Fixed(1)),
            Some(Format::Fixed(1)),
            Some(Format::Fixed(1)),
            Some(Format::Fixed(1)),
            Some(Format::Fixed(1)),
        ]),
    ),
    d("I062/136", Format::Fixed(2)),
    d("I062/130", Format::Fixed(2)),
    d("I062/135", Format::Fixed(2)),
    d("I062/220", Format::Fixed(2)),
    d(
        "I062/390",
        Format::Compound(&[
            Some(Format::Fixed(2)),
            Some(Format::Fixed(7)),
            Some(Format::Fixed(4)),
            Some(Format::Fixed(1)),
            Some(Format::Fixed(4)),
            Some(Format::Fixed(1)),
            Some(Format::Fixed(4)),
            Some(Format::Fixed(4)),
            Some(Format::Fixed(3)),
            Some(Format::Fixed(2)),
            Some(Format::Fixed(2)),
            Some(Format::Repetitive(4)),
            Some(Format::Fixed(6)),
            Some(Format::Fixed(1)),
            Some(Format::Fixed(7)),
            Some(Format::Fixed(7)),
            Some(Format::Fixed(2)),
            Some(Format::Fixed(7)),
        ]),
    ),
    d("I062/270", Format::Extended),
    d("I062/300", Format::Fixed(1)),
    d(
        "I062/110",
        Format::Compound(&[
            Some(Format::Fixed(1)),
            Some(Format::Fixed(4)),
            Some(Format::Fixed(6)),
            Some(Format::Fixed(2)),
            Some(Format::Fixed(2)),
            Some(Format::Fixed(1)),
            Some(Format::Fixed(1)),
        ]),
    ),
    d("I062/120", Format::Fixed(2)),
    d("I062/510", Format::RepetitiveFxN(3)),
    d(
        "I062/500",
        Format::Compound(&[
            Some(Format::Fixed(4)),
            Some(Format::Fixed(2)),
            Some(Format::Fixed(4)),
            Some(Format::Fixed(1)),
            Some(Format::Fixed(1)),
            Some(Format::Fixed(2)),
            Some(Format::Fixed(2)),
            Some(Format::Fixed(1)),
        ]),
    ),
    d(
        "I062/340",
        Format::Compound(&[
            Some(Format::Fixed(2)),
            Some(Format::Fixed(4)),
            Some(Format::Fixed(2)),
            Some(Format::Fixed(2)),
            Some(Format::Fixed(2)),
            Some(Format::Fixed(1)),
        ]),
    ),
    None,
    None,
    None,
    None,
    None,
    d("I062/RE", Format::Explicit),
    d("I062/SP", Format::Explicit),
];

/// The UAP as a slice.
pub fn uap() -> &'static Uap {
    &UAP
}

asterix_record! {
    /// A CAT062 record (one system track).
    pub struct Cat062Record: category 62, uap UAP {
        1 "I010" /// Data source identifier (the SDPS).
        i010: DataSourceId,
        3 "I015" /// Service identification.
        i015: ServiceId,
        4 "I070" /// Time of track information.
        i070: TimeOfDay,
        5 "I105" /// Calculated position, WGS-84.
        i105: Wgs84Position,
        6 "I100" /// Calculated position, Cartesian (system plane).
        i100: CartesianPosition,
        7 "I185" /// Calculated velocity, Cartesian.
        i185: CartesianVelocity,
        9 "I060" /// Track Mode 3/A code.
        i060: TrackMode3A,
        11 "I380" /// Aircraft derived data (address and identification typed).
        i380: AircraftDerived,
        12 "I040" /// Track number.
        i040: SystemTrackNumber,
        17 "I136" /// Measured flight level.
        i136: MeasuredFlightLevel,
    }
}

/// I062/015 (and I063/015, I065/015) service identification.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct ServiceId {
    /// The service.
    pub service_id: u8,
}

impl Item for ServiceId {
    #[inline]
    fn decode(bytes: &[u8]) -> Result<Self, &'static str> {
        Ok(ServiceId {
            service_id: fixed::<1>(bytes)?[0],
        })
    }
    fn encode(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        out.push(self.service_id);
        Ok(())
    }
}

/// LSB of I062/105: 180°/2²⁵.
pub const WGS84_LSB_DEG: f64 = 180.0 / 33_554_432.0;

/// I062/105 calculated position in WGS-84.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct Wgs84Position {
    /// Latitude, LSB 180°/2²⁵.
    pub lat_deg: f64,
    /// Longitude, LSB 180°/2²⁵.
    pub lon_deg: f64,
}

impl Item for Wgs84Position {
    #[inline]
    fn decode(bytes: &[u8]) -> Result<Self, &'static str> {
        let v = be(&fixed::<8>(bytes)?);
        Ok(Wgs84Position {
            lat_deg: signed(field(v, 32, 32), 32) as f64 * WGS84_LSB_DEG,
            lon_deg: signed(field(v, 0, 32), 32) as f64 * WGS84_LSB_DEG,
        })
    }
    fn encode(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        let lat = q_signed("I062/105", "lat_deg", self.lat_deg, WGS84_LSB_DEG, 32)?;
        let lon = q_signed("I062/105", "lon_deg", self.lon_deg, WGS84_LSB_DEG, 32)?;
        put_be(out, lat << 32 | lon, 8);
        Ok(())
    }
}

/// I062/100 calculated position in the SDPS's Cartesian system plane, LSB 0.5 m.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct CartesianPosition {
    /// X (east), m.
    pub x_m: f64,
    /// Y (north), m.
    pub y_m: f64,
}

impl Item for CartesianPosition {
    #[inline]
    fn decode(bytes: &[u8]) -> Result<Self, &'static str> {
        let v = be(&fixed::<6>(bytes)?);
        Ok(CartesianPosition {
            x_m: signed(field(v, 24, 24), 24) as f64 * 0.5,
            y_m: signed(field(v, 0, 24), 24) as f64 * 0.5,
        })
    }
    fn encode(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        let x = q_signed("I062/100", "x_m", self.x_m, 0.5, 24)?;
        let y = q_signed("I062/100", "y_m", self.y_m, 0.5, 24)?;
        put_be(out, x << 24 | y, 6);
        Ok(())
    }
}

/// I062/185 calculated velocity in the Cartesian system plane, LSB 0.25 m/s.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct CartesianVelocity {
    /// Vx (east), m/s.
    pub vx_mps: f64,
    /// Vy (north), m/s.
    pub vy_mps: f64,
}

impl Item for CartesianVelocity {
    #[inline]
    fn decode(bytes: &[u8]) -> Result<Self, &'static str> {
        let v = be(&fixed::<4>(bytes)?);
        Ok(CartesianVelocity {
            vx_mps: signed(field(v, 16, 16), 16) as f64 * 0.25,
            vy_mps: signed(field(v, 0, 16), 16) as f64 * 0.25,
        })
    }
    fn encode(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        let x = q_signed("I062/185", "vx_mps", self.vx_mps, 0.25, 16)?;
        let y = q_signed("I062/185", "vy_mps", self.vy_mps, 0.25, 16)?;
        put_be(out, x << 16 | y, 4);
        Ok(())
    }
}

/// I062/060 track Mode 3/A code.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct TrackMode3A {
    /// V: 1 code not validated.
    pub v: u8,
    /// G: 1 garbled.
    pub g: u8,
    /// CH: 1 Mode 3/A has changed.
    pub ch: u8,
    /// The code, four octal digits.
    pub mode_3a: Mode3ACode,
}

impl Item for TrackMode3A {
    #[inline]
    fn decode(bytes: &[u8]) -> Result<Self, &'static str> {
        let v = be(&fixed::<2>(bytes)?);
        Ok(TrackMode3A {
            v: field(v, 15, 1) as u8,
            g: field(v, 14, 1) as u8,
            ch: field(v, 13, 1) as u8,
            mode_3a: Mode3ACode(field(v, 0, 12) as u16),
        })
    }
    fn encode(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        let v = u64::from(self.v & 1) << 15
            | u64::from(self.g & 1) << 14
            | u64::from(self.ch & 1) << 13
            | u64::from(self.mode_3a.0 & 0xFFF);
        put_be(out, v, 2);
        Ok(())
    }
}

/// I062/040 track number.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct SystemTrackNumber {
    /// The number, 0–65535.
    pub track_number: u16,
}

impl Item for SystemTrackNumber {
    #[inline]
    fn decode(bytes: &[u8]) -> Result<Self, &'static str> {
        Ok(SystemTrackNumber {
            track_number: be(&fixed::<2>(bytes)?) as u16,
        })
    }
    fn encode(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        put_be(out, u64::from(self.track_number), 2);
        Ok(())
    }
}

/// I062/136 measured flight level, LSB 1/4 FL.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct MeasuredFlightLevel {
    /// Pressure altitude (flight level × 100 ft in metres).
    pub pressure_altitude_m: f64,
}

impl Item for MeasuredFlightLevel {
    #[inline]
    fn decode(bytes: &[u8]) -> Result<Self, &'static str> {
        let v = be(&fixed::<2>(bytes)?);
        Ok(MeasuredFlightLevel {
            pressure_altitude_m: signed(v, 16) as f64 * FL_M / 4.0,
        })
    }
    fn encode(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        let fl = q_signed(
            "I062/136",
            "pressure_altitude_m",
            self.pressure_altitude_m,
            FL_M / 4.0,
            16,
        )?;
        put_be(out, fl, 2);
        Ok(())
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
