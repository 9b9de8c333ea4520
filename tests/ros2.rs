//! survfuse in a real ROS 2 workspace. `ros/survfuse_msgs` is built by colcon with ROS 2 from
//! Python wheels (`tests/interop/ros2_workspace.py`, in a venv the tests make), then real
//! rclpy nodes use the Python types rosidl generated from `msg/`:
//!
//! - one subscribes to every survfuse topic of a smoke run (the four processing nodes, the
//!   tracker and the recorder, each its own process, over DDS on loopback): every message each
//!   node says it published arrives and deserializes, and the final UL and radar biases equal
//!   `survfuse eval`'s JSON on the same recording;
//! - one publishes the recording as `AsterixPacket`s that `asterix_ingest` (`input:=topic`)
//!   processes into the same results;
//! - the type hashes rosidl generated (RIHS01) equal those survfuse writes into its bags;
//! - the standard outputs (`standard_outputs`: `visualization_msgs/MarkerArray`,
//!   `sensor_msgs/NavSatFix`, traffic in the fields of `mavros_msgs/ADSBVehicle`) arrive as
//!   the standard message wheels' Python types, each fix and traffic message with the values
//!   of the corrected ADS-B report it comes from, and their type hashes equal the wheels'.
//!
//! Fast DDS is confined to loopback (a profile with UDPv4 on 127.0.0.1 only, no multicast).

mod common;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::OnceLock;
use std::time::{Duration, Instant};
use survfuse::results::Results;

use serde_json::Value;
use survfuse::ros::topics;

const NODES: [&str; 6] = [
    "asterix_ingest",
    "track_association",
    "radar_bias_estimator",
    "adsb_latency_corrector",
    "fusion_tracker",
    "standard_outputs",
];

/// The colcon workspace with survfuse_msgs built, and the environment to run rclpy in it.
struct Workspace {
    install: PathBuf,
    env: Vec<(String, String)>,
    python: PathBuf,
}

fn workspace() -> &'static Workspace {
    static WS: OnceLock<Workspace> = OnceLock::new();
    WS.get_or_init(|| {
        let python = common::venv("ros2");
        let ws = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("ros2_ws");
        // builds survfuse_msgs with colcon (or finds it built)
        let out = common::run_ok(
            Command::new(&python)
                .arg(concat!(
                    env!("CARGO_MANIFEST_DIR"),
                    "/tests/interop/ros2_workspace.py"
                ))
                .arg(env!("CARGO_MANIFEST_DIR"))
                .arg(&ws),
        );
        let v: Value = serde_json::from_slice(&out.stdout).unwrap();
        eprintln!(
            "survfuse_msgs: {} ({} s)",
            if v["built"] == true {
                "built by colcon"
            } else {
                "colcon build up to date"
            },
            v["seconds"]
        );
        let env = v["env"]
            .as_object()
            .unwrap()
            .iter()
            .map(|(k, v)| (k.clone(), v.as_str().unwrap().to_string()))
            .collect();
        Workspace {
            install: PathBuf::from(v["install"].as_str().unwrap()),
            env,
            python,
        }
    })
}

/// An rclpy peer (`tests/interop/rclpy_peer.py`) on `domain`.
fn rclpy(domain: common::Domain, args: &[&str]) -> common::Drained {
    let ws = workspace();
    common::spawn_drained(
        Command::new(&ws.python)
            .arg(concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/tests/interop/rclpy_peer.py"
            ))
            .args(args)
            .envs(ws.env.iter().map(|(k, v)| (k.as_str(), v.as_str())))
            .env("ROS_DOMAIN_ID", domain.to_string()),
    )
}

