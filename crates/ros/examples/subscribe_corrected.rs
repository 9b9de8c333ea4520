//! Subscribes to the latency-corrected ADS-B reports of a running survfuse node set from a
//! Rust program of one's own, with ros2-client over RustDDS as the nodes use them.
//!
//! The DDS participant is bound to loopback (`with_only_networks([127.0.0.1])`) and handed to
//! ros2-client (`Context::from_domain_participant`), as the nodes' own participants are
//! (`survfuse_ros::nodes::bus::Bus::dds`): `Context::new()` would announce itself on every
//! interface. The reader has the topic's QoS (reliable, volatile) and a deep history, and
//! the message type is survfuse's Rust mirror of `msg/CorrectedAdsbReport.msg`.
//!
//! ```sh
//! survfuse simulate --scenario smoke --out out/sim
//! cargo run --release -p survfuse-ros --example subscribe_corrected &
//! survfuse launch launch_cfg/pipeline.yaml input:=out/sim/asterix.pcap
//! ```
//!
//! (`launch_cfg/params/smoke.yaml`, pipeline.yaml's default, puts the nodes on domain 0,
//! this example's default; elsewhere give both the same `domain_id` / `--domain`.)
//!
//! Flags: `--domain N` (default `$ROS_DOMAIN_ID`, else 0), `--count N` (stop after N
//! reports), `--idle-s S` (stop S seconds after the last report; default 10), `--wait-s S`
//! (give up when nothing came for S seconds from the start; default 120). Prints the first
//! reports and, at the end, the reports per aircraft.

use std::collections::BTreeMap;
use std::net::IpAddr;
use std::time::{Duration, Instant};

use anyhow::Context as _;
use ros2_client::qos::{Durability, History, WhenFull};
use ros2_client::{Context, MessageTypeName, Name, NodeName, NodeOptions, QosProfile};
use survfuse_ros::msg::{CorrectedAdsbReport, RosMessage};
use survfuse_ros::topics::ADSB_CORRECTED;

fn main() -> anyhow::Result<()> {
    let mut domain: u16 = std::env::var("ROS_DOMAIN_ID")
        .ok()
        .map_or(Ok(0), |d| d.parse())
        .context("ROS_DOMAIN_ID")?;
    let (mut count, mut idle_s, mut wait_s) = (u64::MAX, 10.0, 120.0);
    let mut args = std::env::args().skip(1);
    while let Some(flag) = args.next() {
        let value = args
            .next()
            .with_context(|| format!("{flag} without its value"))?;
        let bad = || format!("{flag} {value}: not a number");
        match flag.as_str() {
            "--domain" => domain = value.parse().with_context(bad)?,
            "--count" => count = value.parse().with_context(bad)?,
            "--idle-s" => idle_s = value.parse().with_context(bad)?,
            "--wait-s" => wait_s = value.parse().with_context(bad)?,
            _ => anyhow::bail!("unknown flag {flag} (--domain, --count, --idle-s, --wait-s)"),
        }
    }

    // loopback only: the network rule of survfuse's participants
    let participant = rustdds::DomainParticipantBuilder::new(domain)
        .with_only_networks([IpAddr::from([127, 0, 0, 1])])
        .build()
        .context("creating the DDS participant")?;
    let context = Context::from_domain_participant(participant)
        .map_err(|e| anyhow::anyhow!("ros2-client: {e:?}"))?;
    let name =
        NodeName::new("/examples", "corrected_listener").map_err(|e| anyhow::anyhow!("{e:?}"))?;
    let mut node = context
        .new_node(name, NodeOptions::new().enable_rosout(false))
        .map_err(|e| anyhow::anyhow!("ros2-client node: {e:?}"))?;
    let qos = QosProfile::publisher_default()
        .reliability_reliable(WhenFull::Block)
        .durability(Durability::Volatile)
        .history(History::KeepLast { depth: 50_000 });
    let (ns, base) = ADSB_CORRECTED.rsplit_once('/').context("topic name")?;
    let topic = node
        .create_topic(
            &Name::new(ns, base).map_err(|e| anyhow::anyhow!("{e:?}"))?,
            MessageTypeName::new(CorrectedAdsbReport::PACKAGE, CorrectedAdsbReport::NAME),
            &qos,
        )
        .map_err(|e| anyhow::anyhow!("topic {ADSB_CORRECTED}: {e:?}"))?;
    let reader = node
        .create_subscription::<CorrectedAdsbReport>(&topic, Some(qos))
        .map_err(|e| anyhow::anyhow!("subscription: {e:?}"))?;
    eprintln!("listening on {ADSB_CORRECTED}, DDS domain {domain} (loopback)");
    println!("ready");

    let (start, mut last) = (Instant::now(), None::<Instant>);
    let mut received = 0u64;
    let mut by_aircraft: BTreeMap<u32, (u64, String)> = BTreeMap::new();
    while received < count {
        match reader.take() {
            Ok(Some((m, _info))) => {
                received += 1;
                last = Some(Instant::now());
                if received <= 3 {
                    println!(
                        "{:06X} {:>8} t {:.2} s: {:.5}°, {:.5}°, {:.0} m ({} model, SAC/SIC {}/{})",
                        m.target_address,
                        m.callsign.trim(),
                        m.time_s,
                        m.latitude_deg,
                        m.longitude_deg,
                        m.height_m,
                        m.model,
                        m.sac,
                        m.sic
                    );
                }
                let e = by_aircraft.entry(m.target_address).or_default();
                e.0 += 1;
                e.1 = m.model;
            }
            Ok(None) => {
                let quiet = last.map_or(start.elapsed().as_secs_f64() > wait_s, |l| {
                    l.elapsed().as_secs_f64() > idle_s
                });
                if quiet {
                    break;
                }
                std::thread::sleep(Duration::from_millis(5));
            }
            Err(e) => eprintln!("a report that did not decode: {e:?}"),
        }
    }
    for (address, (n, model)) in &by_aircraft {
        println!("aircraft {address:06X}: {n} corrected reports (last with the {model} model)");
    }
    println!(
        "received {received} corrected ADS-B reports from {} aircraft",
        by_aircraft.len()
    );
    anyhow::ensure!(
        received > 0,
        "no corrected report on domain {domain} within {wait_s} s"
    );
    Ok(())
}
