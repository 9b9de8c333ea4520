//! Decodes an ASTERIX recording with the codec crate alone: no core, no ROS, no Rerun.
//!
//! Opens the file with [`survfuse_asterix::source::open_file`] (raw blocks, FINAL, GPS,
//! ORADIS, pcap or pcapng, detected from the content), hands every datagram to a
//! [`survfuse_asterix::Decoder`], and prints the records per category (the same counts as
//! `survfuse decode --format summary`) and a few decoded fields of the first records of
//! each ADS-B (CAT021) and radar (CAT048) source.
//!
//! ```sh
//! cargo run -p survfuse-asterix --example decode -- out/sim/asterix.pcap
//! ```
//!
//! Exit code 0 when every byte was decoded, 3 when records were lost (decode errors or
//! skipped input), 1 when the file cannot be read.

use std::collections::BTreeMap;
use std::ops::ControlFlow;
use std::path::Path;

use survfuse_asterix::item::DataSourceId;
use survfuse_asterix::source::{SourceOptions, open_file};
use survfuse_asterix::{Decoder, Record};

/// Records shown per data source.
const SHOWN: usize = 2;

/// A field that may be absent, with `digits` decimals.
fn show(v: Option<f64>, digits: usize) -> String {
    v.map_or("-".into(), |v| format!("{v:.digits$}"))
}

fn main() -> std::process::ExitCode {
    let Some(path) = std::env::args_os().nth(1) else {
        eprintln!("usage: decode FILE (.ast, .ff, .gps, .pcap, .pcapng)");
        return std::process::ExitCode::from(1);
    };
    let mut source = match open_file(Path::new(&path), &SourceOptions::default()) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("decode: {e}");
            return std::process::ExitCode::from(1);
        }
    };
    let mut decoder = Decoder::default();
    let mut errors = 0u64;
    let mut shown: BTreeMap<(u8, DataSourceId), usize> = BTreeMap::new();
    let stats = source.run(&mut |d| {
        let base = d.file_offset.unwrap_or(0) as usize;
        decoder.decode(
            d.payload,
            base,
            |rec| {
                let Some(id) = rec.source else { return };
                let n = shown.entry((rec.record.category(), id)).or_default();
                if *n >= SHOWN {
                    return;
                }
                *n += 1;
                match rec.record {
                    Record::Cat021(r) => println!(
                        "CAT021 {id} @{}: address {}, time {} s, position {}°, {}°, pressure altitude {} m",
                        rec.offset,
                        r.i080.map_or("-".into(), |a| a.to_string()),
                        show(r.i071.or(r.i073).map(|t| t.time_of_day_s), 3),
                        show(r.i130.map(|p| p.latitude_deg), 5),
                        show(r.i130.map(|p| p.longitude_deg), 5),
                        show(r.i145.map(|f| f.pressure_altitude_m), 0),
                    ),
                    Record::Cat048(r) => println!(
                        "CAT048 {id} @{}: time {} s, range {} m, azimuth {}°, Mode S {}",
                        rec.offset,
                        show(r.i140.map(|t| t.time_of_day_s), 3),
                        show(r.i040.map(|p| p.rho_m), 1),
                        show(r.i040.map(|p| p.theta_rad.to_degrees()), 3),
                        r.i220.map_or("-".into(), |a| a.to_string()),
                    ),
                    _ => {}
                }
            },
            |e| {
                errors += 1;
                if errors <= 5 {
                    eprintln!("decode: datagram {}: {e}", d.index);
                }
            },
        );
        ControlFlow::Continue(())
    });
    let stats = match stats {
        Ok(s) => s,
        Err(e) => {
            eprintln!("decode: {e}");
            return std::process::ExitCode::from(1);
        }
    };
    println!(
        "{}: {} datagrams, {} data blocks ({})",
        source.name(),
        stats.datagrams,
        decoder.stats.blocks,
        stats.framing
    );
    for (cat, n) in decoder.stats.records_by_category() {
        println!("CAT{cat:03}: {n} records");
    }
    println!("total: {} records", decoder.stats.records_total());
    if errors > 0 || stats.lost_data() {
        eprintln!(
            "decode: not fully read: {errors} decode errors, {} input bytes skipped",
            stats.skipped_bytes
        );
        return std::process::ExitCode::from(3);
    }
    std::process::ExitCode::SUCCESS
}
