//! Property tests of the recording framings (plain blocks, FINAL, GPS, ORADIS as files, and
//! ORADIS inside the UDP payloads of a capture): random valid recordings are detected as what
//! they are and read back block for block with their time stamps; damaged ones never panic,
//! count what they skip, and still deliver every frame before the damage.

use std::ops::ControlFlow;
use std::path::{Path, PathBuf};

use proptest::prelude::*;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use survfuse::asterix::{Record, synth, write_block};
use survfuse::source::{self, Framing, SourceOptions};

/// A data block of 1–3 random records of a random category.
fn block(seed: u64) -> Vec<u8> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let n = 1 + (seed % 3) as usize;
    let records: Vec<Record> = (0..n)
        .map(|_| match seed % 3 {
            0 => Record::Cat021(synth::cat021(&mut rng, true)),
            1 => Record::Cat034(synth::cat034(&mut rng, true)),
            _ => Record::Cat048(synth::cat048(&mut rng, true)),
        })
        .collect();
    let mut out = Vec::new();
    write_block(records[0].category(), &mut out, |buf| {
        for r in &records {
            r.encode(buf)?;
        }
        Ok(())
    })
    .unwrap();
    out
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Kind {
    Raw,
    Final,
    Gps,
    Oradis,
}

impl Kind {
    fn framing(self) -> Framing {
        match self {
            Kind::Raw => Framing::Raw,
            Kind::Final => Framing::Final,
            Kind::Gps => Framing::Gps,
            Kind::Oradis => Framing::Oradis,
        }
    }
}

/// A framed file: its bytes, each frame's (start, end), each frame's time stamp.
type Framed = (Vec<u8>, Vec<(usize, usize)>, Vec<Option<f64>>);

/// What a read gave: payloads with their time stamps, skipped bytes, issues, framing note.
type ReadBack = (Vec<(Vec<u8>, Option<f64>)>, u64, u64, String);

/// A file of `blocks` in `kind`.
fn framed(kind: Kind, blocks: &[Vec<u8>]) -> Framed {
    let mut out = Vec::new();
    if kind == Kind::Gps {
        out.resize(2200, 0xCD);
    }
    let (mut spans, mut times) = (Vec::new(), Vec::new());
    for (i, b) in blocks.iter().enumerate() {
        let start = out.len();
        let tod = 36_000.0 + i as f64;
        match kind {
            Kind::Raw => {
                out.extend_from_slice(b);
                times.push(None);
            }
            Kind::Final => {
                out.extend_from_slice(&((b.len() + 12) as u16).to_be_bytes());
                out.extend_from_slice(&[0, 1, 2]);
                out.extend_from_slice(&((tod * 100.0) as u32).to_be_bytes()[1..]);
                out.extend_from_slice(b);
                out.extend_from_slice(&[0xA5; 4]);
                times.push(Some(tod));
            }
            Kind::Gps => {
                out.extend_from_slice(b);
                out.extend_from_slice(&[0; 6]);
                out.extend_from_slice(&((tod * 128.0) as u32).to_be_bytes()[1..]);
                out.push(0);
                times.push(Some(tod));
            }
            Kind::Oradis => {
                out.extend_from_slice(&((b.len() + 6) as u16).to_be_bytes());
                out.extend_from_slice(&[0, 0, 0, 0]);
                out.extend_from_slice(b);
                times.push(None);
            }
        }
        spans.push((start, out.len()));
    }
    (out, spans, times)
}

fn write(name: &str, data: &[u8]) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("survfuse-framing-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, data).unwrap();
    path
}

/// Reads a file: every payload with its time stamp, the source's skipped bytes, issues and
/// framing note.
fn read(path: &Path, framing: Framing) -> ReadBack {
    let mut src = source::open_file(
        path,
        &SourceOptions {
            framing,
            ..Default::default()
        },
    )
    .unwrap();
    let mut got = Vec::new();
    let stats = src
        .run(&mut |d| {
            got.push((d.payload.to_vec(), d.recorded_time_of_day_s));
            ControlFlow::Continue(())
        })
        .unwrap();
    (got, stats.skipped_bytes, stats.issue_count, stats.framing)
}

