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
use super::item::{AircraftAddress, Callsign, DataSourceId, RawItem, TimeOfDay, TrackNumber};

/// With probability 0.7, `f` of a draw of random `u64`s.
fn some<T>(rng: &mut impl Rng, f: impl FnOnce(&mut dyn FnMut() -> u64) -> T) -> Option<T> {
    if rng.random_bool(0.7) {
        let mut draw = || rng.random::<u64>();
        Some(f(&mut draw))
    } else {
        None
    }
}

/// With probability `p`, an extended item of 1 to `max` extents from `f`.
fn extended<T>(
    rng: &mut impl Rng,
    p: f64,
    max: usize,
    f: impl FnOnce(&mut dyn FnMut() -> u64, usize) -> T,
) -> Option<T> {
    let n = rng.random_range(1..=max);
    if rng.random_bool(p) {
        let mut draw = || rng.random::<u64>();
        Some(f(&mut draw, n))
    } else {
        None
    }
}

/// With probability 0.3, pushes the untyped item of FRN `frn` with the bytes `bytes` draws.
fn maybe_raw<R: Rng>(
    rng: &mut R,
    items: &mut Vec<RawItem>,
    frn: u8,
    bytes: impl FnOnce(&mut R) -> Vec<u8>,
) {
    if rng.random_bool(0.3) {
        let bytes = bytes(rng);
        items.push(RawItem { frn, bytes });
    }
}

fn bits(v: u64, n: u32) -> u64 {
    v & ((1u64 << n) - 1)
}

/// A latitude drawn over the whole field halved onto `[-90°, 90°]`, on the grid of `lsb_deg`.
fn latitude(lat_deg: f64, lsb_deg: f64) -> f64 {
    (lat_deg / lsb_deg / 2.0).round() * lsb_deg
}

fn source(rng: &mut impl Rng) -> DataSourceId {
    DataSourceId::synth(&mut || rng.random::<u64>())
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

/// A random CAT048 target report; with `raw_items`, also untyped items kept raw.
pub fn cat048(rng: &mut impl Rng, raw_items: bool) -> Cat048Record {
    let mut r = Cat048Record {
        i010: Some(source(rng)),
        i140: Some(tod(rng)),
        ..Default::default()
    };
    r.i020 = extended(rng, 0.8, 3, cat048::TargetReportDescriptor::synth);
    r.i040 = some(rng, cat048::MeasuredPolar::synth);
    r.i070 = some(rng, cat048::Mode3A::synth);
    r.i090 = some(rng, cat048::FlightLevel::synth);
    r.i130 = some(rng, cat048::PlotCharacteristics::synth);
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
    r.i161 = some(rng, TrackNumber::synth);
    r.i042 = some(rng, cat048::CartesianPosition::synth);
    r.i200 = some(rng, cat048::TrackVelocity::synth);
    r.i170 = extended(rng, 0.7, 2, cat048::TrackStatus::synth);
    r.i210 = some(rng, cat048::TrackQuality::synth);
    r.i110 = some(rng, cat048::Height3d::synth);
    r.i230 = some(rng, cat048::CommsAcas::synth);
    if raw_items {
        // I048/080 Mode 3/A confidence
        maybe_raw(rng, &mut r.raw_items, 17, |rng| {
            vec![rng.random::<u8>() & 0x0F, rng.random()]
        });
        // SP: explicit length octet, then data
        maybe_raw(rng, &mut r.raw_items, 27, |rng| {
            let n = rng.random_range(1..6u8);
            let mut bytes = vec![n];
            bytes.extend((1..n).map(|_| rng.random::<u8>()));
            bytes
        });
    }
    r
}

/// A random CAT021 ADS-B report; with `raw_items`, also untyped items kept raw.
pub fn cat021(rng: &mut impl Rng, raw_items: bool) -> Cat021Record {
    let mut r = Cat021Record {
        i010: Some(source(rng)),
        ..Default::default()
    };
    r.i040 = extended(rng, 0.7, 5, cat021::TargetReportDescriptor::synth);
    r.i161 = some(rng, TrackNumber::synth);
    r.i015 = some(rng, cat021::ServiceId::synth);
    r.i071 = rng.random_bool(0.7).then(|| tod(rng));
    r.i130 = some(rng, cat021::Position::synth).map(|mut p| {
        p.latitude_deg = latitude(p.latitude_deg, cat021::POSITION_LSB_DEG);
        p
    });
    r.i131 = some(rng, cat021::HighResPosition::synth).map(|mut p| {
        p.latitude_deg = latitude(p.latitude_deg, cat021::HIGH_RES_POSITION_LSB_DEG);
        p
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
                mach: Some(bits(v >> 1, 15) as f64 * cat021::MACH_LSB),
            }
        }
    });
    r.i151 = some(rng, cat021::TrueAirspeed::synth);
    r.i080 = some(rng, |d| AircraftAddress(bits(d(), 24) as u32));
    r.i073 = rng.random_bool(0.7).then(|| tod(rng));
    r.i074 = some(rng, cat021::HighPrecisionTime::synth);
    r.i075 = rng.random_bool(0.7).then(|| tod(rng));
    r.i076 = some(rng, cat021::HighPrecisionTime::synth);
    r.i140 = some(rng, cat021::GeometricHeight::synth);
    r.i090 = extended(rng, 0.7, 4, cat021::QualityIndicators::synth);
    r.i210 = some(rng, cat021::MopsVersion::synth);
    r.i070 = some(rng, cat021::Mode3A::synth);
    r.i145 = some(rng, cat021::FlightLevel::synth);
    r.i200 = some(rng, cat021::TargetStatus::synth);
    r.i155 = some(rng, cat021::VerticalRate::synth);
    r.i157 = some(rng, cat021::VerticalRate::synth);
    r.i160 = some(rng, cat021::GroundVector::synth);
    r.i077 = rng.random_bool(0.7).then(|| tod(rng));
    r.i170 = rng.random_bool(0.7).then(|| callsign(rng));
    r.i016 = some(rng, cat021::ServiceManagement::synth);
    r.i008 = some(rng, cat021::OperationalStatus::synth);
    if raw_items {
        // I021/152 magnetic heading
        maybe_raw(rng, &mut r.raw_items, 22, |rng| {
            vec![rng.random(), rng.random()]
        });
        // I021/295 data ages: compound, first two subfields
        maybe_raw(rng, &mut r.raw_items, 42, |rng| {
            vec![0xC0, rng.random(), rng.random()]
        });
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
    r.i020 = some(rng, cat034::SectorNumber::synth);
    r.i041 = some(rng, cat034::AntennaRotationPeriod::synth);
    r.i050 = some(rng, cat034::SystemConfiguration::synth);
    r.i060 = some(rng, cat034::SystemProcessingMode::synth);
    r.i070 = some(rng, |d| {
        let n = bits(d(), 2) as usize;
        cat034::MessageCounts((0..n).map(|_| cat034::MessageCount::synth(d)).collect())
    });
    r.i120 = some(rng, cat034::Position3d::synth).map(|mut p| {
        p.latitude_deg = latitude(p.latitude_deg, cat021::POSITION_LSB_DEG);
        p
    });
    r.i090 = some(rng, cat034::CollimationError::synth);
    if raw_items {
        // I034/110 data filter
        maybe_raw(rng, &mut r.raw_items, 10, |rng| vec![rng.random()]);
    }
    r
}
