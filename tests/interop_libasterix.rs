//! Our encoder against an independent decoder: libasterix (pure Python, from the package
//! registry, in a venv this test makes) decodes ≥ 1000 random records per category written
//! by survfuse, and every field must agree with the typed values we encoded.

mod common;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde_json::{Value, json};
use survfuse::asterix::item::{DataSourceId, FL_M, FT_M, KT_MPS, NM_M};
use survfuse::asterix::{Record, synth, write_block};

const DEG: f64 = 180.0 / std::f64::consts::PI;
const PER_CATEGORY: usize = 1200;

fn nm(m: f64) -> f64 {
    m / NM_M
}
fn deg(r: f64) -> f64 {
    r * DEG
}

fn put(m: &mut serde_json::Map<String, Value>, k: &str, v: Option<Value>) {
    if let Some(v) = v {
        m.insert(k.to_string(), v);
    }
}

/// A bit field's libasterix mnemonic, shift and width.
type BitField = (&'static str, u32, u32);

/// The bits of I034/050's PSR and SSR subfields (alike).
const I050_RADAR: &[BitField] = &[("ANT", 7, 1), ("CHAB", 5, 2), ("OVL", 4, 1), ("MSC", 3, 1)];
/// I034/050's subfields (COM, PSR, SSR, MDS) by their bits, a row a subfield.
#[rustfmt::skip]
const I050: [&[BitField]; 4] = [
    &[("NOGO", 7, 1), ("RDPC", 6, 1), ("RDPR", 5, 1), ("OVLRDP", 4, 1), ("OVLXMT", 3, 1), ("MSC", 2, 1), ("TSV", 1, 1)],
    I050_RADAR,
    I050_RADAR,
    &[("ANT", 15, 1), ("CHAB", 13, 2), ("OVLSUR", 12, 1), ("MSC", 11, 1), ("SCF", 10, 1), ("DLF", 9, 1), ("OVLSCF", 8, 1), ("OVLDLF", 7, 1)],
];
/// I034/060's subfields by their bits.
const I060: [&[BitField]; 4] = [
    &[("REDRDP", 4, 3), ("REDXMT", 1, 3)],
    &[("POL", 7, 1), ("REDRAD", 4, 3), ("STC", 2, 2)],
    &[("REDRAD", 5, 3)],
    &[("REDRAD", 5, 3), ("CLU", 4, 1)],
];

/// I034/050 or I034/060 in libasterix's shape: COM, PSR and SSR (`first`) and MDS, each
/// present one by its bit fields.
fn com_psr_ssr_mds(
    first: [Option<u8>; 3],
    mds: Option<impl Into<u64>>,
    fields: [&[BitField]; 4],
) -> Value {
    let parts = (first.into_iter().map(|x| x.map(u64::from))).chain([mds.map(Into::into)]);
    let mut v = serde_json::Map::new();
    for ((k, x), fields) in ["COM", "PSR", "SSR", "MDS"]
        .into_iter()
        .zip(parts)
        .zip(fields)
    {
        put(
            &mut v,
            k,
            x.map(|x| {
                let field = |&(name, shift, width): &BitField| {
                    (name.to_string(), json!((x >> shift) & ((1 << width) - 1)))
                };
                Value::Object(fields.iter().map(field).collect())
            }),
        );
    }
    Value::Object(v)
}

/// I010 in libasterix's shape.
fn source(s: DataSourceId) -> Value {
    json!({"SAC": s.sac, "SIC": s.sic})
}

/// Our record in libasterix's shape: item names without the `I`, subitem mnemonics,
/// quantities in the specification's units.
fn expected(rec: &Record) -> Value {
    let mut m = serde_json::Map::new();
    match rec {
        Record::Cat048(r) => {
            put(&mut m, "010", r.i010.map(source));
            put(&mut m, "140", r.i140.map(|t| json!(t.time_of_day_s)));
            put(&mut m, "020", r.i020.as_ref().map(|t| {
                let mut v = json!({"TYP": t.typ, "SIM": t.sim, "RDP": t.rdp, "SPI": t.spi, "RAB": t.rab, "_extents": t.extents});
                if t.extents >= 2 {
                    for (k, x) in [("TST", t.tst), ("ERR", t.err), ("XPP", t.xpp), ("ME", t.me), ("MI", t.mi), ("FOEFRI", t.foe_fri)] {
                        v[k] = json!(x);
                    }
                }
                if t.extents >= 3 {
                    for (k, x) in [("ADSB", t.adsb), ("SCN", t.scn), ("PAI", t.pai)] {
                        v[k] = json!({"EP": x >> 1, "VAL": x & 1});
                    }
                }
                v
            }));
            put(
                &mut m,
                "040",
                r.i040
                    .map(|p| json!({"RHO": nm(p.rho_m), "THETA": deg(p.theta_rad)})),
            );
            put(
                &mut m,
                "070",
                r.i070.map(
                    |c| json!({"V": c.v, "G": c.g, "L": c.l, "MODE3A": c.mode_3a.to_string()}),
                ),
            );
            // the 1.31 text defines FL unsigned; libasterix follows it, so compare modulo 2^14 LSB
            put(&mut m, "090", r.i090.map(|f| json!({"V": f.v, "G": f.g, "FL": (f.pressure_altitude_m / FL_M).rem_euclid(4096.0)})));
            put(
                &mut m,
                "130",
                r.i130.map(|p| {
                    let mut v = serde_json::Map::new();
                    put(&mut v, "SRL", p.srl_rad.map(|x| json!(deg(x))));
                    put(&mut v, "SRR", p.srr.map(|x| json!(x)));
                    put(&mut v, "SAM", p.sam_dbm.map(|x| json!(x)));
                    put(&mut v, "PRL", p.prl_rad.map(|x| json!(deg(x))));
                    put(&mut v, "PAM", p.pam_dbm.map(|x| json!(x)));
                    put(&mut v, "RPD", p.rpd_m.map(|x| json!(nm(x))));
                    put(&mut v, "APD", p.apd_rad.map(|x| json!(deg(x))));
                    Value::Object(v)
                }),
            );
            put(&mut m, "220", r.i220.map(|a| json!(a.0)));
            put(&mut m, "240", r.i240.map(|c| json!(c.to_string())));
            put(
                &mut m,
                "250",
                r.i250.as_ref().map(|regs| {
                    Value::Array(
                        regs.0
                            .iter()
                            .map(|g| {
                                let mb =
                                    g.mb_data.iter().fold(0u64, |a, b| (a << 8) | u64::from(*b));
                                json!({"MBDATA": mb, "BDS1": g.bds1, "BDS2": g.bds2})
                            })
                            .collect(),
                    )
                }),
            );
            put(
                &mut m,
                "161",
                r.i161.map(|t| json!({"TRN": t.track_number})),
            );
            put(
                &mut m,
                "042",
                r.i042.map(|p| json!({"X": nm(p.x_m), "Y": nm(p.y_m)})),
            );
            put(
                &mut m,
                "200",
                r.i200
                    .map(|v| json!({"GSP": nm(v.ground_speed_mps), "HDG": deg(v.heading_rad)})),
            );
            put(&mut m, "170", r.i170.as_ref().map(|t| {
                let mut v = json!({"CNF": t.cnf, "RAD": t.rad, "DOU": t.dou, "MAH": t.mah, "CDM": t.cdm, "_extents": t.extents});
                if t.extents >= 2 {
                    for (k, x) in [("TRE", t.tre), ("GHO", t.gho), ("SUP", t.sup), ("TCC", t.tcc)] {
                        v[k] = json!(x);
                    }
                }
                v
            }));
            put(&mut m, "210", r.i210.map(|q| json!({"SIGX": nm(q.sigma_x_m), "SIGY": nm(q.sigma_y_m), "SIGV": nm(q.sigma_v_mps), "SIGH": deg(q.sigma_h_rad)})));
            put(
                &mut m,
                "110",
                r.i110.map(|h| json!({"3DH": h.height_m / FT_M})),
            );
            put(&mut m, "230", r.i230.map(|c| json!({"COM": c.com, "STAT": c.stat, "SI": c.si, "MSSC": c.mssc, "ARC": c.arc, "AIC": c.aic, "B1A": c.b1a, "B1B": c.b1b})));
        }
        Record::Cat021(r) => {
            put(&mut m, "010", r.i010.map(source));
            put(&mut m, "040", r.i040.as_ref().map(|t| {
                let mut v = json!({"ATP": t.atp, "ARC": t.arc, "RC": t.rc, "RAB": t.rab, "_extents": t.extents});
                if t.extents >= 2 {
                    for (k, x) in [("DCR", t.dcr), ("GBS", t.gbs), ("SIM", t.sim), ("TST", t.tst), ("SAA", t.saa), ("CL", t.cl)] {
                        v[k] = json!(x);
                    }
                }
                if t.extents >= 3 {
                    for (k, x) in [("LLC", t.llc), ("IPC", t.ipc), ("NOGO", t.nogo), ("CPR", t.cpr), ("LDPJ", t.ldpj), ("RCF", t.rcf)] {
                        v[k] = json!(x);
                    }
                }
                if t.extents >= 4 {
                    v["TBC"] = json!({"EP": t.tbc >> 6, "VAL": t.tbc & 0x3F});
                }
                if t.extents >= 5 {
                    v["MBC"] = json!({"EP": t.mbc >> 6, "VAL": t.mbc & 0x3F});
                }
                v
            }));
            put(
                &mut m,
                "161",
                r.i161.map(|t| json!({"TRNUM": t.track_number})),
            );
            put(&mut m, "015", r.i015.map(|s| json!(s.service_id)));
            for (k, t) in [
                ("071", r.i071),
                ("072", r.i072),
                ("073", r.i073),
                ("075", r.i075),
                ("077", r.i077),
            ] {
                put(&mut m, k, t.map(|t| json!(t.time_of_day_s)));
            }
            put(
                &mut m,
                "130",
                r.i130
                    .map(|p| json!({"LAT": p.latitude_deg, "LON": p.longitude_deg})),
            );
            put(
                &mut m,
                "131",
                r.i131
                    .map(|p| json!({"LAT": p.latitude_deg, "LON": p.longitude_deg})),
            );
            // AS depends on IM: libasterix gives the raw value
            put(
                &mut m,
                "150",
                r.i150.map(|a| {
                    let raw = match (a.ias_mps, a.mach) {
                        (Some(ias), _) => (ias / survfuse::asterix::cat048::SPEED_LSB_MPS).round(),
                        (_, Some(mach)) => (mach / 0.001).round(),
                        _ => f64::NAN,
                    };
                    json!({"IM": a.im, "AS": raw})
                }),
            );
            put(
                &mut m,
                "151",
                r.i151
                    .map(|t| json!({"RE": t.re, "TAS": t.tas_mps / KT_MPS})),
            );
            put(&mut m, "080", r.i080.map(|a| json!(a.0)));
            put(
                &mut m,
                "074",
                r.i074.map(|h| json!({"FSI": h.fsi, "TOMRP": h.fraction_s})),
            );
            put(
                &mut m,
                "076",
                r.i076.map(|h| json!({"FSI": h.fsi, "TOMRP": h.fraction_s})),
            );
            put(&mut m, "140", r.i140.map(|h| json!(h.height_m / FT_M)));
            put(&mut m, "090", r.i090.as_ref().map(|q| {
                let mut v = json!({"NUCRNACV": q.nucr_nacv, "NUCPNIC": q.nucp_nic, "_extents": q.extents});
                if q.extents >= 2 {
                    for (k, x) in [("NICBARO", q.nic_baro), ("SIL", q.sil), ("NACP", q.nacp)] {
                        v[k] = json!(x);
                    }
                }
                if q.extents >= 3 {
                    for (k, x) in [("SILS", q.sils), ("SDA", q.sda), ("GVA", q.gva)] {
                        v[k] = json!(x);
                    }
                }
                if q.extents >= 4 {
                    v["PIC"] = json!(q.pic);
                }
                v
            }));
            put(
                &mut m,
                "210",
                r.i210
                    .map(|x| json!({"VNS": x.vns, "VN": x.vn, "LTT": x.ltt})),
            );
            put(
                &mut m,
                "070",
                r.i070.map(|c| json!({"MODE3A": c.mode_3a.to_string()})),
            );
            put(
                &mut m,
                "145",
                r.i145.map(|f| json!(f.pressure_altitude_m / FL_M)),
            );
            put(
                &mut m,
                "200",
                r.i200.map(
                    |s| json!({"ICF": s.icf, "LNAV": s.lnav, "ME": s.me, "PS": s.ps, "SS": s.ss}),
                ),
            );
            let fpm = FT_M / 60.0;
            put(
                &mut m,
                "155",
                r.i155
                    .map(|v| json!({"RE": v.re, "BVR": v.vertical_rate_mps / fpm})),
            );
            put(
                &mut m,
                "157",
                r.i157
                    .map(|v| json!({"RE": v.re, "GVR": v.vertical_rate_mps / fpm})),
            );
            put(&mut m, "160", r.i160.map(|g| json!({"RE": g.re, "GS": nm(g.ground_speed_mps), "TA": deg(g.track_angle_rad)})));
            put(&mut m, "170", r.i170.map(|c| json!(c.to_string())));
            put(&mut m, "016", r.i016.map(|s| json!(s.report_period_s)));
            put(&mut m, "008", r.i008.map(|o| json!({"RA": o.ra, "TC": o.tc, "TS": o.ts, "ARV": o.arv, "CDTIA": o.cdtia, "NOTTCAS": o.not_tcas, "SA": o.sa})));
        }
        Record::Cat034(r) => {
            put(&mut m, "010", r.i010.map(source));
            put(&mut m, "000", r.i000.map(|t| json!(t.message_type)));
            put(&mut m, "030", r.i030.map(|t| json!(t.time_of_day_s)));
            put(&mut m, "020", r.i020.map(|s| json!(deg(s.azimuth_rad))));
            put(&mut m, "041", r.i041.map(|p| json!(p.period_s)));
            let i050 = r
                .i050
                .map(|c| com_psr_ssr_mds([c.com, c.psr, c.ssr], c.mds, I050));
            put(&mut m, "050", i050);
            let i060 = r
                .i060
                .map(|c| com_psr_ssr_mds([c.com, c.psr, c.ssr], c.mds, I060));
            put(&mut m, "060", i060);
            put(
                &mut m,
                "070",
                r.i070.as_ref().map(|c| {
                    Value::Array(
                        c.0.iter()
                            .map(|x| json!({"TYP": x.typ, "COUNT": x.count}))
                            .collect(),
                    )
                }),
            );
            put(
                &mut m,
                "120",
                r.i120.map(
                    |p| json!({"HGT": p.height_m, "LAT": p.latitude_deg, "LON": p.longitude_deg}),
                ),
            );
            put(
                &mut m,
                "090",
                r.i090
                    .map(|c| json!({"RNG": nm(c.range_error_m), "AZM": deg(c.azimuth_error_rad)})),
            );
        }
        other => panic!("no libasterix comparison for CAT{:03}", other.category()),
    }
    Value::Object(m)
}

/// What libasterix reads in `file` (`tests/interop/libasterix_dump.py`): a JSON value per
/// record.
fn libasterix_dump(python: &std::path::Path, file: &std::path::Path) -> Vec<Value> {
    let script = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/interop/libasterix_dump.py"
    );
    let out = common::run_ok(std::process::Command::new(python).arg(script).arg(file));
    String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}

