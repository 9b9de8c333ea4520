//! The system tracker against simulated truth, through `survfuse eval` as a user runs it:
//! the thesis preset, tracks scored with corrections and without.

mod common;

use std::path::Path;

/// `survfuse eval` on the simulation in `dir` with `extra` arguments; its standard output.
fn eval(dir: &Path, truth: bool, extra: &[&std::ffi::OsStr]) -> String {
    let mut cmd = std::process::Command::new(common::bin());
    cmd.args(["eval", "--input"])
        .arg(dir.join("asterix.ast"))
        .arg("--sensors")
        .arg(dir.join("sensors.json"));
    if truth {
        cmd.arg("--truth").arg(dir.join("truth.jsonl"));
    }
    let out = common::run_ok(cmd.args(extra));
    String::from_utf8_lossy(&out.stdout).into_owned()
}

#[test]
fn thesis_tracks_with_and_without_corrections() {
    let dir = common::simulate(&common::scratch("tracker-thesis"), "thesis");
    let (json, cat062) = (dir.join("eval.json"), dir.join("tracks.ast"));
    let text = eval(
        &dir,
        true,
        &[
            "--json".as_ref(),
            json.as_os_str(),
            "--cat062".as_ref(),
            cat062.as_os_str(),
        ],
    );
    assert!(text.contains("4. System tracks"), "{text}");
    let v: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("eval.json")).unwrap()).unwrap();
    let t = &v["tracks"];
    let c = &t["corrected"]["score"];
    let r = &t["raw"]["score"];
    let f = |x: &serde_json::Value| x.as_f64().unwrap();
    // continuity: one track per aircraft, held all the time the aircraft is seen
    assert!(f(&c["coverage"]) >= 0.99, "coverage {}", c["coverage"]);
    assert!(
        f(&c["tracks_per_aircraft"]) <= 1.02,
        "{}",
        c["tracks_per_aircraft"]
    );
    assert_eq!(c["swaps"], 0);
    assert_eq!(c["false_tracks"], 0);
    assert!(c["aircraft"].as_u64().unwrap() >= 40);
    // accuracy: once an aircraft's UL is known its track is several times better than the
    // same tracker on the raw ADS-B reports
    let settled = f(&c["adsb_corrected"]["rms_horizontal_m"]);
    let raw_adsb = f(&r["with_adsb"]["rms_horizontal_m"]);
    assert!(settled < 15.0, "corrected, UL known: {settled:.1} m");
    assert!(
        settled < 0.5 * raw_adsb,
        "corrected {settled:.1} m vs raw {raw_adsb:.1} m"
    );
    assert!(f(&c["all"]["rms_horizontal_m"]) < f(&r["all"]["rms_horizontal_m"]));
    assert!(f(&c["turn"]["rms_horizontal_m"]) < f(&r["turn"]["rms_horizontal_m"]));
    // the raw radar plots' biases show as lag and spread the corrections remove
    assert!(f(&c["radar_only"]["rms_horizontal_m"]) < f(&r["radar_only"]["rms_horizontal_m"]));
    let st = &t["corrected"]["stats"];
    assert_eq!(st["reports"], v["counts"]["reports"]);

    // each aircraft's provisional UL (learned from its plots until its own is known) is
    // what holds its ADS-B track on the aircraft in its first minutes: without it, only
    // the fleet's UL
    let fleet_only = dir.join("eval-fleet.json");
    eval(
        &dir,
        true,
        &[
            "--no-provisional-ul".as_ref(),
            "--json".as_ref(),
            fleet_only.as_os_str(),
        ],
    );
    let u: serde_json::Value =
        serde_json::from_slice(&std::fs::read(&fleet_only).unwrap()).unwrap();
    let (with, without) = (
        f(&c["with_adsb"]["rms_horizontal_m"]),
        f(&u["tracks"]["corrected"]["score"]["with_adsb"]["rms_horizontal_m"]),
    );
    assert!(
        with < 0.75 * without,
        "ADS-B aircraft: {with:.1} m with provisional ULs, {without:.1} m with the fleet's only"
    );

    // the aircraft's own velocity and turn rate from Mode S EHS radars (BDS 5,0) are what
    // holds a radar-only track in a turn: without them, the plots alone (measured
    // 2026-12-22: turns 55.4 → 27.8 m, radar-only aircraft 51.1 → 32.9 m)
    let no_ehs = dir.join("eval-no-ehs.json");
    eval(
        &dir,
        true,
        &["--no-ehs".as_ref(), "--json".as_ref(), no_ehs.as_os_str()],
    );
    let e: serde_json::Value = serde_json::from_slice(&std::fs::read(&no_ehs).unwrap()).unwrap();
    let ne = &e["tracks"]["corrected"]["score"];
    for (part, factor) in [("turn", 0.7), ("radar_only", 0.8), ("all", 0.9)] {
        let (with, without) = (
            f(&c[part]["rms_horizontal_m"]),
            f(&ne[part]["rms_horizontal_m"]),
        );
        assert!(
            with < factor * without,
            "{part}: {with:.1} m with EHS, {without:.1} m without"
        );
    }
    assert!(st["ehs_used"].as_u64().unwrap() > 10_000, "{st}");
    assert_eq!(e["tracks"]["corrected"]["stats"]["ehs_used"], 0);

    // the same tracks read back from their CAT062 as another SDPS's output score alike
    let other = dir.join("eval-other.json");
    eval(
        &dir,
        true,
        &[
            "--tracks".as_ref(),
            cat062.as_os_str(),
            "--json".as_ref(),
            other.as_os_str(),
        ],
    );
    let w: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("eval-other.json")).unwrap()).unwrap();
    let o = &w["tracks"]["other"]["score"];
    assert!(w["tracks"]["other"]["records"].as_u64().unwrap() > 50_000);
    for part in ["straight", "turn", "all"] {
        let (a, b) = (
            f(&o[part]["rms_horizontal_m"]),
            f(&c[part]["rms_horizontal_m"]),
        );
        assert!(
            (a - b).abs() < 1.0,
            "{part}: from CAT062 {a:.2} m, tracker {b:.2} m"
        );
    }
    assert!((f(&o["coverage"]) - f(&c["coverage"])).abs() < 0.005);
    assert_eq!(o["swaps"], 0);
}

