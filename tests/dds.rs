//! The node set over DDS: separate processes on loopback give the in-process results; an
//! independent DDS implementation (Eclipse Cyclone DDS) reads our results and feeds our
//! ingest; a killed and restarted node picks the latched biases up; malformed messages are
//! skipped. Each test uses its own DDS domain so that they can run side by side, except the
//! measurement of the whole feed, which runs alone (see [`ALONE`]).

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use serde_json::Value;
use survfuse::estimate::bias::BiasTerm;
use survfuse::results::{BiasMethod, Results};

/// The whole-feed test takes this for writing, the others for reading: it measures the node
/// set, not two cores shared with three other node sets. With all four at once, one CI run
/// (2026-12-18) published at 2.3 k reports/s instead of 30–50 k and its readers lost 3 041
/// and 9 591 of the ADS-B reports — an open defect of the node set under starvation (the
/// book's streaming and performance pages give the figures at scale), not what this test measures.
static ALONE: std::sync::RwLock<()> = std::sync::RwLock::new(());

fn shared_run() -> std::sync::RwLockReadGuard<'static, ()> {
    ALONE.read().unwrap_or_else(|e| e.into_inner())
}

fn smoke(dir: &Path) -> PathBuf {
    common::simulate(dir, "smoke")
}

fn params_file() -> String {
    concat!(env!("CARGO_MANIFEST_DIR"), "/launch_cfg/params/smoke.yaml").to_string()
}

/// A launch file of the four nodes; `extra` adds inline parameters per node.
fn launch_file(
    dir: &Path,
    input: &str,
    domain: common::Domain,
    results: &Path,
    extra: &[(&str, &str, &str)],
) -> PathBuf {
    let mut y = String::from("launch:\n");
    for exec in [
        "asterix_ingest",
        "track_association",
        "radar_bias_estimator",
        "adsb_latency_corrector",
    ] {
        y += &format!(
            "  - node:\n      pkg: survfuse\n      exec: {exec}\n      param:\n        - {{from: \"{}\"}}\n        - {{name: domain_id, value: {domain}}}\n",
            params_file()
        );
        if exec == "asterix_ingest" {
            y += &format!("        - {{name: input, value: \"{input}\"}}\n");
        }
        if exec == "adsb_latency_corrector" {
            y += &format!(
                "        - {{name: results_json, value: \"{}\"}}\n",
                results.display()
            );
        }
        for (n, k, v) in extra {
            if *n == exec {
                y += &format!("        - {{name: {k}, value: {v}}}\n");
            }
        }
    }
    let p = dir.join(format!(
        "launch-{domain}-{}.yaml",
        results.file_stem().unwrap().to_string_lossy()
    ));
    std::fs::write(&p, y).unwrap();
    p
}

fn run_launch(file: &Path, in_process: bool) -> (i32, String) {
    let mut cmd = Command::new(common::bin());
    cmd.arg("launch").arg(file);
    if in_process {
        cmd.arg("--in-process");
    }
    match common::spawn_drained(&mut cmd).wait_for(Duration::from_secs(150)) {
        Ok(out) => (
            out.status.code().unwrap_or(-1),
            String::from_utf8_lossy(&out.stderr).to_string(),
        ),
        Err(out) => panic!(
            "launch timed out:\n{}",
            String::from_utf8_lossy(&out.stderr)
        ),
    }
}

fn check_results(v: &Results) {
    let b = v.radar_bias.as_ref().expect("radar biases");
    assert!(b.is_final);
    assert_eq!(b.radars.len(), 2);
    assert_eq!(v.latency.len(), 6, "UL of the six smoke aircraft");
    // every track piece of the six aircraft, with both models and both variants
    let kinds = &v.references.as_ref().expect("references").digest;
    assert_eq!(kinds.len(), 4, "{kinds:?}");
    let n: Vec<u64> = kinds.values().map(|k| k.trajectories).collect();
    assert!(n.iter().all(|x| *x == n[0] && *x >= 6), "{n:?}");
}

#[test]
fn processes_over_dds_match_the_in_process_run() {
    let _run = shared_run();
    let dir = common::scratch("dds-match");
    let domain = common::domain("dds::processes_over_dds_match_the_in_process_run");
    let sim = smoke(&dir);
    let input = sim.join("asterix.pcap").display().to_string();
    let (rd, ri) = (dir.join("dds.json"), dir.join("inproc.json"));
    let (code, err) = run_launch(&launch_file(&dir, &input, domain, &rd, &[]), false);
    assert_eq!(code, 0, "{err}");
    let (code, err) = run_launch(&launch_file(&dir, &input, domain, &ri, &[]), true);
    assert_eq!(code, 0, "{err}");
    let (a, b) = (common::read_results(&rd), common::read_results(&ri));
    check_results(&a);
    common::assert_same_results(&a, &b);
}

/// Ingest's `publish_arrays` (the reports of each datagram in one message) changes how the
/// reports travel, not what the nodes make of them: the results over DDS equal the
/// per-report in-process run's, to the last bit, and ingest says it published every report.
#[test]
fn reports_in_arrays_give_the_per_report_results() {
    let _run = shared_run();
    let dir = common::scratch("dds-arrays");
    let domain = common::domain("dds::reports_in_arrays_give_the_per_report_results");
    let sim = smoke(&dir);
    let input = sim.join("asterix.pcap").display().to_string();
    let (ra, rp) = (dir.join("arrays.json"), dir.join("reports.json"));
    let arrays = [("asterix_ingest", "publish_arrays", "true")];
    let (code, err) = run_launch(&launch_file(&dir, &input, domain, &ra, &arrays), false);
    assert_eq!(code, 0, "{err}");
    let ingest = err
        .lines()
        .find(|l| l.contains("asterix_ingest: finished"))
        .unwrap_or_else(|| panic!("no ingest summary in:\n{err}"));
    let (code, err) = run_launch(&launch_file(&dir, &input, domain, &rp, &[]), true);
    assert_eq!(code, 0, "{err}");
    let per_report = err
        .lines()
        .find(|l| l.contains("asterix_ingest: finished"))
        .unwrap_or_else(|| panic!("no ingest summary in:\n{err}"));
    let counts = |l: &str| (number_after(l, "records, "), number_after(l, "plots, "));
    assert_eq!(counts(ingest), counts(per_report), "{ingest}\n{per_report}");
    assert!(number_after(ingest, "reports (in ") > 0, "{ingest}");
    assert!(!per_report.contains("arrays"), "{per_report}");
    let (a, b) = (common::read_results(&ra), common::read_results(&rp));
    check_results(&a);
    common::assert_same_results(&a, &b);
}