#[test]
fn libasterix_decodes_what_we_encode() {
    let python = common::venv("libasterix");
    let dir = common::scratch("libasterix");
    let mut rng = ChaCha8Rng::seed_from_u64(2024);
    let mut records = Vec::new();
    let mut bytes = Vec::new();
    for cat in [21u8, 34, 48] {
        for chunk in 0..PER_CATEGORY / 6 {
            let batch: Vec<Record> = (0..6)
                .map(|_| match cat {
                    21 => Record::Cat021(synth::cat021(&mut rng, false)),
                    34 => Record::Cat034(synth::cat034(&mut rng, false)),
                    _ => Record::Cat048(synth::cat048(&mut rng, false)),
                })
                .collect();
            write_block(cat, &mut bytes, |out| {
                batch.iter().try_for_each(|r| r.encode(out))
            })
            .unwrap_or_else(|e| panic!("CAT{cat} block {chunk}: {e}"));
            records.extend(batch);
        }
    }
    let file = dir.join("random.ast");
    std::fs::write(&file, &bytes).unwrap();
    let lines = libasterix_dump(&python, &file);
    assert_eq!(lines.len(), records.len());
    let mut diffs = Vec::new();
    let mut fields = 0usize;
    for (i, (rec, theirs)) in records.iter().zip(&lines).enumerate() {
        assert_eq!(theirs["cat"], json!(rec.category()));
        let ours = expected(rec);
        fields += ours.to_string().matches(':').count();
        let before = diffs.len();
        // ours on the left of each difference, libasterix's on the right
        common::same_json(
            &format!("record {i} CAT{:03}", rec.category()),
            &ours,
            &theirs["items"],
            &mut diffs,
        );
        if diffs.len() > before + 5 {
            break;
        }
    }
    assert!(
        diffs.is_empty(),
        "{} differences, first: {:#?}",
        diffs.len(),
        &diffs[..diffs.len().min(20)]
    );
    eprintln!(
        "libasterix agrees on {} records ({fields} fields)",
        records.len()
    );
}