/// Every CAT062 field survfuse writes decodes to the track's value, within one LSB, in the
/// CroatiaControl `asterix` CLI and in libasterix.
#[test]
fn cat062_decodes_alike_in_both_independent_decoders() {
    use serde_json::Value;
    let dir = common::simulate(&common::scratch("tracker-cat062"), "turn");
    let (cat062, jsonl) = (dir.join("tracks.ast"), dir.join("tracks.jsonl"));
    eval(
        &dir,
        false,
        &[
            "--cat062".as_ref(),
            cat062.as_os_str(),
            "--tracks-jsonl".as_ref(),
            jsonl.as_os_str(),
        ],
    );
    // the tracks as put out, by (track number, time)
    let key = |n: u64, t: f64| (n, (t * 128.0).round() as i64);
    let mut expected = std::collections::BTreeMap::new();
    for l in std::fs::read_to_string(dir.join("tracks.jsonl"))
        .unwrap()
        .lines()
    {
        let v: Value = serde_json::from_str(l).unwrap();
        let k = key(v["number"].as_u64().unwrap(), v["t_s"].as_f64().unwrap());
        expected.insert(k, v);
    }
    assert!(expected.len() > 100, "{} track outputs", expected.len());

    // (name, value from the decoder, expected, tolerance)
    fn near(what: &str, got: f64, want: f64, tol: f64) {
        assert!(
            (got - want).abs() <= tol * 1.0001,
            "{what}: decoded {got}, track {want}"
        );
    }
    let check = |decoder: &str, items: &Value, cli: bool| -> bool {
        let g = |path: &[&str]| -> Option<&Value> {
            let mut v = items;
            for p in path {
                v = v.get(*p)?;
            }
            Some(v)
        };
        let f = |path: &[&str]| g(path).and_then(Value::as_f64).unwrap_or(f64::NAN);
        let (i040, i070): (&[&str], &[&str]) = if cli {
            (&["I040", "TrkN"], &["I070", "ToT"])
        } else {
            (&["040"], &["070"])
        };
        let n = g(i040).and_then(Value::as_u64).unwrap();
        let t = f(i070);
        let tse = if cli {
            g(&["I080", "TSE"])
        } else {
            g(&["080", "TSE"])
        };
        if tse.and_then(Value::as_u64) == Some(1) {
            return false; // the last message of a deleted track: not in the JSON lines
        }
        let Some(e) = expected.get(&key(n, t)) else {
            panic!("{decoder}: track {n} at {t}: no such output");
        };
        let ef = |k: &str| e[k].as_f64().unwrap();
        let name = |a: &str, b: &str| format!("{decoder} track {n} t {t}: {a}/{b}");
        let p = |cli_path: [&str; 2], lib_path: &[&str]| {
            if cli { f(&cli_path) } else { f(lib_path) }
        };
        near(&name("070", "ToT"), t, ef("t_s"), 1.0 / 128.0);
        let pos = |k: usize| e["position_m"][k].as_f64().unwrap();
        let vel = |k: usize| e["velocity_mps"][k].as_f64().unwrap();
        let lat_lsb = 180.0 / 2f64.powi(25);
        // (CLI path, libasterix path, expected, tolerance)
        for (cli_path, lib_path, want, tol) in [
            (["I105", "Lat"], ["105", "LAT"], ef("latitude_deg"), lat_lsb),
            (
                ["I105", "Lon"],
                ["105", "LON"],
                ef("longitude_deg"),
                lat_lsb,
            ),
            (["I100", "X"], ["100", "X"], pos(0), 0.5),
            (["I100", "Y"], ["100", "Y"], pos(1), 0.5),
            (["I185", "Vx"], ["185", "VX"], vel(0), 0.25),
            (["I185", "Vy"], ["185", "VY"], vel(1), 0.25),
        ] {
            near(
                &name(lib_path[0], cli_path[1]),
                p(cli_path, &lib_path),
                want,
                tol,
            );
        }
        if let Some(c) = e["mode_3a"].as_u64() {
            let got = if cli {
                g(&["I060", "Mode3A"])
            } else {
                g(&["060", "MODE3A"])
            };
            assert_eq!(
                got.and_then(Value::as_str),
                Some(format!("{c:04o}").as_str()),
                "{}",
                name("060", "Mode3A")
            );
        }
        if let Some(a) = e["address"].as_u64() {
            let got = if cli {
                g(&["I380", "ADR", "ADR"])
                    .and_then(Value::as_str)
                    .and_then(|s| u64::from_str_radix(s, 16).ok())
            } else {
                g(&["380", "ADR"]).and_then(Value::as_u64)
            };
            assert_eq!(got, Some(a), "{}", name("380", "ADR"));
        }
        if let Some(c) = e["callsign"].as_str() {
            let (id, tid) = if cli {
                (g(&["I380", "ID", "ACID"]), g(&["I245", "TId"]))
            } else {
                (g(&["380", "ID"]), g(&["245", "CHR"]))
            };
            assert_eq!(id.and_then(Value::as_str), Some(c), "{}", name("380", "ID"));
            assert_eq!(
                tid.and_then(Value::as_str),
                Some(c),
                "{}",
                name("245", "CHR")
            );
        }
        if let Some(h) = e["height_m"].as_f64() {
            // libasterix: FL; the CLI: feet
            let fl = if cli {
                f(&["I136", "MFL"]) / 100.0
            } else {
                f(&["136"])
            };
            near(&name("136", "MFL"), fl, h / 0.3048 / 100.0, 0.25);
        }
        let roc = if cli {
            f(&["I220", "RoC"])
        } else {
            f(&["220"])
        };
        near(
            &name("220", "RoC"),
            roc,
            ef("vertical_rate_mps") * 60.0 / 0.3048,
            6.25,
        );
        let trk = p(["I290", "TRK"], &["290", "TRK"]);
        let trk = if cli { f(&["I290", "TRK", "TRK"]) } else { trk };
        near(
            &name("290", "TRK"),
            trk,
            ef("t_s") - ef("last_update_s"),
            0.25,
        );
        let cov = e["covariance"].as_array().unwrap();
        let sx = cov[0].as_f64().unwrap().sqrt();
        let apc = if cli {
            f(&["I500", "APC", "APC_X"])
        } else {
            f(&["500", "APC", "X"])
        };
        near(&name("500", "APC X"), apc, sx.min(32_767.5), 0.5);
        let cnf = if cli {
            f(&["I080", "CNF"])
        } else {
            f(&["080", "CNF"])
        };
        assert_eq!(cnf, 0.0, "{}", name("080", "CNF"));
        true
    };

    let (cli, ini) = common::asterix_cli();
    let out = std::process::Command::new(cli)
        .arg("-d")
        .arg(ini)
        .arg("-j")
        .arg("-f")
        .arg(dir.join("tracks.ast"))
        .output()
        .unwrap();
    let mut n_cli = 0;
    for l in String::from_utf8_lossy(&out.stdout)
        .lines()
        .filter(|l| l.starts_with('{'))
    {
        let v: Value = serde_json::from_str(l).unwrap();
        n_cli += usize::from(check("asterix CLI", &v["CAT062"], true));
    }
    assert_eq!(n_cli, expected.len(), "CLI records compared");

    let python = common::venv("libasterix");
    let out = common::run_ok(
        std::process::Command::new(python)
            .arg(concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/tests/interop/libasterix_dump.py"
            ))
            .arg(dir.join("tracks.ast")),
    );
    let mut n_lib = 0;
    for l in String::from_utf8_lossy(&out.stdout).lines() {
        let v: Value = serde_json::from_str(l).unwrap();
        assert_eq!(v["cat"], 62);
        n_lib += usize::from(check("libasterix", &v["items"], false));
    }
    assert_eq!(n_lib, expected.len(), "libasterix records compared");
    eprintln!(
        "{} track outputs compared field by field in both decoders",
        expected.len()
    );
}

