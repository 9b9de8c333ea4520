//! Reads a survfuse bag with the `mcap` crate directly, as any Rust program could: no
//! survfuse bag reader, only the file format (rosbag2's MCAP storage: one channel per topic,
//! CDR messages, the `.msg` definitions as `ros2msg` schemas).
//!
//! Prints each topic with its message type and message count, then decodes the first
//! message of `/surveillance/adsb/latency` (or of the topic given as second argument, when
//! its type is one of survfuse's messages printed here) from its CDR bytes with
//! `cdr-encoding` into survfuse's Rust mirror of the `.msg` file.
//!
//! ```sh
//! survfuse simulate --scenario smoke --out out/sim
//! survfuse record out/sim/asterix.pcap --out out/bag --params launch_cfg/params/smoke.yaml
//! cargo run --release -p survfuse-ros --example read_bag -- out/bag
//! ```
//!
//! The argument is the bag folder (`metadata.yaml` and `<name>_0.mcap`) or the `.mcap` file.

use std::collections::BTreeMap;
use std::path::PathBuf;

use anyhow::{Context, bail};
use byteorder::LittleEndian;
use survfuse_ros::msg::{AdsbReport, LatencyEstimate, RadarPlot, SensorBias};

fn main() -> anyhow::Result<()> {
    let mut args = std::env::args_os().skip(1);
    let path = PathBuf::from(
        args.next()
            .context("usage: read_bag BAG_FOLDER|FILE.mcap [TOPIC]")?,
    );
    let wanted = args
        .next()
        .map_or("/surveillance/adsb/latency".into(), |t| {
            t.to_string_lossy().into_owned()
        });
    let file = if path.is_dir() {
        let mut files: Vec<PathBuf> = std::fs::read_dir(&path)
            .with_context(|| format!("reading {}", path.display()))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "mcap"))
            .collect();
        files.sort();
        files
            .into_iter()
            .next()
            .with_context(|| format!("{}: no .mcap file in it", path.display()))?
    } else {
        path
    };
    let bytes = std::fs::read(&file).with_context(|| format!("reading {}", file.display()))?;

    // topic → (message type, count), and the first message of the wanted topic
    let mut topics: BTreeMap<String, (String, u64)> = BTreeMap::new();
    let mut first: Option<(String, Vec<u8>)> = None;
    for m in mcap::MessageStream::new(&bytes)
        .with_context(|| format!("{}: not an MCAP file", file.display()))?
    {
        let m = m.with_context(|| format!("{}: damaged", file.display()))?;
        let ty = m
            .channel
            .schema
            .as_ref()
            .map_or(String::new(), |s| s.name.clone());
        topics
            .entry(m.channel.topic.clone())
            .or_insert((ty.clone(), 0))
            .1 += 1;
        if first.is_none() && m.channel.topic == wanted {
            if m.channel.message_encoding != "cdr" {
                bail!("{wanted}: encoding {}, not CDR", m.channel.message_encoding);
            }
            first = Some((ty, m.data.into_owned()));
        }
    }
    println!(
        "{}: {} topics, {} messages",
        file.display(),
        topics.len(),
        topics.values().map(|t| t.1).sum::<u64>()
    );
    for (topic, (ty, n)) in &topics {
        println!("  {topic:<44} {ty:<36} {n}");
    }

    let (ty, cdr) = first.with_context(|| format!("no message on {wanted}"))?;
    // a 4-byte encapsulation header (00 01 00 00: plain CDR, little endian), then the body
    if cdr.len() < 4 || cdr[..2] != [0x00, 0x01] {
        bail!("{wanted}: not little-endian plain CDR");
    }
    let body = &cdr[4..];
    fn decode<T: serde::de::DeserializeOwned>(body: &[u8]) -> anyhow::Result<T> {
        Ok(cdr_encoding::from_bytes::<T, LittleEndian>(body)?.0)
    }
    println!("first message on {wanted} ({ty}, {} bytes):", cdr.len());
    match ty.as_str() {
        "survfuse_msgs/msg/LatencyEstimate" => println!("{:#?}", decode::<LatencyEstimate>(body)?),
        "survfuse_msgs/msg/AdsbReport" => println!("{:#?}", decode::<AdsbReport>(body)?),
        "survfuse_msgs/msg/RadarPlot" => println!("{:#?}", decode::<RadarPlot>(body)?),
        "survfuse_msgs/msg/SensorBias" => println!("{:#?}", decode::<SensorBias>(body)?),
        other => bail!("{wanted}: type {other} is not one this example decodes"),
    }
    Ok(())
}