#[test]
fn libasterix_decodes_the_simulated_feed_as_we_do() {
    let python = common::venv("libasterix");
    let dir = common::scratch("libasterix-sim");
    let s = survfuse::sim::Scenario::load("smoke").unwrap();
    let sim = survfuse::sim::Simulation::run(&s).unwrap();
    let file = dir.join("asterix.ast");
    std::fs::write(&file, sim.raw_bytes()).unwrap();
    let mut ours = Vec::new();
    let mut d = survfuse::asterix::Decoder::default();
    let bytes = std::fs::read(&file).unwrap();
    d.decode(
        &bytes,
        0,
        |r| ours.push(r.record.clone()),
        |e| panic!("{e}"),
    );
    let theirs = libasterix_dump(&python, &file);
    assert_eq!(theirs.len(), ours.len());
    assert_eq!(
        ours.len(),
        sim.radar_reports.len() + sim.adsb_reports.len() + sim.north_markers.len()
    );
    let mut diffs = Vec::new();
    for (i, (rec, t)) in ours.iter().zip(&theirs).enumerate() {
        common::same_json(
            &format!("record {i}"),
            &expected(rec),
            &t["items"],
            &mut diffs,
        );
    }
    assert!(diffs.is_empty(), "{:#?}", &diffs[..diffs.len().min(20)]);
}