/// The joint estimate in the nodes (`combine:=joint`, `method:=joint`) gives what
/// `survfuse eval --method joint` gives on the same feed: the same radar biases and the same
/// UL of every aircraft, to the last bit.
#[test]
fn the_joint_method_in_the_nodes_is_evals() {
    let _run = shared_run();
    let dir = common::scratch("joint-nodes");
    let sim = smoke(&dir);
    let input = sim.join("asterix.pcap").display().to_string();
    let results = dir.join("joint.json");
    let extra = [
        ("radar_bias_estimator", "combine", "joint"),
        ("adsb_latency_corrector", "method", "joint"),
    ];
    let (code, err) = run_launch(
        &launch_file(
            &dir,
            &input,
            common::domain("dds::the_joint_method_in_the_nodes_is_evals"),
            &results,
            &extra,
        ),
        true,
    );
    assert_eq!(code, 0, "{err}");
    let nodes = common::read_results(&results);
    check_results(&nodes);
    let nb = nodes.radar_bias.as_ref().unwrap();
    assert_eq!(nb.method, BiasMethod::Joint);
    let json = dir.join("eval.json");
    common::run_ok(
        Command::new(common::bin())
            .args(["eval", "--input", &input, "--reference", "44.5,5.0"])
            .args(["--method", "joint", "--no-tracker", "--json"])
            .arg(&json),
    );
    let eval = common::read_results(&json);
    let eb = eval.radar_bias.as_ref().unwrap();
    assert_eq!(eb.method, BiasMethod::Joint);
    let mut n = 0;
    for r in &nb.radars {
        for term in BiasTerm::ALL {
            let e = eb
                .radar(r.sensor)
                .and_then(|x| x.term(term))
                .unwrap_or_else(|| panic!("{} {term} not in eval", r.sensor));
            assert_eq!(
                r.term(term).unwrap().estimate,
                e.estimate,
                "{} {term}",
                r.sensor
            );
            n += 1;
        }
    }
    assert_eq!(n, 12);
    assert_eq!(eval.latency.len(), 6);
    for l in &nodes.latency {
        let e = eval
            .latency
            .iter()
            .find(|x| x.target == l.target)
            .unwrap_or_else(|| panic!("{} not in eval", l.target));
        assert_eq!(l.latency_s, e.latency_s, "{l:?}");
    }
}

fn peer(args: &[&str]) -> common::Drained {
    let python = common::venv("cyclonedds");
    common::spawn_drained(
        Command::new(python)
            .arg(concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/tests/interop/cyclone_peer.py"
            ))
            .arg(concat!(env!("CARGO_MANIFEST_DIR"), "/msg"))
            .args(args),
    )
}

#[test]
fn cyclone_dds_reads_our_results_and_feeds_our_ingest() {
    let _run = shared_run();
    let dir = common::scratch("dds-cyclone");
    let sim = smoke(&dir);
    let input = sim.join("asterix.pcap").display().to_string();
    // 1. Cyclone subscribes to the UL and the biases
    let domain = common::domain("dds::cyclone_dds_reads_our_results_and_feeds_our_ingest/results");
    let mut listener = peer(&[&domain.to_string(), "listen", "90"]);
    assert!(
        listener.wait_for_stdout("\"ready\"", Duration::from_secs(60)),
        "the Cyclone listener did not create its readers"
    );
    let rd = dir.join("dds.json");
    let (code, err) = run_launch(
        &launch_file(
            &dir,
            &input,
            domain,
            &rd,
            &[("adsb_latency_corrector", "wait_for_subscribers", "1")],
        ),
        false,
    );
    assert_eq!(code, 0, "{err}");
    let out = listener.wait();
    assert!(
        out.status.success(),
        "peer: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let ours = common::read_results(&rd);
    check_results(&ours);
    let mut final_lat = Vec::new();
    let mut final_bias = None;
    for l in String::from_utf8_lossy(&out.stdout).lines() {
        let v: Value = serde_json::from_str(l).unwrap();
        match v["topic"].as_str() {
            Some("latency") if v["sample"]["final"] == true => final_lat.push(v["sample"].clone()),
            Some("bias") if v["sample"]["final"] == true => final_bias = Some(v["sample"].clone()),
            _ => {}
        }
    }
    // what Cyclone decoded from our messages is what the corrector wrote
    let close = |a: f64, b: &Value| (a - b.as_f64().unwrap()).abs() <= 1e-9 * a.abs().max(1.0);
    assert_eq!(final_lat.len(), ours.latency.len());
    for m in &final_lat {
        let l = ours
            .latency
            .iter()
            .find(|l| l.target.to_string() == m["target"].as_str().unwrap())
            .unwrap_or_else(|| panic!("{m} not in our results"));
        assert!(close(l.latency_s, &m["latency_s"]), "{m} {l:?}");
        assert!(close(l.sigma_s, &m["sigma_s"]), "{m} {l:?}");
        assert!(close(l.coverage_s, &m["coverage_s"]), "{m} {l:?}");
        assert_eq!(u64::from(l.pieces), m["pieces"].as_u64().unwrap(), "{m}");
    }
    let fb = final_bias.as_ref().expect("Cyclone got the final biases");
    let ob = ours.radar_bias.as_ref().unwrap();
    assert_eq!(fb["method"], "information");
    assert_eq!(fb["final"], true);
    let radars = fb["radars"].as_array().unwrap();
    assert_eq!(radars.len(), ob.radars.len());
    for (m, r) in radars.iter().zip(&ob.radars) {
        assert_eq!(
            (m["sac"].as_u64(), m["sic"].as_u64()),
            (Some(u64::from(r.sensor.sac)), Some(u64::from(r.sensor.sic)))
        );
        for t in &r.terms {
            assert!(close(t.estimate, &m["estimate"][t.term.index()]), "{m}");
            assert!(close(t.sigma, &m["sigma"][t.term.index()]), "{m}");
        }
    }
    let cov = fb["covariance"].as_array().unwrap();
    assert_eq!(cov.len(), ob.covariance.len());
    assert!(ob.covariance.iter().zip(cov).all(|(a, b)| close(*a, b)));

    // 2. Cyclone publishes the raw feed as AsterixPacket; our ingest reads the topic
    let rt = dir.join("topic.json");
    let domain = common::domain("dds::cyclone_dds_reads_our_results_and_feeds_our_ingest/packets");
    let publisher = peer(&[
        &domain.to_string(),
        "publish",
        sim.join("asterix.ast").to_str().unwrap(),
        "60",
    ]);
    let (code, err) = run_launch(&launch_file(&dir, "topic", domain, &rt, &[]), false);
    let _ = publisher.wait();
    assert_eq!(code, 0, "{err}");
    common::assert_same_results(&common::read_results(&rt), &ours);
}

struct Node(std::process::Child);

impl Node {
    /// Its exit code, waiting at most `limit` (then the test fails naming `what`).
    fn exit_code(&mut self, limit: Duration, what: &str) -> Option<i32> {
        let start = Instant::now();
        loop {
            if let Some(st) = self.0.try_wait().unwrap() {
                return st.code();
            }
            assert!(start.elapsed() < limit, "{what} did not finish");
            std::thread::sleep(Duration::from_millis(100));
        }
    }
}

impl Drop for Node {
    fn drop(&mut self) {
        let _ = self.0.kill();
    }
}

fn node(exec: &str, domain: common::Domain, params: &[(&str, String)], log: &Path) -> Node {
    let mut cmd = Command::new(common::bin());
    cmd.args([
        "node",
        exec,
        "--ros-args",
        "--params-file",
        &params_file(),
        "-p",
        &format!("domain_id:={domain}"),
    ]);
    for (k, v) in params {
        cmd.args(["-p", &format!("{k}:={v}")]);
    }
    let f = std::fs::File::create(log).unwrap();
    Node(cmd.stdout(Stdio::null()).stderr(f).spawn().unwrap())
}

/// A participant of the test's own on `domain` (loopback), node `/test/<name>`; inside a
/// tokio runtime.
fn test_bus(domain: common::Domain, name: &str) -> survfuse::nodes::bus::Bus {
    use survfuse::nodes::bus::{Bus, DdsSettings};
    Bus::dds(
        &DdsSettings {
            domain_id: domain.id(),
            ..Default::default()
        },
        "/test",
        name,
        Default::default(),
    )
    .unwrap()
}

/// Waits (at most 90 s) until ingest's status says it has read `fraction` of its input.
async fn ingest_reaches(bus: &survfuse::nodes::bus::Bus, fraction: f64) {
    source_reaches(bus, "asterix_ingest", fraction, None).await;
}

/// Waits (at most 90 s) until the status of the source node `node` says it has read
/// `fraction` of its input; the last status of node `watch` seen by then, if any.
async fn source_reaches(
    bus: &survfuse::nodes::bus::Bus,
    node: &str,
    fraction: f64,
    watch: Option<&str>,
) -> Option<survfuse::ros::msg::StreamStatus> {
    let mut status = bus
        .snapshot_subscriber::<survfuse::ros::msg::StreamStatus>("/surveillance/status")
        .unwrap();
    let mut watched = None;
    let waited = tokio::time::timeout(Duration::from_secs(90), async {
        while let Some(s) = status.recv().await {
            let reached = s.node.ends_with(node) && s.progress >= fraction;
            if watch.is_some_and(|w| s.node.ends_with(w)) {
                watched = Some(s);
            }
            if reached {
                break;
            }
        }
    })
    .await;
    assert!(waited.is_ok(), "{node} made no progress in 90 s");
    watched
}

/// The thesis hour, simulated once, and the undisturbed run of the four nodes on it (in one
/// process): the feed and the results every kill-and-restart run is compared with.
fn thesis_reference() -> &'static (PathBuf, PathBuf, String) {
    static REF: std::sync::OnceLock<(PathBuf, PathBuf, String)> = std::sync::OnceLock::new();
    REF.get_or_init(|| {
        let dir = common::scratch("dds-restart");
        let input = common::simulate(&dir, "thesis")
            .join("asterix.ast")
            .display()
            .to_string();
        let reference = dir.join("reference.json");
        let (code, err) = run_launch(
            &launch_file(
                &dir,
                &input,
                common::domain("dds::thesis_reference"),
                &reference,
                &[("track_association", "track_timeout_s", "60")],
            ),
            true,
        );
        assert_eq!(code, 0, "{err}");
        // its nodes' summaries, for what a restarted run can be expected to lose
        std::fs::write(dir.join("reference.log"), &err).unwrap();
        (dir, reference, input)
    })
}

