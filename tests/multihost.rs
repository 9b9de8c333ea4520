//! The node set on two "hosts": `asterix_ingest` in one network namespace, the other three
//! processing nodes in a second, joined only by a veth pair with private addresses — each
//! with its own loopback, no other interface, no route anywhere else. Each node names its
//! interface in its parameters (`interfaces: [<address>]`), as the book's node-set page says
//! (`docs/src/nodes.md`, Networks); the results equal those of the same nodes in one process.
//!
//! Needs root (network namespaces and veth). Without it the test says it skipped, unless
//! `SURVFUSE_REQUIRE_ROOT=1` (which `.ci/run` sets): then it fails.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Duration;

/// A network namespace held open by a sleeping child (killed on drop).
struct Netns {
    holder: std::process::Child,
}

impl Netns {
    fn new() -> Result<Self, String> {
        let holder = Command::new("unshare")
            .args(["-n", "sleep", "600"])
            .stdin(Stdio::null())
            .spawn()
            .map_err(|e| format!("unshare: {e}"))?;
        let ns = Netns { holder };
        // the child is in its own namespace once its netns link differs from ours
        let ours = std::fs::read_link("/proc/self/ns/net").map_err(|e| e.to_string())?;
        for _ in 0..200 {
            if let Ok(l) = std::fs::read_link(format!("/proc/{}/ns/net", ns.pid()))
                && l != ours
            {
                return Ok(ns);
            }
            std::thread::sleep(Duration::from_millis(10));
        }
        Err("unshare -n did not make a namespace (not root?)".into())
    }

    fn pid(&self) -> u32 {
        self.holder.id()
    }

    /// A command run inside the namespace.
    fn cmd(&self, program: impl AsRef<std::ffi::OsStr>) -> Command {
        let mut c = Command::new("nsenter");
        c.arg("-t")
            .arg(self.pid().to_string())
            .arg("-n")
            .arg(program);
        c
    }

    fn ip(&self, args: &str) -> Result<(), String> {
        let out = self
            .cmd("ip")
            .args(args.split_whitespace())
            .output()
            .map_err(|e| format!("ip {args}: {e}"))?;
        if out.status.success() {
            Ok(())
        } else {
            Err(format!(
                "ip {args}: {}",
                String::from_utf8_lossy(&out.stderr).trim()
            ))
        }
    }
}

impl Drop for Netns {
    fn drop(&mut self) {
        let _ = self.holder.kill();
        let _ = self.holder.wait();
    }
}

/// Two namespaces joined by a veth pair: A has 10.213.0.1/30, B 10.213.0.2/30.
fn two_hosts() -> Result<(Netns, Netns), String> {
    let (a, b) = (Netns::new()?, Netns::new()?);
    a.ip(&format!(
        "link add sfv0 type veth peer name sfv1 netns {}",
        b.pid()
    ))?;
    // each host has its own loopback (RustDDS reaches participants on the same host over
    // it) and its end of the pair
    a.ip("link set lo up")?;
    b.ip("link set lo up")?;
    a.ip("addr add 10.213.0.1/30 dev sfv0")?;
    a.ip("link set sfv0 up")?;
    b.ip("addr add 10.213.0.2/30 dev sfv1")?;
    b.ip("link set sfv1 up")?;
    Ok((a, b))
}

const NODES: [&str; 4] = [
    "asterix_ingest",
    "track_association",
    "radar_bias_estimator",
    "adsb_latency_corrector",
];