fn kind_of(k: u8) -> Kind {
    [Kind::Raw, Kind::Final, Kind::Gps, Kind::Oradis][k as usize % 4]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    /// A valid recording is detected as its framing and read back exactly.
    #[test]
    fn valid_recordings_are_detected_and_read_back(seed in any::<u64>(), n in 2usize..20, k in 0u8..4) {
        let kind = kind_of(k);
        let blocks: Vec<Vec<u8>> = (0..n).map(|i| block(seed.wrapping_add(i as u64 * 7919))).collect();
        let (data, _, times) = framed(kind, &blocks);
        let path = write(&format!("valid-{seed}-{k}"), &data);
        let (got, skipped, issues, note) = read(&path, Framing::Auto);
        let expect = match kind {
            Kind::Raw => "plain data blocks",
            Kind::Final => "FINAL",
            Kind::Gps => "GPS",
            Kind::Oradis => "ORADIS",
        };
        prop_assert!(note.contains(expect), "{:?} detected as: {}", kind, note);
        prop_assert_eq!((skipped, issues), (0, 0));
        let payloads: Vec<Vec<u8>> = got.iter().map(|g| g.0.clone()).collect();
        prop_assert_eq!(payloads, blocks);
        let stamps: Vec<Option<f64>> = got.iter().map(|g| g.1).collect();
        prop_assert_eq!(stamps, times);
    }

    /// Damage inside one frame (flipped bytes, a cut file): no panic, what is skipped is
    /// counted, and every frame before the damaged one comes out unchanged.
    #[test]
    fn damaged_recordings_keep_what_comes_before(
        seed in any::<u64>(),
        n in 3usize..16,
        k in 0u8..4,
        at in any::<usize>(),
        flips in proptest::collection::vec((any::<usize>(), 1u8..=255), 1..4),
        cut in any::<bool>(),
    ) {
        let kind = kind_of(k);
        let blocks: Vec<Vec<u8>> = (0..n).map(|i| block(seed.wrapping_add(i as u64 * 104_729))).collect();
        let (mut data, spans, _) = framed(kind, &blocks);
        let damaged = at % n;
        let (start, end) = spans[damaged];
        if cut {
            data.truncate(start + (flips[0].0 % (end - start)));
        } else {
            for (pos, x) in &flips {
                data[start + pos % (end - start)] ^= x;
            }
        }
        let path = write(&format!("damaged-{seed}-{k}"), &data);
        // forced (what a user does once the framing is known) and detected
        for framing in [kind.framing(), Framing::Auto] {
            let (got, skipped, _issues, _) = read(&path, framing);
            if framing == kind.framing() {
                prop_assert!(got.len() >= damaged, "{} of {} frames before the damage", got.len(), damaged);
                for i in 0..damaged {
                    prop_assert_eq!(&got[i].0, &blocks[i], "frame {} before the damage", i);
                }
                if cut {
                    // a cut frame is skipped and counted (resynchronisation may still find
                    // something block-like inside it: that is all it may hand out)
                    prop_assert!(skipped > 0 || data.len() == start, "a cut frame skipped nothing");
                    let tail: usize = got[damaged..].iter().map(|g| g.0.len()).sum();
                    prop_assert!(tail <= data.len() - start);
                }
            }
        }
    }
}

/// ORADIS frames inside the UDP payloads of a capture are detected per datagram and
/// unwrapped; a datagram of plain blocks in the same capture is read as plain.
#[test]
fn oradis_payloads_in_a_capture() {
    let blocks: Vec<Vec<u8>> = (0..6).map(block).collect();
    let mut pcap = vec![
        0xD4, 0xC3, 0xB2, 0xA1, 2, 0, 4, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0xFF, 0xFF, 0, 0, 1, 0, 0, 0,
    ];
    let mut payloads: Vec<Vec<u8>> = blocks
        .chunks(2)
        .map(|c| framed(Kind::Oradis, c).0)
        .collect();
    payloads.push(blocks[0].clone()); // plain
    for (i, p) in payloads.iter().enumerate() {
        let mut frame = vec![0u8; 12];
        frame.extend_from_slice(&[0x08, 0x00]);
        let total = (20 + 8 + p.len()) as u16;
        frame.extend_from_slice(&[0x45, 0]);
        frame.extend_from_slice(&total.to_be_bytes());
        frame.extend_from_slice(&[0, 0, 0x40, 0, 64, 17, 0, 0, 127, 0, 0, 1, 127, 0, 0, 1]);
        frame.extend_from_slice(&[0x1F, 0x90, 0x1F, 0x91]);
        frame.extend_from_slice(&((8 + p.len()) as u16).to_be_bytes());
        frame.extend_from_slice(&[0, 0]);
        frame.extend_from_slice(p);
        pcap.extend_from_slice(&(i as u32).to_le_bytes());
        pcap.extend_from_slice(&0u32.to_le_bytes());
        pcap.extend_from_slice(&(frame.len() as u32).to_le_bytes());
        pcap.extend_from_slice(&(frame.len() as u32).to_le_bytes());
        pcap.extend_from_slice(&frame);
    }
    let path = write("oradis.pcap", &pcap);
    let mut src = source::open_file(&path, &SourceOptions::default()).unwrap();
    let mut got = Vec::new();
    let stats = src
        .run(&mut |d| {
            got.push(d.payload.to_vec());
            ControlFlow::Continue(())
        })
        .unwrap();
    let mut expect = blocks.clone();
    expect.push(blocks[0].clone());
    assert_eq!(got, expect);
    assert_eq!(stats.payload_framings.get("oradis"), Some(&3));
    assert_eq!(stats.payload_framings.get("plain"), Some(&1));
    assert!(!stats.lost_data());
}