/// The thesis hour's datagrams in a bag (`/asterix/packets`), for a live feed.
fn thesis_packets() -> &'static PathBuf {
    static BAG: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    BAG.get_or_init(|| {
        let (dir, _, input) = thesis_reference();
        let bag = dir.join("packets");
        common::run_ok(
            Command::new(common::bin())
                .args(["record", input, "--topics", "/asterix/packets", "--params"])
                .arg(params_file())
                .arg("--out")
                .arg(&bag),
        );
        bag
    })
}

/// A run of the four node processes on the thesis hour at 200× real time (18 s; tracks are
/// cut after 60 s without reports, so segments and biases flow during the run) in which
/// `victim` is killed (SIGKILL) once ingest has read a random share of the feed between 20 and
/// 80 %, and started again. `garbage`: a participant of the test's first sends five messages
/// that do not decode under the Segment type's name. Returns the run's directory (logs
/// `<node>.log`, the restarted one's `second.log`), its results and the nodes' exit codes.
fn kill_and_restart(
    victim: &str,
    domain: common::Domain,
    garbage: bool,
) -> (
    PathBuf,
    Results,
    Vec<(String, Option<i32>)>,
    survfuse::ros::msg::StreamStatus,
) {
    use survfuse::ros::msg::RosMessage;
    let (base, _, input) = thesis_reference();
    let dir = base.join(victim);
    std::fs::create_dir_all(&dir).unwrap();
    let seed = victim.bytes().fold(std::process::id() as u64, |h, b| {
        (h * 31 + b as u64) % 1_000_003
    });
    let at = 0.2 + 0.6 * (seed % 1000) as f64 / 1000.0;
    eprintln!("{victim}: killed at {:.0} % of the feed", at * 100.0);
    let results = dir.join("results.json");
    // a restarted ingest takes a live feed (a file would be read again from its start): the
    // thesis hour's datagrams replayed from a bag on /asterix/packets
    let live = victim == "asterix_ingest";
    let params = |exec: &str| -> Vec<(&'static str, String)> {
        match exec {
            "asterix_ingest" if live => vec![("input", "topic".into())],
            "asterix_ingest" => vec![("input", input.clone()), ("rate", "200".into())],
            "track_association" => vec![("track_timeout_s", "60".into())],
            "adsb_latency_corrector" => {
                vec![("results_json", results.display().to_string())]
            }
            _ => vec![],
        }
    };
    let short = |exec: &str| match exec {
        "asterix_ingest" => "ingest",
        "track_association" => "assoc",
        "radar_bias_estimator" => "bias",
        _ => "corrector",
    };
    let mut nodes: Vec<(&str, Node)> = [
        "asterix_ingest",
        "track_association",
        "radar_bias_estimator",
        "adsb_latency_corrector",
    ]
    .into_iter()
    .map(|e| {
        let mut p = params(e);
        if e == victim && e == "adsb_latency_corrector" {
            p[0].1 = dir.join("first.json").display().to_string();
        }
        let log = if e == victim {
            "first".into()
        } else {
            short(e).to_string()
        };
        (
            short(e),
            node(e, domain, &p, &dir.join(format!("{log}.log"))),
        )
    })
    .collect();
    if live {
        let replay = node(
            "replay",
            domain,
            &[
                ("bag", thesis_packets().display().to_string()),
                ("rate", "200".into()),
                ("topics", "[/asterix/packets]".into()),
            ],
            &dir.join("replay.log"),
        );
        nodes.push(("replay", replay));
    }

    // a participant of ours that sends garbage under the Segment type's name
    #[derive(Clone, serde::Serialize, serde::Deserialize)]
    struct Garbage {
        x: u8,
    }
    impl RosMessage for Garbage {
        const PACKAGE: &'static str = "survfuse_msgs";
        const NAME: &'static str = "Segment";
        const DEFINITION: &'static str = "uint8 x\n";
    }
    let rt = tokio::runtime::Runtime::new().unwrap();
    // kept to the end: its (latched) garbage reaches a reader whose match completes late,
    // as on a loaded machine, rather than going with a participant that has gone
    let bus = rt.block_on(async { test_bus(domain, "garbage") });
    let garbage_writer =
        garbage.then(|| bus.publisher::<Garbage>("/surveillance/segments").unwrap());
    let last = rt.block_on(async {
        if let Some(p) = &garbage_writer {
            p.wait_for_subscribers(2, Duration::from_secs(20)).await;
            for _ in 0..5 {
                p.publish(Garbage { x: 7 }).await.unwrap();
            }
        }
        // by ingest's own progress, not a fixed delay, so a slow start-up does not move the
        // kill to the beginning
        let source = if live { "replay" } else { "asterix_ingest" };
        source_reaches(&bus, source, at, Some(victim)).await
    });
    let last = last.unwrap_or_else(|| panic!("no status of {victim} before the kill"));
    let i = nodes.iter().position(|(n, _)| *n == short(victim)).unwrap();
    drop(nodes.remove(i));
    std::thread::sleep(Duration::from_millis(300));
    nodes.push((
        "second",
        node(victim, domain, &params(victim), &dir.join("second.log")),
    ));
    let codes: Vec<(String, Option<i32>)> = nodes
        .iter_mut()
        .map(|(n, c)| (n.to_string(), c.exit_code(Duration::from_secs(150), n)))
        .collect();
    drop((garbage_writer, bus));
    for (n, c) in &codes {
        let log = std::fs::read_to_string(dir.join(format!("{n}.log"))).unwrap();
        assert!(!log.contains("panicked"), "{n} panicked:\n{log}");
        // 0, or 3 where skipped input was counted
        assert!(matches!(c, Some(0) | Some(3)), "{n}: exit {c:?}\n{log}");
    }
    (dir.clone(), common::read_results(&results), codes, last)
}

