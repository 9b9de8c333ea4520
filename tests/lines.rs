//! Redundant lines: the thesis feed on two lines, each missing datagrams the other has,
//! read with `--input` twice, gives the single feed's results and counts every copy.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use survfuse::sim::output::write_pcap;
use survfuse::sim::{Datagram, Scenario, Simulation};

/// The thesis feed, simulated once per test into `dir/sim`.
fn thesis(dir: &Path) -> (PathBuf, Simulation) {
    let sim = Simulation::run(&Scenario::load("thesis").unwrap()).unwrap();
    let out = dir.join("sim");
    sim.write(&out).unwrap();
    (out, sim)
}

fn records(d: &Datagram) -> u64 {
    survfuse::asterix::decode_datagram(&d.bytes, |_| {}, |e| panic!("{e}")).records_total()
}

/// Writes the datagrams `keep` takes, `lag_s(k)` later than the feed, as a pcap.
fn line(
    path: &Path,
    sim: &Simulation,
    keep: impl Fn(usize) -> bool,
    lag_s: impl Fn(usize) -> f64,
) -> PathBuf {
    let days = survfuse::time::parse_date(&sim.scenario.date).unwrap();
    let dgs: Vec<Datagram> = sim
        .datagrams
        .iter()
        .enumerate()
        .filter(|(k, _)| keep(*k))
        .map(|(k, d)| Datagram {
            t_emit_s: d.t_emit_s + lag_s(k),
            ..d.clone()
        })
        .collect();
    write_pcap(path, &dgs, days).unwrap();
    path.to_path_buf()
}

/// `survfuse <cmd>` on the inputs with the simulation's sensors and truth: its standard
/// output without the lines that name the input or say how long it took.
fn run(cmd: &str, sim_dir: &Path, inputs: &[&Path]) -> (String, Vec<String>) {
    let mut c = Command::new(common::bin());
    c.arg(cmd);
    for i in inputs {
        c.arg("--input").arg(i);
    }
    c.arg("--sensors").arg(sim_dir.join("sensors.json"));
    if cmd == "eval" {
        c.arg("--truth").arg(sim_dir.join("truth.jsonl"));
    }
    let out = String::from_utf8(common::run_ok(&mut c).stdout).unwrap();
    let (mut kept, mut lines) = (String::new(), Vec::new());
    for (i, l) in out.lines().enumerate() {
        if l.starts_with("line ") {
            lines.push(l.to_string());
        } else if i == 0 {
            // "<input>: N reports …": the rest of it must agree
            kept += l.split_once(": ").map_or(l, |(_, rest)| rest);
            kept += "\n";
        } else if !l.contains("cost per report") {
            kept += l;
            kept += "\n";
        }
    }
    (kept, lines)
}

/// The summary line of line `name` for these counts.
fn summary(name: &str, path: &Path, records: u64, duplicates: u64, only: u64) -> String {
    format!(
        "line {name} {}: {records} records, {duplicates} duplicates dropped, {only} only on this line",
        path.display()
    )
}

fn first_difference(a: &str, b: &str) -> String {
    a.lines()
        .zip(b.lines())
        .find(|(x, y)| x != y)
        .map(|(x, y)| format!("\n  single: {x}\n  lines:  {y}"))
        .unwrap_or_else(|| "(one is longer)".into())
}

#[test]
fn two_lines_each_missing_datagrams_give_the_single_feeds_results_and_exact_counts() {
    let dir = common::scratch("lines_two");
    let (sim_dir, sim) = thesis(&dir);
    let n = sim.datagrams.len();
    // each line misses about one datagram in twenty, never one the other misses
    let missing_on = |k: usize| match (k.wrapping_mul(2_654_435_761) >> 7) % 20 {
        3 => Some('A'),
        11 => Some('B'),
        _ => None,
    };
    let recs: Vec<u64> = sim.datagrams.iter().map(records).collect();
    let sum = |f: &dyn Fn(usize) -> bool| (0..n).filter(|k| f(*k)).map(|k| recs[k]).sum::<u64>();
    let only_a = sum(&|k| missing_on(k) == Some('B'));
    let only_b = sum(&|k| missing_on(k) == Some('A'));
    let shared = sum(&|k| missing_on(k).is_none());
    assert!(only_a > 1000 && only_b > 1000, "{only_a} {only_b}");

    let single = sim_dir.join("asterix.pcap");
    let (want, none) = run("eval", &sim_dir, &[&single]);
    assert!(none.is_empty(), "one input has no line summary: {none:?}");
    let a = line(
        &dir.join("a.pcap"),
        &sim,
        |k| missing_on(k) != Some('A'),
        |_| 0.0,
    );
    for lag_s in [0.0, 0.08, 0.2] {
        let b = line(
            &dir.join("b.pcap"),
            &sim,
            |k| missing_on(k) != Some('B'),
            |_| lag_s,
        );
        let (got, lines) = run("eval", &sim_dir, &[&a, &b]);
        assert!(
            got == want,
            "B {lag_s} s behind: the tables differ from the single feed's:{}",
            first_difference(&want, &got)
        );
        assert_eq!(
            lines,
            [
                summary("A", &a, shared + only_a, 0, only_a),
                summary("B", &b, shared + only_b, shared, only_b),
            ],
            "B {lag_s} s behind"
        );
    }

    // a delay that varies datagram by datagram (0–200 ms, the line keeping its order):
    // the estimates are still the single feed's, and every copy is still found
    let mut t_last = f64::MIN;
    let lags: Vec<f64> = sim
        .datagrams
        .iter()
        .enumerate()
        .map(|(k, d)| {
            let jitter = 0.2 * ((k as f64 * 0.618_033_988_75).fract());
            // no overtaking: a line delivers in the order it was given
            t_last = (d.t_emit_s + jitter).max(t_last);
            t_last - d.t_emit_s
        })
        .collect();
    let b = line(
        &dir.join("b.pcap"),
        &sim,
        |k| missing_on(k) != Some('B'),
        |k| lags[k],
    );
    let (want, _) = run("estimate", &sim_dir, &[&single]);
    let (got, lines) = run("estimate", &sim_dir, &[&a, &b]);
    assert!(
        got == want,
        "a varying delay: the estimates differ:{}",
        first_difference(&want, &got)
    );
    // a copy B delivered with less delay than any before it may come first: then line A's
    // is the copy; every shared record is still dropped once
    let dropped_on_a = lines[0]
        .split(", ")
        .nth(1)
        .and_then(|d| d.split(' ').next())
        .and_then(|d| d.parse::<u64>().ok())
        .unwrap_or_else(|| panic!("{}", lines[0]));
    assert!(dropped_on_a < shared / 100, "{dropped_on_a} of {shared}");
    assert_eq!(
        lines,
        [
            summary("A", &a, shared + only_a, dropped_on_a, only_a),
            summary("B", &b, shared + only_b, shared - dropped_on_a, only_b),
        ]
    );
}

