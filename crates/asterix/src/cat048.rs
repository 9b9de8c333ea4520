//! CAT048, monoradar target reports (EUROCONTROL ASTERIX Part 4, edition 1.31; the UAP is
//! the same for editions 1.27–1.32).
//!
//! One struct per typed item, each documenting its LSB and unit; every other item of the UAP
//! is walked by its structure and kept raw ([`Cat048Record::raw_items`]).
//!
//! ```
//! use survfuse_asterix::{decode_datagram, Record};
//! // the CAT048 sample of CroatiaControl's asterix project (one record)
//! let block = [
//!     0x30, 0x00, 0x30, 0xFD, 0xF7, 0x02, 0x19, 0xC9, 0x35, 0x6D, 0x4D, 0xA0, 0xC5, 0xAF,
//!     0xF1, 0xE0, 0x02, 0x00, 0x05, 0x28, 0x3C, 0x66, 0x0C, 0x10, 0xC2, 0x36, 0xD4, 0x18,
//!     0x20, 0x01, 0xC0, 0x78, 0x00, 0x31, 0xBC, 0x00, 0x00, 0x40, 0x0D, 0xEB, 0x07, 0xB9,
//!     0x58, 0x2E, 0x41, 0x00, 0x20, 0xF5,
//! ];
//! let mut records = Vec::new();
//! decode_datagram(&block, |r| records.push(r.record.clone()), |e| panic!("{e}"));
//! let Record::Cat048(r) = &records[0] else { panic!() };
//! let polar = r.i040.unwrap();
//! assert!((polar.rho_m / 1852.0 - 197.68359375).abs() < 1e-9);
//! assert_eq!(r.i220.unwrap().to_string(), "3C660C");
//! ```

use serde::Serialize;

use super::declare::{asterix_record, item};
use super::error::EncodeError;
use super::framing::Uap;
use super::item::{
    AircraftAddress, Callsign, DataSourceId, FL_M, FT_M, Item, Mode3ACode, NM_M, TURN_RAD,
    TimeOfDay, TrackNumber, fixed,
};

asterix_record! {
    /// A CAT048 record.
    pub struct Cat048Record: category 48 {
        /// Data source identifier.
        1 "I010" i010: DataSourceId,
        /// Time of day (detection time, UTC).
        2 "I140" i140: TimeOfDay,
        /// Target report descriptor.
        3 "I020" i020: TargetReportDescriptor,
        /// Measured position in polar coordinates (slant range, azimuth).
        4 "I040" i040: MeasuredPolar,
        /// Mode 3/A code.
        5 "I070" i070: Mode3A,
        /// Flight level (Mode C), signed.
        6 "I090" i090: FlightLevel,
        /// Radar plot characteristics.
        7 "I130" i130: PlotCharacteristics,
        /// Mode S aircraft address.
        8 "I220" i220: AircraftAddress,
        /// Aircraft identification.
        9 "I240" i240: Callsign,
        /// Mode S MB data (BDS registers, raw).
        10 "I250" i250: BdsRegisters,
        /// Track number.
        11 "I161" i161: TrackNumber,
        /// Calculated position in Cartesian coordinates.
        12 "I042" i042: CartesianPosition,
        /// Calculated track velocity in polar coordinates.
        13 "I200" i200: TrackVelocity,
        /// Track status.
        14 "I170" i170: TrackStatus,
        /// Track quality.
        15 "I210" i210: TrackQuality,
        /// Height measured by a 3D radar.
        19 "I110" i110: Height3d,
        /// Communications/ACAS capability and flight status.
        21 "I230" i230: CommsAcas,
    }
    /// The CAT048 UAP, FRN 1–28.
    uap UAP: [Option<ItemDef>; 28] = "I048" [
        010: 2, 140: 3, 020: fx, 040: 4, 070: 2, 090: 2, 130: (1 * 7),
        220: 3, 240: 6, 250: [8], 161: 2, 042: 4, 200: 4, 170: fx,
        210: 4, 030: rfx, 080: 2, 100: 4, 110: 2, 120: (2 [6]), 230: 2,
        260: 7, 055: 1, 050: 2, 065: 1, 060: 2, SP: ex, RE: ex,
    ];
}