/// A launch file of the five nodes on `input`, each also waiting for `extra_peers`, with a
/// recorder of every topic into `bag` when given.
fn launch_file(
    dir: &Path,
    sensors: &Path,
    input: &str,
    domain: common::Domain,
    results: &Path,
    extra_peers: &[&str],
    bag: Option<&Path>,
) -> PathBuf {
    let params = concat!(env!("CARGO_MANIFEST_DIR"), "/launch_cfg/params/smoke.yaml");
    let mut execs: Vec<&str> = NODES.to_vec();
    if bag.is_some() {
        execs.push("recorder");
    }
    let peers: Vec<String> = execs
        .iter()
        .chain(extra_peers)
        .map(|p| format!("\"{p}\""))
        .collect();
    let mut y = String::from("launch:\n");
    for exec in &execs {
        y += &format!(
            "  - node:\n      pkg: survfuse\n      exec: {exec}\n      param:\n        - {{from: \"{params}\"}}\n        - {{name: domain_id, value: {domain}}}\n        - {{name: peers, value: [{}]}}\n",
            peers.join(", ")
        );
        y += &format!(
            "        - {{name: sensors, value: \"{}\"}}\n",
            sensors.display()
        );
        match *exec {
            "asterix_ingest" => {
                y += &format!("        - {{name: input, value: \"{input}\"}}\n");
                if input != "topic" {
                    y += "        - {name: publish_packets, value: true}\n";
                }
            }
            "adsb_latency_corrector" => {
                y += &format!(
                    "        - {{name: results_json, value: \"{}\"}}\n",
                    results.display()
                )
            }
            "recorder" => {
                y += &format!(
                    "        - {{name: bag, value: \"{}\"}}\n        - {{name: end_after, value: [{}]}}\n",
                    bag.unwrap().display(),
                    NODES.join(", ")
                )
            }
            _ => {}
        }
    }
    let p = dir.join(format!("launch-{domain}.yaml"));
    std::fs::write(&p, y).unwrap();
    p
}