/// The thesis preset with the gross faults of `tests/faults.rs` (1 % plot jumps of 1 NM or
/// 1°, 0.1 % garbled Mode S addresses, 1 % duplicates, 0.1 % time stamps 30 s back, 1 %
/// zero ground speeds): the tracker leaves the jumps out (outliers), also those of Mode 3/A
/// plots outside their track's gate, and gives garbled addresses to the track of their code
/// and position, and restarts a young track at an outlier, so its corrected tracks stay
/// within 10 % of the clean feed's overall and 15 % for radar-only aircraft, one track per
/// aircraft (measured 2026-12-22, with EHS: 17.8 → 18.2 m, 32.8 → 33.5 m, 1.00; without the
/// young restart 33.9 m and 74.4 m; 2026-12-18, before EHS: 37.2 → 38.6 m, 64.0 → 66.4 m;
/// without the outlier rules 36.8 → 55.8 m, 63.5 → 111.6 m, 1.21).
#[test]
fn gross_faults_barely_move_the_tracks() {
    let dir = common::scratch("tracker-faults");
    let out = common::run_ok(std::process::Command::new(common::bin()).args([
        "simulate",
        "--scenario",
        "thesis",
        "--print-scenario",
    ]));
    let mut yaml = String::from_utf8(out.stdout).unwrap();
    for (k, v) in [
        ("plot_jump_probability", "0.01"),
        ("wrong_address_probability", "0.001"),
        ("duplicate_probability", "0.01"),
        ("time_back_probability", "0.001"),
        ("zero_ground_speed_probability", "0.01"),
    ] {
        let from = format!("{k}: 0.0\n");
        assert!(yaml.contains(&from), "{k} not in the printed scenario");
        yaml = yaml.replace(&from, &format!("{k}: {v}\n"));
    }
    let scenario = dir.join("faulty.yaml");
    std::fs::write(&scenario, yaml).unwrap();
    let score = |sim: &Path| -> serde_json::Value {
        let json = sim.join("eval.json");
        eval(sim, true, &["--json".as_ref(), json.as_os_str()]);
        common::read_json(&json)["tracks"]["corrected"].clone()
    };
    let clean = score(&common::simulate(&dir.join("clean"), "thesis"));
    let faulty_dir = dir.join("faulty");
    common::run_ok(
        std::process::Command::new(common::bin())
            .arg("simulate")
            .arg("--scenario")
            .arg(&scenario)
            .arg("--out")
            .arg(&faulty_dir),
    );
    let faulty = score(&faulty_dir);
    let rms =
        |v: &serde_json::Value, part: &str| v["score"][part]["rms_horizontal_m"].as_f64().unwrap();
    let (c, f) = (rms(&clean, "all"), rms(&faulty, "all"));
    let (cr, fr) = (rms(&clean, "radar_only"), rms(&faulty, "radar_only"));
    eprintln!("corrected tracks: all {c:.1} → {f:.1} m, radar-only {cr:.1} → {fr:.1} m");
    assert!(f < 1.1 * c, "all: {c:.1} → {f:.1} m");
    assert!(fr < 1.15 * cr, "radar-only: {cr:.1} → {fr:.1} m");
    let s = &faulty["score"];
    assert!(s["tracks_per_aircraft"].as_f64().unwrap() <= 1.02, "{s}");
    assert_eq!(s["false_tracks"], 0, "{s}");
    let stats = &faulty["stats"];
    assert!(stats["outliers"].as_u64().unwrap() > 100, "{stats}");
    assert!(stats["address_mismatch"].as_u64().unwrap() > 10, "{stats}");
}

