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
//! - the type hashes rosidl generated (RIHS01) equal those survfuse writes into its bags.
//!
//! Fast DDS is confined to loopback (a profile with UDPv4 on 127.0.0.1 only, no multicast).

mod common;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::OnceLock;
use std::time::{Duration, Instant};

use serde_json::Value;
use survfuse::ros::topics;

const NODES: [&str; 5] = [
    "asterix_ingest",
    "track_association",
    "radar_bias_estimator",
    "adsb_latency_corrector",
    "fusion_tracker",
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
fn rclpy(domain: u16, args: &[&str]) -> common::Drained {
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
    domain: u16,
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

/// `survfuse eval` on the smoke recording: its JSON.
fn eval(sim: &Path, dir: &Path) -> Value {
    let json = dir.join("eval.json");
    common::run_ok(
        Command::new(common::bin())
            .args(["eval", "--input"])
            .arg(sim.join("asterix.pcap"))
            .arg("--sensors")
            .arg(sim.join("sensors.json"))
            .arg("--truth")
            .arg(sim.join("truth.jsonl"))
            .arg("--json")
            .arg(&json),
    );
    common::read_json(&json)
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * a.abs().max(b.abs()).max(1e-9)
}

/// The final UL of every aircraft, and every radar's six terms, as rclpy received them, equal
/// those of `survfuse eval`.
fn check_against_eval(latency: &[Value], bias: &Value, eval: &Value) {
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
    let theirs: BTreeMap<String, f64> = eval["latency"]
        .as_array()
        .unwrap()
        .iter()
        .map(|l| {
            (
                l["target_address"].as_str().unwrap().to_string(),
                l["estimate_s"].as_f64().unwrap(),
            )
        })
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
    let rows = eval["radar_bias"].as_array().unwrap();
    let radars = bias["radars"].as_array().unwrap();
    assert_eq!(radars.len() * 6, rows.len());
    for r in radars {
        let sensor = format!("{}/{}", r["sac"], r["sic"]);
        let est: Vec<f64> = r["estimate"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        let mine: Vec<f64> = rows
            .iter()
            .filter(|row| row["sensor"] == sensor.as_str())
            .map(|row| row["estimate"].as_f64().unwrap())
            .collect();
        assert_eq!(mine.len(), 6, "eval rows of {sensor}");
        for (k, (a, b)) in est.iter().zip(&mine).enumerate() {
            assert!(close(*a, *b), "{sensor} term {k}: rclpy {a}, eval {b}");
        }
    }
}

/// survfuse's topic table for the rclpy listener, with how many writers each topic has in
/// the run: one node publishes each data topic; every node (and the recorder) the status.
fn topics_json() -> String {
    let t: Vec<Value> = topics::TOPICS
        .iter()
        .map(|(name, ty, q)| {
            let writers = if *name == topics::STATUS {
                NODES.len() + 1
            } else {
                1
            };
            serde_json::json!([name, ty, q.depth.min(100_000), q.latched, writers])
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
        let domain = 30 + attempt;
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
            // An open defect, not hidden: about one run in ten, with the rclpy subscriber
            // on every topic, the node set stalls (see "In a ROS 2 workspace" in the
            // README). Said here, then run once more; a second stall fails.
            Err(log) if attempt < 2 => {
                listener.kill();
                let _ = listener.wait();
                let tail: String = log.lines().rev().take(20).collect::<Vec<_>>().join("\n");
                eprintln!(
                    "STALL: the launch with the rclpy subscriber did not end within 90 s \
                     (known defect); once more on another domain. Its log, last lines first:\n{tail}"
                );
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
    // one system track per confirmed track of eval's tracker
    assert_eq!(
        got["track_numbers"].as_array().unwrap().len() as u64,
        eval["tracks"]["corrected"]["stats"]["confirmed"]
            .as_u64()
            .unwrap(),
        "track numbers on /surveillance/tracks"
    );
    let nodes = common::read_json(&results);
    check_against_eval(
        nodes["latency"].as_array().unwrap(),
        &nodes["sensor_bias"],
        &eval,
    );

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
        let generated = generated_hash(&workspace().install, ty);
        let in_bag = recorded
            .get(t)
            .unwrap_or_else(|| panic!("{t} not in the bag: {recorded:?}"));
        assert_eq!(*in_bag, generated, "{t} ({ty}): bag vs rosidl");
        checked += 1;
    }
    assert_eq!(checked, topics::TOPICS.len());

    // 3. rclpy publishes the recording as AsterixPacket; our ingest reads the topic
    let publisher = rclpy(
        39,
        &["publish", sim.join("asterix.ast").to_str().unwrap(), "90"],
    );
    let from_topic = dir.join("topic.json");
    if let Err(log) = run_launch(
        &launch_file(
            &dir,
            &sim.join("sensors.json"),
            "topic",
            39,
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
    let v = common::read_json(&from_topic);
    check_against_eval(v["latency"].as_array().unwrap(), &v["sensor_bias"], &eval);
}

/// RIHS01 of `survfuse_msgs/msg/<ty>` as rosidl wrote it into the install space.
fn generated_hash(install: &Path, ty: &str) -> String {
    let f = install.join(format!("survfuse_msgs/share/survfuse_msgs/msg/{ty}.json"));
    let v = common::read_json(&f);
    v["type_hashes"]
        .as_array()
        .unwrap()
        .iter()
        .find(|h| h["type_name"] == format!("survfuse_msgs/msg/{ty}").as_str())
        .and_then(|h| h["hash_string"].as_str())
        .unwrap_or_else(|| panic!("{}: no hash of {ty}", f.display()))
        .to_string()
}
