//! rosbag2 MCAP bags: independent readers (the Python `rosbags` and `mcap` packages) read our
//! bags with the values we wrote; we read a bag `rosbags` wrote; a recording replayed through
//! the nodes gives the results of the direct run; a recorder killed with SIGKILL leaves a bag
//! whose complete chunks come back; bad files get clear errors.

mod common;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use serde_json::Value;

fn survfuse(args: &[&str]) -> std::process::Output {
    Command::new(common::bin()).args(args).output().unwrap()
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn peer(args: &[&str]) -> String {
    let py = common::venv("rosbags");
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/interop/bag_peer.py");
    let out = common::run_ok(Command::new(py).arg(script).args(args).current_dir("/"));
    String::from_utf8(out.stdout).unwrap()
}

fn msg_dir() -> &'static str {
    concat!(env!("CARGO_MANIFEST_DIR"), "/msg")
}

fn params(name: &str) -> String {
    format!(
        "{}/launch_cfg/params/{name}.yaml",
        env!("CARGO_MANIFEST_DIR")
    )
}

/// `survfuse record` of the smoke scenario's pipeline into `dir/bag`.
fn record_smoke(dir: &Path) -> (PathBuf, PathBuf) {
    let sim = common::simulate(dir, "smoke");
    let bag = dir.join("bag");
    let out = survfuse(&[
        "record",
        s(&sim.join("asterix.pcap")),
        "--out",
        s(&bag),
        "--params",
        &params("smoke"),
    ]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    (sim, bag)
}

/// Messages per topic, each canonical JSON, sorted (readers may order equal times
/// differently).
fn by_topic(lines: &str) -> BTreeMap<String, Vec<String>> {
    let mut m: BTreeMap<String, Vec<String>> = BTreeMap::new();
    for l in lines.lines() {
        let v: Value = serde_json::from_str(l).unwrap();
        if v.get("summary").is_some() {
            continue;
        }
        let topic = v["topic"].as_str().unwrap().to_string();
        m.entry(topic)
            .or_default()
            .push(serde_json::to_string(&v["message"]).unwrap());
    }
    for v in m.values_mut() {
        v.sort();
    }
    m
}

#[test]
fn rosbags_and_mcap_read_our_bag_with_the_values_we_wrote() {
    let dir = common::scratch("bag-peers");
    let (_, bag) = record_smoke(&dir);
    // the bag carries the plane and the date it was made with, for replay and viz
    let meta: serde_yaml_ng::Value =
        serde_yaml_ng::from_str(&std::fs::read_to_string(bag.join("metadata.yaml")).unwrap())
            .unwrap();
    let custom = &meta["rosbag2_bagfile_information"]["custom_data"];
    assert_eq!(
        custom["survfuse.reference_lat_deg"].as_str(),
        Some("44.500000000")
    );
    assert_eq!(
        custom["survfuse.reference_lon_deg"].as_str(),
        Some("5.000000000")
    );
    assert_eq!(custom["survfuse.date"].as_str(), Some("2026-03-02"));
    let theirs = peer(&["rosbags", s(&bag), msg_dir()]);
    let summary: Value = serde_json::from_str(theirs.lines().last().unwrap()).unwrap();
    let summary = &summary["summary"];
    // counts: what rosbags deserialized = metadata.yaml = what we say we wrote
    assert_eq!(summary["counts"], summary["metadata_counts"]);
    let ours = survfuse(&["bag", "dump", s(&bag)]);
    assert_eq!(ours.status.code(), Some(0));
    let ours = String::from_utf8(ours.stdout).unwrap();
    let (a, b) = (by_topic(&theirs), by_topic(&ours));
    // every topic but the system tracks (`record` runs no tracker), with the standard ones
    assert_eq!(a.len(), 14, "every survfuse topic: {:?}", a.keys());
    for t in [
        "/surveillance/markers",
        "/surveillance/adsb/fix",
        "/surveillance/traffic",
    ] {
        assert!(!a[t].is_empty(), "nothing on {t}");
    }
    for (topic, msgs) in &a {
        assert_eq!(
            summary["counts"][topic].as_u64().unwrap() as usize,
            msgs.len()
        );
        let mine = &b[topic];
        assert_eq!(msgs.len(), mine.len(), "{topic}");
        for (x, y) in msgs.iter().zip(mine) {
            let (x, y): (Value, Value) = (
                serde_json::from_str(x).unwrap(),
                serde_json::from_str(y).unwrap(),
            );
            let mut d = Vec::new();
            common::same_json(topic, &x, &y, &mut d);
            assert!(d.is_empty(), "{topic}: {:?}", &d[..d.len().min(5)]);
        }
    }
    // spot checks against the simulation: 1291 datagrams, reports of both kinds
    assert_eq!(a["/asterix/packets"].len(), 1291);
    assert!(a["/surveillance/radar/plots"].len() > 500);
    // the type hashes we wrote are the ones rosbags computes from the definitions
    for (topic, h) in summary["hashes"].as_object().unwrap() {
        assert!(h["metadata"].as_str().unwrap().starts_with("RIHS01_"));
        assert_eq!(h["metadata"], h["rosbags"], "{topic}");
    }

    let file = bag.join("bag_0.mcap");
    let m: Value = serde_json::from_str(&peer(&["mcap", s(&file)])).unwrap();
    assert_eq!(m["profile"], "ros2");
    assert_eq!(m["compression"], serde_json::json!(["zstd"]));
    assert!(m["chunks"].as_u64().unwrap() >= 1);
    assert_eq!(m["counts"], summary["counts"]);
    let total: u64 = m["counts"]
        .as_object()
        .unwrap()
        .values()
        .map(|v| v.as_u64().unwrap())
        .sum();
    assert_eq!(m["statistics_count"].as_u64(), Some(total));
    for (name, enc) in m["schemas"].as_object().unwrap() {
        assert!(
            name.starts_with("survfuse_msgs/msg/")
                || name == "visualization_msgs/msg/MarkerArray"
                || name == "sensor_msgs/msg/NavSatFix",
            "{name}"
        );
        assert_eq!(enc, "ros2msg");
    }
    for (topic, c) in m["channels"].as_object().unwrap() {
        assert_eq!(c["encoding"], "cdr", "{topic}");
        let q = c["metadata"]["offered_qos_profiles"].as_str().unwrap();
        assert!(q.contains("reliability: reliable"), "{topic}: {q}");
    }
}

#[test]
fn we_read_a_bag_written_by_rosbags() {
    let dir = common::scratch("bag-foreign");
    let sim = common::simulate(&dir, "smoke");
    let bag = dir.join("rosbags_bag");
    let w: Value = serde_json::from_str(&peer(&[
        "write",
        s(&bag),
        msg_dir(),
        s(&sim.join("asterix.ast")),
    ]))
    .unwrap();
    let n = w["packets"].as_u64().unwrap();
    let out = survfuse(&["bag", "dump", s(&bag), "--topics", "/asterix/packets"]);
    assert_eq!(out.status.code(), Some(0));
    let raw = std::fs::read(sim.join("asterix.ast")).unwrap();
    let mut pos = 0usize;
    let mut count = 0u64;
    for l in String::from_utf8(out.stdout).unwrap().lines() {
        let v: Value = serde_json::from_str(l).unwrap();
        let m = &v["message"];
        assert_eq!(m["sequence"].as_u64(), Some(count));
        assert_eq!(m["source"], "rosbags");
        let data: Vec<u8> = m["data"]
            .as_array()
            .unwrap()
            .iter()
            .map(|b| b.as_u64().unwrap() as u8)
            .collect();
        assert_eq!(&raw[pos..pos + data.len()], &data[..], "packet {count}");
        let stamp_ns = m["header"]["stamp"]["sec"].as_u64().unwrap() * 1_000_000_000
            + m["header"]["stamp"]["nanosec"].as_u64().unwrap();
        assert_eq!(v["log_time_ns"].as_u64(), Some(stamp_ns));
        pos += data.len();
        count += 1;
    }
    assert_eq!(count, n);
    assert_eq!(pos, raw.len());
    // its std_msgs/String topic is listed, and skipped by replay as a type we do not have
    let info = survfuse(&["bag", "info", s(&bag)]);
    let text = String::from_utf8(info.stdout).unwrap();
    assert!(
        text.contains("/chatter") && text.contains("std_msgs/msg/String"),
        "{text}"
    );
}

#[test]
fn replaying_the_recording_through_the_nodes_gives_the_direct_results() {
    let dir = common::scratch("bag-roundtrip");
    let (sim, bag) = record_smoke(&dir);
    // the direct run, in process, with its results
    let direct = dir.join("direct.json");
    let launch = dir.join("direct.yaml");
    std::fs::write(
        &launch,
        String::from("launch:\n")
            + &format!(
                "  - node: {{pkg: survfuse, exec: asterix_ingest, param: [{{from: \"{p}\"}}, {{name: input, value: \"{}\"}}]}}\n  - node: {{pkg: survfuse, exec: track_association, param: [{{from: \"{p}\"}}]}}\n  - node: {{pkg: survfuse, exec: radar_bias_estimator, param: [{{from: \"{p}\"}}]}}\n  - node: {{pkg: survfuse, exec: adsb_latency_corrector, param: [{{from: \"{p}\"}}, {{name: results_json, value: \"{}\"}}]}}\n",
                s(&sim.join("asterix.pcap")),
                s(&direct),
                p = params("smoke")
            ),
    )
    .unwrap();
    let out = survfuse(&["launch", "--in-process", s(&launch)]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // the bag's raw datagrams replayed through the four nodes as processes over DDS
    let p = dir.join("params.yaml");
    std::fs::write(
        &p,
        std::fs::read_to_string(params("smoke")).unwrap().replace(
            "domain_id: 0",
            &format!(
                "domain_id: {}",
                common::domain(
                    "bag::replaying_the_recording_through_the_nodes_gives_the_direct_results"
                )
            ),
        ),
    )
    .unwrap();
    let replayed = dir.join("replayed.json");
    let out = survfuse(&[
        "launch",
        concat!(env!("CARGO_MANIFEST_DIR"), "/launch_cfg/replay.yaml"),
        &format!("bag:={}", s(&bag)),
        &format!("params:={}", s(&p)),
        &format!("results:={}", s(&replayed)),
    ]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    common::assert_same(&common::read_json(&replayed), &common::read_json(&direct));
}

struct Child(std::process::Child);

impl Drop for Child {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

#[test]
fn a_killed_recorder_leaves_a_bag_whose_complete_chunks_come_back() {
    let dir = common::scratch("bag-kill");
    let sample = concat!(env!("CARGO_MANIFEST_DIR"), "/bags/thesis_packets");
    let bag = dir.join("live");
    let domain = format!(
        "domain_id:={}",
        common::domain("bag::a_killed_recorder_leaves_a_bag_whose_complete_chunks_come_back")
    );
    let log = std::fs::File::create(dir.join("recorder.log")).unwrap();
    let mut rec = Child(
        Command::new(common::bin())
            .args([
                "node",
                "recorder",
                "--ros-args",
                "-p",
                &domain,
                "-p",
                &format!("bag:={}", s(&bag)),
                "-p",
                "topics:=/asterix/packets",
                "-p",
                "flush_interval_s:=0.5",
            ])
            .stdout(Stdio::null())
            .stderr(log)
            .spawn()
            .unwrap(),
    );
    // one hour at 300× real time: 12 s of replay
    let mut rep = Child(
        Command::new(common::bin())
            .args([
                "replay",
                sample,
                "--rate",
                "300",
                "--ros-args",
                "-p",
                &domain,
            ])
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap(),
    );
    // kill the recorder mid-way, once it has written something
    let file = bag.join("live_0.mcap");
    let start = Instant::now();
    loop {
        std::thread::sleep(Duration::from_millis(200));
        let size = std::fs::metadata(&file).map_or(0, |m| m.len());
        if size > 300_000 || start.elapsed() > Duration::from_secs(60) {
            break;
        }
    }
    // SAFETY: kill(2) on our own child.
    unsafe {
        libc::kill(rec.0.id() as i32, libc::SIGKILL);
    }
    let _ = rec.0.wait();
    let _ = rep.0.kill();
    let _ = rep.0.wait();
    assert!(!bag.join("metadata.yaml").exists());

    // strict readers refuse it with a clear message; info says it is damaged
    let out = survfuse(&["bag", "info", s(&bag)]);
    assert_eq!(out.status.code(), Some(3));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("DAMAGED"), "{text}");

    let fixed = dir.join("recovered");
    let lines = recovered_as_the_stream_reader_reads(&bag, &file, &fixed);
    assert!(
        lines.len() < 15026,
        "the recorder was killed before the end"
    );
    // the packets are the sample's first ones, in order, none missing
    for (i, v) in lines.iter().enumerate() {
        assert_eq!(v["message"]["sequence"].as_u64(), Some(i as u64));
    }
}

/// `bag recover` of the damaged `bag` (its file `file`) into `fixed`: its messages, after
/// checking that they are as many as the `mcap` package's stream reader reads of the file
/// (at least one) and that the recovered bag is complete.
fn recovered_as_the_stream_reader_reads(bag: &Path, file: &Path, fixed: &Path) -> Vec<Value> {
    let p: Value = serde_json::from_str(&peer(&["mcap-partial", s(file)])).unwrap();
    let theirs = p["messages"].as_u64().unwrap();
    assert!(theirs > 0, "{p}");
    let out = survfuse(&["bag", "recover", s(bag), s(fixed)]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let dump = survfuse(&["bag", "dump", s(fixed)]);
    assert_eq!(dump.status.code(), Some(0));
    let lines: Vec<Value> = String::from_utf8(dump.stdout)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(lines.len() as u64, theirs);
    let out = survfuse(&["bag", "info", s(fixed)]);
    assert_eq!(out.status.code(), Some(0));
    lines
}

#[test]
fn bad_bags_get_clear_errors() {
    let dir = common::scratch("bag-bad");
    let junk = dir.join("junk.mcap");
    std::fs::write(&junk, b"PK\x03\x04 this is a zip file, not a bag").unwrap();
    let domain = format!(
        "domain_id:={}",
        common::domain("bag::bad_bags_get_clear_errors")
    );
    for args in [
        vec!["bag", "info", s(&junk)],
        vec!["replay", s(&junk), "--ros-args", "-p", &domain],
    ] {
        let out = survfuse(&args);
        assert_eq!(out.status.code(), Some(1), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.contains("junk.mcap") && err.contains("not an MCAP file"),
            "{err}"
        );
    }
    // a cut file: readable up to the cut, reported damaged
    let sample = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/bags/thesis_packets/thesis_packets_0.mcap"
    );
    let bytes = std::fs::read(sample).unwrap();
    let cut = dir.join("cut.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() / 3]).unwrap();
    let out = survfuse(&["bag", "info", s(&cut)]);
    assert_eq!(out.status.code(), Some(3));
    assert!(String::from_utf8_lossy(&out.stdout).contains("DAMAGED"));
    // sqlite3 bags and empty folders are named, not guessed at
    let sq = dir.join("sqlite_bag");
    std::fs::create_dir_all(&sq).unwrap();
    std::fs::write(
        sq.join("metadata.yaml"),
        "rosbag2_bagfile_information:\n  version: 5\n  storage_identifier: sqlite3\n  relative_file_paths: [a.db3]\n",
    )
    .unwrap();
    let out = survfuse(&["bag", "info", s(&sq)]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("only mcap bags"));
    let empty = dir.join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    let out = survfuse(&["bag", "info", s(&empty)]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("neither metadata.yaml nor .mcap"));
}

/// A recorder on a filesystem that fills up (a 1.5 MB tmpfs in a mount namespace of its
/// own; the smoke recording takes about 2.8 MB): it stops with an error that names the file
/// and says why, exit 1, and `bag recover` gets back what an independent stream reader reads
/// of the cut file, less than the whole — the raw datagrams from the first, none missing.
#[test]
fn a_recorder_on_a_full_disk_says_so_and_leaves_a_recoverable_bag() {
    let dir = common::scratch("bag-full-disk");
    let sim = common::simulate(&dir, "smoke");
    let mnt = dir.join("tmpfs");
    std::fs::create_dir_all(&mnt).unwrap();
    let partial = dir.join("partial");
    // everything that needs the tmpfs runs in the namespace; the cut bag is copied out
    let script = format!(
        "mount -t tmpfs -o size=1500k survfuse-full '{mnt}' || exit 77\n\
         '{bin}' record '{input}' --out '{mnt}/bag' --params '{params}' 2> '{dir}/record.err'\n\
         echo $? > '{dir}/record.code'\n\
         cp -r '{mnt}/bag' '{partial}'",
        mnt = s(&mnt),
        bin = s(&common::bin()),
        input = s(&sim.join("asterix.pcap")),
        params = params("smoke"),
        dir = s(&dir),
        partial = s(&partial),
    );
    let st = Command::new("unshare")
        .args(["-m", "sh", "-c", &script])
        .status();
    let ran = st
        .as_ref()
        .is_ok_and(|st| st.code() != Some(77) && st.success());
    if !ran {
        assert!(
            std::env::var_os("SURVFUSE_REQUIRE_ROOT").is_none_or(|v| v != "1"),
            "a tmpfs in a mount namespace: {st:?}, and SURVFUSE_REQUIRE_ROOT=1 says this test must run"
        );
        eprintln!("SKIPPED: a tmpfs in a mount namespace needs root ({st:?})");
        return;
    }
    let code = std::fs::read_to_string(dir.join("record.code")).unwrap();
    let err = std::fs::read_to_string(dir.join("record.err")).unwrap();
    assert_eq!(code.trim(), "1", "{err}");
    let file = partial.join("bag_0.mcap");
    let last = err
        .lines()
        .rev()
        .find(|l| l.contains("No space left"))
        .unwrap_or("");
    assert!(
        err.contains("No space left on device") && err.contains("bag_0.mcap"),
        "the error says neither the cause nor the file: {err}"
    );
    eprintln!("recorder on a full disk: {last}");
    assert!(!partial.join("metadata.yaml").exists());

    let lines = recovered_as_the_stream_reader_reads(&partial, &file, &dir.join("recovered"));
    assert!(lines.len() > 1000, "{} messages recovered", lines.len());
    let packets: Vec<&Value> = lines
        .iter()
        .filter(|v| v["topic"] == "/asterix/packets")
        .collect();
    // the whole recording holds about 13 800 messages; the disk took about 11 500
    assert!(
        lines.len() < 13_500,
        "{} messages: the disk was not full",
        lines.len()
    );
    // ingest publishes first, so its datagrams are early in the file: a prefix, in order
    assert!(!packets.is_empty());
    for (i, v) in packets.iter().enumerate() {
        assert_eq!(v["message"]["sequence"].as_u64(), Some(i as u64));
    }
}

/// A capture whose radars the node set cannot place (no sensor table; only one of its seven
/// radars sends its position in CAT034 I120), recorded with no parameters: the bag holds
/// every raw packet, the plots that could not be placed are counted as rejected with their
/// reason, the missing sensor table is said once, and nothing was lost: exit 0.
#[test]
fn recording_a_capture_without_its_sensor_table_loses_nothing_and_says_what_is_missing() {
    let Some(shared) = common::shared_dir() else {
        return;
    };
    let pcap = shared.join("asterix-samples/cat_034_048.pcap");
    let dir = common::scratch("bag-record-unplaced");
    let bag = dir.join("x.bag");
    let out = survfuse(&["record", s(&pcap), "--out", s(&bag)]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{err}");
    let said: Vec<&str> = err
        .lines()
        .filter(|l| l.contains("not in the sensor table"))
        .collect();
    assert_eq!(said.len(), 1, "{err}");
    for radar in ["25/11", "25/13", "25/14", "25/201", "25/204", "25/205"] {
        assert!(said[0].contains(radar), "{radar}: {}", said[0]);
    }
    assert!(said[0].contains("sensors:="), "{}", said[0]);
    // what could not be placed is counted by its reason
    let summary = err
        .lines()
        .find(|l| l.starts_with("/asterix_ingest:"))
        .unwrap_or_else(|| panic!("{err}"));
    assert!(
        summary.contains("162 records, 19 plots")
            && summary.contains("90 records not placed (unknown_radar_position 90)"),
        "{summary}"
    );
    let info = survfuse(&["bag", "info", s(&bag)]);
    let text = String::from_utf8_lossy(&info.stdout);
    let packets = text
        .lines()
        .find(|l| l.trim_start().starts_with("/asterix/packets "))
        .unwrap_or_else(|| panic!("{text}"));
    assert!(packets.trim_end().ends_with(" 100"), "{packets}");
}
