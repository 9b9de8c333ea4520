//! Every recording in `../shared/asterix-samples/real/` (real feeds published by other ASTERIX
//! projects, in their framings) decoded by survfuse — framing detected, nothing forced — and
//! by the CroatiaControl `asterix` CLI given each file's framing (`-G`, `-F`, `-R`, `-P` or
//! plain): for every category survfuse decodes, the same records in the same order, byte for
//! byte, and the typed values the CLI prints for them within one LSB; the frame time stamps
//! of GPS and FINAL recordings equal the CLI's. Where the CLI cannot be the reference, the
//! test says why and checks something else.

mod common;

use std::collections::BTreeMap;
use std::ops::ControlFlow;
use std::path::Path;

use serde_json::Value;
use survfuse::asterix::cat001::{MeasuredPolar, TruncatedTime};
use survfuse::asterix::cat048::{FlightLevel, Mode3A};
use survfuse::asterix::item::{DataSourceId, FT_M, NM_M, hex};
use survfuse::asterix::{CATEGORIES, Decoder, Record};
use survfuse::source::{self, SourceOptions};

/// One record as survfuse read it: category, hex, record, data source (own or carried over),
/// the frame's recorded time of day.
type OurRecord = (u8, String, Record, Option<(u8, u8)>, Option<f64>);

/// What survfuse read from one file.
struct Ours {
    records: Vec<OurRecord>,
    errors: u64,
    skipped_bytes: u64,
    framing: String,
}

fn ours(path: &Path) -> Ours {
    let mut src = source::open_file(path, &SourceOptions::default()).unwrap();
    let mut decoder = Decoder::default();
    let mut records = Vec::new();
    let stats = src
        .run(&mut |d| {
            let tod = d.recorded_time_of_day_s;
            decoder.decode(
                d.payload,
                0,
                |r| {
                    records.push((
                        r.record.category(),
                        hex(r.bytes),
                        r.record.clone(),
                        r.source.map(|s| (s.sac, s.sic)),
                        tod,
                    ))
                },
                |_| {},
            );
            ControlFlow::Continue(())
        })
        .unwrap();
    Ours {
        records,
        errors: decoder.stats.errors_total(),
        skipped_bytes: stats.skipped_bytes,
        framing: stats.framing,
    }
}

/// What survfuse read from a file of one record: read whole, without errors.
fn one_clean_record(path: &Path) -> Ours {
    let o = ours(path);
    assert_eq!(
        (o.errors, o.skipped_bytes, o.records.len()),
        (0, 0, 1),
        "{}",
        path.display()
    );
    o
}

/// The CLI's records of the categories survfuse decodes: (category, hex, JSON).
fn theirs(path: &Path, flag: Option<&str>) -> Vec<(u8, String, Value)> {
    let (cli, ini) = common::asterix_cli();
    let mut cmd = std::process::Command::new(cli);
    cmd.arg("-d").arg(ini).arg("-j");
    if let Some(f) = flag {
        cmd.arg(f);
    }
    let out = cmd.arg("-f").arg(path).output().unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    text.lines()
        .filter(|l| l.starts_with('{'))
        .map(|l| {
            // The CLI writes some strings' control characters unescaped.
            let clean: String = l
                .chars()
                .map(|c| if c.is_control() { ' ' } else { c })
                .collect();
            serde_json::from_str::<Value>(&clean)
                .unwrap_or_else(|e| panic!("{}: CLI line not JSON ({e}): {l}", path.display()))
        })
        .filter_map(|v| {
            let cat = v["cat"].as_u64()? as u8;
            let hexdata = v["hexdata"].as_str()?.to_string();
            CATEGORIES.contains(&cat).then_some((cat, hexdata, v))
        })
        .collect()
}

/// The CLI option for a file's framing.
fn cli_flag(name: &str) -> Option<&'static str> {
    let lower = name.to_ascii_lowercase();
    if lower.ends_with(".gps") {
        Some("-G")
    } else if lower.ends_with(".ff") {
        Some("-F")
    } else if lower.ends_with("cat_001_002.pcap") {
        Some("-R")
    } else if lower.ends_with(".pcap") {
        Some("-P")
    } else {
        None
    }
}

enum V {
    /// A value and its LSB.
    Num(f64, f64),
    /// A value in LSBs, against the CLI's value divided by the CLI's own scale (where its
    /// definitions round an LSB: CAT001 ground speed in 0.22 kt for 2⁻¹⁴ NM/s = 0.2197 kt).
    Count(f64, f64),
    Text(String),
}

