//! Rerun output: `survfuse viz` writes the .rrd of the `smoke` scenario; the Python
//! rerun-sdk of the Rust crate's version (a venv the test makes) verifies it, finds the
//! recording and its blueprint, the expected entity paths with one row per plot, ADS-B
//! report and final reference point (counted against the simulator's manifest and the
//! corrector's results), and reads the UL estimates back equal to the results.

#![cfg(feature = "rerun")]

mod common;

use std::collections::BTreeMap;
use std::process::Command;

use serde_json::Value;

/// What the independent reader (`tests/interop/viz_peer.py`, the Python rerun-sdk) finds
/// in `rrd`.
fn viz_peer(rrd: &std::path::Path) -> Value {
    let peer = Command::new(common::venv("rerun"))
        .arg(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/tests/interop/viz_peer.py"
        ))
        .arg(rrd)
        // no usage analytics from Rerun's tools
        .env("CI", "1")
        .current_dir("/")
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&peer.stdout);
    assert!(
        peer.status.success(),
        "{text}\n{}",
        String::from_utf8_lossy(&peer.stderr)
    );
    serde_json::from_str(text.trim()).unwrap()
}

#[test]
fn the_smoke_rrd_holds_every_report_plot_and_reference_point() {
    let dir = common::scratch("viz-smoke");
    let sim = common::simulate(&dir, "smoke");
    let rrd = dir.join("smoke.rrd");
    let results = dir.join("results.json");
    let params = concat!(env!("CARGO_MANIFEST_DIR"), "/launch_cfg/params/smoke.yaml");
    let out = Command::new(common::bin())
        .arg("viz")
        .arg(sim.join("asterix.ast"))
        .arg("--rrd")
        .arg(&rrd)
        .arg("--results")
        .arg(&results)
        .args(["--params", params])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{err}");
    assert!(
        err.contains("truth: "),
        "the truth beside the input is used:\n{err}"
    );

    let v = viz_peer(&rrd);
    assert_eq!(v["verify"], true);
    assert_eq!(v["recordings"], serde_json::json!(["survfuse"]));
    assert_eq!(
        v["blueprints"],
        serde_json::json!(["survfuse"]),
        "the default blueprint travels with the recording"
    );
    let rows: BTreeMap<String, u64> = v["rows"]
        .as_object()
        .unwrap()
        .iter()
        .map(|(k, n)| (k.clone(), n.as_u64().unwrap()))
        .collect();
    let sum = |f: &dyn Fn(&str) -> bool| -> u64 {
        rows.iter().filter(|(k, _)| f(k)).map(|(_, n)| *n).sum()
    };

    // what the simulator says it wrote
    let manifest = common::read_json(&sim.join("manifest.json"));
    let plots = manifest["counts"]["radar_reports"].as_u64().unwrap();
    let adsb = manifest["counts"]["adsb_reports"].as_u64().unwrap();
    assert!(plots > 500 && adsb > 1000, "{manifest}");
    for layer in ["world", "plane"] {
        let p = sum(&|k| k.starts_with(&format!("/{layer}/radar/")) && k.ends_with("/plots"));
        assert_eq!(p, plots, "{layer}: one row per radar plot");
        let a = sum(&|k| k.starts_with(&format!("/{layer}/aircraft/")) && k.ends_with("/adsb"));
        assert_eq!(a, adsb, "{layer}: one row per ADS-B report");
    }
    for radar in ["20_1", "20_2"] {
        assert!(
            rows.contains_key(&format!("/world/radar/{radar}/plots")),
            "{radar}: {rows:?}"
        );
    }

    // reference points, per model and variant, as the corrector counted them
    let r = common::read_results(&results);
    let mut want: BTreeMap<String, u64> = BTreeMap::new();
    for (kind, d) in &r.references.as_ref().unwrap().digest {
        let name = kind.to_string().replace("_smoothed", "_rts");
        want.insert(name, d.points);
    }
    assert_eq!(want.len(), 4, "{want:?}");
    for (name, n) in &want {
        let got = sum(&|k| {
            k.starts_with("/world/aircraft/") && k.ends_with(&format!("/reference/{name}"))
        });
        assert_eq!(got, *n, "reference points {name}");
        assert!(*n > 100, "{name}: {n}");
    }
    // truth, the time series and the table
    assert!(sum(&|k| k.ends_with("/truth") && k.starts_with("/world/aircraft/")) > 1000);
    for term in [
        "range_bias_m",
        "range_gain",
        "azimuth_bias_rad",
        "eccentricity_sin_rad",
        "eccentricity_cos_rad",
        "time_offset_s",
    ] {
        for radar in ["20_1", "20_2"] {
            for suffix in ["", "/plus_sigma", "/minus_sigma", "/truth"] {
                let k = format!("/bias/{term}/{radar}{suffix}");
                assert!(rows.get(&k).is_some_and(|n| *n > 0), "{k}");
            }
        }
    }
    assert!(rows.get("/aircraft").is_some_and(|n| *n > 0));
    assert!(sum(&|k| k.starts_with("/errors/along_track/")) > 100);

    // the final UL of every aircraft, read back through the catalog server
    let lat = v["latency"].as_object().unwrap();
    let finals = &r.latency;
    assert!(!finals.is_empty());
    for l in finals {
        let id = l.target.to_string().to_ascii_lowercase();
        let got = lat
            .get(&format!("/latency/{id}"))
            .and_then(Value::as_f64)
            .unwrap_or_else(|| panic!("no UL series for {id}: {lat:?}"));
        let want_ms = l.latency_s * 1e3;
        assert!(
            (got - want_ms).abs() < 1e-9 * want_ms.abs().max(1.0),
            "{id}: {got} ms vs {want_ms} ms"
        );
    }
}

