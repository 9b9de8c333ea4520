//! Random typed records on the LSB grid, for property tests, interoperability checks and
//! benchmarks.
//!
//! Every value is drawn as a raw integer and scaled by its LSB exactly as the decoder
//! scales it, so `decode(encode(r)) == r` must hold for every generated record. Extended
//! items get a random number of extents with fields drawn only inside them.
//!
//! ```
//! use rand::SeedableRng;
//! let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
//! let r = survfuse_asterix::synth::cat048(&mut rng, true);
//! let mut bytes = Vec::new();
//! r.encode(&mut bytes).unwrap();
//! assert!(!bytes.is_empty());
//! ```

use rand::{Rng, RngExt};

use super::cat021::{self, Cat021Record};
use super::cat034::{self, Cat034Record};
use super::cat048::{self, Cat048Record};
use super::item::{
    AircraftAddress, Callsign, DataSourceId, FL_M, Mode3ACode, RawItem, TURN_RAD, TimeOfDay,
    TrackNumber,
};

fn some<T>(rng: &mut impl Rng, f: impl FnOnce(&mut dyn FnMut() -> u64) -> T) -> Option<T> {
    if rng.random_bool(0.7) {
        let mut draw = || rng.random::<u64>();
        Some(f(&mut draw))
    } else {
        None
    }
}

fn bits(v: u64, n: u32) -> u64 {
    v & ((1u64 << n) - 1)
}

fn sbits(v: u64, n: u32) -> f64 {
    let shift = 64 - n;
    (((v << shift) as i64) >> shift) as f64
}

fn u8b(v: u64, n: u32) -> u8 {
    bits(v, n) as u8
}

fn source(rng: &mut impl Rng) -> DataSourceId {
    DataSourceId {
        sac: rng.random(),
        sic: rng.random(),
    }
}

fn tod(rng: &mut impl Rng) -> TimeOfDay {
    TimeOfDay {
        time_of_day_s: rng.random_range(0..86400 * 128) as f64 / 128.0,
    }
}

fn callsign(rng: &mut impl Rng) -> Callsign {
    const ALPHABET: &[u8] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789 ";
    let text: String = (0..8)
        .map(|_| ALPHABET[rng.random_range(0..ALPHABET.len())] as char)
        .collect();
    Callsign::from_text(&text).unwrap_or_default()
}

/// Number of extents in `1..=max`, and a mask that keeps a field only if its octet is present.
fn extents(rng: &mut impl Rng, max: usize) -> usize {
    rng.random_range(1..=max)
}

fn in_ext(n: usize, octet: usize, v: u8) -> u8 {
    if octet < n { v } else { 0 }
}

