//! The examples (`crates/*/examples`, docs/src/examples.md) run on real inputs and print
//! what the rest of survfuse says about the same input: the decoder's counts are
//! `survfuse decode`'s, the estimates are near the simulated truth, the DDS subscriber gets
//! the corrected reports of a launched node set, the bag reader's counts are the bag's
//! metadata, and the Rerun example's .rrd reads back with the rows it logged.
//!
//! The example binaries are those next to this test's (`<target>/<profile>/examples`):
//! `cargo test` builds them; when this test is run alone (`cargo test --test examples`),
//! which builds no example, it builds them first with the same cargo and profile (fresh
//! ones are not rebuilt).

mod common;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;
use std::time::Duration;

/// `<target>/<profile>/examples/<name>`, built if need be.
fn example(name: &str) -> PathBuf {
    static BUILT: OnceLock<Result<PathBuf, String>> = OnceLock::new();
    let dir = BUILT.get_or_init(|| {
        let exe = std::env::current_exe().map_err(|e| e.to_string())?;
        // <target>/<profile>/deps/examples-<hash>
        let profile_dir = exe
            .parent()
            .and_then(Path::parent)
            .ok_or("no profile dir")?;
        let target = profile_dir.parent().ok_or("no target dir")?;
        let profile = profile_dir
            .file_name()
            .ok_or("no profile")?
            .to_string_lossy();
        let mut cmd = Command::new(env!("CARGO"));
        cmd.args(["build", "--offline", "--workspace", "--examples"])
            .arg("--manifest-path")
            .arg(concat!(env!("CARGO_MANIFEST_DIR"), "/Cargo.toml"))
            .env("CARGO_TARGET_DIR", target);
        match &*profile {
            "debug" => {}
            "release" => {
                cmd.arg("--release");
            }
            p => {
                cmd.args(["--profile", p]);
            }
        }
        let out = cmd.output().map_err(|e| format!("cargo: {e}"))?;
        if !out.status.success() {
            return Err(format!(
                "building the examples failed:\n{}",
                String::from_utf8_lossy(&out.stderr)
            ));
        }
        Ok(profile_dir.join("examples"))
    });
    match dir {
        Ok(d) => d.join(name),
        Err(e) => panic!("{e}"),
    }
}

fn stdout_of(cmd: &mut Command) -> String {
    String::from_utf8(common::run_ok(cmd).stdout).unwrap()
}

/// `CATnnn: N records` lines of a decode summary.
fn records_by_category(text: &str) -> BTreeMap<String, u64> {
    text.lines()
        .filter_map(|l| {
            let (cat, rest) = l.trim().split_once(": ")?;
            let n = rest.strip_suffix(" records")?;
            Some((cat.to_string(), n.parse().ok()?))
        })
        .filter(|(c, _)| c.starts_with("CAT"))
        .collect()
}

/// Asserts that `address`, read from `line`, is an aircraft of the scenario.
fn assert_one_of(addresses: &[String], address: &str, line: &str) {
    assert!(
        addresses.iter().any(|a| a == address),
        "{line}: not in {addresses:?}"
    );
}

/// The smoke scenario's Mode S addresses, upper-case hex, from its truth file.
fn smoke_addresses(sim: &Path) -> Vec<String> {
    let truth = survfuse::sim::truth::Truth::load(&sim.join("truth.jsonl")).unwrap();
    truth
        .aircraft
        .iter()
        .filter_map(|a| a.address.map(|x| format!("{x:06X}")))
        .collect()
}

#[test]
fn the_decode_example_counts_what_survfuse_decode_counts() {
    let dir = common::scratch("examples-decode");
    let sim = common::simulate(&dir, "smoke");
    let addresses = smoke_addresses(&sim);
    for file in ["asterix.pcap", "asterix.ast"] {
        let input = sim.join(file);
        let ours = stdout_of(Command::new(example("decode")).arg(&input));
        let cli = stdout_of(
            Command::new(common::bin())
                .args(["decode", "--format", "summary"])
                .arg(&input),
        );
        let (a, b) = (records_by_category(&ours), records_by_category(&cli));
        assert!(
            a.contains_key("CAT021") && a.contains_key("CAT048"),
            "{ours}"
        );
        assert_eq!(a, b, "example:\n{ours}\nsurvfuse decode:\n{cli}");
        let total: u64 = b.values().sum();
        assert!(ours.contains(&format!("total: {total} records")), "{ours}");
        // the decoded fields: every CAT021 line names an aircraft of the scenario
        let shown: Vec<&str> = ours.lines().filter(|l| l.starts_with("CAT021 ")).collect();
        assert!(!shown.is_empty(), "{ours}");
        for l in shown {
            let addr = l
                .split("address ")
                .nth(1)
                .unwrap()
                .split(',')
                .next()
                .unwrap();
            assert_one_of(&addresses, addr, l);
        }
    }
}