/// I010's SAC and SIC, as values to compare.
fn sac_sic(i010: Option<DataSourceId>) -> Vec<(&'static str, V)> {
    i010.map_or_else(Vec::new, |s| {
        vec![
            ("I010/SAC", V::Num(s.sac.into(), 0.0)),
            ("I010/SIC", V::Num(s.sic.into(), 0.0)),
        ]
    })
}

/// The items CAT001 plots and tracks share: measured position, Mode 3/A, Mode C, time.
fn cat001_position_and_codes(
    i040: Option<MeasuredPolar>,
    i070: Option<Mode3A>,
    i090: Option<FlightLevel>,
    i141: Option<TruncatedTime>,
) -> Vec<(&'static str, V)> {
    let mut v = Vec::new();
    if let Some(p) = i040 {
        v.push(("I040/RHO", V::Num(p.rho_m / NM_M, 1.0 / 128.0)));
        v.push((
            "I040/THETA",
            V::Num(p.theta_rad.to_degrees(), 360.0 / 65536.0),
        ));
    }
    if let Some(m) = i070 {
        v.push(("I070/Mode3A", V::Text(m.mode_3a.to_string())));
    }
    if let Some(f) = i090 {
        v.push(("I090/ModeC", V::Num(f.flight_level(), 0.25)));
    }
    if let Some(t) = i141 {
        v.push(("I141/Time", V::Num(t.truncated_s, 1.0 / 128.0)));
    }
    v
}