/// A random CAT048 target report; with `raw_items`, also untyped items kept raw.
pub fn cat048(rng: &mut impl Rng, raw_items: bool) -> Cat048Record {
    let mut r = Cat048Record {
        i010: Some(source(rng)),
        i140: Some(tod(rng)),
        ..Default::default()
    };
    let n = extents(rng, 3);
    let (a, b, c): (u64, u64, u64) = (rng.random(), rng.random(), rng.random());
    r.i020 = rng
        .random_bool(0.8)
        .then(|| cat048::TargetReportDescriptor {
            extents: n as u8,
            typ: u8b(a, 3),
            sim: u8b(a >> 3, 1),
            rdp: u8b(a >> 4, 1),
            spi: u8b(a >> 5, 1),
            rab: u8b(a >> 6, 1),
            tst: in_ext(n, 1, u8b(b, 1)),
            err: in_ext(n, 1, u8b(b >> 1, 1)),
            xpp: in_ext(n, 1, u8b(b >> 2, 1)),
            me: in_ext(n, 1, u8b(b >> 3, 1)),
            mi: in_ext(n, 1, u8b(b >> 4, 1)),
            foe_fri: in_ext(n, 1, u8b(b >> 5, 2)),
            adsb: in_ext(n, 2, u8b(c, 2)),
            scn: in_ext(n, 2, u8b(c >> 2, 2)),
            pai: in_ext(n, 2, u8b(c >> 4, 2)),
            further: Default::default(),
        })
        .map(|mut t| {
            // the last present extent must carry a bit, or a shorter chain would be written
            if n == 2 && t.tst | t.err | t.xpp | t.me | t.mi | t.foe_fri == 0 {
                t.tst = 1;
            }
            if n == 3 && t.adsb | t.scn | t.pai == 0 {
                t.pai = 1;
            }
            t
        });
    r.i040 = some(rng, |d| cat048::MeasuredPolar {
        rho_m: bits(d(), 16) as f64 * cat048::RHO_LSB_M,
        theta_rad: bits(d(), 16) as f64 * cat048::THETA_LSB_RAD,
    });
    r.i070 = some(rng, |d| {
        let v = d();
        cat048::Mode3A {
            v: u8b(v, 1),
            g: u8b(v >> 1, 1),
            l: u8b(v >> 2, 1),
            mode_3a: Mode3ACode(bits(v >> 3, 12) as u16),
        }
    });
    r.i090 = some(rng, |d| {
        let v = d();
        cat048::FlightLevel {
            v: u8b(v, 1),
            g: u8b(v >> 1, 1),
            pressure_altitude_m: sbits(v >> 2, 14) * cat048::FL_LSB_M,
        }
    });
    r.i130 = some(rng, |d| {
        let mut p = cat048::PlotCharacteristics::default();
        let mask = d();
        let opt = |bit: u32| mask >> bit & 1 == 1;
        if opt(0) {
            p.srl_rad = Some(bits(d(), 8) as f64 * cat048::RUNLENGTH_LSB_RAD);
        }
        if opt(1) {
            p.srr = Some(bits(d(), 8) as u8);
        }
        if opt(2) {
            p.sam_dbm = Some(bits(d(), 8) as u8 as i8);
        }
        if opt(3) {
            p.prl_rad = Some(bits(d(), 8) as f64 * cat048::RUNLENGTH_LSB_RAD);
        }
        if opt(4) {
            p.pam_dbm = Some(bits(d(), 8) as u8 as i8);
        }
        if opt(5) {
            p.rpd_m = Some(sbits(d(), 8) * cat048::RHO_LSB_M);
        }
        if opt(6) {
            p.apd_rad = Some(sbits(d(), 8) * TURN_RAD / 16384.0);
        }
        p
    });
    r.i220 = some(rng, |d| AircraftAddress(bits(d(), 24) as u32));
    r.i240 = rng.random_bool(0.7).then(|| callsign(rng));
    r.i250 = some(rng, |d| {
        let n = bits(d(), 2) as usize;
        cat048::BdsRegisters(
            (0..n)
                .map(|_| {
                    let v = d();
                    cat048::BdsRegister {
                        mb_data: std::array::from_fn(|i| (v >> (8 * i)) as u8),
                        bds1: (d() & 0xF) as u8,
                        bds2: (d() & 0xF) as u8,
                    }
                })
                .collect(),
        )
    });
    r.i161 = some(rng, |d| TrackNumber {
        track_number: bits(d(), 12) as u16,
        spare: 0,
    });
    r.i042 = some(rng, |d| cat048::CartesianPosition {
        x_m: sbits(d(), 16) * cat048::CART_LSB_M,
        y_m: sbits(d(), 16) * cat048::CART_LSB_M,
    });
    r.i200 = some(rng, |d| cat048::TrackVelocity {
        ground_speed_mps: bits(d(), 16) as f64 * cat048::SPEED_LSB_MPS,
        heading_rad: bits(d(), 16) as f64 * cat048::THETA_LSB_RAD,
    });
    let n = extents(rng, 2);
    r.i170 = some(rng, |d| {
        let (a, b) = (d(), d());
        let mut t = cat048::TrackStatus {
            extents: n as u8,
            cnf: u8b(a, 1),
            rad: u8b(a >> 1, 2),
            dou: u8b(a >> 3, 1),
            mah: u8b(a >> 4, 1),
            cdm: u8b(a >> 5, 2),
            tre: in_ext(n, 1, u8b(b, 1)),
            gho: in_ext(n, 1, u8b(b >> 1, 1)),
            sup: in_ext(n, 1, u8b(b >> 2, 1)),
            tcc: in_ext(n, 1, u8b(b >> 3, 1)),
            further: Default::default(),
        };
        if n == 2 && t.tre | t.gho | t.sup | t.tcc == 0 {
            t.gho = 1;
        }
        t
    });
    r.i210 = some(rng, |d| cat048::TrackQuality {
        sigma_x_m: bits(d(), 8) as f64 * cat048::CART_LSB_M,
        sigma_y_m: bits(d(), 8) as f64 * cat048::CART_LSB_M,
        sigma_v_mps: bits(d(), 8) as f64 * cat048::SPEED_LSB_MPS,
        sigma_h_rad: bits(d(), 8) as f64 * TURN_RAD / 4096.0,
    });
    r.i110 = some(rng, |d| cat048::Height3d {
        height_m: sbits(d(), 14) * cat048::HEIGHT_3D_LSB_M,
    });
    r.i230 = some(rng, |d| {
        let v = d();
        cat048::CommsAcas {
            com: u8b(v, 3),
            stat: u8b(v >> 3, 3),
            si: u8b(v >> 6, 1),
            mssc: u8b(v >> 7, 1),
            arc: u8b(v >> 8, 1),
            aic: u8b(v >> 9, 1),
            b1a: u8b(v >> 10, 1),
            b1b: u8b(v >> 11, 4),
            spare: 0,
        }
    });
    if raw_items {
        if rng.random_bool(0.3) {
            // I048/080 Mode 3/A confidence (FRN 17)
            r.raw_items.push(RawItem {
                frn: 17,
                bytes: vec![rng.random::<u8>() & 0x0F, rng.random()],
            });
        }
        if rng.random_bool(0.3) {
            // SP (FRN 27): explicit length octet, then data
            let n = rng.random_range(1..6u8);
            let mut bytes = vec![n];
            bytes.extend((1..n).map(|_| rng.random::<u8>()));
            r.raw_items.push(RawItem { frn: 27, bytes });
        }
    }
    r
}

