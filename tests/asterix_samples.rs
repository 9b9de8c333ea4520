//! The codec against public recordings and an independent decoder's output
//! (`../shared/asterix-samples`, see its README).

mod common;

use std::ops::ControlFlow;

use serde_json::Value;
use survfuse::asterix::item::{DataSourceId, FL_M, FT_M, KT_MPS, NM_M};
use survfuse::asterix::{Decoder, Record};
use survfuse::source::{SourceOptions, open_file};

const DEG: f64 = 180.0 / std::f64::consts::PI;

/// `../shared/asterix-samples`, if the shared fixtures are there.
fn samples_dir() -> Option<std::path::PathBuf> {
    common::shared_dir().map(|s| s.join("asterix-samples"))
}

/// Every record of a file with its bytes.
fn decode_all(path: &std::path::Path) -> (Vec<(Vec<u8>, Record)>, Decoder) {
    let mut src = open_file(path, &SourceOptions::default()).unwrap();
    let mut decoder = Decoder::default();
    let mut out = Vec::new();
    src.run(&mut |d| {
        decoder.decode(
            d.payload,
            0,
            |r| out.push((r.bytes.to_vec(), r.record.clone())),
            |e| panic!("{}: {e}", path.display()),
        );
        ControlFlow::Continue(())
    })
    .unwrap();
    (out, decoder)
}

fn num(v: &Value, path: &[&str]) -> Option<f64> {
    let mut v = v;
    for p in path {
        v = v.get(*p)?;
    }
    v.as_f64()
}

fn text<'a>(v: &'a Value, path: &[&str]) -> Option<&'a str> {
    let mut v = v;
    for p in path {
        v = v.get(*p)?;
    }
    v.as_str()
}