/// The number just before the first `what` in `text`.
fn count_before(text: &str, what: &str) -> u64 {
    text.find(what)
        .and_then(|i| text[..i].split_whitespace().last())
        .and_then(|v| v.parse().ok())
        .unwrap_or_else(|| panic!("no number before '{what}' in:\n{text}"))
}

/// What a run with `victim` killed and restarted lost of the undisturbed run's reports in
/// reference trajectories (latency model), and what it may lose: the reports that reached
/// neither the victim nor its successor — the feed's, less those the victim had by its last
/// status before the kill and those its successor took (its summary) — and, for the
/// association, those it held in open tracks (at most its undisturbed run's peak), with 1 %
/// of the feed besides for tracks cut differently. On a loaded machine the successor starts
/// later and more of the feed passes while it is down: that loss is counted, not guessed.
fn lost_and_accounted(
    dir: &Path,
    victim: &str,
    last: &survfuse::ros::msg::StreamStatus,
    run: &Results,
    reference: &Results,
) -> (u64, u64) {
    let undisturbed = std::fs::read_to_string(dir.join("../reference.log")).unwrap();
    let line = |text: &str, node: &str| -> String {
        text.lines()
            .find(|l| l.contains(&format!("{node}: ")) && l.contains("finished"))
            .or_else(|| text.lines().find(|l| l.starts_with(&format!("{node}: "))))
            .unwrap_or_else(|| panic!("no summary of {node} in:\n{text}"))
            .to_string()
    };
    let ingest = line(&undisturbed, "asterix_ingest");
    let feed = count_before(&ingest, " plots,") + count_before(&ingest, " ADS-B reports");
    let second = std::fs::read_to_string(dir.join("second.log")).unwrap();
    let second = line(&second, victim);
    let (counts, took_after) = if victim == "asterix_ingest" {
        let took = count_before(&second, " plots,") + count_before(&second, " ADS-B reports");
        (last.topics_out.iter().zip(&last.counts_out), took)
    } else {
        let took = count_before(&second, " reports by address")
            + count_before(&second, " by Mode 3/A")
            + count_before(&second, " unassociated");
        (last.topics_in.iter().zip(&last.counts_in), took)
    };
    let took_before: u64 = counts
        .filter(|(t, _)| {
            [survfuse::ros::topics::PLOTS, survfuse::ros::topics::ADSB].contains(&t.as_str())
        })
        .map(|(_, n)| n)
        .sum();
    let held = if victim == "track_association" {
        number_after(&line(&undisturbed, "track_association"), "at most ")
    } else {
        0
    };
    let missed = feed.saturating_sub(took_before + took_after);
    let points =
        |v: &Results| v.references.as_ref().unwrap().digest[&"latency".parse().unwrap()].points;
    let lost = points(reference).saturating_sub(points(run));
    eprintln!(
        "{victim} restarted: {lost} of {} reports in references lost; {missed} reached neither it nor its successor ({took_before} before the kill, {took_after} after), {held} held at most",
        points(reference)
    );
    (lost, missed + held + feed / 100)
}

/// The first line of `log` that contains `what`.
fn log_line(dir: &Path, log: &str, what: &str) -> String {
    let text = std::fs::read_to_string(dir.join(log)).unwrap();
    text.lines()
        .find(|l| l.contains(what))
        .unwrap_or_else(|| panic!("no '{what}' in {log}:\n{text}"))
        .to_string()
}

/// The word after the first `after` in `text`, parsed.
fn value_after<T: std::str::FromStr>(text: &str, after: &str) -> T {
    text.split(after)
        .nth(1)
        .and_then(|v| v.split_whitespace().next())
        .and_then(|v| v.parse().ok())
        .unwrap_or_else(|| panic!("no value after '{after}' in:\n{text}"))
}

/// The number after `after` in `line`.
fn number_after(line: &str, after: &str) -> u64 {
    line.split(after)
        .nth(1)
        .and_then(|v| v.split(|c: char| !c.is_ascii_digit()).next())
        .and_then(|v| v.parse().ok())
        .unwrap_or_else(|| panic!("no number after '{after}' in {line}"))
}

/// Killed and restarted mid-stream, the corrector gets every event and every bias version
/// published before it started (both topics are latched) and ends with the undisturbed
/// run's results, to the last bit; garbage on the segments topic is skipped and counted.
#[test]
fn a_restarted_corrector_gets_the_latched_events_and_bad_messages_are_skipped() {
    let _run = shared_run();
    let (dir, restarted, codes, _) = kill_and_restart(
        "adsb_latency_corrector",
        common::domain(
            "dds::a_restarted_corrector_gets_the_latched_events_and_bad_messages_are_skipped",
        ),
        true,
    );
    // the bias estimator saw the garbage: it skipped it and says it lost data
    let bias_log = std::fs::read_to_string(dir.join("bias.log")).unwrap();
    assert!(
        bias_log.contains("skipped a message that does not decode"),
        "{bias_log}"
    );
    assert!(
        codes.iter().any(|(n, c)| n == "bias" && *c == Some(3)),
        "{codes:?}"
    );
    // the restarted corrector started from the first event, with its own biases
    let line = log_line(&dir, "second.log", "first event");
    assert_eq!(number_after(&line, "first event "), 0, "{line}");
    assert_eq!(number_after(&line, "since version "), 0, "{line}");
    common::assert_same_results(&restarted, &common::read_results(&thesis_reference().1));
}

/// Killed and restarted mid-stream, the radar bias estimator gets every event published
/// before it started (latched) and the corrector waits for its versions: the final biases,
/// UL and references are the undisturbed run's, to the last bit.
#[test]
fn a_restarted_bias_estimator_ends_with_the_undisturbed_results() {
    let _run = shared_run();
    let (dir, restarted, _, _) = kill_and_restart(
        "radar_bias_estimator",
        common::domain("dds::a_restarted_bias_estimator_ends_with_the_undisturbed_results"),
        false,
    );
    let second = std::fs::read_to_string(dir.join("second.log")).unwrap();
    assert!(!second.contains("messages missing"), "{second}");
    common::assert_same_results(&restarted, &common::read_results(&thesis_reference().1));
}

