//! Property tests of the codec: round trips of random typed records, and malformed input
//! (random bytes, mutated blocks) that must never panic or loop.

use proptest::prelude::*;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use survfuse::asterix::framing::Blocks;
use survfuse::asterix::{Decoder, Record, synth, write_block};

fn block_of(records: &[Record]) -> Vec<u8> {
    let mut out = Vec::new();
    let cat = records[0].category();
    write_block(cat, &mut out, |buf| {
        for r in records {
            r.encode(buf)?;
        }
        Ok(())
    })
    .unwrap();
    out
}

fn random_records(seed: u64, n: usize) -> Vec<Record> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let cat = seed % 3;
    (0..n)
        .map(|_| match cat {
            0 => Record::Cat021(synth::cat021(&mut rng, true)),
            1 => Record::Cat034(synth::cat034(&mut rng, true)),
            _ => Record::Cat048(synth::cat048(&mut rng, true)),
        })
        .collect()
}

fn decode_all(bytes: &[u8]) -> (Vec<Record>, u64) {
    let mut d = Decoder::default();
    let mut out = Vec::new();
    d.decode(bytes, 0, |r| out.push(r.record.clone()), |_| {});
    (out, d.stats.errors_total())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(600))]

    /// The JSON-lines writer writes what serde_json writes, byte for byte.
    #[test]
    fn json_lines_equal_serde_json(seed in any::<u64>(), n in 1usize..4, datagram in any::<u64>(), time in any::<Option<f64>>()) {
        use survfuse::asterix::json::{Line, Place, write_line};
        for (i, r) in random_records(seed, n).iter().enumerate() {
            let place = Place {
                datagram,
                offset: i as u64,
                receive_time_s: time,
                recorded_time_of_day_s: time.map(|t| t / 3.0),
                source: Some(std::net::SocketAddr::from(([127, 0, 0, 1], 4000 + i as u16))),
            };
            let mut ours = Vec::new();
            write_line(&mut ours, &place, r).unwrap();
            let mut reference = serde_json::to_vec(&Line { place: &place, record: r }).unwrap();
            reference.push(b'\n');
            prop_assert_eq!(String::from_utf8(ours).unwrap(), String::from_utf8(reference).unwrap());
        }
    }

    /// encode → decode gives back the typed records, for each category.
    #[test]
    fn encode_then_decode_is_identity(seed in any::<u64>(), n in 1usize..8) {
        let records = random_records(seed, n);
        let bytes = block_of(&records);
        let (back, errors) = decode_all(&bytes);
        prop_assert_eq!(errors, 0);
        prop_assert_eq!(back, records);
    }

    /// decode → encode of what we wrote gives the same bytes (shortest FSPEC, same extents).
    #[test]
    fn decode_then_encode_is_byte_exact(seed in any::<u64>()) {
        let records = random_records(seed, 4);
        let bytes = block_of(&records);
        let (back, _) = decode_all(&bytes);
        prop_assert_eq!(block_of(&back), bytes);
    }

    /// Arbitrary bytes never panic, and every error names an offset inside the input.
    #[test]
    fn random_bytes_never_panic(data in proptest::collection::vec(any::<u8>(), 0..600)) {
        let mut d = Decoder::default();
        d.decode(&data, 0, |_| {}, |e| assert!(e.offset() <= data.len()));
        // framing alone terminates too
        prop_assert!(Blocks::new(&data).count() <= data.len() / 3 + 1);
    }

    /// Real blocks with bit flips, truncation or an edited LEN never panic; the records of
    /// the first block that end before the first damaged byte come out first, unchanged.
    #[test]
    fn mutated_blocks_never_panic(
        seed in any::<u64>(),
        flips in proptest::collection::vec((any::<usize>(), 0u8..8), 0..6),
        cut in any::<usize>(),
        len_edit in any::<Option<u16>>(),
    ) {
        let records = random_records(seed, 5);
        let mut bytes = block_of(&records);
        // where each record of the first block ends
        let ends: Vec<usize> = (1..=records.len()).map(|k| block_of(&records[..k]).len()).collect();
        let mut second = block_of(&random_records(seed ^ 1, 3));
        bytes.append(&mut second);
        let mut damage = bytes.len();
        for (pos, bit) in flips {
            let i = pos % bytes.len();
            bytes[i] ^= 1 << bit;
            damage = damage.min(i);
        }
        if let Some(len) = len_edit {
            bytes[1..3].copy_from_slice(&len.to_be_bytes());
            damage = damage.min(1);
        }
        let cut = cut % (bytes.len() + 1);
        bytes.truncate(cut);
        // a block cut short is dropped whole and counted: its LEN runs past the data, and a
        // cut cannot be told from a corrupted LEN, after which the next block's bytes would
        // be read as records
        let first_len = ends[ends.len() - 1];
        damage = damage.min(if cut < first_len { 0 } else { cut });
        let mut d = Decoder::default();
        let mut out = Vec::new();
        d.decode(&bytes, 0, |r| out.push(r.record.clone()), |e| assert!(e.offset() <= bytes.len()));
        prop_assert!(out.len() <= 8 + bytes.len());
        // every record of the first block that ends before the first damaged byte comes out
        // first, unchanged
        let intact = ends.iter().filter(|&&e| e <= damage).count();
        prop_assert!(out.len() >= intact, "{} records out, {intact} intact before byte {damage}", out.len());
        prop_assert_eq!(&out[..intact], &records[..intact]);
    }

    /// Raw-file and pcap readers survive arbitrary content too.
    #[test]
    fn sources_never_panic(data in proptest::collection::vec(any::<u8>(), 0..400), pcap_magic in any::<bool>()) {
        use std::ops::ControlFlow;
        let mut data = data;
        if pcap_magic {
            let mut head = vec![0xD4, 0xC3, 0xB2, 0xA1, 2, 0, 4, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0xFF, 0xFF, 0, 0, 1, 0, 0, 0];
            head.append(&mut data);
            data = head;
        }
        let dir = std::env::temp_dir().join(format!("survfuse-prop-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("input.bin");
        std::fs::write(&path, &data).unwrap();
        if let Ok(mut src) = survfuse::source::open_file(&path, &Default::default()) {
            let _ = src.run(&mut |d| {
                let mut dec = Decoder::default();
                dec.decode(d.payload, 0, |_| {}, |_| {});
                ControlFlow::Continue(())
            });
        }
    }
}