/// Node `exec` in `ns`, on the interface `address`, waiting for the other three.
fn node(ns: &Netns, exec: &str, address: &str, params: &Path, extra: &[String]) -> common::Drained {
    let peers: Vec<&str> = NODES.iter().copied().filter(|n| *n != exec).collect();
    let mut c = ns.cmd(common::bin());
    c.args(["node", exec, "--ros-args", "--params-file"])
        .arg(params)
        .args(["-p", &format!("interfaces:=[{address}]")])
        .args(["-p", &format!("peers:=[{}]", peers.join(","))]);
    for e in extra {
        c.args(["-p", e]);
    }
    common::spawn_drained(&mut c)
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn nodes_on_two_hosts_joined_by_a_veth_pair_give_the_one_process_results() {
    let (a, b) = match two_hosts() {
        Ok(h) => h,
        Err(e) => {
            assert!(
                std::env::var_os("SURVFUSE_REQUIRE_ROOT").is_none_or(|v| v != "1"),
                "network namespaces: {e}, and SURVFUSE_REQUIRE_ROOT=1 says this test must run"
            );
            eprintln!("SKIPPED: network namespaces and veth need root: {e}");
            return;
        }
    };
    let dir = common::scratch("multihost");
    let sim = common::simulate(&dir, "smoke");
    let params_file = PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/launch_cfg/params/smoke.yaml"
    ));
    let params = dir.join("params.yaml");
    std::fs::write(
        &params,
        std::fs::read_to_string(&params_file)
            .unwrap()
            .replace(
                "domain_id: 0",
                &format!(
                    "domain_id: {}",
                    common::domain(
                        "multihost::nodes_on_two_hosts_joined_by_a_veth_pair_give_the_one_process_results"
                    )
                ),
            ),
    )
    .unwrap();
    let sensors = format!("sensors:={}", s(&sim.join("sensors.json")));

    // the reference: the same four nodes in one process
    let direct = dir.join("direct.json");
    let launch = dir.join("direct.yaml");
    std::fs::write(
        &launch,
        format!(
            "launch:\n  - node: {{pkg: survfuse, exec: asterix_ingest, param: [{{from: \"{p}\"}}, {{name: input, value: \"{}\"}}, {{name: sensors, value: \"{}\"}}]}}\n  - node: {{pkg: survfuse, exec: track_association, param: [{{from: \"{p}\"}}]}}\n  - node: {{pkg: survfuse, exec: radar_bias_estimator, param: [{{from: \"{p}\"}}]}}\n  - node: {{pkg: survfuse, exec: adsb_latency_corrector, param: [{{from: \"{p}\"}}, {{name: results_json, value: \"{}\"}}]}}\n",
            s(&sim.join("asterix.pcap")),
            s(&sim.join("sensors.json")),
            s(&direct),
            p = s(&params_file),
        ),
    )
    .unwrap();
    common::run_ok(
        Command::new(common::bin())
            .args(["launch", "--in-process"])
            .arg(&launch),
    );

    // host A: ingest; host B: the other three; each on its end of the veth pair only
    let results = dir.join("two_hosts.json");
    let mut children = vec![(
        "asterix_ingest",
        node(
            &a,
            "asterix_ingest",
            "10.213.0.1",
            &params,
            &[
                format!("input:={}", s(&sim.join("asterix.pcap"))),
                sensors.clone(),
            ],
        ),
    )];
    for exec in &NODES[1..] {
        let mut extra = vec![sensors.clone()];
        if *exec == "adsb_latency_corrector" {
            extra.push(format!("results_json:={}", s(&results)));
        }
        children.push((exec, node(&b, exec, "10.213.0.2", &params, &extra)));
    }
    let mut logs = String::new();
    let mut failed = Vec::new();
    for (exec, c) in children {
        let out = match c.wait_for(Duration::from_secs(120)) {
            Ok(o) => o,
            Err(o) => {
                failed.push(format!("{exec}: did not end within 120 s"));
                o
            }
        };
        if !out.status.success() && failed.iter().all(|f| !f.starts_with(exec)) {
            failed.push(format!("{exec}: {}", out.status));
        }
        logs += &format!("--- {exec}\n{}", String::from_utf8_lossy(&out.stderr));
    }
    assert!(failed.is_empty(), "{failed:?}\n{logs}");
    // the DDS traffic went over the veth pair: its counters moved
    let rx = |ns: &Netns, dev: &str| -> u64 {
        // /proc/net is the reading process's namespace (sysfs would show ours)
        let out = ns.cmd("cat").arg("/proc/net/dev").output().unwrap();
        String::from_utf8_lossy(&out.stdout)
            .lines()
            .find_map(|l| {
                l.trim()
                    .strip_prefix(&format!("{dev}:"))
                    .map(str::to_string)
            })
            .and_then(|rest| rest.split_whitespace().next()?.parse().ok())
            .unwrap_or_else(|| panic!("{dev} not in /proc/net/dev"))
    };
    let (rx_a, rx_b) = (rx(&a, "sfv0"), rx(&b, "sfv1"));
    eprintln!("veth: {rx_a} bytes received on host A, {rx_b} on host B");
    assert!(rx_b > 100_000, "host B received {rx_b} bytes over the veth");
    common::assert_same(&common::read_json(&results), &common::read_json(&direct));
}