/// The whole `thesis` feed (82 169 reports, published as fast as DDS takes them) reaches the
/// association node: every report ingest published is received, none evicted or dropped.
#[test]
fn the_whole_thesis_feed_crosses_dds_without_loss() {
    let _alone = ALONE.write().unwrap_or_else(|e| e.into_inner());
    let out = Command::new(common::bin())
        .args(["bench", "dds", "--domain-id"])
        .arg(common::domain("dds::the_whole_thesis_feed_crosses_dds_without_loss").to_string())
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{stdout}\n{stderr}");
    let line = stdout
        .lines()
        .find(|l| l.starts_with("dds: ingest → association"))
        .unwrap_or_else(|| panic!("no DDS row in:\n{stdout}"));
    assert!(line.contains("82169 of 82169 reports (no loss)"), "{line}");
    // and with each datagram's reports in one message: as many arrays came as went, and
    // they held every report
    let line = stdout
        .lines()
        .find(|l| l.starts_with("dds, arrays: ingest → association"))
        .unwrap_or_else(|| panic!("no arrays row in:\n{stdout}"));
    let (got, sent): (u64, u64) = (value_after(line, "association"), value_after(line, " of "));
    assert!(got == sent && got > 10_000, "{line}");
    assert!(line.contains(" arrays, 82169 reports (no loss)"), "{line}");
    // the four processes' CPU: some, and no more than two cores over the whole run's wall
    let cpu = stdout
        .lines()
        .find(|l| l.starts_with("dds: CPU of the four processes"))
        .unwrap_or_else(|| panic!("no CPU row in:\n{stdout}"));
    let user: f64 = value_after(cpu, "user ");
    let system: f64 = value_after(cpu, "+ system ");
    let wall: f64 = value_after(&stdout, "last result (");
    assert!(user > 0.1 && system >= 0.0, "{cpu}");
    let cores = std::thread::available_parallelism().map_or(2, |n| n.get()) as f64;
    assert!(
        user + system <= cores * wall * 1.05,
        "{cpu} in {wall} s wall"
    );
    // the datagrams the kernel dropped meanwhile, counted where Linux counts them, and the
    // setting named when there were some and it is below what RustDDS asks
    if std::path::Path::new("/proc/net/snmp").exists() {
        let drops = stdout
            .lines()
            .find(|l| l.starts_with("dds: UDP datagrams the kernel dropped"))
            .unwrap_or_else(|| panic!("no drops row in:\n{stdout}"));
        let n: u64 = value_after(drops, "dropped ");
        let cap: u64 = std::fs::read_to_string("/proc/sys/net/core/rmem_max")
            .map_or(u64::MAX, |t| t.trim().parse().unwrap_or(u64::MAX));
        assert_eq!(
            drops.contains("sysctl -w net.core.rmem_max="),
            n > 0 && cap < 8 << 20,
            "{drops}"
        );
    }
}

/// A subscriber that stalls: the corrector is stopped (SIGSTOP) for 10 s a fifth of the way
/// into the feed while ingest goes on publishing, then continued. Ingest's memory stays that
/// of a normal run and the others end cleanly. The corrector either loses nothing (reliable
/// writers keep what it has not acknowledged: its results are the undisturbed one-process
/// run's) or, when RustDDS's loops ended on the EINTR that Linux gives `epoll_wait` after a
/// stop and continue, it says so and exits 1 — never a silent hang.
#[test]
fn a_subscriber_stalled_for_ten_seconds_loses_nothing_or_says_why() {
    let _run = shared_run();
    let dir = common::scratch("dds-stall");
    let sim = smoke(&dir);
    let input = sim.join("asterix.pcap").display().to_string();
    let reference = dir.join("reference.json");
    let domain =
        common::domain("dds::a_subscriber_stalled_for_ten_seconds_loses_nothing_or_says_why");
    let (code, err) = run_launch(&launch_file(&dir, &input, domain, &reference, &[]), true);
    assert_eq!(code, 0, "{err}");

    let stalled = dir.join("stalled.json");
    // each waits for the other three (and their readers) before it sends, so the stall
    // comes mid-stream, not during discovery
    let peers = |me: &str| {
        let others: Vec<&str> = [
            "asterix_ingest",
            "track_association",
            "radar_bias_estimator",
            "adsb_latency_corrector",
        ]
        .into_iter()
        .filter(|n| *n != me)
        .collect();
        ("peers", format!("[{}]", others.join(",")))
    };
    // the smoke feed's 407 s of data at 30× real time: about 14 s of publishing
    let mut ingest = node(
        "asterix_ingest",
        domain,
        &[
            ("input", input.clone()),
            ("rate", "30".into()),
            peers("asterix_ingest"),
        ],
        &dir.join("ingest.log"),
    );
    let mut assoc = node(
        "track_association",
        domain,
        &[peers("track_association")],
        &dir.join("assoc.log"),
    );
    let mut bias = node(
        "radar_bias_estimator",
        domain,
        &[peers("radar_bias_estimator")],
        &dir.join("bias.log"),
    );
    let mut corrector = node(
        "adsb_latency_corrector",
        domain,
        &[
            ("results_json", stalled.display().to_string()),
            peers("adsb_latency_corrector"),
        ],
        &dir.join("corrector.log"),
    );
    let rt = tokio::runtime::Runtime::new().unwrap();
    rt.block_on(async {
        let bus = test_bus(domain, "watch");
        ingest_reaches(&bus, 0.2).await;
    });
    let pid = corrector.0.id() as i32;
    // SAFETY: kill(2) on our own child.
    unsafe { libc::kill(pid, libc::SIGSTOP) };
    std::thread::sleep(Duration::from_secs(10));
    // SAFETY: as above.
    unsafe { libc::kill(pid, libc::SIGCONT) };
    let mut corrector_code = None;
    for (n, c) in [
        ("ingest", &mut ingest),
        ("assoc", &mut assoc),
        ("bias", &mut bias),
        ("corrector", &mut corrector),
    ] {
        let code = c.exit_code(Duration::from_secs(150), n);
        let log = std::fs::read_to_string(dir.join(format!("{n}.log"))).unwrap();
        if n == "corrector" {
            corrector_code = code;
            if code == Some(1) {
                assert!(log.contains("DDS has stopped in this process"), "{log}");
                eprintln!("the continued corrector's DDS had ended; it said so and exited 1");
            } else {
                assert_eq!(code, Some(0), "{n}:\n{log}");
            }
        } else {
            assert_eq!(code, Some(0), "{n}:\n{log}");
        }
    }
    // ingest was still publishing while the corrector was stopped
    let ingest_log = std::fs::read_to_string(dir.join("ingest.log")).unwrap();
    let peak: u64 = value_after(&ingest_log, "peak memory ");
    eprintln!("ingest's peak memory with a stalled subscriber: {peak} MB");
    assert!(peak < 100, "ingest peak memory {peak} MB");
    if corrector_code == Some(0) {
        common::assert_same_results(
            &common::read_results(&stalled),
            &common::read_results(&reference),
        );
    }
}