#[test]
fn the_estimate_example_finds_the_simulated_biases_and_latencies() {
    use survfuse::estimate::bias::BiasTerm;
    // the thesis scenario (an hour, 48 aircraft, two radars): enough straight flight for
    // biases of a few metres (the six aircraft of `smoke` leave σ of the range bias at 90 m)
    let dir = common::scratch("examples-estimate");
    let sim = common::simulate(&dir, "thesis");
    let json = dir.join("results.json");
    let text = stdout_of(
        Command::new(example("estimate"))
            .arg(sim.join("asterix.pcap"))
            .arg("--sensors")
            .arg(sim.join("sensors.json"))
            .arg("--truth")
            .arg(sim.join("truth.jsonl"))
            .arg("--json")
            .arg(&json),
    );
    let results = common::read_results(&json);
    let truth = survfuse::sim::truth::Truth::load(&sim.join("truth.jsonl")).unwrap();
    let biases = results.radar_bias.as_ref().expect("radar biases");
    assert_eq!(biases.radars.len(), truth.radars.len(), "{text}");
    for r in &truth.radars {
        let est = biases
            .radar(r.id())
            .unwrap_or_else(|| panic!("{}: {text}", r.id()));
        assert!(
            est.trajectories >= 3,
            "{}: {} trajectories",
            r.id(),
            est.trajectories
        );
        // the truth the results carry is the file's (time offsets: relative to the mean)
        let range = est.term(BiasTerm::RangeBias).unwrap();
        assert_eq!(range.truth, Some(r.bias.terms()[0]));
        for t in &est.terms {
            let err = t.estimate - t.truth.unwrap();
            assert!(
                err.abs() <= 3.5 * t.sigma,
                "{} {:?}: {} vs truth {} (σ {})\n{text}",
                r.id(),
                t.term,
                t.estimate,
                t.truth.unwrap(),
                t.sigma
            );
        }
        assert!(
            (range.estimate - range.truth.unwrap()).abs() < 5.0,
            "{text}"
        );
        let time = est.term(BiasTerm::TimeOffset).unwrap();
        assert!(
            (time.estimate - time.truth.unwrap()).abs() < 0.020,
            "{text}"
        );
    }
    // the ADS-B aircraft have their UL, near the truth
    assert!(results.latency.len() >= 30, "{text}");
    let rms = (results
        .latency
        .iter()
        .map(|l| l.error_s.unwrap().powi(2))
        .sum::<f64>()
        / results.latency.len() as f64)
        .sqrt();
    assert!(rms < 0.025, "UL error RMS {rms} s\n{text}");
    for l in &results.latency {
        let err = l.error_s.expect("truth of the UL");
        assert!(
            err.abs() <= 3.5 * l.sigma_s,
            "{}: UL {} s, truth {:?}, σ {}\n{text}",
            l.target,
            l.latency_s,
            l.truth_s,
            l.sigma_s
        );
    }
    assert!(text.contains("UL "), "{text}");
}

#[test]
fn the_subscriber_example_gets_the_corrected_reports_of_a_launched_node_set() {
    let dir = common::scratch("examples-subscribe");
    let sim = common::simulate(&dir, "smoke");
    let domain = common::domain(
        "examples::the_subscriber_example_gets_the_corrected_reports_of_a_launched_node_set",
    );
    let mut listener = common::spawn_drained(
        Command::new(example("subscribe_corrected"))
            .env("ROS_DOMAIN_ID", domain.to_string())
            .args(["--idle-s", "15", "--wait-s", "200"]),
    );
    assert!(
        listener.wait_for_stdout("ready", Duration::from_secs(60)),
        "the example did not start"
    );
    let params = concat!(env!("CARGO_MANIFEST_DIR"), "/launch_cfg/params/smoke.yaml");
    let mut launch = String::from("launch:\n");
    for exec in [
        "asterix_ingest",
        "track_association",
        "radar_bias_estimator",
        "adsb_latency_corrector",
    ] {
        launch += &format!(
            "  - node:\n      pkg: survfuse\n      exec: {exec}\n      param:\n        - {{from: \"{params}\"}}\n        - {{name: domain_id, value: {domain}}}\n"
        );
        if exec == "asterix_ingest" {
            launch += &format!(
                "        - {{name: input, value: \"{}\"}}\n",
                sim.join("asterix.pcap").display()
            );
        }
    }
    let file = dir.join("launch.yaml");
    std::fs::write(&file, launch).unwrap();
    let run = common::spawn_drained(Command::new(common::bin()).arg("launch").arg(&file))
        .wait_for(Duration::from_secs(150));
    let run = match run {
        Ok(o) => o,
        Err(o) => panic!("launch timed out: {}", String::from_utf8_lossy(&o.stderr)),
    };
    let launched = String::from_utf8_lossy(&run.stderr).to_string();
    assert_eq!(run.status.code(), Some(0), "{launched}");
    let heard = match listener.wait_for(Duration::from_secs(60)) {
        Ok(o) => o,
        Err(o) => panic!(
            "the example did not end: {}",
            String::from_utf8_lossy(&o.stderr)
        ),
    };
    let out = String::from_utf8_lossy(&heard.stdout).to_string();
    assert!(
        heard.status.success(),
        "{out}\n{}",
        String::from_utf8_lossy(&heard.stderr)
    );
    // every CAT021 report of the feed, corrected, from every aircraft of the scenario
    let cat021 = records_by_category(&stdout_of(
        Command::new(common::bin())
            .args(["decode", "--format", "summary"])
            .arg(sim.join("asterix.pcap")),
    ))["CAT021"];
    eprintln!("{out}the feed: {cat021} CAT021 records");
    let line = out
        .lines()
        .find(|l| l.starts_with("received "))
        .expect(&out);
    let n: u64 = line.split(' ').nth(1).unwrap().parse().unwrap();
    assert!(
        n > 0 && n <= cat021,
        "{line}: the feed has {cat021} CAT021 records"
    );
    assert!(
        n * 10 >= cat021 * 9,
        "{line}: of {cat021} CAT021 records\n{launched}"
    );
    // the six aircraft of the scenario, each with ADS-B
    let addresses = smoke_addresses(&sim);
    let heard: Vec<&str> = out
        .lines()
        .filter_map(|l| l.strip_prefix("aircraft ")?.get(..6))
        .collect();
    assert_eq!(heard.len(), addresses.len(), "{out}");
    for a in heard {
        assert_one_of(&addresses, a, a);
    }
}

