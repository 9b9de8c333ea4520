//! CAT021, ADS-B target reports (EUROCONTROL ASTERIX Part 12, edition 2.6; the UAP is the
//! same for editions 2.1–2.7).
//!
//! One struct per typed item with its LSB and unit; all other items of the UAP are walked by
//! their structure and kept raw ([`Cat021Record::raw_items`]).
//!
//! ```
//! use survfuse_asterix::cat021::HighResPosition;
//! use survfuse_asterix::item::Item;
//! // latitude 2²⁹ × 180/2³⁰ ° = 90°, longitude −2²⁹ × 180/2³⁰ ° = −90°
//! let p = HighResPosition::decode(&[0x20, 0, 0, 0, 0xE0, 0, 0, 0]).unwrap();
//! assert_eq!((p.latitude_deg, p.longitude_deg), (90.0, -90.0));
//! ```

use serde::Serialize;

use super::cat048::{FL_LSB_M, SPEED_LSB_MPS};
use super::declare::{asterix_record, item};
use super::error::EncodeError;
use super::framing::Uap;
use super::item::{
    AircraftAddress, Callsign, DataSourceId, FT_M, Item, KT_MPS, Mode3ACode, TURN_RAD, TimeOfDay,
    TrackNumber, be, field, fixed, put_be, q,
};

asterix_record! {
    /// A CAT021 record.
    pub struct Cat021Record: category 21 {
        /// Data source identifier (the ground station).
        1 "I010" i010: DataSourceId,
        /// Target report descriptor.
        2 "I040" i040: TargetReportDescriptor,
        /// Track number.
        3 "I161" i161: TrackNumber,
        /// Service identification.
        4 "I015" i015: ServiceId,
        /// Time of applicability for position.
        5 "I071" i071: TimeOfDay,
        /// Position in WGS-84 (LSB 180/2²³ °).
        6 "I130" i130: Position,
        /// High-resolution position in WGS-84 (LSB 180/2³⁰ °).
        7 "I131" i131: HighResPosition,
        /// Time of applicability for velocity.
        8 "I072" i072: TimeOfDay,
        /// Air speed (IAS or Mach).
        9 "I150" i150: AirSpeed,
        /// True airspeed.
        10 "I151" i151: TrueAirspeed,
        /// Target (ICAO 24-bit) address.
        11 "I080" i080: AircraftAddress,
        /// Time of message reception for position.
        12 "I073" i073: TimeOfDay,
        /// Time of message reception of position, high precision.
        13 "I074" i074: HighPrecisionTime,
        /// Time of message reception for velocity.
        14 "I075" i075: TimeOfDay,
        /// Time of message reception of velocity, high precision.
        15 "I076" i076: HighPrecisionTime,
        /// Geometric height.
        16 "I140" i140: GeometricHeight,
        /// Quality indicators (NUCr/NACv, NUCp/NIC, NICbaro, SIL, NACp, SILS, SDA, GVA, PIC).
        17 "I090" i090: QualityIndicators,
        /// MOPS version.
        18 "I210" i210: MopsVersion,
        /// Mode 3/A code.
        19 "I070" i070: Mode3A,
        /// Flight level.
        21 "I145" i145: FlightLevel,
        /// Target status.
        23 "I200" i200: TargetStatus,
        /// Barometric vertical rate.
        24 "I155" i155: VerticalRate,
        /// Geometric vertical rate.
        25 "I157" i157: VerticalRate,
        /// Airborne ground vector.
        26 "I160" i160: GroundVector,
        /// Time of ASTERIX report transmission.
        28 "I077" i077: TimeOfDay,
        /// Target identification.
        29 "I170" i170: Callsign,
        /// Service management (report period).
        35 "I016" i016: ServiceManagement,
        /// Aircraft operational status.
        36 "I008" i008: OperationalStatus,
    }
    /// The CAT021 UAP (editions 2.1–2.7), FRN 1–49.
    uap UAP: [Option<ItemDef>; 49] = "I021" [
        010: 2, 040: fx, 161: 2, 015: 1, 071: 3, 130: 6, 131: 8,
        072: 3, 150: 2, 151: 2, 080: 3, 073: 3, 074: 4, 075: 3,
        076: 4, 140: 2, 090: fx, 210: 1, 070: 2, 230: 2, 145: 2,
        152: 2, 200: 1, 155: 2, 157: 2, 160: 4, 165: 2, 077: 3,
        170: 6, 020: 1, 220: (2 2 2 1), 146: 2, 148: 2, 110: (fx [15]), 016: 1,
        008: 1, 271: fx, 132: 1, 250: [8], 260: 7, 400: 1, 295: (1 * 23),
        -, -, -, -, -, RE: ex, SP: ex,
    ];
}

