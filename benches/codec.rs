//! Codec throughput on a realistic mixed feed: the `thesis` scenario's CAT048 + CAT021 +
//! CAT034 datagrams, two seeds (≈ 165 000 records).
//!
//! `cargo bench --bench codec`

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use std::hint::black_box;
use survfuse::asterix::json::{Place, write_line};
use survfuse::asterix::{Decoder, Record};
use survfuse::sim::{Scenario, Simulation};

fn feed() -> Vec<Vec<u8>> {
    let mut out = Vec::new();
    for seed in [1, 2] {
        let mut s = Scenario::load("thesis").expect("preset");
        s.seed = seed;
        let sim = Simulation::run(&s).expect("simulation");
        out.extend(sim.datagrams.into_iter().map(|d| d.bytes));
    }
    out
}

fn bench(c: &mut Criterion) {
    let datagrams = feed();
    let mut count = Decoder::default();
    for d in &datagrams {
        count.decode(d, 0, |_| {}, |_| {});
    }
    let n = count.stats.records_total();
    let mut g = c.benchmark_group("decode");
    g.throughput(Throughput::Elements(n));
    g.bench_function(format!("typed records ({n})"), |b| {
        b.iter(|| {
            let mut d = Decoder::default();
            let mut sum = 0u64;
            for dg in &datagrams {
                d.decode(dg, 0, |r| sum += u64::from(r.record.category()), |_| {});
            }
            black_box(sum)
        })
    });
    g.bench_function(format!("framing only ({n})"), |b| {
        b.iter(|| {
            let mut k = 0usize;
            for dg in &datagrams {
                for block in survfuse::asterix::framing::Blocks::new(dg).flatten() {
                    if let Some(recs) = block.records() {
                        k += recs.flatten().count();
                    }
                }
            }
            black_box(k)
        })
    });
    g.finish();

    let mut records: Vec<Record> = Vec::new();
    for d in &datagrams {
        Decoder::default().decode(d, 0, |r| records.push(r.record.clone()), |_| {});
    }
    let mut sink = Vec::with_capacity(256 << 20);
    let place = Place {
        datagram: 0,
        offset: 0,
        receive_time_s: None,
        recorded_time_of_day_s: None,
        source: None,
    };
    for r in &records {
        write_line(&mut sink, &place, r).expect("vec");
    }
    let mut g = c.benchmark_group("jsonl");
    g.throughput(Throughput::Bytes(sink.len() as u64));
    g.sample_size(10);
    g.bench_function("write", |b| {
        b.iter(|| {
            sink.clear();
            for (i, r) in records.iter().enumerate() {
                let place = Place {
                    datagram: i as u64,
                    offset: 0,
                    receive_time_s: None,
                    recorded_time_of_day_s: None,
                    source: None,
                };
                write_line(&mut sink, &place, r).expect("vec");
            }
            black_box(sink.len())
        })
    });
    g.finish();

    let mut g = c.benchmark_group("encode");
    g.throughput(Throughput::Elements(records.len() as u64));
    g.bench_function("records", |b| {
        let mut out = Vec::with_capacity(16 << 20);
        b.iter(|| {
            out.clear();
            for r in &records {
                r.encode(&mut out).expect("encodable");
            }
            black_box(out.len())
        })
    });
    g.finish();
}

/// The payloads of a real recording in `../shared/asterix-samples/real` (read through the
/// framing survfuse detects), if the shared fixtures are there.
fn real(name: &str) -> Option<(std::path::PathBuf, Vec<Vec<u8>>)> {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../shared/asterix-samples/real")
        .join(name);
    if !path.is_file() {
        eprintln!("SKIPPED: {} not found", path.display());
        return None;
    }
    let mut src = survfuse::source::open_file(&path, &Default::default()).ok()?;
    let mut out = Vec::new();
    src.run(&mut |d| {
        out.push(d.payload.to_vec());
        std::ops::ControlFlow::Continue(())
    })
    .ok()?;
    Some((path, out))
}

/// CAT001 (a real 2-hour GPS recording of a Spanish radar) and CAT062 (30 min of system
/// tracks in FINAL frames) typed decode, and the cost of reading through a detected framing.
fn bench_real(c: &mut Criterion) {
    for (label, name) in [
        ("CAT001 (canalB.gps)", "ifsnop_reader_network_canalB.gps"),
        (
            "CAT062 (final_frame_062_30min.ff)",
            "jlgconsulting_JADE-JavaAsterixDecoderEncoder_final_frame_062_30min.ff",
        ),
    ] {
        let Some((path, payloads)) = real(name) else {
            continue;
        };
        let mut count = Decoder::default();
        for d in &payloads {
            count.decode(d, 0, |_| {}, |_| {});
        }
        let n = count.stats.records_total();
        let mut g = c.benchmark_group("real");
        g.throughput(Throughput::Elements(n));
        g.bench_function(format!("{label}: typed decode ({n} records)"), |b| {
            b.iter(|| {
                let mut d = Decoder::default();
                let mut sum = 0u64;
                for dg in &payloads {
                    d.decode(dg, 0, |r| sum += r.bytes.len() as u64, |_| {});
                }
                black_box(sum)
            })
        });
        // the whole file: detection, frames, decode (the file is in the page cache)
        g.bench_function(format!("{label}: file, framing detected, decoded"), |b| {
            b.iter(|| {
                let mut src =
                    survfuse::source::open_file(&path, &Default::default()).expect("opens");
                let mut d = Decoder::default();
                let mut sum = 0u64;
                src.run(&mut |dg| {
                    d.decode(dg.payload, 0, |r| sum += r.bytes.len() as u64, |_| {});
                    std::ops::ControlFlow::Continue(())
                })
                .expect("reads");
                black_box(sum)
            })
        });
        g.finish();
    }
}

criterion_group!(benches, bench, bench_real);
criterion_main!(benches);