#[test]
fn the_bag_example_reads_the_counts_of_the_bags_metadata() {
    let dir = common::scratch("examples-bag");
    let sim = common::simulate(&dir, "smoke");
    let bag = dir.join("bag");
    common::run_ok(
        Command::new(common::bin())
            .arg("record")
            .arg(sim.join("asterix.pcap"))
            .arg("--out")
            .arg(&bag)
            .arg("--params")
            .arg(concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/launch_cfg/params/smoke.yaml"
            )),
    );
    let out = stdout_of(Command::new(example("read_bag")).arg(&bag));
    let meta: serde_yaml_ng::Value =
        serde_yaml_ng::from_str(&std::fs::read_to_string(bag.join("metadata.yaml")).unwrap())
            .unwrap();
    let mut expected = BTreeMap::new();
    for t in meta["rosbag2_bagfile_information"]["topics_with_message_count"]
        .as_sequence()
        .unwrap()
    {
        let n = t["message_count"].as_u64().unwrap();
        if n > 0 {
            let name = t["topic_metadata"]["name"].as_str().unwrap().to_string();
            expected.insert(name, n);
        }
    }
    let got: BTreeMap<String, u64> = out
        .lines()
        .filter(|l| l.starts_with("  /"))
        .map(|l| {
            let f: Vec<&str> = l.split_whitespace().collect();
            (f[0].to_string(), f[f.len() - 1].parse().unwrap())
        })
        .collect();
    assert!(expected.len() >= 10, "{expected:?}");
    assert_eq!(got, expected, "{out}");
    // the decoded UL estimate: one of the scenario's aircraft, a plausible latency
    let addresses = smoke_addresses(&sim);
    let target = out
        .lines()
        .find_map(|l| l.trim().strip_prefix("target: \""))
        .expect(&out)
        .trim_end_matches("\",");
    assert!(addresses.iter().any(|a| a == target), "{target}: {out}");
    let latency: f64 = out
        .lines()
        .find_map(|l| l.trim().strip_prefix("latency_s: "))
        .expect(&out)
        .trim_end_matches(',')
        .parse()
        .unwrap();
    assert!((-1.0..=3.0).contains(&latency), "UL {latency} s");
}

#[cfg(feature = "rerun")]
#[test]
fn the_rerun_example_writes_an_rrd_that_reads_back_with_its_rows() {
    use re_sdk::external::re_log_encoding::DecoderApp;
    use re_sdk::log::{Chunk, LogMsg};
    let dir = common::scratch("examples-rerun");
    let rrd = dir.join("mine.rrd");
    let out = stdout_of(Command::new(example("log_rerun")).arg(&rrd));
    assert!(
        out.contains("logged 600 ADS-B reports and 10 UL estimates"),
        "{out}"
    );
    let file = std::io::BufReader::new(std::fs::File::open(&rrd).unwrap());
    let mut rows: BTreeMap<String, usize> = BTreeMap::new();
    let mut apps = Vec::new();
    for msg in DecoderApp::decode_eager(file).unwrap() {
        match msg.unwrap() {
            LogMsg::ArrowMsg(store, m) if store.is_recording() => {
                let chunk = Chunk::from_arrow_msg(&m).unwrap();
                // the rows on the timeline, not the static style of each layer
                if chunk.is_static() {
                    continue;
                }
                let path = chunk.entity_path().to_string();
                *rows
                    .entry(path.trim_start_matches('/').to_string())
                    .or_default() += chunk.num_rows();
            }
            LogMsg::SetStoreInfo(info) => apps.push(info.info.application_id().to_string()),
            _ => {}
        }
    }
    assert!(apps.iter().any(|a| a == "survfuse"), "{apps:?}");
    for (path, n) in [
        ("world/aircraft/3c65a1/adsb", 600),
        ("plane/aircraft/3c65a1/adsb", 600),
        ("latency/3c65a1", 10),
    ] {
        assert_eq!(rows.get(path).copied(), Some(n), "{path}: {rows:#?}");
    }
}
