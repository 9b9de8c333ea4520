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

criterion_group!(benches, bench);
criterion_main!(benches);