#[test]
fn the_demo_runs_the_nodes_over_dds_and_agrees_with_eval() {
    let dir = common::scratch("demo-smoke");
    let out = Command::new(common::bin())
        .args(["demo", "--scenario", "smoke", "--domain-id"])
        .arg(
            common::domain("viz::the_demo_runs_the_nodes_over_dds_and_agrees_with_eval")
                .to_string(),
        )
        .arg("--out")
        .arg(&dir)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{text}\n{err}");
    for n in [
        "recorder",
        "viz",
        "asterix_ingest",
        "track_association",
        "radar_bias_estimator",
        "adsb_latency_corrector",
        "fusion_tracker",
    ] {
        assert!(err.contains(&format!("/{n}: ")), "{n}:\n{err}");
    }
    assert!(
        text.contains("The nodes' results (biases of 2 radars, UL of 6 aircraft"),
        "{text}"
    );
    // the tables are those of `survfuse eval` on the same feed
    let eval = Command::new(common::bin())
        .arg("eval")
        .arg("--input")
        .arg(dir.join("sim/asterix.ast"))
        .arg("--truth")
        .arg(dir.join("sim/truth.jsonl"))
        .arg("--sensors")
        .arg(dir.join("sim/sensors.json"))
        .output()
        .unwrap();
    assert!(eval.status.success());
    let eval_text = String::from_utf8_lossy(&eval.stdout);
    let tables = |t: &str| -> String {
        t.lines()
            .skip_while(|l| !l.starts_with("1. Radar biases"))
            .take_while(|l| !l.starts_with("Verdict"))
            // the one line that is a timing, not a result
            .filter(|l| !l.contains("cost per report"))
            .collect::<Vec<_>>()
            .join("\n")
    };
    assert!(!tables(&eval_text).is_empty());
    assert_eq!(tables(&text), tables(&eval_text));
    for f in [
        "bag/metadata.yaml",
        "survfuse.rrd",
        "results.json",
        "plots/turn_closeup.png",
    ] {
        assert!(dir.join(f).exists(), "{f}");
    }
    // the tracker node's system tracks: every report taken, CAT062 that decodes
    let t = common::read_results(&dir.join("tracks.json"))
        .tracks
        .unwrap();
    let eval = common::read_results(&dir.join("eval.json"));
    assert_eq!(t.corrected.stats.reports, eval.counts.unwrap().reports);
    assert_eq!(t.corrected.stats.too_late, 0, "{t:?}");
    let records = t.cat062.unwrap().records;
    assert!(records > 1000, "{t:?}");
    let dec = Command::new(common::bin())
        .args(["decode", "--format", "summary"])
        .arg(dir.join("tracks.ast"))
        .output()
        .unwrap();
    assert!(dec.status.success());
    let summary = String::from_utf8_lossy(&dec.stdout);
    assert!(
        summary.contains(&format!("CAT062: {records} records")),
        "{summary}"
    );
    // the .rrd has the tracks as a layer, on the map and on the plane, and as a table
    let v = viz_peer(&dir.join("survfuse.rrd"));
    let rows = v["rows"].as_object().unwrap();
    for layer in ["world", "plane"] {
        let n: u64 = rows
            .iter()
            .filter(|(k, _)| k.starts_with(&format!("/{layer}/aircraft/")) && k.ends_with("/track"))
            .map(|(_, n)| n.as_u64().unwrap())
            .sum();
        assert!(n > 100, "{layer}: {n} track points");
    }
    // its last table: one line per track the tracker still held, each a CAT062 track
    let table = v["tracks_table"]
        .as_str()
        .unwrap_or_else(|| panic!("no tracks table: {v}"));
    let numbers: Vec<u64> = table
        .lines()
        .skip(2)
        .map(|l| {
            l.trim_matches('|')
                .split('|')
                .next()
                .unwrap()
                .trim()
                .parse()
                .unwrap()
        })
        .collect();
    assert!(!numbers.is_empty(), "{table}");
    let decoded = Command::new(common::bin())
        .arg("decode")
        .arg(dir.join("tracks.ast"))
        .output()
        .unwrap();
    let in_cat062: std::collections::BTreeSet<u64> = String::from_utf8_lossy(&decoded.stdout)
        .lines()
        .filter_map(|l| serde_json::from_str::<Value>(l).ok())
        .filter_map(|r| r["I040"]["track_number"].as_u64())
        .collect();
    for n in &numbers {
        assert!(
            in_cat062.contains(n),
            "track {n} of the table not in the CAT062:\n{table}"
        );
    }
}