/// Values of our record to compare with the CLI's: (path under `CATnnn`, value).
fn values(rec: &Record) -> Vec<(&'static str, V)> {
    let mut v: Vec<(&'static str, V)> = Vec::new();
    let n = |x: f64, lsb: f64| V::Num(x, lsb);
    let deg = |r: f64| r.to_degrees();
    let kt = 3600.0 / NM_M;
    match rec {
        Record::Cat001Plot(r) => {
            v.extend(sac_sic(r.i010));
            if let Some(t) = r.i020 {
                v.push(("I020/TYP", n(t.typ.into(), 0.0)));
                v.push(("I020/SSRPSR", n(t.ssr_psr.into(), 0.0)));
                v.push(("I020/SPI", n(t.spi.into(), 0.0)));
            }
            v.extend(cat001_position_and_codes(r.i040, r.i070, r.i090, r.i141));
        }
        Record::Cat001Track(r) => {
            v.extend(sac_sic(r.i010));
            if let Some(t) = r.i020 {
                v.push(("I020/TYP", n(t.typ.into(), 0.0)));
                v.push(("I020/SSRPSR", n(t.ssr_psr.into(), 0.0)));
            }
            if let Some(t) = r.i161 {
                v.push(("I161/tpn", n(t.number.into(), 0.0)));
            }
            if let Some(s) = r.i200 {
                let lsb_kt = 3600.0 / 16384.0;
                v.push((
                    "I200/CalcGS",
                    V::Count((s.ground_speed_mps * kt / lsb_kt).round(), 0.22),
                ));
                v.push(("I200/CalcHdg", n(deg(s.heading_rad), 360.0 / 65536.0)));
            }
            v.extend(cat001_position_and_codes(r.i040, r.i070, r.i090, r.i141));
        }
        Record::Cat002(r) => {
            v.extend(sac_sic(r.i010));
            if let Some(m) = r.i000 {
                v.push(("I000/type", n(m.message_type.into(), 0.0)));
            }
            if let Some(t) = r.i030 {
                v.push(("I030/ToD", n(t.time_of_day_s, 1.0 / 128.0)));
            }
        }
        Record::Cat062(r) => {
            v.extend(sac_sic(r.i010));
            if let Some(s) = r.i015 {
                v.push(("I015/SID", n(s.service_id.into(), 0.0)));
            }
            if let Some(t) = r.i070 {
                v.push(("I070/ToT", n(t.time_of_day_s, 1.0 / 128.0)));
            }
            if let Some(p) = r.i105 {
                v.push(("I105/Lat", n(p.lat_deg, 180.0 / 33_554_432.0)));
                v.push(("I105/Lon", n(p.lon_deg, 180.0 / 33_554_432.0)));
            }
            if let Some(p) = r.i100 {
                v.push(("I100/X", n(p.x_m, 0.5)));
                v.push(("I100/Y", n(p.y_m, 0.5)));
            }
            if let Some(p) = r.i185 {
                v.push(("I185/Vx", n(p.vx_mps, 0.25)));
                v.push(("I185/Vy", n(p.vy_mps, 0.25)));
            }
            if let Some(m) = r.i060 {
                v.push(("I060/Mode3A", V::Text(m.mode_3a.to_string())));
            }
            if let Some(a) = &r.i380 {
                if let Some(x) = a.address {
                    v.push(("I380/ADR/ADR", V::Text(x.to_string())));
                }
                if let Some(c) = a.identification {
                    v.push(("I380/ID/ACID", V::Text(c.to_string())));
                }
            }
            if let Some(t) = r.i040 {
                v.push(("I040/TrkN", n(t.track_number.into(), 0.0)));
            }
            if let Some(f) = r.i136 {
                v.push(("I136/MFL", n(f.pressure_altitude_m / FT_M, 25.0)));
            }
        }
        Record::Cat063(r) => {
            if let Some(s) = r.i010 {
                v.push(("I010/SAC", n(s.sac.into(), 0.0)));
            }
            if let Some(t) = r.i030 {
                v.push(("I030/ToD", n(t.time_of_day_s, 1.0 / 128.0)));
            }
            if let Some(s) = r.i050 {
                v.push(("I050/SAC", n(s.sac.into(), 0.0)));
                v.push(("I050/SIC", n(s.sic.into(), 0.0)));
            }
        }
        Record::Cat065(r) => {
            if let Some(s) = r.i010 {
                v.push(("I010/SIC", n(s.sic.into(), 0.0)));
            }
            if let Some(m) = r.i000 {
                v.push(("I000/Typ", n(m.message_type.into(), 0.0)));
            }
            if let Some(s) = r.i015 {
                v.push(("I015/SID", n(s.service_id.into(), 0.0)));
            }
            if let Some(t) = r.i030 {
                v.push(("I030/ToD", n(t.time_of_day_s, 1.0 / 128.0)));
            }
        }
        Record::Cat048(r) => {
            if let Some(s) = r.i010 {
                v.push(("I010/SAC", n(s.sac.into(), 0.0)));
            }
            if let Some(t) = r.i140 {
                v.push(("I140/ToD", n(t.time_of_day_s, 1.0 / 128.0)));
            }
        }
        Record::Cat034(r) => {
            if let Some(s) = r.i010 {
                v.push(("I010/SAC", n(s.sac.into(), 0.0)));
            }
        }
        Record::Cat021(r) => {
            if let Some(s) = r.i010 {
                v.push(("I010/SAC", n(s.sac.into(), 0.0)));
            }
        }
        // no CLI reference: it has only CAT021 2.6
        Record::Cat021Legacy(_) => {}
    }
    v
}

/// The BDS 5,0 registers (track and turn report) of a CAT048 record's I250 against the
/// CLI's reading of them (its definitions: angles signed in degrees, speeds in kt; TAS as a
/// signed field, which it is not, so its values agree modulo 2048 kt); and each against the
/// radar's own track (I200) where the record has one, collected for the test's medians (the
/// register is the aircraft's, up to 1.3 s old; the radar's track is smoothed and lags in
/// turns). Returns the values compared.
fn bds50(name: &str, i: usize, rec: &Record, body: &Value) -> usize {
    let Record::Cat048(r) = rec else { return 0 };
    let Some(regs) = &r.i250 else { return 0 };
    let mut n = 0;
    for (k, reg) in regs.0.iter().enumerate() {
        let Some(t) = reg.track_and_turn() else {
            continue;
        };
        let theirs = &body["I250"][k];
        assert_eq!(
            theirs["BDS"].as_str(),
            Some("50"),
            "{name}: record {i}: I250 {k}"
        );
        let kt = 3600.0 / NM_M;
        let signed = |d: f64| if d >= 180.0 { d - 360.0 } else { d };
        for (f, ours, lsb, modulo) in [
            ("RA", t.roll_rad.map(f64::to_degrees), 45.0 / 256.0, None),
            (
                "TTA",
                t.track_rad.map(|v| signed(v.to_degrees())),
                90.0 / 512.0,
                None,
            ),
            ("GS", t.ground_speed_mps.map(|v| v * kt), 2.0, None),
            (
                "TAR",
                t.track_rate_rad_s.map(f64::to_degrees),
                1.0 / 32.0,
                None,
            ),
            (
                "TAS",
                t.true_airspeed_mps.map(|v| v * kt),
                2.0,
                Some(2048.0),
            ),
        ] {
            let status = theirs[format!("{f}_STATUS")].as_u64();
            assert_eq!(
                ours.is_some(),
                status == Some(1),
                "{name}: record {i}: BDS 5,0 {f} status"
            );
            let Some(x) = ours else { continue };
            let mut y = theirs[f].as_f64().unwrap();
            if let Some(m) = modulo {
                y = y.rem_euclid(m);
            }
            assert!(
                (x - y).abs() < lsb * 1e-6 + 1e-9,
                "{name}: record {i}: BDS 5,0 {f}: ours {x}, CLI {y}"
            );
            n += 1;
        }
        if let (Some(v), Some(gs), Some(trk)) = (r.i200, t.ground_speed_mps, t.track_rad) {
            let dv = (gs - v.ground_speed_mps) * kt;
            let dt = signed((trk - v.heading_rad).to_degrees().rem_euclid(360.0));
            BDS50_VS_TRACK.lock().unwrap().push((dv.abs(), dt.abs()));
        }
    }
    n
}

/// |Δ ground speed| (kt) and |Δ track| (°) of each BDS 5,0 ground vector against its
/// record's I200.
static BDS50_VS_TRACK: std::sync::Mutex<Vec<(f64, f64)>> = std::sync::Mutex::new(Vec::new());

fn at<'a>(v: &'a Value, path: &str) -> Option<&'a Value> {
    path.split('/').try_fold(v, |v, k| v.get(k))
}