/// The UAP as a slice.
pub fn uap() -> &'static Uap {
    &UAP
}

item! {
    /// I021/040 target report descriptor (extended; 5 extents typed).
    pub struct TargetReportDescriptor: extended 5, "I021/040" {
        /// ATP: address type (0 24-bit ICAO, 1 duplicate, 2 surface vehicle, 3 anonymous).
        atp: u8 = code(1: 8/6),
        /// ARC: altitude reporting capability (0 25 ft, 1 100 ft, 2 unknown).
        arc: u8 = code(1: 5/4),
        /// RC: range check.
        rc: u8 = code(1: 3),
        /// RAB: 1 report from a field monitor.
        rab: u8 = code(1: 2),
        /// DCR: differential correction.
        dcr: u8 = code(2: 8),
        /// GBS: ground bit set.
        gbs: u8 = code(2: 7),
        /// SIM: simulated target.
        sim: u8 = code(2: 6),
        /// TST: test target.
        tst: u8 = code(2: 5),
        /// SAA: selected altitude available.
        saa: u8 = code(2: 4),
        /// CL: confidence level.
        cl: u8 = code(2: 3/2),
        /// LLC: list lookup check.
        llc: u8 = code(3: 7),
        /// IPC: independent position check failed.
        ipc: u8 = code(3: 6),
        /// NOGO: no-go bit.
        nogo: u8 = code(3: 5),
        /// CPR: compact position reporting validation failed.
        cpr: u8 = code(3: 4),
        /// LDPJ: local decoding position jump.
        ldpj: u8 = code(3: 3),
        /// RCF: range check failed.
        rcf: u8 = code(3: 2),
        /// TBC: total bits corrected, `EP<<6 | VAL`.
        tbc: u8 = code(4: 8/2),
        /// MBC: maximum bits corrected, `EP<<6 | VAL`.
        mbc: u8 = code(5: 8/2),
        /// Spare bit of the second extension as received.
        #[serde(skip)]
        spare: u8 = spare(3: 8),
    }

    /// I021/015 (and I062/015, I063/015, I065/015) service identification.
    pub struct ServiceId: fixed 1, "I021/015" {
        /// Service identifier, as assigned by the ground station.
        service_id: u8 = code(8/1),
    }

    /// LSB of I021/130 latitude and longitude: 180/2²³ °.
    pub const POSITION_LSB_DEG: f64 = 180.0 / 8_388_608.0;
    /// LSB of I021/131 latitude and longitude: 180/2³⁰ °.
    pub const HIGH_RES_POSITION_LSB_DEG: f64 = 180.0 / 1_073_741_824.0;

    /// I021/130 position in WGS-84, 24-bit two's complement, LSB 180/2²³ ° (≈ 2.4 m).
    pub struct Position: fixed 6, "I021/130" {
        /// Latitude, degrees north.
        latitude_deg: f64 = signed(48/25, POSITION_LSB_DEG),
        /// Longitude, degrees east.
        longitude_deg: f64 = signed(24/1, POSITION_LSB_DEG),
    }

    /// I021/131 high-resolution position, 32-bit two's complement, LSB 180/2³⁰ ° (≈ 1.9 cm).
    pub struct HighResPosition: fixed 8, "I021/131" {
        /// Latitude, degrees north.
        latitude_deg: f64 = signed(64/33, HIGH_RES_POSITION_LSB_DEG),
        /// Longitude, degrees east.
        longitude_deg: f64 = signed(32/1, HIGH_RES_POSITION_LSB_DEG),
    }

    /// I021/151 true airspeed, LSB 1 kt.
    pub struct TrueAirspeed: fixed 2, "I021/151" {
        /// RE: 1 the value exceeds the range (the field then holds the maximum).
        re: u8 = code(16),
        /// True airspeed.
        tas_mps: f64 = unsigned(15/1, KT_MPS),
    }

    /// LSB of I021/074 and I021/076 fractions: 2⁻³⁰ s.
    pub const HIGH_PRECISION_LSB_S: f64 = 1.0 / 1_073_741_824.0;

    /// I021/074, I021/076 high-precision time of message reception: the fraction of the second
    /// and how the full second relates to the 3-octet time item (FSI).
    pub struct HighPrecisionTime: fixed 4, "I021/074" {
        /// FSI: 3 same whole second as the time item, 2 minus one, 1 plus one, 0 reserved.
        fsi: u8 = code(32/31),
        /// Fractional part of the second, LSB 2⁻³⁰ s.
        fraction_s: f64 = unsigned(30/1, HIGH_PRECISION_LSB_S),
    }

    /// LSB of I021/140: 6.25 ft.
    pub const GEOMETRIC_HEIGHT_LSB_M: f64 = 6.25 * FT_M;

    /// I021/140 geometric height above the WGS-84 ellipsoid, LSB 6.25 ft.
    pub struct GeometricHeight: fixed 2, "I021/140" {
        /// Height.
        height_m: f64 = signed(16/1, GEOMETRIC_HEIGHT_LSB_M),
    }

    /// I021/090 quality indicators (extended; 4 extents typed; further extents are the 2.7
    /// validation items).
    pub struct QualityIndicators: extended 4, "I021/090" {
        /// NUCr or NACv (velocity).
        nucr_nacv: u8 = code(1: 8/6),
        /// NUCp or NIC (position integrity).
        nucp_nic: u8 = code(1: 5/2),
        /// NICbaro (extent 1).
        nic_baro: u8 = code(2: 8),
        /// SIL.
        sil: u8 = code(2: 7/6),
        /// NACp (position accuracy).
        nacp: u8 = code(2: 5/2),
        /// SILS: SIL supplement (extent 2).
        sils: u8 = code(3: 6),
        /// SDA: system design assurance.
        sda: u8 = code(3: 5/4),
        /// GVA: geometric altitude accuracy.
        gva: u8 = code(3: 3/2),
        /// PIC: position integrity category (extent 3).
        pic: u8 = code(4: 8/5),
        /// The 3 low bits after PIC (spare in 2.6; SRC and spare in 2.7), as received.
        #[serde(skip_serializing_if = "crate::item::is_zero_u8")]
        pic_low_bits: u8 = spare(4: 4/2),
        /// Spare bits of extent 2 as received.
        #[serde(skip)]
        spare: u8 = spare(3: 8/7),
    }

    /// I021/210 MOPS version.
    pub struct MopsVersion: fixed 1, "I021/210" {
        /// VNS: 1 version not supported.
        vns: u8 = code(7),
        /// VN: 0 ED102/DO-260, 1 DO-260A, 2 ED102A/DO-260B, 3 ED-102B/DO-260C.
        vn: u8 = code(6/4),
        /// LTT: link technology (0 other, 1 UAT, 2 1090 ES, 3 VDL 4).
        ltt: u8 = code(3/1),
    }

    /// I021/070 Mode 3/A code.
    pub struct Mode3A: fixed 2, "I021/070" {
        /// The code, four octal digits.
        mode_3a: Mode3ACode = code(12/1),
    }

    /// I021/145 flight level, signed, LSB 1/4 FL.
    pub struct FlightLevel: fixed 2, "I021/145" {
        /// Pressure altitude (flight level × 100 ft in metres).
        pressure_altitude_m: f64 = signed(16/1, FL_LSB_M),
    }

    /// I021/200 target status.
    pub struct TargetStatus: fixed 1, "I021/200" {
        /// ICF: intent change flag.
        icf: u8 = code(8),
        /// LNAV: 1 LNAV mode not engaged.
        lnav: u8 = code(7),
        /// ME: military emergency.
        me: u8 = code(6),
        /// PS: priority status (0 none, 1 general emergency, …).
        ps: u8 = code(5/3),
        /// SS: surveillance status (0 none, 1 permanent alert, 2 temporary alert, 3 SPI).
        ss: u8 = code(2/1),
    }

    /// LSB of I021/155 and I021/157: 6.25 ft/min.
    pub const VERTICAL_RATE_LSB_MPS: f64 = 6.25 * FT_M / 60.0;

    /// I021/155 barometric or I021/157 geometric vertical rate, signed 15 bits, LSB 6.25 ft/min.
    pub struct VerticalRate: fixed 2, "I021/155" {
        /// RE: 1 value exceeds the range.
        re: u8 = code(16),
        /// Vertical rate, positive up.
        vertical_rate_mps: f64 = signed(15/1, VERTICAL_RATE_LSB_MPS),
    }

    /// LSB of I021/160 track angle: 360°/2¹⁶.
    pub const TRACK_ANGLE_LSB_RAD: f64 = TURN_RAD / 65536.0;

    /// I021/160 airborne ground vector.
    pub struct GroundVector: fixed 4, "I021/160" {
        /// RE: 1 value exceeds the range.
        re: u8 = code(32),
        /// Ground speed, LSB 2⁻¹⁴ NM/s, 15 bits.
        ground_speed_mps: f64 = unsigned(31/17, SPEED_LSB_MPS),
        /// Track angle from true north, clockwise, LSB 360°/2¹⁶.
        track_angle_rad: f64 = angle(16/1, TRACK_ANGLE_LSB_RAD),
    }

    /// LSB of I021/016 report period: 0.5 s.
    pub const REPORT_PERIOD_LSB_S: f64 = 0.5;

    /// I021/016 service management: report period, LSB 0.5 s.
    pub struct ServiceManagement: fixed 1, "I021/016" {
        /// Report period.
        report_period_s: f64 = unsigned(8/1, REPORT_PERIOD_LSB_S),
    }

    /// I021/008 aircraft operational status.
    pub struct OperationalStatus: fixed 1, "I021/008" {
        /// RA: TCAS resolution advisory active.
        ra: u8 = code(8),
        /// TC: target trajectory change report capability.
        tc: u8 = code(7/6),
        /// TS: target state report capability.
        ts: u8 = code(5),
        /// ARV: air-referenced velocity report capability.
        arv: u8 = code(4),
        /// CDTI/A: cockpit display of traffic information, airborne.
        cdtia: u8 = code(3),
        /// Not TCAS: 1 TCAS not operational.
        not_tcas: u8 = code(2),
        /// SA: single antenna.
        sa: u8 = code(1),
    }
}