/// A random CAT021 ADS-B report; with `raw_items`, also untyped items kept raw.
pub fn cat021(rng: &mut impl Rng, raw_items: bool) -> Cat021Record {
    let mut r = Cat021Record {
        i010: Some(source(rng)),
        ..Default::default()
    };
    let n = extents(rng, 5);
    r.i040 = some(rng, |d| {
        let (a, b, c, e4, e5) = (d(), d(), d(), d(), d());
        let mut t = cat021::TargetReportDescriptor {
            extents: n as u8,
            atp: u8b(a, 3),
            arc: u8b(a >> 3, 2),
            rc: u8b(a >> 5, 1),
            rab: u8b(a >> 6, 1),
            dcr: in_ext(n, 1, u8b(b, 1)),
            gbs: in_ext(n, 1, u8b(b >> 1, 1)),
            sim: in_ext(n, 1, u8b(b >> 2, 1)),
            tst: in_ext(n, 1, u8b(b >> 3, 1)),
            saa: in_ext(n, 1, u8b(b >> 4, 1)),
            cl: in_ext(n, 1, u8b(b >> 5, 2)),
            llc: in_ext(n, 2, u8b(c, 1)),
            ipc: in_ext(n, 2, u8b(c >> 1, 1)),
            nogo: in_ext(n, 2, u8b(c >> 2, 1)),
            cpr: in_ext(n, 2, u8b(c >> 3, 1)),
            ldpj: in_ext(n, 2, u8b(c >> 4, 1)),
            rcf: in_ext(n, 2, u8b(c >> 5, 1)),
            tbc: in_ext(n, 3, u8b(e4, 7)),
            mbc: in_ext(n, 4, u8b(e5, 7)),
            spare: 0,
            further: Default::default(),
        };
        match n {
            2 if t.dcr | t.gbs | t.sim | t.tst | t.saa | t.cl == 0 => t.gbs = 1,
            3 if t.llc | t.ipc | t.nogo | t.cpr | t.ldpj | t.rcf == 0 => t.ipc = 1,
            4 if t.tbc == 0 => t.tbc = 0x41,
            5 if t.mbc == 0 => t.mbc = 0x41,
            _ => {}
        }
        t
    });
    r.i161 = some(rng, |d| TrackNumber {
        track_number: bits(d(), 12) as u16,
        spare: 0,
    });
    r.i015 = some(rng, |d| cat021::ServiceId {
        service_id: bits(d(), 8) as u8,
    });
    r.i071 = rng.random_bool(0.7).then(|| tod(rng));
    // latitudes are kept within ±90° by halving the raw value
    r.i130 = some(rng, |d| cat021::Position {
        latitude_deg: (sbits(d(), 24) / 2.0).round() * cat021::POSITION_LSB_DEG,
        longitude_deg: sbits(d(), 24) * cat021::POSITION_LSB_DEG,
    });
    r.i131 = some(rng, |d| cat021::HighResPosition {
        latitude_deg: (sbits(d(), 32) / 2.0).round() * cat021::HIGH_RES_POSITION_LSB_DEG,
        longitude_deg: sbits(d(), 32) * cat021::HIGH_RES_POSITION_LSB_DEG,
    });
    r.i072 = rng.random_bool(0.7).then(|| tod(rng));
    r.i150 = some(rng, |d| {
        let v = d();
        if v & 1 == 0 {
            cat021::AirSpeed {
                im: 0,
                ias_mps: Some(bits(v >> 1, 15) as f64 * cat048::SPEED_LSB_MPS),
                mach: None,
            }
        } else {
            cat021::AirSpeed {
                im: 1,
                ias_mps: None,
                mach: Some(bits(v >> 1, 15) as f64 * 0.001),
            }
        }
    });
    r.i151 = some(rng, |d| {
        let v = d();
        cat021::TrueAirspeed {
            re: u8b(v, 1),
            tas_mps: bits(v >> 1, 15) as f64 * super::item::KT_MPS,
        }
    });
    r.i080 = some(rng, |d| AircraftAddress(bits(d(), 24) as u32));
    r.i073 = rng.random_bool(0.7).then(|| tod(rng));
    r.i074 = some(rng, |d| {
        let v = d();
        cat021::HighPrecisionTime {
            fsi: u8b(v, 2),
            fraction_s: bits(v >> 2, 30) as f64 * cat021::HIGH_PRECISION_LSB_S,
        }
    });
    r.i075 = rng.random_bool(0.7).then(|| tod(rng));
    r.i076 = some(rng, |d| {
        let v = d();
        cat021::HighPrecisionTime {
            fsi: u8b(v, 2),
            fraction_s: bits(v >> 2, 30) as f64 * cat021::HIGH_PRECISION_LSB_S,
        }
    });
    r.i140 = some(rng, |d| cat021::GeometricHeight {
        height_m: sbits(d(), 16) * cat021::GEOMETRIC_HEIGHT_LSB_M,
    });
    let n = extents(rng, 4);
    r.i090 = some(rng, |d| {
        let (a, b, c, e) = (d(), d(), d(), d());
        let mut q = cat021::QualityIndicators {
            extents: n as u8,
            nucr_nacv: u8b(a, 3),
            nucp_nic: u8b(a >> 3, 4),
            nic_baro: in_ext(n, 1, u8b(b, 1)),
            sil: in_ext(n, 1, u8b(b >> 1, 2)),
            nacp: in_ext(n, 1, u8b(b >> 3, 4)),
            sils: in_ext(n, 2, u8b(c, 1)),
            sda: in_ext(n, 2, u8b(c >> 1, 2)),
            gva: in_ext(n, 2, u8b(c >> 3, 2)),
            pic: in_ext(n, 3, u8b(e, 4)),
            pic_low_bits: 0,
            spare: 0,
            further: Default::default(),
        };
        match n {
            2 if q.nic_baro | q.sil | q.nacp == 0 => q.nacp = 9,
            3 if q.sils | q.sda | q.gva == 0 => q.sda = 2,
            4 if q.pic == 0 => q.pic = 8,
            _ => {}
        }
        q
    });
    r.i210 = some(rng, |d| {
        let v = d();
        cat021::MopsVersion {
            vns: u8b(v, 1),
            vn: u8b(v >> 1, 3),
            ltt: u8b(v >> 4, 3),
        }
    });
    r.i070 = some(rng, |d| cat021::Mode3A {
        mode_3a: Mode3ACode(bits(d(), 12) as u16),
    });
    r.i145 = some(rng, |d| cat021::FlightLevel {
        pressure_altitude_m: sbits(d(), 16) * FL_M / 4.0,
    });
    r.i200 = some(rng, |d| {
        let v = d();
        cat021::TargetStatus {
            icf: u8b(v, 1),
            lnav: u8b(v >> 1, 1),
            me: u8b(v >> 2, 1),
            ps: u8b(v >> 3, 3),
            ss: u8b(v >> 6, 2),
        }
    });
    r.i155 = some(rng, |d| {
        let v = d();
        cat021::VerticalRate {
            re: u8b(v, 1),
            vertical_rate_mps: sbits(v >> 1, 15) * cat021::VERTICAL_RATE_LSB_MPS,
        }
    });
    r.i157 = some(rng, |d| {
        let v = d();
        cat021::VerticalRate {
            re: u8b(v, 1),
            vertical_rate_mps: sbits(v >> 1, 15) * cat021::VERTICAL_RATE_LSB_MPS,
        }
    });
    r.i160 = some(rng, |d| {
        let v = d();
        cat021::GroundVector {
            re: u8b(v, 1),
            ground_speed_mps: bits(v >> 1, 15) as f64 * cat048::SPEED_LSB_MPS,
            track_angle_rad: bits(v >> 16, 16) as f64 * TURN_RAD / 65536.0,
        }
    });
    r.i077 = rng.random_bool(0.7).then(|| tod(rng));
    r.i170 = rng.random_bool(0.7).then(|| callsign(rng));
    r.i016 = some(rng, |d| cat021::ServiceManagement {
        report_period_s: bits(d(), 8) as f64 * 0.5,
    });
    r.i008 = some(rng, |d| {
        let v = d();
        cat021::OperationalStatus {
            ra: u8b(v, 1),
            tc: u8b(v >> 1, 2),
            ts: u8b(v >> 3, 1),
            arv: u8b(v >> 4, 1),
            cdtia: u8b(v >> 5, 1),
            not_tcas: u8b(v >> 6, 1),
            sa: u8b(v >> 7, 1),
        }
    });
    if raw_items {
        if rng.random_bool(0.3) {
            // I021/152 magnetic heading (FRN 22)
            r.raw_items.push(RawItem {
                frn: 22,
                bytes: vec![rng.random(), rng.random()],
            });
        }
        if rng.random_bool(0.3) {
            // I021/295 data ages (FRN 42): compound, first two subfields
            r.raw_items.push(RawItem {
                frn: 42,
                bytes: vec![0xC0, rng.random(), rng.random()],
            });
        }
    }
    r
}