/// Compares one file; returns (records, values) compared.
fn compare(path: &Path, reference: &Path, flag: Option<&str>) -> (usize, usize) {
    let name = path.file_name().unwrap().to_string_lossy().to_string();
    let o = ours(path);
    let t = theirs(reference, flag);
    assert_eq!(
        o.errors, 0,
        "{name}: survfuse decode errors ({})",
        o.framing
    );
    assert_eq!(o.skipped_bytes, 0, "{name}: bytes skipped ({})", o.framing);
    let count = |v: Vec<u8>| {
        let mut m = BTreeMap::new();
        for c in v {
            *m.entry(c).or_insert(0usize) += 1;
        }
        m
    };
    let ours_count = count(o.records.iter().map(|r| r.0).collect());
    let theirs_count = count(t.iter().map(|r| r.0).collect());
    let mut values_compared = 0;
    // The CLI picks CAT001's UAP (plot or track) from a fixed bit of the record, which is
    // I020's TYP only when the record starts with I010: a CAT001 record without I010 can be
    // misread by it (and the rest of its block with it). Such records are not compared; the
    // next record both read alike continues the comparison.
    let mut unverified = 0usize;
    let mut j = 0usize;
    for (i, (cat, hex, rec, source, tod)) in o.records.iter().enumerate() {
        let Some((tcat, thex, tv)) = t.get(j) else {
            panic!("{name}: record {i}: the CLI has no more records")
        };
        if (cat, hex) != (tcat, thex) {
            let cli_blind = *cat == 1 && rec.data_source().is_none();
            assert!(
                cli_blind,
                "{name}: record {i} differs: ours CAT{cat:03} {hex}, CLI CAT{tcat:03} {thex}"
            );
            unverified += 1;
            if let Some(next) = o.records.get(i + 1) {
                j = (j..(j + 16).min(t.len()))
                    .find(|&k| t[k].1 == next.1)
                    .unwrap_or_else(|| panic!("{name}: record {i}: no common record after it"));
            }
            continue;
        }
        j += 1;
        let body = &tv[format!("CAT{cat:03}")];
        for (p, val) in values(rec) {
            let theirs =
                at(body, p).unwrap_or_else(|| panic!("{name}: record {i}: CLI has no {p}: {body}"));
            match val {
                V::Num(x, lsb) => {
                    let y = theirs.as_f64().unwrap();
                    assert!(
                        (x - y).abs() <= lsb.max(1e-9) * 1.0001 + 1e-7 * y.abs(),
                        "{name}: record {i}: CAT{cat:03} {p}: ours {x}, CLI {y}"
                    );
                }
                V::Count(x, scale) => {
                    let y = (theirs.as_f64().unwrap() / scale).round();
                    assert_eq!(x, y, "{name}: record {i}: CAT{cat:03} {p} in LSBs");
                }
                // An identification with codes outside the ICAO alphabet: survfuse shows them
                // as '?', the CLI ends its string at the first one.
                V::Text(s) => assert_eq!(
                    s.split('?').next().unwrap_or("").trim_end(),
                    theirs.as_str().unwrap().trim_end(),
                    "{name}: record {i}: CAT{cat:03} {p}"
                ),
            }
            values_compared += 1;
        }
        values_compared += bds50(&name, i, rec, body);
        // a CAT001 record without I010 takes the block's data source
        if *cat == 1 {
            assert!(source.is_some(), "{name}: record {i}: no data source");
        }
        // the frame time stamps: GPS in seconds of day, FINAL in milliseconds
        if let (Some(tod), Some(ts)) = (tod, tv["timestamp"].as_f64()) {
            let expected = if flag == Some("-F") { ts / 1000.0 } else { ts };
            assert!(
                (tod - expected).abs() < 1e-6,
                "{name}: record {i}: frame time {tod}, CLI {expected}"
            );
            values_compared += 1;
        }
    }
    if unverified == 0 {
        assert_eq!(ours_count, theirs_count, "{name}: records by category");
    } else {
        eprintln!(
            "{name}: {unverified} CAT001 records without I010 the CLI misreads, not compared"
        );
        assert!(
            unverified <= (o.records.len() / 100).max(1),
            "{name}: {unverified} records not compared"
        );
    }
    (o.records.len() - unverified, values_compared)
}