/// The `fusion_tracker` node, fed over DDS (by `replay`, from a bag) exactly the corrected
/// streams that `survfuse eval`'s corrected tracker takes, puts out eval's tracks: the same
/// tracks at the same output instants, at the same positions and velocities to the LSBs of
/// CAT062 (I100 0.5 m, I185 0.25 m/s). The node and `eval` run one tracker; the node's merge
/// of its two topics restores ingest's order; and both take an instant by the time each
/// report is tracked at (a radar plot's clock-corrected time).
#[test]
fn the_tracker_node_puts_out_evals_tracks_from_the_same_corrected_streams() {
    use serde_json::Value;
    use survfuse::sim::{Scenario, Simulation};
    let root = common::scratch("tracker-node-eval");
    let dir = common::simulate(&root, "thesis");
    let jsonl = dir.join("tracks.jsonl");
    eval(&dir, true, &["--tracks-jsonl".as_ref(), jsonl.as_os_str()]);

    // the same feed's corrected streams, as a bag
    let scenario = Scenario::load("thesis").unwrap();
    let sim = Simulation::run(&scenario).unwrap();
    let mut o = survfuse::report::ReportOptions::for_plane(scenario.plane());
    o.sensors = sim.sensors();
    let bag = root.join("corrected");
    let written = survfuse::ros::corrected::write_corrected_bag(
        &bag,
        sim.datagrams.iter().map(|d| d.bytes.as_slice()),
        o,
        survfuse::time::parse_date(&scenario.date).unwrap(),
    )
    .unwrap();
    assert_eq!(written.messages, 82_169);

    // replay → fusion_tracker, two processes on DDS (loopback)
    let cat062 = root.join("node-tracks.ast");
    let common_params = format!(
        "        - {{name: reference_lat_deg, value: {}}}\n        - {{name: reference_lon_deg, value: {}}}\n        - {{name: date, value: \"{}\"}}\n        - {{name: domain_id, value: {}}}\n",
        scenario.system_reference.lat_deg,
        scenario.system_reference.lon_deg,
        scenario.date,
        common::domain(
            "tracker::the_tracker_node_puts_out_evals_tracks_from_the_same_corrected_streams"
        )
    );
    let launch = root.join("launch.yaml");
    std::fs::write(
        &launch,
        format!(
            "launch:\n  - node:\n      pkg: survfuse\n      exec: replay\n      param:\n{common_params}        - {{name: bag, value: \"{}\"}}\n        - {{name: rate, value: max}}\n  - node:\n      pkg: survfuse\n      exec: fusion_tracker\n      param:\n{common_params}        - {{name: end_after, value: [replay]}}\n        - {{name: cat062_file, value: \"{}\"}}\n",
            bag.display(),
            cat062.display()
        ),
    )
    .unwrap();
    let out = common::run_ok(
        std::process::Command::new(common::bin())
            .arg("launch")
            .arg(&launch),
    );
    let log =
        String::from_utf8_lossy(&out.stderr).into_owned() + &String::from_utf8_lossy(&out.stdout);
    assert!(
        log.contains("fusion_tracker: finished: 82169 reports"),
        "{log}"
    );

    // eval's tracks by (number, instant)
    let key = |n: u64, t: f64| (n, (t * 128.0).round() as i64);
    let mut expected = std::collections::BTreeMap::new();
    for l in std::fs::read_to_string(&jsonl).unwrap().lines() {
        let v: Value = serde_json::from_str(l).unwrap();
        expected.insert(
            key(v["number"].as_u64().unwrap(), v["t_s"].as_f64().unwrap()),
            v,
        );
    }
    assert!(expected.len() > 50_000, "{} track outputs", expected.len());
    // the node's, read back
    let decoded = common::run_ok(
        std::process::Command::new(common::bin())
            .arg("decode")
            .arg(&cat062),
    );
    let mut seen = std::collections::BTreeSet::new();
    for l in String::from_utf8_lossy(&decoded.stdout).lines() {
        let v: Value = serde_json::from_str(l).unwrap();
        // I080's first extension: SIM TSE TSB FPC AFF STP KOS FX — the last record of a
        // deleted track (TSE) is not an output of the JSON lines
        let i080 = v["I080"]["raw_hex"].as_str().unwrap();
        if i080.len() >= 4 && u8::from_str_radix(&i080[2..4], 16).unwrap() & 0x40 != 0 {
            continue;
        }
        let n = v["I040"]["track_number"].as_u64().unwrap();
        let t = v["I070"]["time_of_day_s"].as_f64().unwrap();
        let e = expected
            .get(&key(n, t))
            .unwrap_or_else(|| panic!("the node's track {n} at {t}: not in eval's output"));
        let f = |v: &Value| v.as_f64().unwrap();
        let near = |what: &str, got: f64, want: f64, lsb: f64| {
            assert!(
                (got - want).abs() <= lsb / 2.0 + 1e-9,
                "track {n} at {t}: {what} {got} from the node, {want} from eval"
            );
        };
        near("x", f(&v["I100"]["x_m"]), f(&e["position_m"][0]), 0.5);
        near("y", f(&v["I100"]["y_m"]), f(&e["position_m"][1]), 0.5);
        near(
            "vx",
            f(&v["I185"]["vx_mps"]),
            f(&e["velocity_mps"][0]),
            0.25,
        );
        near(
            "vy",
            f(&v["I185"]["vy_mps"]),
            f(&e["velocity_mps"][1]),
            0.25,
        );
        assert!(seen.insert(key(n, t)), "track {n} at {t} twice");
    }
    let missing: Vec<_> = expected
        .keys()
        .filter(|k| !seen.contains(*k))
        .take(5)
        .collect();
    assert!(
        missing.is_empty(),
        "eval's outputs the node did not put out: {missing:?}"
    );
}