/// The UAP as a slice.
pub fn uap() -> &'static Uap {
    &UAP
}

item! {
    /// I048/020 target report descriptor (extended; up to 3 extents are typed).
    pub struct TargetReportDescriptor: extended 3, "I048/020" {
        /// TYP: 0 no detection, 1 PSR, 2 SSR, 3 SSR+PSR, 4 Mode S all-call, 5 Mode S roll-call,
        /// 6 all-call+PSR, 7 roll-call+PSR.
        typ: u8 = code(1: 8/6),
        /// SIM: 1 simulated.
        sim: u8 = code(1: 5),
        /// RDP: RDP chain 1 (0) or 2 (1).
        rdp: u8 = code(1: 4),
        /// SPI: special position identification.
        spi: u8 = code(1: 3),
        /// RAB: 1 report from a field monitor.
        rab: u8 = code(1: 2),
        /// TST: 1 test target (extent 1).
        tst: u8 = code(2: 8),
        /// ERR: 1 extended range present.
        err: u8 = code(2: 7),
        /// XPP: 1 X-pulse present.
        xpp: u8 = code(2: 6),
        /// ME: military emergency.
        me: u8 = code(2: 5),
        /// MI: military identification.
        mi: u8 = code(2: 4),
        /// FOE/FRI: Mode 4 result.
        foe_fri: u8 = code(2: 3/2),
        /// ADSB EP and VAL bits (extent 2), as `EP<<1 | VAL`.
        adsb: u8 = code(3: 8/7),
        /// SCN EP and VAL bits.
        scn: u8 = code(3: 6/5),
        /// PAI EP and VAL bits.
        pai: u8 = code(3: 4/3),
    }

    /// LSB of I048/040 RHO: 1/256 NM.
    pub const RHO_LSB_M: f64 = NM_M / 256.0;
    /// LSB of I048/040 THETA: 360°/2¹⁶.
    pub const THETA_LSB_RAD: f64 = TURN_RAD / 65536.0;

    /// I048/040 measured position: slant range and azimuth from the radar.
    pub struct MeasuredPolar: fixed 4, "I048/040" {
        /// Slant range, LSB 1/256 NM (7.234 m), below 256 NM.
        rho_m: f64 = unsigned(32/17, RHO_LSB_M),
        /// Azimuth from north, clockwise, LSB 360°/2¹⁶, in `[0, 2π)`.
        theta_rad: f64 = angle(16/1, THETA_LSB_RAD),
    }

    /// I048/070 Mode 3/A code with its validity bits.
    pub struct Mode3A: fixed 2, "I048/070" {
        /// V: 1 code not validated.
        v: u8 = code(16),
        /// G: 1 garbled.
        g: u8 = code(15),
        /// L: 1 code not extracted during the last scan (smoothed).
        l: u8 = code(14),
        /// The code, four octal digits.
        mode_3a: Mode3ACode = code(12/1),
    }

    /// LSB of a CAT048/CAT021 flight level: 1/4 FL (25 ft).
    pub const FL_LSB_M: f64 = FL_M / 4.0;

    /// I048/090 flight level (Mode C), read as signed 14 bits (the edition text says unsigned;
    /// fielded radars send two's complement, e.g. 0x3FFC for FL −1).
    pub struct FlightLevel: fixed 2, "I048/090" {
        /// V: 1 code not validated.
        v: u8 = code(16),
        /// G: 1 garbled.
        g: u8 = code(15),
        /// Pressure altitude (flight level × 100 ft in metres), LSB 1/4 FL = 7.62 m.
        pressure_altitude_m: f64 = signed(14/1, FL_LSB_M),
    }

    /// LSB of I048/130 SRL and PRL: 360°/2¹³.
    pub const RUNLENGTH_LSB_RAD: f64 = TURN_RAD / 8192.0;

    /// LSB of I048/130 APD: 360°/2¹⁴.
    pub const APD_LSB_RAD: f64 = TURN_RAD / 16384.0;

    /// I048/130 radar plot characteristics (compound; every subfield optional).
    pub struct PlotCharacteristics: compound 7, "I048/130" {
        /// SRL: SSR plot runlength, LSB 360°/2¹³.
        srl_rad: Option<f64> = unsigned(1: 8/1, RUNLENGTH_LSB_RAD),
        /// SRR: number of received SSR replies.
        srr: Option<u8> = code(2: 8/1),
        /// SAM: amplitude of the SSR reply, dBm.
        sam_dbm: Option<i8> = code(3: 8/1),
        /// PRL: primary plot runlength, LSB 360°/2¹³.
        prl_rad: Option<f64> = unsigned(4: 8/1, RUNLENGTH_LSB_RAD),
        /// PAM: amplitude of the primary plot, dBm.
        pam_dbm: Option<i8> = code(5: 8/1),
        /// RPD: range difference PSR − SSR, LSB 1/256 NM.
        rpd_m: Option<f64> = signed(6: 8/1, RHO_LSB_M),
        /// APD: azimuth difference PSR − SSR, LSB 360°/2¹⁴.
        apd_rad: Option<f64> = signed(7: 8/1, APD_LSB_RAD),
    }

    /// LSB of I048/042 X and Y: 1/128 NM.
    pub const CART_LSB_M: f64 = NM_M / 128.0;

    /// I048/042 calculated position, Cartesian, radar-centred (x east, y north).
    pub struct CartesianPosition: fixed 4, "I048/042" {
        /// X, LSB 1/128 NM, ±256 NM.
        x_m: f64 = signed(32/17, CART_LSB_M),
        /// Y, LSB 1/128 NM, ±256 NM.
        y_m: f64 = signed(16/1, CART_LSB_M),
    }

    /// LSB of ASTERIX ground speeds: 2⁻¹⁴ NM/s.
    pub const SPEED_LSB_MPS: f64 = NM_M / 16384.0;

    /// I048/200 calculated track velocity, polar.
    pub struct TrackVelocity: fixed 4, "I048/200" {
        /// Ground speed, LSB 2⁻¹⁴ NM/s (0.113 m/s).
        ground_speed_mps: f64 = unsigned(32/17, SPEED_LSB_MPS),
        /// Heading from north, clockwise, LSB 360°/2¹⁶.
        heading_rad: f64 = angle(16/1, THETA_LSB_RAD),
    }

    /// I048/170 track status (extended; 2 extents typed).
    pub struct TrackStatus: extended 2, "I048/170" {
        /// CNF: 0 confirmed, 1 tentative.
        cnf: u8 = code(1: 8),
        /// RAD: 0 combined, 1 PSR, 2 SSR/Mode S, 3 invalid.
        rad: u8 = code(1: 7/6),
        /// DOU: 1 low confidence in plot-to-track association.
        dou: u8 = code(1: 5),
        /// MAH: 1 horizontal manoeuvre.
        mah: u8 = code(1: 4),
        /// CDM: 0 maintaining, 1 climbing, 2 descending, 3 unknown.
        cdm: u8 = code(1: 3/2),
        /// TRE: 1 last report of the track.
        tre: u8 = code(2: 8),
        /// GHO: 1 ghost track.
        gho: u8 = code(2: 7),
        /// SUP: 1 track maintained with neighbour information.
        sup: u8 = code(2: 6),
        /// TCC: plot coordinate transformation mechanism.
        tcc: u8 = code(2: 5),
    }

    /// LSB of I048/210 σ heading: 360°/2¹².
    pub const SIGMA_HEADING_LSB_RAD: f64 = TURN_RAD / 4096.0;

    /// I048/210 track quality (standard deviations).
    pub struct TrackQuality: fixed 4, "I048/210" {
        /// σ x, LSB 1/128 NM.
        sigma_x_m: f64 = unsigned(32/25, CART_LSB_M),
        /// σ y, LSB 1/128 NM.
        sigma_y_m: f64 = unsigned(24/17, CART_LSB_M),
        /// σ ground speed, LSB 2⁻¹⁴ NM/s.
        sigma_v_mps: f64 = unsigned(16/9, SPEED_LSB_MPS),
        /// σ heading, LSB 360°/2¹².
        sigma_h_rad: f64 = unsigned(8/1, SIGMA_HEADING_LSB_RAD),
    }

    /// LSB of I048/110: 25 ft.
    pub const HEIGHT_3D_LSB_M: f64 = 25.0 * FT_M;

    /// I048/110 height measured by a 3D radar.
    pub struct Height3d: fixed 2, "I048/110" {
        /// Height, LSB 25 ft (7.62 m), signed 14 bits.
        height_m: f64 = signed(14/1, HEIGHT_3D_LSB_M),
    }

    /// I048/230 communications/ACAS capability and flight status.
    pub struct CommsAcas: fixed 2, "I048/230" {
        /// COM: communications capability.
        com: u8 = code(16/14),
        /// STAT: flight status.
        stat: u8 = code(13/11),
        /// SI: SI/II transponder capability.
        si: u8 = code(10),
        /// MSSC: Mode S specific service capability.
        mssc: u8 = code(8),
        /// ARC: altitude reporting capability (0: 100 ft, 1: 25 ft).
        arc: u8 = code(7),
        /// AIC: aircraft identification capability.
        aic: u8 = code(6),
        /// B1A: BDS 1,0 bit 16.
        b1a: u8 = code(5),
        /// B1B: BDS 1,0 bits 37–40.
        b1b: u8 = code(4/1),
        /// Spare bit as received.
        #[serde(skip)]
        spare: u8 = spare(9),
    }
}