/// A slow subscriber of ingest that reports what it has taken, as every node does: ingest
/// holds its publishing at `max_in_flight` for it, and after its end keeps its writers until
/// the subscriber has everything (it drains the last ones at 50 a second, far beyond the 2 s
/// a node used to linger) — every plot and report arrives.
#[test]
fn a_slow_subscriber_holds_ingest_and_gets_everything() {
    use survfuse::ros::msg::{AdsbReport, RadarPlot, StreamStatus};
    let _run = shared_run();
    let dir = common::scratch("dds-slow");
    let input = smoke(&dir).join("asterix.pcap").display().to_string();
    let (domain, window) = (
        common::domain("dds::a_slow_subscriber_holds_ingest_and_gets_everything"),
        300u64,
    );
    let mut ingest = node(
        "asterix_ingest",
        domain,
        &[
            ("input", input),
            ("max_in_flight", window.to_string()),
            ("peers", "[slow]".into()),
        ],
        &dir.join("ingest.log"),
    );
    let (plots_t, adsb_t) = ("/surveillance/radar/plots", "/surveillance/adsb/reports");
    let rt = tokio::runtime::Runtime::new().unwrap();
    let (taken, ended_with, most_in_flight, alive_at_last) = rt.block_on(async {
        let bus = test_bus(domain, "slow");
        let mut plots = bus.subscriber::<RadarPlot>(plots_t).unwrap();
        let mut adsb = bus.subscriber::<AdsbReport>(adsb_t).unwrap();
        let mut statuses = bus
            .snapshot_subscriber::<StreamStatus>("/surveillance/status")
            .unwrap();
        let out = bus
            .publisher::<StreamStatus>("/surveillance/status")
            .unwrap();
        let mut taken = [0u64; 2];
        let (mut published, mut ended_with) = ([0u64; 2], None::<[u64; 2]>);
        let (mut most_in_flight, mut alive_at_last) = (0u64, false);
        let mut every = tokio::time::interval(Duration::from_millis(200));
        let deadline = tokio::time::Instant::now() + Duration::from_secs(120);
        while tokio::time::Instant::now() < deadline {
            if let Some(e) = ended_with
                && taken == e
            {
                alive_at_last = matches!(ingest.0.try_wait(), Ok(None));
                break;
            }
            // slow at the end: what is still in flight when ingest ends takes seconds
            let pause = if ended_with.is_some() { 20 } else { 1 };
            tokio::select! {
                _ = every.tick() => {
                    let s = StreamStatus {
                        node: "slow".into(),
                        topics_in: vec![plots_t.into(), adsb_t.into()],
                        counts_in: taken.to_vec(),
                        ..Default::default()
                    };
                    out.publish(s).await.unwrap();
                }
                Some(s) = statuses.recv() => if s.node.ends_with("asterix_ingest") {
                    for (k, t) in [plots_t, adsb_t].iter().enumerate() {
                        if let Some(i) = s.topics_out.iter().position(|x| x == t) {
                            published[k] = published[k].max(s.counts_out[i]);
                        }
                    }
                    if s.end_of_stream {
                        ended_with = Some(published);
                    }
                },
                Some(_) = plots.recv() => {
                    taken[0] += 1;
                    tokio::time::sleep(Duration::from_millis(pause)).await;
                }
                Some(_) = adsb.recv() => {
                    taken[1] += 1;
                    tokio::time::sleep(Duration::from_millis(pause)).await;
                }
            }
            for k in 0..2 {
                most_in_flight = most_in_flight.max(published[k].saturating_sub(taken[k]));
            }
        }
        (taken, ended_with, most_in_flight, alive_at_last)
    });
    let code = ingest.exit_code(Duration::from_secs(60), "ingest");
    let log = std::fs::read_to_string(dir.join("ingest.log")).unwrap();
    assert_eq!(code, Some(0), "{log}");
    let ended_with = ended_with.unwrap_or_else(|| panic!("no end of stream from ingest:\n{log}"));
    assert_eq!(taken, ended_with, "every plot and report arrived");
    assert!(
        ended_with[0] > 500 && ended_with[1] > 2_000,
        "{ended_with:?}"
    );
    // ingest's own counts lag: what it had published was at most the window ahead
    assert!(most_in_flight <= window, "{most_in_flight} in flight");
    assert!(
        alive_at_last,
        "ingest had gone before the last report was taken"
    );
    let held: f64 = value_after(&log, "held ");
    assert!(held > 0.0, "ingest was never held:\n{log}");
}

