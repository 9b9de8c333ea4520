//! `survfuse bench --json`: the figures as one JSON document whose numbers agree with the
//! work each figure says it did.

mod common;

use std::process::Command;

#[test]
fn bench_json_gives_every_figure_with_a_value_that_agrees_with_its_work() {
    let out = common::run_ok(Command::new(common::bin()).args([
        "bench",
        "decode",
        "chain",
        "bag",
        "--json",
        "--min-seconds",
        "0.05",
    ]));
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout)
        .unwrap_or_else(|e| panic!("not JSON ({e}): {}", String::from_utf8_lossy(&out.stdout)));
    assert_eq!(doc["scenario"], "thesis");
    assert_eq!(doc["datagrams"], 15026);
    assert_eq!(doc["lost_data"], false);
    assert!(doc["machine"].as_str().is_some_and(|m| m.contains("cores")));
    let figures = doc["figures"].as_array().expect("figures");
    let names: Vec<&str> = figures
        .iter()
        .map(|f| f["figure"].as_str().unwrap())
        .collect();
    assert_eq!(
        names,
        [
            "decode (typed, in memory)",
            "offline chain (decode → references)",
            "bag: record (serialize + zstd MCAP)",
            "bag: read back",
        ]
    );
    // each rate is the count its work names over its time
    for (f, unit) in figures
        .iter()
        .zip(["records/s", "reports/s", "messages/s", "messages/s"])
    {
        assert_eq!(f["unit"], unit, "{f}");
        let seconds = f["seconds"].as_f64().unwrap();
        let value = f["value"].as_f64().unwrap();
        let count: f64 = f["work"]
            .as_str()
            .unwrap()
            .split(' ')
            .next()
            .and_then(|n| n.parse().ok())
            .unwrap_or_else(|| panic!("no count in {f}"));
        assert!(seconds > 0.0 && value.is_finite(), "{f}");
        assert!(
            (value - count / seconds).abs() <= 1e-9 * value,
            "{value} ≠ {count} / {seconds}: {f}"
        );
    }
    assert_eq!(
        figures[0]["work"].as_str().unwrap().split(' ').next(),
        Some("83370")
    );
    assert_eq!(
        figures[1]["work"].as_str().unwrap().split(' ').next(),
        Some("82169")
    );
}