impl FlightLevel {
    /// The flight level in hundreds of feet.
    pub fn flight_level(&self) -> f64 {
        self.pressure_altitude_m / FL_M
    }
}

/// One BDS register of I048/250 (Comm-B data kept raw).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct BdsRegister {
    /// The 56-bit MB field.
    pub mb_data: [u8; 7],
    /// BDS1: register number, high nibble.
    pub bds1: u8,
    /// BDS2: register number, low nibble.
    pub bds2: u8,
}

impl Serialize for BdsRegister {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let tt = self.track_and_turn();
        let mut m = s.serialize_map(Some(2 + tt.is_some() as usize))?;
        m.serialize_entry("mb_data_hex", &super::item::hex(&self.mb_data))?;
        m.serialize_entry(
            "bds",
            &format_args!("{:X}{:X}", self.bds1, self.bds2).to_string(),
        )?;
        if let Some(t) = tt {
            m.serialize_entry("track_and_turn", &t)?;
        }
        m.end()
    }
}

impl BdsRegister {
    /// The register decoded, if it is BDS 5,0 (track and turn report).
    pub fn track_and_turn(&self) -> Option<super::bds::TrackAndTurn> {
        ((self.bds1, self.bds2) == (5, 0)).then(|| super::bds::TrackAndTurn::decode(&self.mb_data))
    }

    /// A BDS 5,0 register.
    pub fn from_track_and_turn(t: &super::bds::TrackAndTurn) -> Self {
        BdsRegister {
            mb_data: t.encode(),
            bds1: 5,
            bds2: 0,
        }
    }
}

impl Item for BdsRegister {
    #[inline]
    fn decode(bytes: &[u8]) -> Result<Self, &'static str> {
        let [m0, m1, m2, m3, m4, m5, m6, bds] = fixed::<8>(bytes)?;
        Ok(BdsRegister {
            mb_data: [m0, m1, m2, m3, m4, m5, m6],
            bds1: bds >> 4,
            bds2: bds & 0xF,
        })
    }
    fn encode(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        out.extend_from_slice(&self.mb_data);
        out.push((self.bds1 & 0xF) << 4 | (self.bds2 & 0xF));
        Ok(())
    }
}

item! {
    /// I048/250 Mode S MB data: the BDS registers of the reply.
    pub struct BdsRegisters(pub Vec<BdsRegister>): repetitive 8, "I048/250", "more than 255 registers";
}