/// A random CAT034 service message.
pub fn cat034(rng: &mut impl Rng, raw_items: bool) -> Cat034Record {
    let mut r = Cat034Record {
        i010: Some(source(rng)),
        i000: Some(cat034::MessageType {
            message_type: rng.random_range(1..=7),
        }),
        i030: Some(tod(rng)),
        ..Default::default()
    };
    r.i020 = some(rng, |d| cat034::SectorNumber {
        azimuth_rad: bits(d(), 8) as f64 * cat034::SECTOR_LSB_RAD,
    });
    r.i041 = some(rng, |d| cat034::AntennaRotationPeriod {
        period_s: bits(d(), 16) as f64 / 128.0,
    });
    r.i050 = some(rng, |d| {
        let m = d();
        cat034::SystemConfiguration {
            com: (m & 1 == 1).then(|| (d() as u8) & 0xFE),
            psr: (m & 2 == 2).then(|| (d() as u8) & 0xF8),
            ssr: (m & 4 == 4).then(|| (d() as u8) & 0xF8),
            mds: (m & 8 == 8).then(|| (d() as u16) & 0xFF80),
        }
    });
    r.i060 = some(rng, |d| {
        let m = d();
        cat034::SystemProcessingMode {
            com: (m & 1 == 1).then(|| (d() as u8) & 0x7E),
            psr: (m & 2 == 2).then(|| (d() as u8) & 0xFC),
            ssr: (m & 4 == 4).then(|| (d() as u8) & 0xE0),
            mds: (m & 8 == 8).then(|| (d() as u8) & 0xF0),
        }
    });
    r.i070 = some(rng, |d| {
        let n = bits(d(), 2) as usize;
        cat034::MessageCounts(
            (0..n)
                .map(|_| {
                    let v = d();
                    cat034::MessageCount {
                        typ: u8b(v, 5),
                        count: bits(v >> 5, 11) as u16,
                    }
                })
                .collect(),
        )
    });
    r.i120 = some(rng, |d| cat034::Position3d {
        height_m: sbits(d(), 16),
        latitude_deg: (sbits(d(), 24) / 2.0).round() * cat021::POSITION_LSB_DEG,
        longitude_deg: sbits(d(), 24) * cat021::POSITION_LSB_DEG,
    });
    r.i090 = some(rng, |d| cat034::CollimationError {
        range_error_m: sbits(d(), 8) * super::item::NM_M / 128.0,
        azimuth_error_rad: sbits(d(), 8) * TURN_RAD / 16384.0,
    });
    if raw_items && rng.random_bool(0.3) {
        // I034/110 data filter (FRN 10)
        r.raw_items.push(RawItem {
            frn: 10,
            bytes: vec![rng.random()],
        });
    }
    r
}