/// An idle node stopped for a second and continued (what Ctrl-Z then `fg` does): RustDDS's
/// event and discovery loops end on the EINTR of their `epoll_wait`, so the node can no
/// longer send or receive; it says so and exits 1 instead of waiting forever.
#[test]
fn a_node_whose_dds_died_after_a_stop_says_so_and_exits() {
    let _run = shared_run();
    let dir = common::scratch("dds-stop-continue");
    let mut n = node(
        "radar_bias_estimator",
        common::domain("dds::a_node_whose_dds_died_after_a_stop_says_so_and_exits"),
        &[],
        &dir.join("bias.log"),
    );
    // stopped once its DDS runs (it says so), not after a guessed start-up time
    let start = Instant::now();
    while !std::fs::read_to_string(dir.join("bias.log")).is_ok_and(|l| l.contains("DDS domain")) {
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "the node did not start its DDS participant within 60 s"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
    let pid = n.0.id() as i32;
    // SAFETY: kill(2) on our own child.
    unsafe { libc::kill(pid, libc::SIGSTOP) };
    std::thread::sleep(Duration::from_secs(1));
    // SAFETY: as above.
    unsafe { libc::kill(pid, libc::SIGCONT) };
    // within 20 s: it checks once a second
    let code = n.exit_code(Duration::from_secs(20), "the node whose DDS ended");
    let log = std::fs::read_to_string(dir.join("bias.log")).unwrap();
    assert_eq!(code, Some(1), "{log}");
    assert!(log.contains("DDS has stopped in this process"), "{log}");
}

/// How far the results of a disturbed run are from the undisturbed one's, in σ of their
/// difference, √(σ² + σ′²) of the two estimates (a restart takes some of an aircraft's data
/// away, so its estimate is less certain, not wrong): the largest over the radar bias terms
/// and over the aircraft's UL. Every radar and every aircraft must be there, and at least
/// 80 % of the reference trajectories.
fn deviation_in_sigma(run: &Results, reference: &Results) -> (f64, f64) {
    let radars = |v: &Results| v.radar_bias.as_ref().unwrap().radars.clone();
    let (rr, br) = (radars(reference), radars(run));
    assert_eq!(br.len(), rr.len(), "radars");
    let mut bias = 0f64;
    for (r, b) in rr.iter().zip(&br) {
        assert_eq!(r.sensor, b.sensor);
        for (e, x) in r.terms.iter().zip(&b.terms) {
            bias = bias.max((x.estimate - e.estimate).abs() / e.sigma.hypot(x.sigma));
        }
    }
    let uls = |v: &Results| -> std::collections::BTreeMap<String, (f64, f64)> {
        v.latency
            .iter()
            .map(|l| (l.target.to_string(), (l.latency_s, l.sigma_s)))
            .collect()
    };
    let (ru, bu) = (uls(reference), uls(run));
    assert_eq!(
        bu.keys().collect::<Vec<_>>(),
        ru.keys().collect::<Vec<_>>(),
        "aircraft with a UL"
    );
    let ul = ru
        .iter()
        .map(|(k, (e, s))| (bu[k].0 - e).abs() / s.hypot(bu[k].1))
        .fold(0f64, f64::max);
    (bias, ul)
}

/// Killed and restarted mid-stream, the association loses the tracks it had open (their
/// sections and pieces so far; the noise it had accumulated): its successor numbers its
/// events on from its predecessor's (from the subscribers' statuses), every node ends, and
/// the biases and UL stay within 3 σ of the undisturbed run's (σ of the difference;
/// measured in two runs: biases within 0.5 and 0.9 σ, UL within 1.4 and 0.8 σ — in the
/// first the worst aircraft lost 279 of its 1 034 s and its UL's σ went from 8 to 17 ms),
/// and the references lose no more than what it held and what passed while it was down
/// (killed at 37 %: 14 732 of 82 156 reports lost; 3 390 passed, 18 852 held at most).
#[test]
fn a_restarted_association_numbers_on_and_the_results_stay_close() {
    let _run = shared_run();
    let (dir, restarted, _, last) = kill_and_restart(
        "track_association",
        common::domain("dds::a_restarted_association_numbers_on_and_the_results_stay_close"),
        false,
    );
    let line = log_line(&dir, "second.log", "a predecessor handed on");
    assert!(number_after(&line, "handed on ") > 0, "{line}");
    for log in ["bias.log", "corrector.log"] {
        let text = std::fs::read_to_string(dir.join(log)).unwrap();
        assert!(!text.contains("out of order"), "{log}:\n{text}");
    }
    let reference = common::read_results(&thesis_reference().1);
    let (bias, ul) = deviation_in_sigma(&restarted, &reference);
    eprintln!("association restarted: biases within {bias:.2} σ, UL within {ul:.2} σ");
    assert!(bias < 3.0 && ul < 3.0, "biases {bias:.2} σ, UL {ul:.2} σ");
    let (lost, accounted) =
        lost_and_accounted(&dir, "track_association", &last, &restarted, &reference);
    assert!(
        lost <= accounted,
        "{lost} reports lost, {accounted} accounted for"
    );
}

/// Killed and restarted mid-stream on a live feed (datagrams on `/asterix/packets`), ingest
/// loses what came while it was down (about a second: 200 s of the feed at 200×; the tracks
/// that spanned it are cut); its successor's reports are taken after its predecessor's, and
/// the biases and UL stay within 3 σ of the undisturbed run's (σ of the difference;
/// measured in two runs: biases within 0.6 and 0.2 σ, UL within 0.6 and 0.4 σ), and the
/// references lose no more than what passed while it was down (killed at 41 %: 2 993 of
/// 82 156 reports lost, 4 035 passed).
#[test]
fn a_restarted_ingest_on_a_live_feed_and_the_results_stay_close() {
    let _run = shared_run();
    let (dir, restarted, _, last) = kill_and_restart(
        "asterix_ingest",
        common::domain("dds::a_restarted_ingest_on_a_live_feed_and_the_results_stay_close"),
        false,
    );
    let assoc = std::fs::read_to_string(dir.join("assoc.log")).unwrap();
    assert!(assoc.contains(" 0 never came"), "{assoc}");
    let reference = common::read_results(&thesis_reference().1);
    let (bias, ul) = deviation_in_sigma(&restarted, &reference);
    eprintln!("ingest restarted: biases within {bias:.2} σ, UL within {ul:.2} σ");
    assert!(bias < 3.0 && ul < 3.0, "biases {bias:.2} σ, UL {ul:.2} σ");
    let (lost, accounted) =
        lost_and_accounted(&dir, "asterix_ingest", &last, &restarted, &reference);
    assert!(
        lost <= accounted,
        "{lost} reports lost, {accounted} accounted for"
    );
}

/// The reports the association took, from its summary line in `log`: by address, by
/// Mode 3/A and unassociated.
fn association_reports(log: &str) -> u64 {
    let line = log
        .lines()
        .find(|l| l.contains("track_association: ") && l.contains("reports by address"))
        .unwrap_or_else(|| panic!("no association summary in:\n{log}"));
    let after = line.split("track_association: ").nth(1).unwrap();
    let num = |key: &str| -> u64 {
        let before = after.split(key).next().unwrap();
        before
            .rsplit(|c: char| !c.is_ascii_digit())
            .find(|w| !w.is_empty())
            .and_then(|w| w.parse().ok())
            .unwrap_or_else(|| panic!("no count before '{key}' in {line}"))
    };
    num(" reports by address") + num(" by Mode 3/A") + num(" unassociated")
}

/// Hot standby: two ingest processes (two hosts, a line each) publish into one domain; line
/// A misses one datagram in twenty and its ingest is killed halfway. The association
/// recognises each report the other had given by its content, takes every report of the
/// feed once, and the results are the undisturbed run's.
#[test]
fn two_ingests_on_one_domain_give_each_report_once_and_killing_one_loses_nothing() {
    use survfuse::sim::{Scenario, Simulation};
    let _run = shared_run();
    let domain = common::domain(
        "dds::two_ingests_on_one_domain_give_each_report_once_and_killing_one_loses_nothing",
    );
    let (base, reference, input) = thesis_reference();
    let dir = base.join("standby");
    std::fs::create_dir_all(&dir).unwrap();
    // the thesis feed again (the simulation is deterministic), less one datagram in twenty
    let sim = Simulation::run(&Scenario::load("thesis").unwrap()).unwrap();
    let line_a: Vec<_> = sim
        .datagrams
        .iter()
        .enumerate()
        .filter(|(k, _)| k % 20 != 3)
        .map(|(_, d)| d.clone())
        .collect();
    let a = dir.join("line_a.ast");
    survfuse::sim::output::write_raw(&a, &line_a).unwrap();
    let results = dir.join("results.json");
    let ingest = |input: String| vec![("input", input), ("rate", "200".to_string())];
    let mut first = Some(node(
        "asterix_ingest",
        domain,
        &ingest(a.display().to_string()),
        &dir.join("ingest_a.log"),
    ));
    let mut nodes = [
        (
            "ingest_b",
            node(
                "asterix_ingest",
                domain,
                &ingest(input.clone()),
                &dir.join("ingest_b.log"),
            ),
        ),
        (
            "assoc",
            node(
                "track_association",
                domain,
                &[("track_timeout_s", "60".into())],
                &dir.join("assoc.log"),
            ),
        ),
        (
            "bias",
            node("radar_bias_estimator", domain, &[], &dir.join("bias.log")),
        ),
        (
            "corrector",
            node(
                "adsb_latency_corrector",
                domain,
                &[("results_json", results.display().to_string())],
                &dir.join("corrector.log"),
            ),
        ),
    ];
    let rt = tokio::runtime::Runtime::new().unwrap();
    let bus = rt.block_on(async { test_bus(domain, "standby_watch") });
    rt.block_on(ingest_reaches(&bus, 0.5));
    // line A's host goes down
    drop(first.take());
    let codes: Vec<(&str, Option<i32>)> = nodes
        .iter_mut()
        .map(|(n, c)| (*n, c.exit_code(Duration::from_secs(150), n)))
        .collect();
    drop(bus);
    let assoc = std::fs::read_to_string(dir.join("assoc.log")).unwrap();
    for (n, c) in &codes {
        let log = std::fs::read_to_string(dir.join(format!("{n}.log"))).unwrap();
        assert_eq!(*c, Some(0), "{n} exited {c:?}:\n{log}");
    }
    let undisturbed = std::fs::read_to_string(base.join("reference.log")).unwrap();
    assert_eq!(
        association_reports(&assoc),
        association_reports(&undisturbed),
        "each report once, none lost:\n{assoc}"
    );
    assert!(
        assoc.contains("2 ingest publishers"),
        "the association told the two ingests apart:\n{assoc}"
    );
    let run = common::read_results(&results);
    let (bias, ul) = deviation_in_sigma(&run, &common::read_results(reference));
    eprintln!("hot standby: biases within {bias:.2} σ, UL within {ul:.2} σ of the undisturbed run");
    assert!(bias < 1.0 && ul < 1.0, "biases {bias:.2} σ, UL {ul:.2} σ");
}

/// A latched writer that nobody reads keeps its topic's depth, as keep-last means, not
/// everything up to RustDDS's fallback of 8 192 samples: a late subscriber to the segments
/// topic (depth 300) gets the last 300 of 400 published 8 s before it came (RustDDS trims
/// a writer's history every 6 s). Before the writers
/// had a resource limit it got all 400, and the topics nobody in a launch subscribes to
/// (trajectory biases, 29 KB each) grew with the recording.
#[test]
fn a_writer_without_readers_keeps_its_depth_and_no_more() {
    use ros2_client::qos::{Durability, History, WhenFull};
    use ros2_client::{Context, MessageTypeName, Name, NodeName, NodeOptions, QosProfile};
    use survfuse::ros::msg::RosMessage;
    let _run = shared_run();
    #[derive(Clone, serde::Serialize, serde::Deserialize)]
    struct Numbered {
        n: u32,
    }
    impl RosMessage for Numbered {
        const PACKAGE: &'static str = "survfuse_msgs";
        const NAME: &'static str = "Segment";
        const DEFINITION: &'static str = "uint32 n\n";
    }
    let domain = common::domain("dds::a_writer_without_readers_keeps_its_depth_and_no_more");
    let rt = tokio::runtime::Runtime::new().unwrap();
    let bus = rt.block_on(async { test_bus(domain, "keeper") });
    let writer = bus.publisher::<Numbered>("/surveillance/segments").unwrap();
    // bounded: this loop has been seen not to end, the writer parked for good on its send
    // buffer with no reader matched; a hang is said here as a failure
    let published = rt.block_on(async {
        tokio::time::timeout(Duration::from_secs(60), async {
            for n in 0..400 {
                writer.publish(Numbered { n }).await.unwrap();
            }
        })
        .await
    });
    assert!(
        published.is_ok(),
        "400 samples to a latched writer nobody reads did not go out in 60 s: RustDDS's send \
         buffer parked the writer (unsent backlog at its depth-300 limit?)"
    );
    // RustDDS trims a writer's history every 6 s
    std::thread::sleep(Duration::from_secs(8));
    // a late reader of its own (another participant, loopback only) with room for all
    let dp = rustdds::DomainParticipantBuilder::new(domain.id())
        .with_only_networks([std::net::IpAddr::from([127, 0, 0, 1])])
        .build()
        .unwrap();
    let ctx = Context::from_domain_participant(dp).unwrap();
    let mut node = ctx
        .new_node(
            NodeName::new("/test", "late").unwrap(),
            NodeOptions::new().enable_rosout(false),
        )
        .unwrap();
    let qos = QosProfile::publisher_default()
        .reliability_reliable(WhenFull::Block)
        .durability(Durability::TransientLocal)
        .history(History::KeepLast { depth: 10_000 });
    let topic = node
        .create_topic(
            &Name::new("/surveillance", "segments").unwrap(),
            MessageTypeName::new("survfuse_msgs", "Segment"),
            &qos,
        )
        .unwrap();
    let sub = node
        .create_subscription::<Numbered>(&topic, Some(qos))
        .unwrap();
    let mut got = Vec::new();
    let start = Instant::now();
    // until the history has come and nothing more for 3 s (at most 60 s)
    let mut last_new = Instant::now();
    while start.elapsed() < Duration::from_secs(60)
        && (got.is_empty() || last_new.elapsed() < Duration::from_secs(3))
    {
        match sub.take() {
            Ok(Some((m, _))) => {
                got.push(m.n);
                last_new = Instant::now();
            }
            _ => std::thread::sleep(Duration::from_millis(10)),
        }
    }
    drop(writer);
    // the newest 300, and one more: RustDDS's cut is `newest − limit`, inclusive
    let first = got.first().copied().unwrap_or(0);
    assert!((99..=100).contains(&first), "kept from {first} on: {got:?}");
    assert_eq!(got, (first..400).collect::<Vec<u32>>());
}

/// The tests' DDS domains come from one table (`tests/common/domains.rs`): no two of its
/// entries share a domain, each entry is taken by one place only, and no test names a
/// domain by number (`domain_id:=N`, `--domain-id N`, `ROS_DOMAIN_ID=N` in a launch or
/// parameter text, where the type [`common::Domain`] cannot guard it).
#[test]
fn every_dds_test_has_a_domain_of_its_own() {
    use std::collections::BTreeMap;
    let mut by_domain = BTreeMap::new();
    let mut by_name = BTreeMap::new();
    for (who, d) in common::domains::DOMAINS {
        assert!((1..=232).contains(d) && *d != 42, "{who}: domain {d}");
        if let Some(other) = by_domain.insert(*d, *who) {
            panic!("domain {d} is both {other}'s and {who}'s");
        }
        assert!(
            by_name.insert(*who, *d).is_none(),
            "{who} twice in the table"
        );
    }
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests");
    let mut sources = Vec::new();
    for sub in [dir.clone(), dir.join("common")] {
        for e in std::fs::read_dir(&sub).unwrap() {
            let p = e.unwrap().path();
            if p.extension().is_some_and(|x| x == "rs") && !p.ends_with("common/domains.rs") {
                sources.push((p.clone(), std::fs::read_to_string(&p).unwrap()));
            }
        }
    }
    // each entry taken exactly once, and every lookup names an entry
    let mut taken: BTreeMap<&str, Vec<String>> = BTreeMap::new();
    for (p, text) in &sources {
        // spelt in two halves, so that this test's own text is not a lookup
        let lookup = concat!("common::", "domain(");
        for (i, _) in text.match_indices(lookup) {
            let rest = text[i + lookup.len()..].trim_start();
            let Some(rest) = rest.strip_prefix('"') else {
                panic!("{}: common::domain takes a literal name", p.display());
            };
            let name = &rest[..rest.find('"').unwrap()];
            assert!(
                by_name.contains_key(name),
                "{}: the table has no entry {name}",
                p.display()
            );
            taken.entry(name).or_default().push(p.display().to_string());
        }
    }
    for who in by_name.keys() {
        let at = taken.get(who).map_or(0, Vec::len);
        assert_eq!(at, 1, "{who} taken {at} times: {:?}", taken.get(who));
    }
    // no domain by number in a launch, parameter or command-line text
    for (p, text) in &sources {
        for key in ["domain_id", "domain-id", "ROS_DOMAIN_ID"] {
            for (i, _) in text.match_indices(key) {
                let after = text[i + key.len()..]
                    .trim_start_matches(|c: char| ":=\", {}".contains(c) || c == '\\');
                let after = after.strip_prefix("value").unwrap_or(after);
                let after = after.trim_start_matches(|c: char| ":=\", {".contains(c));
                let digits: String = after.chars().take_while(char::is_ascii_digit).collect();
                // "domain_id: 0" is what the shipped parameter files say, which tests replace
                assert!(
                    digits.is_empty() || digits == "0",
                    "{}: a domain by number ({key} {digits}); take one from tests/common/domains.rs",
                    p.display()
                );
            }
        }
    }
}