/// The recordings in `../shared/asterix-samples/real` (not its notes and expected outputs),
/// sorted.
fn recordings(shared: &Path) -> Vec<std::path::PathBuf> {
    let mut files: Vec<_> = std::fs::read_dir(shared.join("asterix-samples/real"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| {
            let n = p.file_name().unwrap().to_string_lossy().to_string();
            !(n.ends_with(".md") || n.ends_with(".txt"))
        })
        .collect();
    files.sort();
    files
}

#[test]
fn every_real_recording_matches_the_croatiacontrol_cli() {
    let Some(shared) = common::shared_dir() else {
        return;
    };
    let files = recordings(&shared);
    let (mut records, mut values, mut checked) = (0, 0, 0);
    for path in &files {
        let name = path.file_name().unwrap().to_string_lossy().to_string();
        match name.as_str() {
            // An early CAT062 edition (2008) whose UAP neither decoder has: both stop on
            // most blocks. What matters here is that survfuse says so.
            "CroatiaControlLtd_asterix_asterix.pcap" => {
                let o = ours(path);
                assert!(o.errors > 0, "{name}: an unknown edition decoded silently");
                eprintln!(
                    "{name}: old CAT062 edition, {} decode errors reported (no reference)",
                    o.errors
                );
                continue;
            }
            // Three plots in one block, only the first with I010 (the test file jASTERIX wrote
            // for SAC/SIC propagation). The CLI picks CAT001's UAP from a fixed octet, which
            // is not I020 when I010 is absent, reads the second plot as a track and loses the
            // rest of the block; checked against the bytes by hand instead: the three records
            // are the same plot (FSPEC FE, then 7E twice), all of source 0/1.
            "OpenATSGmbH_jASTERIX_cat001ed1.1_sacsic_propagation.bin" => {
                let o = ours(path);
                assert_eq!((o.errors, o.skipped_bytes), (0, 0), "{name}");
                assert_eq!(o.records.len(), 3, "{name}");
                let lens: Vec<usize> = o.records.iter().map(|r| r.1.len() / 2).collect();
                assert_eq!(lens, [17, 15, 15], "{name}: record lengths");
                for (i, (_, _, rec, source, _)) in o.records.iter().enumerate() {
                    let Record::Cat001Plot(p) = rec else {
                        panic!("{name}: record {i} is not a plot")
                    };
                    assert_eq!(*source, Some((0, 1)), "{name}: record {i}: source");
                    assert_eq!(p.i040.unwrap().rho_m / NM_M, 16312.0 / 128.0);
                    assert_eq!(p.i070.unwrap().mode_3a.to_string(), "5543");
                    assert_eq!(p.i141.unwrap().truncated_s, 0x6EB7 as f64 / 128.0);
                }
                records += 3;
                checked += 1;
                continue;
            }
            // CAT048 with a Reserved Expansion Field, which the CLI's definitions lack: it
            // decodes nothing. The same file is checked against libasterix in
            // tests/asterix_samples.rs; here only that survfuse reads its one record whole.
            "hpuhr_jASTERIX_cat048ed1.23.bin" => {
                one_clean_record(path);
                records += 1;
                checked += 1;
                continue;
            }
            // CAT021 edition 0.26: the CLI only has 2.6, under which the one record reads as
            // two. survfuse's auto edition must read it as one 0.26 record; the values are
            // the ones jASTERIX's test of this file expects (FM012, 496C2E).
            "hpuhr_jASTERIX_cat021ed0.26.bin" => {
                let o = one_clean_record(path);
                let Record::Cat021Legacy(r) = &o.records[0].2 else {
                    panic!("{name}: not read as edition 0.26")
                };
                assert_eq!(r.i080.unwrap().to_string(), "496C2E");
                assert_eq!(r.i170.unwrap().trimmed(), "FM012");
                assert_eq!(r.i010.map(|s| (s.sac, s.sic)), Some((0, 5)));
                records += 1;
                checked += 1;
                continue;
            }
            // IEEE 802.3 + LLC frames with no IP: the CLI reads nothing from the capture.
            // Its project ships the same data as plain blocks (sample.ast): the capture must
            // give exactly those records.
            "mokhtarimokhtar_goasterix_sample.pcap" => {
                let ast = shared
                    .join("asterix-samples/real")
                    .join("mokhtarimokhtar_goasterix_sample.ast");
                let (r, v) = compare(path, &ast, None);
                // 18 records, of which one CAT001 track without I010 the CLI misreads
                assert_eq!(r, 17, "{name}: records compared");
                records += r;
                values += v;
                checked += 1;
                continue;
            }
            _ => {}
        }
        let (r, v) = compare(path, path, cli_flag(&name));
        eprintln!("{name}: {r} records, {v} values agree");
        records += r;
        values += v;
        checked += 1;
    }
    // the aircraft's own ground vector against the radar's track of it: a wrong sign, bit
    // boundary or LSB would put the medians far off (measured: 5.5 kt and 1.9° over 674
    // registers; a few aircraft send a stale track, 100° off)
    let mut d = BDS50_VS_TRACK.lock().unwrap().clone();
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v.get(v.len() / 2).copied().unwrap_or(f64::NAN)
    };
    let (mut dv, mut dt): (Vec<f64>, Vec<f64>) = d.drain(..).unzip();
    let n = dv.len();
    let (mv, mt) = (median(&mut dv), median(&mut dt));
    eprintln!(
        "{checked} files, {records} records, {values} values agree with the CLI; \
         {n} BDS 5,0 ground vectors against their radar track: median |Δ| {mv:.1} kt, {mt:.2}°"
    );
    assert!(checked >= 33, "only {checked} files compared");
    assert!(n >= 500, "only {n} BDS 5,0 registers against a radar track");
    assert!(
        mv < 20.0 && mt < 3.0,
        "BDS 5,0 against I200: median {mv:.1} kt, {mt:.2}°"
    );
    assert!(records > 200_000, "only {records} records compared");
}