/// One value of ours to compare: its path under the category in the expectation
/// (`I040/RHO`), our value in the expectation's unit, the tolerance (one LSB).
type Row = (&'static str, Option<f64>, f64);

/// SAC and SIC, which CAT048 and CAT034 share.
fn sac_sic(i010: Option<DataSourceId>) -> [Row; 2] {
    [
        ("I010/SAC", i010.map(|s| f64::from(s.sac)), 0.0),
        ("I010/SIC", i010.map(|s| f64::from(s.sic)), 0.0),
    ]
}

/// Checks every row against the expectation `e`; returns how many it had.
fn compare(e: &Value, rows: &[Row], record: usize) -> usize {
    rows.iter()
        .filter(|&&(path, ours, lsb)| {
            let keys: Vec<&str> = path.split('/').collect();
            check(path, num(e, &keys), ours, lsb, record)
        })
        .count()
}

/// Checks one expected value against ours; returns whether it was present in the expectation.
fn check(what: &str, expected: Option<f64>, ours: Option<f64>, lsb: f64, record: usize) -> bool {
    let Some(e) = expected else { return false };
    let o = ours.unwrap_or_else(|| panic!("record {record}: {what} expected {e}, absent in ours"));
    assert!(
        (o - e).abs() <= lsb,
        "record {record}: {what}: ours {o}, expected {e} (tolerance one LSB = {lsb})"
    );
    true
}

#[test]
fn pcap_records_match_independent_decoder() {
    let Some(dir) = samples_dir() else {
        return;
    };
    let (records, decoder) = decode_all(&dir.join("cat_034_048.pcap"));
    let expected: Vec<Value> = std::fs::read_to_string(dir.join("cat_034_048.expected.jsonl"))
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(records.len(), 162);
    assert_eq!(expected.len(), 162);
    assert_eq!(decoder.stats.records[48], 128);
    assert_eq!(decoder.stats.records[34], 34);
    let mut compared = 0usize;
    let mut bds50 = 0usize;
    for (i, ((bytes, rec), exp)) in records.iter().zip(&expected).enumerate() {
        let hex = survfuse::asterix::item::hex(bytes);
        assert_eq!(
            hex,
            exp["hexdata"].as_str().unwrap(),
            "record {i}: bytes differ"
        );
        match rec {
            Record::Cat048(r) => {
                let e = &exp["CAT048"];
                let o = |x: Option<u8>| x.map(f64::from);
                let (i020, i130) = (r.i020.as_ref(), r.i130.as_ref());
                let (i170, i230) = (r.i170.as_ref(), r.i230.as_ref());
                let mut rows = sac_sic(r.i010).to_vec();
                rows.extend([
                    ("I140/ToD", r.i140.map(|t| t.time_of_day_s), 1.0 / 128.0),
                    ("I020/TYP", o(i020.map(|x| x.typ)), 0.0),
                    ("I020/SIM", o(i020.map(|x| x.sim)), 0.0),
                    ("I020/RDP", o(i020.map(|x| x.rdp)), 0.0),
                    ("I020/SPI", o(i020.map(|x| x.spi)), 0.0),
                    ("I020/RAB", o(i020.map(|x| x.rab)), 0.0),
                    ("I040/RHO", r.i040.map(|p| p.rho_m / NM_M), 1.0 / 256.0),
                    (
                        "I040/THETA",
                        r.i040.map(|p| p.theta_rad * DEG),
                        360.0 / 65536.0,
                    ),
                    ("I070/V", o(r.i070.map(|x| x.v)), 0.0),
                    ("I070/G", o(r.i070.map(|x| x.g)), 0.0),
                    ("I070/L", o(r.i070.map(|x| x.l)), 0.0),
                    ("I090/V", o(r.i090.map(|x| x.v)), 0.0),
                    ("I090/G", o(r.i090.map(|x| x.g)), 0.0),
                    (
                        "I130/SRLP/SRL",
                        i130.and_then(|x| x.srl_rad).map(|v| v * DEG),
                        360.0 / 8192.0,
                    ),
                    (
                        "I130/SRRP/SRR",
                        i130.and_then(|x| x.srr).map(f64::from),
                        0.0,
                    ),
                    (
                        "I130/SAMP/SAM",
                        i130.and_then(|x| x.sam_dbm).map(f64::from),
                        0.0,
                    ),
                    (
                        "I130/PRLP/PRL",
                        i130.and_then(|x| x.prl_rad).map(|v| v * DEG),
                        360.0 / 8192.0,
                    ),
                    ("I161/Tn", r.i161.map(|t| f64::from(t.track_number)), 0.0),
                    ("I042/X", r.i042.map(|p| p.x_m / NM_M), 1.0 / 128.0),
                    ("I042/Y", r.i042.map(|p| p.y_m / NM_M), 1.0 / 128.0),
                    (
                        "I200/CGS",
                        r.i200.map(|v| v.ground_speed_mps / KT_MPS),
                        3600.0 / 16384.0,
                    ),
                    (
                        "I200/CHdg",
                        r.i200.map(|v| v.heading_rad * DEG),
                        360.0 / 65536.0,
                    ),
                    ("I170/CNF", o(i170.map(|x| x.cnf)), 0.0),
                    ("I170/RAD", o(i170.map(|x| x.rad)), 0.0),
                    ("I170/DOU", o(i170.map(|x| x.dou)), 0.0),
                    ("I170/MAH", o(i170.map(|x| x.mah)), 0.0),
                    ("I170/CDM", o(i170.map(|x| x.cdm)), 0.0),
                    ("I170/TRE", o(i170.map(|x| x.tre)), 0.0),
                    ("I170/GHO", o(i170.map(|x| x.gho)), 0.0),
                    ("I170/SUP", o(i170.map(|x| x.sup)), 0.0),
                    ("I170/TCC", o(i170.map(|x| x.tcc)), 0.0),
                    ("I230/COM", o(i230.map(|x| x.com)), 0.0),
                    ("I230/STAT", o(i230.map(|x| x.stat)), 0.0),
                    ("I230/SI", o(i230.map(|x| x.si)), 0.0),
                    ("I230/ModeSSSC", o(i230.map(|x| x.mssc)), 0.0),
                    ("I230/ARC", o(i230.map(|x| x.arc)), 0.0),
                    ("I230/AIC", o(i230.map(|x| x.aic)), 0.0),
                    ("I230/BDS16", o(i230.map(|x| x.b1a)), 0.0),
                    ("I230/BDS37", o(i230.map(|x| x.b1b)), 0.0),
                    ("I110/3D_Height", r.i110.map(|h| h.height_m / FT_M), 25.0),
                ]);
                let mut n = compare(e, &rows, i);
                // The independent decoder reads I090 unsigned; the README states the two
                // records with raw 0x3FFC are FL −1 when read as signed, as we do.
                let fl_expected =
                    num(e, &["I090", "FL"]).map(|fl| if fl > 4000.0 { fl - 4096.0 } else { fl });
                let fl = r.i090.map(|x| x.pressure_altitude_m / FL_M);
                n += usize::from(check("I090/FL", fl_expected, fl, 0.25, i));
                if let Some(code) = text(e, &["I070", "Mode3A"]) {
                    assert_eq!(
                        r.i070.unwrap().mode_3a.to_string(),
                        code,
                        "record {i}: Mode 3/A"
                    );
                    n += 1;
                }
                if let Some(a) = text(e, &["I220", "ACAddr"]) {
                    assert_eq!(r.i220.unwrap().to_string(), a, "record {i}: address");
                    n += 1;
                }
                if let Some(t) = text(e, &["I240", "TId"]) {
                    assert_eq!(r.i240.unwrap().to_string(), t, "record {i}: identification");
                    n += 1;
                }
                if let Some(list) = e.get("I250").and_then(Value::as_array) {
                    let ours = &r.i250.as_ref().unwrap().0;
                    assert_eq!(ours.len(), list.len(), "record {i}: I250 count");
                    for (reg, x) in ours.iter().zip(list) {
                        assert_eq!(
                            format!("{:X}{:X}", reg.bds1, reg.bds2),
                            x["BDS"].as_str().unwrap()
                        );
                        // BDS 5,0 (track and turn) as the independent decoder reads it:
                        // angles signed in degrees, speeds in kt
                        if let Some(t) = reg.track_and_turn() {
                            let signed_deg = |v: f64| {
                                let d = v.to_degrees();
                                if d >= 180.0 { d - 360.0 } else { d }
                            };
                            for (k, ours, lsb) in [
                                ("RA", t.roll_rad.map(f64::to_degrees), 45.0 / 256.0),
                                ("TTA", t.track_rad.map(signed_deg), 90.0 / 512.0),
                                ("GS", t.ground_speed_mps.map(|v| v / KT_MPS), 2.0),
                                ("TAR", t.track_rate_rad_s.map(f64::to_degrees), 1.0 / 32.0),
                                ("TAS", t.true_airspeed_mps.map(|v| v / KT_MPS), 2.0),
                            ] {
                                let status = x[format!("{k}_STATUS")].as_u64() == Some(1);
                                assert_eq!(ours.is_some(), status, "record {i}: BDS 5,0 {k}");
                                let theirs = x[k].as_f64().filter(|_| status);
                                n += usize::from(check(k, theirs, ours, lsb, i));
                            }
                            bds50 += 1;
                        }
                    }
                    n += 1;
                }
                assert!(n > 0, "record {i}: nothing compared");
                compared += n;
            }
            Record::Cat034(r) => {
                let e = &exp["CAT034"];
                let mut rows = sac_sic(r.i010).to_vec();
                rows.extend([
                    (
                        "I000/MsgTyp",
                        r.i000.map(|m| f64::from(m.message_type)),
                        0.0,
                    ),
                    ("I030/ToD", r.i030.map(|t| t.time_of_day_s), 1.0 / 128.0),
                    (
                        "I020/Azi",
                        r.i020.map(|s| s.azimuth_rad * DEG),
                        360.0 / 256.0,
                    ),
                    ("I041/RotS", r.i041.map(|p| p.period_s), 1.0 / 128.0),
                    ("I120/Height", r.i120.map(|p| p.height_m), 1.0),
                    (
                        "I120/LAT",
                        r.i120.map(|p| p.latitude_deg),
                        180.0 / 8_388_608.0,
                    ),
                    (
                        "I120/Lon",
                        r.i120.map(|p| p.longitude_deg),
                        180.0 / 8_388_608.0,
                    ),
                ]);
                let mut n = compare(e, &rows, i);
                // I050/I060 bits, through our JSON form
                let ours = serde_json::to_value(r).unwrap();
                for (item, sub, theirs, mine) in [
                    ("I050", "COM", "NOGO", "nogo"),
                    ("I050", "COM", "RDPC", "rdpc"),
                    ("I050", "COM", "RDPR", "rdpr"),
                    ("I050", "COM", "OVLRDP", "ovlrdp"),
                    ("I050", "COM", "OVLXMT", "ovlxmt"),
                    ("I050", "COM", "MSC", "msc"),
                    ("I050", "COM", "TSV", "tsv"),
                    ("I050", "PSR", "PSRANT", "ant"),
                    ("I050", "PSR", "PSRCHAB", "chab"),
                    ("I050", "PSR", "PSROVL", "ovl"),
                    ("I050", "PSR", "PSRMSC", "msc"),
                    ("I050", "SSR", "SSRANT", "ant"),
                    ("I050", "SSR", "SSRCHAB", "chab"),
                    ("I050", "SSR", "SSROVL", "ovl"),
                    ("I050", "SSR", "SSRMSC", "msc"),
                    ("I050", "MDS", "MDSANT", "ant"),
                    ("I050", "MDS", "MDSCHAB", "chab"),
                    ("I050", "MDS", "MDSOVLSUR", "ovlsur"),
                    ("I050", "MDS", "MDSMSC", "msc"),
                    ("I050", "MDS", "MDSSCF", "scf"),
                    ("I050", "MDS", "MDSDLF", "dlf"),
                    ("I050", "MDS", "MDSOVLSCF", "ovlscf"),
                    ("I050", "MDS", "MDSOVLDLF", "ovldlf"),
                    ("I060", "COM", "REDRDP", "redrdp"),
                    ("I060", "COM", "REDXMT", "redxmt"),
                    ("I060", "MDS", "MDSREDRAD", "redrad"),
                    ("I060", "MDS", "CLU", "clu"),
                ] {
                    let lower = sub.to_lowercase();
                    let theirs = num(e, &[item, sub, theirs]);
                    let mine = num(&ours, &[item, lower.as_str(), mine]);
                    n += usize::from(check(item, theirs, mine, 0.0, i));
                }
                assert!(n > 0, "record {i}: nothing compared");
                compared += n;
            }
            other => panic!("record {i}: unexpected CAT{:03}", other.category()),
        }
    }
    eprintln!(
        "compared {compared} values in 162 records ({} BDS 5,0 registers)",
        bds50
    );
    assert!(bds50 > 0, "no BDS 5,0 register compared");
    assert!(compared > 2500, "only {compared} values compared");
}

#[test]
fn real_records_reencode_byte_exact() {
    let Some(dir) = samples_dir() else {
        return;
    };
    let mut n = 0;
    for f in [
        "cat_034_048.pcap",
        "cat048.raw",
        "cat034.raw",
        "cat021ed2.1.bin",
        "cat048ed1.15.bin",
        "cat048ed1.23.bin",
        "cat21_re.ast",
    ] {
        let (records, _) = decode_all(&dir.join(f));
        for (bytes, rec) in records {
            let mut out = Vec::new();
            rec.encode(&mut out).unwrap();
            assert_eq!(
                survfuse::asterix::item::hex(&out),
                survfuse::asterix::item::hex(&bytes),
                "{f}"
            );
            n += 1;
        }
    }
    assert_eq!(n, 162 + 1 + 1 + 1 + 1 + 1 + 2);
}

#[test]
fn single_record_samples_give_published_values() {
    let Some(dir) = samples_dir() else {
        return;
    };
    let (r, _) = decode_all(&dir.join("cat048.raw"));
    let Record::Cat048(c) = &r[0].1 else { panic!() };
    let p = c.i040.unwrap();
    assert!((p.rho_m / NM_M - 197.68359375).abs() < 1e-9);
    assert!((p.theta_rad * DEG - 340.13671875).abs() < 1e-9);
    assert_eq!(c.i140.unwrap().time_of_day_s, 27354.6015625);
    assert_eq!(c.i220.unwrap().to_string(), "3C660C");
    assert_eq!(c.i240.unwrap().to_string(), "DLH65A  ");
    assert_eq!((c.i010.unwrap().sac, c.i010.unwrap().sic), (25, 201));
    assert!((c.i090.unwrap().flight_level() - 330.0).abs() < 1e-9);
    assert_eq!(c.i070.unwrap().mode_3a.to_string(), "1000");
    assert_eq!(c.i161.unwrap().track_number, 3563);
    assert!((c.i200.unwrap().ground_speed_mps / KT_MPS - 434.3994).abs() < 1e-4);
    assert!((c.i200.unwrap().heading_rad * DEG - 124.0027).abs() < 1e-4);

    let (r, _) = decode_all(&dir.join("cat021ed2.1.bin"));
    let Record::Cat021(a) = &r[0].1 else { panic!() };
    assert_eq!((a.i010.unwrap().sac, a.i010.unwrap().sic), (0, 3));
    let pos = a.i130.unwrap();
    assert!((pos.latitude_deg - 46.84420108795166).abs() < 1e-12);
    assert!((pos.longitude_deg - 12.2985291481018).abs() < 1e-12);
    assert_eq!(a.i073.unwrap().time_of_day_s, 33502.8828125);
    assert_eq!(a.i075.unwrap().time_of_day_s, 33502.46875);
    assert_eq!(a.i077.unwrap().time_of_day_s, 33503.1328125);
    assert!((a.i140.unwrap().height_m / FT_M - 34750.0).abs() < 1e-6);
    assert!((a.i145.unwrap().flight_level() - 350.0).abs() < 1e-9);
    assert_eq!(a.i170.unwrap().to_string(), "EZS14ZH ");
    assert_eq!(a.i080.unwrap().to_string(), "1A4B65");
    assert_eq!(a.i161.unwrap().track_number, 1375);

    for f in [
        "cat048ed1.15.bin",
        "cat048ed1.23.bin",
        "cat034.raw",
        "cat21_re.ast",
    ] {
        let (r, d) = decode_all(&dir.join(f));
        assert!(!r.is_empty(), "{f}");
        assert_eq!(d.stats.errors_total(), 0, "{f}");
    }
    // 1.23 carries RE, skipped by its length octet and kept raw
    let (r, _) = decode_all(&dir.join("cat048ed1.23.bin"));
    let Record::Cat048(c) = &r[0].1 else { panic!() };
    assert!(c.raw_items.iter().any(|i| i.frn == 28), "RE kept raw");
}

#[test]
fn unknown_categories_are_skipped_by_length() {
    let Some(dir) = samples_dir() else {
        return;
    };
    // a real French feed with CAT030, CAT032 and CAT255 blocks among CAT001/002/034/048
    let (r, d) = decode_all(&dir.join("real/mokhtarimokhtar_goasterix_sample.ast"));
    assert_eq!(r.len(), 18);
    for cat in [30, 32, 255] {
        assert_eq!(d.stats.unknown_category_blocks[cat], 1, "CAT{cat:03}");
    }
    assert_eq!(d.stats.errors_total(), 0);
    // CAT062/065, once skipped, are decoded now
    let (r, d) = decode_all(&dir.join("cat_062_065.pcap"));
    assert_eq!(
        (r.len(), d.stats.records[62], d.stats.records[65]),
        (3, 2, 1)
    );
}