#[test]
fn a_line_that_drops_out_for_a_minute_loses_nothing() {
    let dir = common::scratch("lines_dropout");
    let (sim_dir, sim) = thesis(&dir);
    let t0 = sim.datagrams[0].t_emit_s + 600.0;
    let gap = |k: usize| (t0..t0 + 60.0).contains(&sim.datagrams[k].t_emit_s);
    let in_gap: u64 = (0..sim.datagrams.len())
        .filter(|k| gap(*k))
        .map(|k| records(&sim.datagrams[k]))
        .sum();
    let all: u64 = sim.datagrams.iter().map(records).sum();
    assert!(in_gap > 1000, "{in_gap}");
    let (want, _) = run("eval", &sim_dir, &[&sim_dir.join("asterix.pcap")]);
    let a = line(&dir.join("a.pcap"), &sim, |k| !gap(k), |_| 0.0);
    let b = line(&dir.join("b.pcap"), &sim, |_| true, |_| 0.15);
    // whichever line is named first: the copies are counted against the second
    for (first, second) in [(&a, &b), (&b, &a)] {
        let (got, lines) = run("eval", &sim_dir, &[first, second]);
        assert!(
            got == want,
            "{} first: the tables differ:{}",
            first.display(),
            first_difference(&want, &got)
        );
        let count = |p: &PathBuf| if p == &a { all - in_gap } else { all };
        let only = |p: &PathBuf| if p == &a { 0 } else { in_gap };
        assert_eq!(
            lines,
            [
                summary("A", first, count(first), 0, only(first)),
                summary("B", second, count(second), all - in_gap, only(second)),
            ]
        );
    }
}