/// `survfuse decode`'s JSON-lines writer on every record of every real recording (all the
/// categories and editions survfuse types, raw items included) writes exactly what
/// serde_json writes for the same line.
#[test]
fn every_real_record_writes_the_json_serde_json_writes() {
    use survfuse::asterix::json::{Line, Place, write_line};
    let Some(shared) = common::shared_dir() else {
        return;
    };
    let files = recordings(&shared);
    let (mut records, mut bytes) = (0usize, 0usize);
    let mut categories = std::collections::BTreeSet::new();
    for path in &files {
        for (i, (cat, _, rec, _, tod)) in ours(path).records.iter().enumerate() {
            let place = Place {
                datagram: i as u64,
                offset: 3,
                receive_time_s: None,
                recorded_time_of_day_s: *tod,
                source: None,
            };
            let mut line = Vec::new();
            write_line(&mut line, &place, rec).unwrap();
            let mut reference = serde_json::to_vec(&Line {
                place: &place,
                record: rec,
            })
            .unwrap();
            reference.push(b'\n');
            assert!(
                line == reference,
                "{}: record {i}:\n ours {}\n serde_json {}",
                path.display(),
                String::from_utf8_lossy(&line),
                String::from_utf8_lossy(&reference)
            );
            records += 1;
            bytes += line.len();
            categories.insert(*cat);
        }
    }
    eprintln!(
        "{records} records of categories {categories:?} from {} files: {bytes} bytes of JSON lines, identical",
        files.len()
    );
    assert!(records > 200_000, "only {records} records");
}