/// LSB of I021/150 Mach number: 0.001.
pub const MACH_LSB: f64 = 0.001;

/// I021/150 air speed: IAS (LSB 2⁻¹⁴ NM/s) when `im` is 0, Mach (LSB 0.001) when 1.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct AirSpeed {
    /// IM: 0 IAS, 1 Mach.
    pub im: u8,
    /// Indicated airspeed (when `im` = 0).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ias_mps: Option<f64>,
    /// Mach number (when `im` = 1).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mach: Option<f64>,
}

impl Item for AirSpeed {
    #[inline]
    fn decode(bytes: &[u8]) -> Result<Self, &'static str> {
        let v = be(&fixed::<2>(bytes)?);
        let im = field(v, 15, 1) as u8;
        let raw = field(v, 0, 15) as f64;
        Ok(if im == 0 {
            AirSpeed {
                im,
                ias_mps: Some(raw * SPEED_LSB_MPS),
                mach: None,
            }
        } else {
            AirSpeed {
                im,
                ias_mps: None,
                mach: Some(raw * MACH_LSB),
            }
        })
    }
    fn encode(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        let raw = match (self.im, self.ias_mps, self.mach) {
            (0, Some(ias), _) => q("I021/150", "ias_mps").unsigned(ias, SPEED_LSB_MPS, 15)?,
            (1, _, Some(m)) => q("I021/150", "mach").unsigned(m, MACH_LSB, 15)? | 0x8000,
            _ => {
                return Err(EncodeError::BadRawItem {
                    item: "I021/150",
                    reason: "IM disagrees with the value given",
                });
            }
        };
        put_be(out, raw, 2);
        Ok(())
    }
}

impl FlightLevel {
    /// The flight level in hundreds of feet.
    pub fn flight_level(&self) -> f64 {
        self.pressure_altitude_m / super::item::FL_M
    }
}
