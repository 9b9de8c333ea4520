//! Throughput figures of the bags for `survfuse bench`: recording a feed's packets and
//! reports into an MCAP bag, and reading it back.

use std::path::Path;
use std::time::Instant;

use crate::bag::{BagReader, BagTopic, BagWriter, WriterOptions};
use crate::cdr;
use crate::msg::{AdsbReport, AsterixPacket, Header, RadarPlot, Time};
use crate::topics;
use survfuse_core::bench::{Figure, si};

/// Datagrams (emission time of day, s; bytes) as AsterixPacket messages dated `date_days`.
pub fn packets(date_days: i64, datagrams: &[(f64, &[u8])]) -> Vec<AsterixPacket> {
    datagrams
        .iter()
        .enumerate()
        .map(|(i, (t_emit_s, bytes))| AsterixPacket {
            header: Header {
                stamp: Time::from_unix_s(date_days as f64 * 86_400.0 + t_emit_s),
                frame_id: String::new(),
            },
            source: "bench".into(),
            sequence: i as u64,
            data: bytes.to_vec(),
        })
        .collect()
}

/// Adds our `topic` of message type `type_name`, with the topic's QoS, to the bag `w`.
fn add_our_topic(w: &mut BagWriter, topic: &str, type_name: &str) -> anyhow::Result<usize> {
    Ok(w.add_topic(BagTopic::ours(topic, type_name, topics::qos_of(topic))?)?)
}

/// Writes `m` on topic `t` of the bag `w`, logged and published at `stamp`.
fn put<T: serde::Serialize>(w: &mut BagWriter, t: usize, m: &T, stamp: Time) -> anyhow::Result<()> {
    let ns = (stamp.unix_s() * 1e9) as u64;
    w.write(t, ns, ns, &cdr::encode(m)?)?;
    Ok(())
}

/// A bag of `msgs` on `/asterix/packets`, each logged at its stamp.
pub fn write_packets_bag(dir: &Path, msgs: &[AsterixPacket]) -> anyhow::Result<()> {
    let mut w = BagWriter::create(dir, &WriterOptions::default())?;
    let t = add_our_topic(&mut w, topics::PACKETS, "AsterixPacket")?;
    for m in msgs {
        put(&mut w, t, m, m.header.stamp)?;
    }
    w.finish()?;
    Ok(())
}

/// Records `packets`, `plots` and `adsb` into a bag in `dir` as the recorder does
/// (serialize, stamp, write, then finish the bag) and reads it back with every CRC checked.
pub fn bag(
    dir: &Path,
    packets: &[AsterixPacket],
    plots: &[RadarPlot],
    adsb: &[AdsbReport],
) -> anyhow::Result<Vec<Figure>> {
    let pk = packets;
    let n = (pk.len() + plots.len() + adsb.len()) as u64;
    // what the recorder does per message: serialize, stamp, write; then finish the bag
    let t0 = Instant::now();
    let mut w = BagWriter::create(dir, &WriterOptions::default())?;
    let tp = add_our_topic(&mut w, topics::PACKETS, "AsterixPacket")?;
    let tr = add_our_topic(&mut w, topics::PLOTS, "RadarPlot")?;
    let ta = add_our_topic(&mut w, topics::ADSB, "AdsbReport")?;
    for m in pk {
        put(&mut w, tp, m, m.header.stamp)?;
    }
    for m in plots {
        put(&mut w, tr, m, m.header.stamp)?;
    }
    for m in adsb {
        put(&mut w, ta, m, m.header.stamp)?;
    }
    let summary = w.finish()?;
    let write_s = t0.elapsed().as_secs_f64();
    let size = std::fs::metadata(&summary.file).map_or(0, |m| m.len());
    let t1 = Instant::now();
    let mut read = 0u64;
    BagReader::open(dir)?.read(false, |_, m| {
        read += 1;
        std::hint::black_box(m.data.len());
        std::ops::ControlFlow::Continue(())
    })?;
    let read_s = t1.elapsed().as_secs_f64();
    anyhow::ensure!(read == n, "read {read} of {n} messages back");
    Ok(vec![
        Figure {
            figure: "bag: record (serialize + zstd MCAP)".into(),
            work: format!("{n} messages, {:.1} MB file", size as f64 / 1e6),
            seconds: write_s,
            rate: si(n as f64 / write_s, "messages"),
            value: Some(n as f64 / write_s),
            unit: "messages/s".into(),
        },
        Figure {
            figure: "bag: read back".into(),
            work: format!("{n} messages, CRCs checked"),
            seconds: read_s,
            rate: si(n as f64 / read_s, "messages"),
            value: Some(n as f64 / read_s),
            unit: "messages/s".into(),
        },
    ])
}