/// Live: the ingest node on two UDP lines (`input:=[udp://…, udp://…]`, loopback), each
/// missing datagrams the other has, publishes each report once and counts each line.
#[test]
fn the_ingest_node_on_two_udp_lines_publishes_each_report_once() {
    use serde_yaml_ng::Value;
    use std::collections::BTreeMap;
    use std::sync::Arc;
    use std::time::{Duration, Instant};
    use survfuse::nodes::{bus, params::NodeArgs, runtime::NodeContext};
    use survfuse::ros::msg::{AdsbReport, RadarPlot};

    let dir = common::scratch("lines_udp");
    let sim = Simulation::run(&Scenario::load("smoke").unwrap()).unwrap();
    sim.write(&dir.join("sim")).unwrap();
    let missing_on = |k: usize| match k % 13 {
        4 => Some('A'),
        9 => Some('B'),
        _ => None,
    };
    // what the single feed gives
    let mut options = survfuse::report::ReportOptions::for_plane(sim.scenario.plane());
    options.sensors = sim.sensors();
    let mut builder = survfuse::report::ReportBuilder::new(options);
    let mut want = 0u64;
    for d in &sim.datagrams {
        builder.push_datagram(&d.bytes, |_| want += 1);
    }
    let recs: Vec<u64> = sim.datagrams.iter().map(records).collect();
    let sum = |f: &dyn Fn(usize) -> bool| {
        (0..recs.len())
            .filter(|k| f(*k))
            .map(|k| recs[k])
            .sum::<u64>()
    };
    let (only_a, only_b, shared) = (
        sum(&|k| missing_on(k) == Some('B')),
        sum(&|k| missing_on(k) == Some('A')),
        sum(&|k| missing_on(k).is_none()),
    );

    let ports: Vec<u16> = (0..2)
        .map(|_| {
            let s = std::net::UdpSocket::bind("127.0.0.1:0").unwrap();
            s.local_addr().unwrap().port()
        })
        .collect();
    let lines: Vec<String> = ports
        .iter()
        .map(|p| format!("udp://127.0.0.1:{p}"))
        .collect();
    let mut args = NodeArgs::new("asterix_ingest");
    let set = |args: &mut NodeArgs, k: &str, v: Value| args.params.insert(k.into(), v);
    set(
        &mut args,
        "input",
        Value::Sequence(lines.iter().map(|l| Value::from(l.as_str())).collect()),
    );
    set(
        &mut args,
        "sensors",
        Value::from(dir.join("sim/sensors.json").display().to_string()),
    );
    // the feed goes in some 500 times faster than real time, and the two sockets are read
    // side by side: one line may be a few hundred milliseconds ahead, minutes of data time
    set(&mut args, "duplicate_window_s", Value::from(86_400.0));
    for k in ["startup_timeout_s", "eos_timeout_s", "linger_s"] {
        set(&mut args, k, Value::from(0.0));
    }
    let local = bus::LocalBus::default();
    let shutdown = tokio_util::sync::CancellationToken::new();
    let ready = Arc::new(tokio::sync::Notify::new());
    let ctx = NodeContext {
        args,
        bus: bus::Bus::local(&local, BTreeMap::new()),
        shutdown: shutdown.clone(),
        ready: ready.clone(),
    };
    let rt = tokio::runtime::Runtime::new().unwrap();
    let report = rt.block_on(async move {
        let listen = bus::Bus::local(&local, BTreeMap::new());
        let mut plots = listen
            .subscriber::<RadarPlot>(survfuse::ros::topics::PLOTS)
            .unwrap();
        let mut adsb = listen
            .subscriber::<AdsbReport>(survfuse::ros::topics::ADSB)
            .unwrap();
        let node = tokio::spawn(async move {
            survfuse::registry()
                .get("asterix_ingest")
                .unwrap()
                .run(ctx)
                .await
        });
        ready.notified().await;
        let datagrams: Vec<(usize, Vec<u8>)> = sim
            .datagrams
            .iter()
            .enumerate()
            .map(|(k, d)| (k, d.bytes.clone()))
            .collect();
        let sender = std::thread::spawn(move || {
            let s = std::net::UdpSocket::bind("127.0.0.1:0").unwrap();
            for (k, bytes) in datagrams {
                // line A's copy, then line B's
                for (line, port) in [('A', ports[0]), ('B', ports[1])] {
                    if missing_on(k) != Some(line) {
                        s.send_to(&bytes, ("127.0.0.1", port)).unwrap();
                    }
                }
                // paced (about 5 000 datagrams a second): no socket buffer overflows
                if k % 10 == 9 {
                    std::thread::sleep(Duration::from_millis(2));
                }
            }
        });
        // every report the single feed has, or 60 s
        let start = Instant::now();
        let mut got = 0u64;
        while got < want && start.elapsed() < Duration::from_secs(60) {
            tokio::select! {
                m = plots.recv() => got += u64::from(m.is_some()),
                m = adsb.recv() => got += u64::from(m.is_some()),
                _ = tokio::time::sleep(Duration::from_secs(1)) => {}
            }
        }
        sender.join().unwrap();
        // and nothing more than that
        let extra = tokio::time::timeout(Duration::from_millis(500), async {
            tokio::select! { _ = plots.recv() => 1, _ = adsb.recv() => 1 }
        })
        .await
        .unwrap_or(0);
        shutdown.cancel();
        let report = node.await.unwrap().unwrap();
        (got + extra, report)
    });
    let (got, report) = report;
    assert_eq!(got, want, "reports published: {}", report.summary);
    // which line's copy comes first is the sockets' race; every shared record is dropped
    // once, and what one line alone had is counted there
    let summary = &report.summary;
    let count = |line: &str, what: &str| -> u64 {
        let part = summary
            .split("; ")
            .find(|p| p.starts_with(&format!("line {line} ")))
            .unwrap_or_else(|| panic!("no line {line} in: {summary}"));
        let before = part.split(what).next().unwrap();
        before
            .rsplit(' ')
            .find(|w| !w.is_empty())
            .and_then(|w| w.parse().ok())
            .unwrap_or_else(|| panic!("no '{what}' in {part}"))
    };
    assert!(
        summary.contains(&format!("line A {}:", lines[0])),
        "{summary}"
    );
    assert!(
        summary.contains(&format!("line B {}:", lines[1])),
        "{summary}"
    );
    assert_eq!(count("A", " records"), shared + only_a, "{summary}");
    assert_eq!(count("B", " records"), shared + only_b, "{summary}");
    assert_eq!(count("A", " only on this line"), only_a, "{summary}");
    assert_eq!(count("B", " only on this line"), only_b, "{summary}");
    assert_eq!(
        count("A", " duplicates dropped") + count("B", " duplicates dropped"),
        shared,
        "{summary}"
    );
}