/// Runs a launch file to its end; `Err` with its log when it has not ended within `limit`
/// (the launcher and its nodes, one process group, are then stopped).
fn run_launch(file: &Path, limit: Duration) -> Result<(), String> {
    use std::os::unix::process::CommandExt;
    let mut child = Command::new(common::bin())
        .arg("launch")
        .arg(file)
        .process_group(0)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // read stderr as it comes so a talkative launch cannot block on a full pipe
    let mut err = child.stderr.take().unwrap();
    let reader = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = std::io::Read::read_to_string(&mut err, &mut s);
        s
    });
    let start = Instant::now();
    let status = loop {
        if let Some(st) = child.try_wait().unwrap() {
            break st;
        }
        if start.elapsed() > limit {
            let group = -(child.id() as i32);
            // SIGTERM first: the launcher forwards it and each node reports what it did
            unsafe { libc::kill(group, libc::SIGTERM) };
            let stop = Instant::now();
            while child.try_wait().unwrap().is_none() && stop.elapsed() < Duration::from_secs(10) {
                std::thread::sleep(Duration::from_millis(100));
            }
            unsafe { libc::kill(group, libc::SIGKILL) };
            let _ = child.wait();
            return Err(reader.join().unwrap());
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    let err = reader.join().unwrap();
    assert!(status.success(), "launch failed:\n{err}");
    Ok(())
}

fn wait_peer(child: common::Drained, what: &str) -> Value {
    let out = child.wait();
    assert!(
        out.status.success(),
        "rclpy {what}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    let line = text
        .lines()
        .rev()
        .find(|l| l.starts_with('{'))
        .unwrap_or_else(|| panic!("rclpy {what} printed nothing: {text}"));
    serde_json::from_str(line).unwrap()
}

/// `survfuse eval` on the smoke recording: its results.
fn eval(sim: &Path, dir: &Path) -> Results {
    let json = dir.join("eval.json");
    common::run_ok(
        common::eval_cmd(sim, "asterix.pcap")
            .arg("--json")
            .arg(&json),
    );
    common::read_results(&json)
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * a.abs().max(b.abs()).max(1e-9)
}

/// The final UL of every aircraft, and every radar's six terms, as rclpy received them, equal
/// those of `survfuse eval`.
fn check_against_eval(latency: &[Value], bias: &Value, eval: &Results) {
    let ours: BTreeMap<String, f64> = latency
        .iter()
        .filter(|l| l["final"] == true && l["has_target_address"] == true)
        .map(|l| {
            (
                format!("{:06X}", l["target_address"].as_u64().unwrap()),
                l["latency_s"].as_f64().unwrap(),
            )
        })
        .collect();
    let theirs: BTreeMap<String, f64> = eval
        .latency
        .iter()
        .map(|l| (l.target.to_string(), l.latency_s))
        .collect();
    assert_eq!(
        ours.keys().collect::<Vec<_>>(),
        theirs.keys().collect::<Vec<_>>(),
        "aircraft with a final UL"
    );
    for (a, ul) in &ours {
        assert!(
            close(*ul, theirs[a]),
            "{a}: rclpy {ul} s, eval {} s",
            theirs[a]
        );
    }
    assert_eq!(bias["final"], true);
    let rows = eval.radar_bias.as_ref().unwrap();
    let radars = bias["radars"].as_array().unwrap();
    assert_eq!(radars.len(), rows.radars.len());
    for r in radars {
        let sensor = format!("{}/{}", r["sac"], r["sic"]);
        let est: Vec<f64> = serde_json::from_value(r["estimate"].clone()).unwrap();
        let mine: Vec<f64> = rows
            .radars
            .iter()
            .filter(|row| row.sensor.to_string() == sensor)
            .flat_map(|row| row.terms.iter().map(|t| t.estimate))
            .collect();
        assert_eq!(mine.len(), 6, "eval rows of {sensor}");
        for (k, (a, b)) in est.iter().zip(&mine).enumerate() {
            assert!(close(*a, *b), "{sensor} term {k}: rclpy {a}, eval {b}");
        }
    }
}

/// The nodes' results equal `survfuse eval`'s: every aircraft's final UL, every radar's six
/// terms.
fn check_results_against_eval(nodes: &Results, eval: &Results) {
    assert_eq!(
        nodes.latency.len(),
        eval.latency.len(),
        "aircraft with a UL"
    );
    for l in &nodes.latency {
        let e = eval.latency.iter().find(|e| e.target == l.target);
        let e = e.unwrap_or_else(|| panic!("{} not in eval", l.target));
        assert!(
            close(l.latency_s, e.latency_s),
            "{}: nodes {l:?}, eval {e:?}",
            l.target
        );
    }
    let (nb, eb) = (
        nodes.radar_bias.as_ref().unwrap(),
        eval.radar_bias.as_ref().unwrap(),
    );
    assert!(nb.is_final);
    assert_eq!(nb.radars.len(), eb.radars.len());
    for r in &nb.radars {
        let e = eb.radar(r.sensor).unwrap();
        for (a, b) in r.terms.iter().zip(&e.terms) {
            assert!(
                close(a.estimate, b.estimate),
                "{} {}: nodes {a:?}, eval {b:?}",
                r.sensor,
                a.term
            );
        }
    }
}

/// survfuse's topic table for the rclpy listener, with how many writers each topic has in
/// the run: one node publishes each data topic; every node (and the recorder) the status.
/// The listener keeps at least 1 000 messages per topic: Python takes longer over a
/// MarkerArray than the node takes to send the next, and a reader's keep-last history drops
/// what it has not taken (a viewer wants only the newest; this test counts every one).
fn topics_json() -> String {
    let t: Vec<Value> = topics::TOPICS
        .iter()
        .map(|(name, ty, q)| {
            let writers = if *name == topics::STATUS {
                NODES.len() + 1
            } else {
                1
            };
            serde_json::json!([name, ty, q.depth.clamp(1_000, 100_000), q.latched, writers])
        })
        .collect();
    serde_json::to_string(&t).unwrap()
}

#[test]
fn rclpy_reads_every_topic_of_a_smoke_run_and_feeds_our_ingest() {
    let dir = common::scratch("ros2-rclpy");
    let sim = common::simulate(&dir, "smoke");
    let eval = eval(&sim, &dir);
    workspace();

    // 1. rclpy subscribes to every topic; the nodes wait for its readers (it is their peer)
    let (results, bag) = (dir.join("nodes.json"), dir.join("bag"));
    let mut attempt = 0;
    let got = loop {
        attempt += 1;
        let domain = if attempt == 1 {
            common::domain(
                "ros2::rclpy_reads_every_topic_of_a_smoke_run_and_feeds_our_ingest/listen",
            )
        } else {
            common::domain(
                "ros2::rclpy_reads_every_topic_of_a_smoke_run_and_feeds_our_ingest/listen_again",
            )
        };
        let _ = std::fs::remove_dir_all(&bag);
        let mut listener = rclpy(domain, &["listen", "150", &topics_json()]);
        let file = launch_file(
            &dir,
            &sim.join("sensors.json"),
            &sim.join("asterix.pcap").display().to_string(),
            domain,
            &results,
            &["rclpy_listener"],
            Some(&bag),
        );
        match run_launch(&file, Duration::from_secs(90)) {
            Ok(()) => break wait_peer(listener, "listener"),
            // A stall (statuses held back behind a lost one, a fixed defect whose story is
            // in git) should not come back; if it does it is said here, kept, and run once
            // more, and a second stall fails.
            Err(log) if attempt < 2 => {
                listener.kill();
                let _ = listener.wait();
                let tail: String = log.lines().rev().take(20).collect::<Vec<_>>().join("\n");
                eprintln!(
                    "STALL: the launch with the rclpy subscriber did not end within 90 s; \
                     once more on another domain. Its log, last lines first:\n{tail}"
                );
                // kept, whole, where a passing run's captured output is not lost: to count
                // them and to read every node's log of each
                let kept = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("ros2-stalls.log");
                if let Ok(mut f) = std::fs::OpenOptions::new()
                    .create(true)
                    .append(true)
                    .open(&kept)
                {
                    use std::io::Write as _;
                    let _ = writeln!(f, "STALL (domain {domain}):\n{log}\n");
                }
            }
            Err(log) => panic!("the launch with the rclpy subscriber stalled twice:\n{log}"),
        }
    };
    let counts = got["counts"].as_object().unwrap();
    let finals = got["finals"].as_object().unwrap();
    for n in NODES {
        assert!(
            finals.keys().any(|k| k.ends_with(n)),
            "end of stream of {n} not received: {:?}",
            finals.keys()
        );
    }
    // every message a node says it published arrived; every topic carried some
    for (node, f) in finals {
        let outs = f["topics_out"].as_array().unwrap();
        for (t, n) in outs.iter().zip(f["counts_out"].as_array().unwrap()) {
            let t = t.as_str().unwrap();
            if t == topics::STATUS {
                continue;
            }
            let n = n.as_u64().unwrap();
            assert_eq!(
                counts[t].as_u64().unwrap(),
                n,
                "{t}: rclpy received {} of the {n} {node} published",
                counts[t]
            );
        }
    }
    for (t, _, _) in topics::TOPICS {
        if [topics::PLOT_ARRAYS, topics::ADSB_ARRAYS].contains(t) {
            // carried only with ingest's publish_arrays, instead of the per-report topics
            // this run checks (their CDR against the .msg: tests/ros_msgs.rs; their type
            // hashes against rosidl's: below)
            continue;
        }
        assert!(
            counts[*t].as_u64().unwrap() > 0,
            "nothing on {t}: {counts:?}"
        );
        assert!(got["first"][*t].is_object(), "{t}");
    }
    check_against_eval(
        got["latency"].as_array().unwrap(),
        got["sensor_bias"].as_array().unwrap().last().unwrap(),
        &eval,
    );
    check_standard_outputs(&got);
    // one system track per confirmed track of eval's tracker
    assert_eq!(
        got["track_numbers"].as_array().unwrap().len() as u64,
        eval.tracks.as_ref().unwrap().corrected.stats.confirmed,
        "track numbers on /surveillance/tracks"
    );
    check_results_against_eval(&common::read_results(&results), &eval);

    // 2. the type hashes rosidl generated are those in our bag
    let meta: Value =
        serde_yaml_ng::from_str(&std::fs::read_to_string(bag.join("metadata.yaml")).unwrap())
            .unwrap();
    let recorded: BTreeMap<&str, &str> =
        meta["rosbag2_bagfile_information"]["topics_with_message_count"]
            .as_array()
            .unwrap()
            .iter()
            .map(|t| {
                let m = &t["topic_metadata"];
                (
                    m["name"].as_str().unwrap(),
                    m["type_description_hash"].as_str().unwrap(),
                )
            })
            .collect();
    let mut checked = 0;
    for (t, ty, _) in topics::TOPICS {
        let generated = generated_hash(workspace(), ty);
        let in_bag = recorded
            .get(t)
            .unwrap_or_else(|| panic!("{t} not in the bag: {recorded:?}"));
        assert_eq!(*in_bag, generated, "{t} ({ty}): bag vs rosidl");
        checked += 1;
    }
    assert_eq!(checked, topics::TOPICS.len());

    // 3. rclpy publishes the recording as AsterixPacket; our ingest reads the topic
    let domain =
        common::domain("ros2::rclpy_reads_every_topic_of_a_smoke_run_and_feeds_our_ingest/publish");
    let publisher = rclpy(
        domain,
        &["publish", sim.join("asterix.ast").to_str().unwrap(), "90"],
    );
    let from_topic = dir.join("topic.json");
    if let Err(log) = run_launch(
        &launch_file(
            &dir,
            &sim.join("sensors.json"),
            "topic",
            domain,
            &from_topic,
            &[],
            None,
        ),
        Duration::from_secs(120),
    ) {
        panic!("the launch on rclpy's packets did not end:\n{log}");
    }
    let sent = wait_peer(publisher, "publisher");
    assert!(sent["published"].as_u64().unwrap() > 0);
    check_results_against_eval(&common::read_results(&from_topic), &eval);
}

/// RIHS01 of a topic type as rosidl generated it: survfuse_msgs' (`<ty>`) in the colcon
/// install space, a standard one (`pkg/msg/Type`) in its wheel's share directory.
fn generated_hash(ws: &Workspace, ty: &str) -> String {
    let (f, full) = match ty.split_once('/') {
        Some((pkg, rest)) => (
            ws.python
                .parent()
                .and_then(Path::parent)
                .unwrap()
                .join(format!("share/{pkg}/{rest}.json")),
            ty.to_string(),
        ),
        None => (
            ws.install
                .join(format!("survfuse_msgs/share/survfuse_msgs/msg/{ty}.json")),
            format!("survfuse_msgs/msg/{ty}"),
        ),
    };
    let v = common::read_json(&f);
    v["type_hashes"]
        .as_array()
        .unwrap()
        .iter()
        .find(|h| h["type_name"] == full.as_str())
        .and_then(|h| h["hash_string"].as_str())
        .unwrap_or_else(|| panic!("{}: no hash of {full}", f.display()))
        .to_string()
}

/// The standard outputs as rclpy received them: every NavSatFix and traffic message carries
/// the values of the corrected ADS-B report of its aircraft at its time (converted as the
/// messages define: degrees, m/s, squawk digits, validity flags), at most one of each per
/// aircraft and second of data time, and the markers cover the aircraft, the references and
/// the system tracks.
fn check_standard_outputs(got: &Value) {
    use std::collections::{BTreeSet, HashMap};
    let key = |addr: u64, stamp: &Value| {
        (
            addr,
            stamp["sec"].as_i64().unwrap(),
            stamp["nanosec"].as_u64().unwrap(),
        )
    };
    let reports: HashMap<(u64, i64, u64), &Value> = got["corrected_adsb"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| {
            (
                key(r["target_address"].as_u64().unwrap(), &r["header"]["stamp"]),
                r,
            )
        })
        .collect();
    let aircraft: BTreeSet<u64> = reports.keys().map(|k| k.0).collect();
    // the error model each corrected report says it carries, as rclpy decoded it: the
    // aircraft's own UL (corrected), the fleet's (moved, not corrected) or none
    let mut models: BTreeMap<String, u64> = BTreeMap::new();
    for r in reports.values() {
        let model = r["model"].as_str().unwrap();
        *models.entry(model.to_string()).or_default() += 1;
        let (ul, sigma) = (
            r["latency_s"].as_f64().unwrap(),
            r["latency_sigma_s"].as_f64().unwrap(),
        );
        // corrected: the aircraft's own UL is known; applied is it ("latency") or the
        // provisional one when that is the more precise
        if model == "latency" {
            assert_eq!(r["corrected"], true, "{r}");
        }
        if r["corrected"] == true {
            assert!(model == "latency" || model == "provisional", "{r}");
        }
        match model {
            "latency" | "provisional" | "fleet" => {
                assert!(sigma > 0.0 && ul.is_finite(), "{r}")
            }
            "nacp" => assert_eq!((ul, sigma), (0.0, 0.0), "{r}"),
            other => panic!("model {other}: {r}"),
        }
    }
    eprintln!("corrected ADS-B reports by model: {models:?}");
    let fixes = got["fixes"].as_array().unwrap();
    let traffic = got["traffic"].as_array().unwrap();
    assert!(!fixes.is_empty() && fixes.len() == traffic.len());
    let t_of = |st: &Value| st["sec"].as_f64().unwrap() + st["nanosec"].as_f64().unwrap() * 1e-9;
    let mut last: HashMap<u64, f64> = HashMap::new();
    for f in fixes {
        let addr = u64::from_str_radix(f["header"]["frame_id"].as_str().unwrap(), 16).unwrap();
        let r = reports
            .get(&key(addr, &f["header"]["stamp"]))
            .unwrap_or_else(|| panic!("a NavSatFix with no corrected report behind it: {f}"));
        assert_eq!(f["latitude"], r["latitude_deg"]);
        assert_eq!(f["longitude"], r["longitude_deg"]);
        assert_eq!(f["altitude"], r["height_m"]);
        let (c, rc) = (&f["position_covariance"], &r["covariance_m2"]);
        assert_eq!(
            (&c[0], &c[1], &c[3], &c[4]),
            (&rc[0], &rc[1], &rc[2], &rc[3])
        );
        assert!(c[8].as_f64().unwrap() > 0.0);
        assert_eq!(f["position_covariance_type"], 1);
        let t = t_of(&f["header"]["stamp"]);
        if let Some(p) = last.insert(addr, t) {
            assert!(
                t - p >= 1.0 - 1e-6,
                "{addr:06X}: fixes {p} and {t} within a period"
            );
        }
    }
    assert_eq!(
        last.keys().copied().collect::<BTreeSet<_>>(),
        aircraft,
        "every aircraft gets fixes"
    );
    let f32_of = |v: &Value| v.as_f64().unwrap() as f32;
    let mut vertical = 0;
    for v in traffic {
        let addr = v["icao_address"].as_u64().unwrap();
        let r = reports
            .get(&key(addr, &v["header"]["stamp"]))
            .unwrap_or_else(|| panic!("traffic with no corrected report behind it: {v}"));
        assert_eq!(v["latitude"], r["latitude_deg"]);
        assert_eq!(v["longitude"], r["longitude_deg"]);
        assert_eq!(f32_of(&v["altitude"]), f32_of(&r["height_m"]));
        assert_eq!(v["callsign"], r["callsign"].as_str().unwrap().trim());
        let flags = v["flags"].as_u64().unwrap();
        assert_eq!(flags & 3, 3, "coordinates and altitude valid");
        if r["has_ground_vector"] == true {
            assert_eq!(flags & 12, 12);
            let track = r["track_rad"]
                .as_f64()
                .unwrap()
                .to_degrees()
                .rem_euclid(360.0);
            assert!(
                (f64::from(f32_of(&v["heading"])) - track).abs() < 1e-3,
                "{v}"
            );
            assert_eq!(f32_of(&v["hor_velocity"]), f32_of(&r["ground_speed_mps"]));
        } else {
            assert_eq!(flags & 12, 0);
        }
        if r["has_mode_3a"] == true {
            // the four octal digits, written as a decimal number
            let code = format!("{:04o}", r["mode_3a"].as_u64().unwrap());
            assert_eq!(v["squawk"].as_u64().unwrap(), code.parse::<u64>().unwrap());
            assert_eq!(flags & 32, 32);
        }
        if flags & 128 != 0 {
            // the height change from one of the aircraft's reports 4 to 10 s earlier
            vertical += 1;
            let t = t_of(&v["header"]["stamp"]);
            let h = r["height_m"].as_f64().unwrap();
            let vz = f64::from(f32_of(&v["ver_velocity"]));
            assert!(
                reports.iter().any(|(k, r0)| {
                    let t0 = t_of(&r0["header"]["stamp"]);
                    k.0 == addr
                        && (4.0..=10.0).contains(&(t - t0))
                        && ((h - r0["height_m"].as_f64().unwrap()) / (t - t0) - vz).abs()
                            < 1e-3 * vz.abs().max(1.0)
                }),
                "{v}: no earlier report gives ver_velocity {vz}"
            );
        }
        assert_eq!(v["altitude_type"], 1, "geometric heights");
        assert!(v["tslc"]["sec"].as_i64().unwrap() < 60, "{v}");
    }
    assert!(
        vertical * 2 > traffic.len(),
        "vertical rates on {vertical} of {}",
        traffic.len()
    );
    // markers: every aircraft (an arrow or sphere and a label), both models' references, and
    // the system tracks
    let m = &got["markers"];
    let ids = |ns: &str| -> BTreeSet<u64> {
        m[ns]["ids"]
            .as_array()
            .unwrap_or_else(|| panic!("no markers in {ns}: {m}"))
            .iter()
            .map(|x| x.as_u64().unwrap())
            .collect()
    };
    assert_eq!(ids("aircraft"), aircraft);
    assert_eq!(ids("aircraft_label"), aircraft);
    let tracks: BTreeSet<u64> = serde_json::from_value(got["track_numbers"].clone()).unwrap();
    assert_eq!(ids("tracks"), tracks);
    for ns in ["reference_latency", "reference_nacp"] {
        assert!(!ids(ns).is_empty(), "{ns}");
        assert_eq!(m[ns]["types"], serde_json::json!([4]), "{ns}: line strips");
    }
    assert_eq!(m["aircraft_label"]["types"], serde_json::json!([9]));
}
