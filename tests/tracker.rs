//! The system tracker against simulated truth, through `survfuse eval` as a user runs it:
//! the thesis preset, tracks scored with corrections and without.

mod common;

#[test]
fn thesis_tracks_with_and_without_corrections() {
    let dir = common::scratch("tracker-thesis");
    let ok = std::process::Command::new(common::bin())
        .args(["simulate", "--scenario", "thesis", "--out"])
        .arg(&dir)
        .status()
        .unwrap();
    assert!(ok.success());
    let out = std::process::Command::new(common::bin())
        .args(["eval", "--input"])
        .arg(dir.join("asterix.ast"))
        .arg("--truth")
        .arg(dir.join("truth.jsonl"))
        .arg("--sensors")
        .arg(dir.join("sensors.json"))
        .arg("--json")
        .arg(dir.join("eval.json"))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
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
}
