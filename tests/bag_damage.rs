//! Damaged bags: a bag written by survfuse, then cut short, with flipped bytes, a bad chunk
//! CRC, a length field of 2⁶² bytes, or a missing, garbled or contradicting `metadata.yaml`.
//! No read panics or allocates what a length field claims; a tolerant read delivers every
//! message of every intact chunk, exactly and in order, and nothing else; a strict read
//! either delivers the whole bag or fails naming the damage; `bag recover` keeps what the
//! tolerant read gets. The expectations come from the file's record layout, walked here by
//! hand (opcode, length, chunk header), not from the reader under test.

mod common;

use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use std::process::Command;

use proptest::prelude::*;
use survfuse::bag::{self, BagReader, BagTopic, BagWriter, WriterOptions};
use survfuse::ros::topics;

/// One message as it must come back: topic name, log time, bytes.
type Msg = (String, u64, Vec<u8>);

/// A top-level record of the data section: offset, opcode, body length; for a chunk, the
/// log times it covers.
#[derive(Debug, Clone)]
struct Rec {
    at: usize,
    opcode: u8,
    len: usize,
    times: Option<(u64, u64)>,
}

/// Writes a bag of `n` messages on two topics with small chunks; returns its folder, its
/// MCAP file and the messages in order.
fn write_bag(dir: &Path, n: usize, seed: u64) -> (PathBuf, PathBuf, Vec<Msg>) {
    let _ = std::fs::remove_dir_all(dir);
    let folder = dir.join("bag");
    let mut w = BagWriter::create(
        &folder,
        &WriterOptions {
            chunk_size: 1500,
            ..Default::default()
        },
    )
    .unwrap();
    let names = [topics::PACKETS, topics::STATUS];
    let handles: Vec<usize> = names
        .iter()
        .map(|t| {
            let ty = topics::type_of(t).unwrap();
            w.add_topic(BagTopic::ours(t, ty, topics::qos_of(t)).unwrap())
                .unwrap()
        })
        .collect();
    let mut x = seed | 1;
    let mut msgs = Vec::new();
    for i in 0..n {
        // xorshift bytes: chunks that do not compress to nothing
        let len = 20 + (x % 200) as usize;
        let data: Vec<u8> = (0..len)
            .map(|_| {
                x ^= x << 13;
                x ^= x >> 7;
                x ^= x << 17;
                x as u8
            })
            .collect();
        let k = i % 2;
        let t = 1_772_409_600_000_000_000 + i as u64 * 1_000_000;
        w.write(handles[k], t, t, &data).unwrap();
        msgs.push((names[k].to_string(), t, data));
    }
    let s = w.finish().unwrap();
    (folder, s.file, msgs)
}

/// The chunk records of an MCAP file, in order.
fn chunks_of(b: &[u8]) -> Vec<Rec> {
    layout(b).into_iter().filter(|r| r.opcode == 0x06).collect()
}

/// The data section's top-level records, from the bytes (magic, then opcode + u64 length +
/// body, up to the data end record).
fn layout(b: &[u8]) -> Vec<Rec> {
    let u64_at = |i: usize| u64::from_le_bytes(b[i..i + 8].try_into().unwrap());
    let mut out = Vec::new();
    let mut at = 8;
    loop {
        let opcode = b[at];
        let len = u64_at(at + 1) as usize;
        // chunk: start time, end time, uncompressed size, crc, compression, compressed size
        let times = (opcode == 0x06).then(|| (u64_at(at + 9), u64_at(at + 17)));
        out.push(Rec {
            at,
            opcode,
            len,
            times,
        });
        at += 9 + len;
        if opcode == 0x0f {
            return out;
        }
    }
}

fn chunk_msgs<'a>(msgs: &'a [Msg], r: &Rec) -> impl Iterator<Item = &'a Msg> + 'a {
    let (a, z) = r.times.unwrap_or((1, 0));
    msgs.iter().filter(move |m| m.1 >= a && m.1 <= z)
}

/// Every message but those of chunk `r`.
fn without(msgs: &[Msg], r: &Rec) -> Vec<Msg> {
    let (a, z) = r.times.unwrap_or((1, 0));
    msgs.iter()
        .filter(|m| m.1 < a || m.1 > z)
        .cloned()
        .collect()
}

/// Messages of the chunks among `recs`.
fn of_chunks(msgs: &[Msg], recs: &[Rec]) -> Vec<Msg> {
    let mut v: Vec<Msg> = recs
        .iter()
        .flat_map(|r| chunk_msgs(msgs, r))
        .cloned()
        .collect();
    v.sort_by_key(|m| m.1);
    v
}

/// A read of `path`: the messages, or the error's text; and the summary.
fn read(path: &Path, tolerant: bool) -> (Result<Vec<Msg>, String>, bag::ReadSummary) {
    let r = match BagReader::open(path) {
        Ok(r) => r,
        Err(e) => return (Err(e.to_string()), Default::default()),
    };
    let mut got = Vec::new();
    match r.read(tolerant, |t, m| {
        got.push((t[m.topic].name.clone(), m.log_time_ns, m.data));
        ControlFlow::Continue(())
    }) {
        Ok(s) => (Ok(got), s),
        Err(e) => (Err(e.to_string()), Default::default()),
    }
}

#[derive(Debug, Clone)]
enum Damage {
    /// Cut at this share of the file.
    Cut(f64),
    /// XOR one byte at this share of the file.
    Flip(f64, u8),
    /// Break the CRC of the k-th chunk (mod their number).
    Crc(usize),
    /// Declare 2⁶² bytes in the k-th record after the header (mod their number).
    Huge(usize),
    /// Declare a compression string of 3.9 GB in the k-th chunk (mod their number).
    LongString(usize),
}

fn damage() -> impl Strategy<Value = Damage> {
    prop_oneof![
        (0.0..1.0f64).prop_map(Damage::Cut),
        ((0.0..1.0f64), 1..=255u8).prop_map(|(p, x)| Damage::Flip(p, x)),
        (0..64usize).prop_map(Damage::Crc),
        (0..64usize).prop_map(Damage::Huge),
        (0..64usize).prop_map(Damage::LongString),
    ]
}

/// What a tolerant read must deliver: `Exactly` these messages, or `Prefix` (these first,
/// anything after: the record structure is broken and the reader may not find its way), or
/// an error.
#[derive(Debug)]
enum Expect {
    Exactly(Vec<Msg>),
    EitherOf(Vec<Msg>, Vec<Msg>),
    Prefix(Vec<Msg>),
    Error,
}

/// Applies `d` to `b`; returns what a tolerant read must give and whether a strict read
/// may succeed (with the whole bag) at all.
fn apply(b: &mut Vec<u8>, d: &Damage, msgs: &[Msg]) -> (Expect, bool) {
    let recs = layout(b);
    let chunks: Vec<&Rec> = recs.iter().filter(|r| r.opcode == 0x06).collect();
    let all = msgs.to_vec();
    let before = |i: usize| of_chunks(msgs, &recs[..i]);
    match *d {
        Damage::Cut(f) => {
            let at = ((b.len() - 1) as f64 * f) as usize;
            b.truncate(at);
            if at < 8 {
                return (Expect::Error, false);
            }
            let whole: Vec<Rec> = recs
                .iter()
                .filter(|r| r.at + 9 + r.len <= at)
                .cloned()
                .collect();
            (Expect::Exactly(of_chunks(msgs, &whole)), false)
        }
        Damage::Flip(f, x) => {
            let at = ((b.len() - 1) as f64 * f) as usize;
            b[at] ^= x;
            if at < 8 {
                return (Expect::Error, false);
            }
            let end = recs.last().map_or(0, |r| r.at + 9 + r.len);
            if at >= end {
                // summary or footer: not needed to read the messages
                return (Expect::Exactly(all), true);
            }
            let i = recs.iter().position(|r| at < r.at + 9 + r.len).unwrap_or(0);
            let r = &recs[i];
            if at < r.at + 9 {
                (Expect::Prefix(before(i)), true)
            } else if r.opcode == 0x06 {
                let without = without(msgs, r);
                (Expect::EitherOf(all, without), true)
            } else {
                (Expect::Exactly(all), true)
            }
        }
        Damage::Crc(k) => {
            let r = chunks[k % chunks.len()];
            // opcode, length, start time, end time, uncompressed size: then the CRC
            b[r.at + 33] ^= 0x5a;
            let without = without(msgs, r);
            (Expect::Exactly(without), false)
        }
        Damage::LongString(k) => {
            let r = chunks[k % chunks.len()];
            // after start and end time, uncompressed size and CRC: the string's u32 length
            b[r.at + 37..r.at + 41].copy_from_slice(&0xe8cd_3c36u32.to_le_bytes());
            let without = without(msgs, r);
            (Expect::Exactly(without), false)
        }
        Damage::Huge(k) => {
            let i = 1 + k % (recs.len() - 1);
            let at = recs[i].at + 1;
            b[at..at + 8].copy_from_slice(&(1u64 << 62).to_le_bytes());
            (Expect::Exactly(before(i)), false)
        }
    }
}

fn check(dir: &Path, n: usize, seed: u64, d: &Damage) -> Result<(), TestCaseError> {
    let (folder, file, msgs) = write_bag(dir, n, seed);
    let mut b = std::fs::read(&file).unwrap();
    let (expect, strict_may_pass) = apply(&mut b, d, &msgs);
    std::fs::write(&file, &b).unwrap();

    let (tolerant, summary) = read(&folder, true);
    match (&expect, &tolerant) {
        (Expect::Error, Err(e)) => prop_assert!(e.contains("not an MCAP file"), "{e}"),
        (Expect::Exactly(want), Ok(got)) => {
            prop_assert_eq!(got.len(), want.len(), "{:?}", summary);
            prop_assert!(got == want, "not the intact messages");
        }
        (Expect::EitherOf(a, z), Ok(got)) => {
            prop_assert!(
                got == a || got == z,
                "{} messages, {:?}",
                got.len(),
                summary
            )
        }
        (Expect::Prefix(want), Ok(got)) => {
            prop_assert!(got.len() >= want.len(), "{} < {}", got.len(), want.len());
            prop_assert!(got[..want.len()] == want[..], "the intact head differs");
        }
        (e, g) => {
            return Err(TestCaseError::fail(format!(
                "expected {e:?}, got {:?}",
                g.as_ref().map(Vec::len)
            )));
        }
    }
    if let Ok(got) = &tolerant {
        // a read that lost messages says where
        prop_assert!(got == &msgs || summary.damaged.is_some(), "{:?}", summary);
    }

    let (strict, _) = read(&folder, false);
    match strict {
        Ok(got) => {
            prop_assert!(strict_may_pass, "a strict read passed damage {d:?}");
            prop_assert!(got == msgs, "a strict read delivered other messages");
        }
        Err(e) => prop_assert!(e.contains(file.to_str().unwrap()), "{e}"),
    }

    // recover keeps exactly what the tolerant read got, in a bag that reads strictly
    let fixed = dir.join("fixed");
    let _ = std::fs::remove_dir_all(&fixed);
    match (bag::recover(&folder, &fixed), &tolerant) {
        (Ok(_), Ok(got)) => {
            let (again, s) = read(&fixed, false);
            prop_assert!(again.as_ref() == Ok(got), "recover: {:?}", s);
        }
        (Err(_), Err(_)) => {}
        (r, t) => {
            return Err(TestCaseError::fail(format!(
                "recover {:?} but tolerant read {:?}",
                r.map(|_| ()),
                t.as_ref().map(Vec::len)
            )));
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, ..ProptestConfig::default() })]

    #[test]
    fn damaged_bags_give_back_every_intact_chunk(
        n in 30..120usize,
        seed in any::<u64>(),
        d in damage(),
    ) {
        let dir = common::scratch("bag-damage");
        check(&dir, n, seed, &d)?;
    }
}

/// `survfuse bag info BAG`: its exit status and what it printed.
fn bag_info(bag: &Path) -> (Option<i32>, String) {
    let out = Command::new(common::bin())
        .args(["bag", "info", bag.to_str().unwrap()])
        .output()
        .unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
    )
}

#[test]
fn metadata_that_is_missing_garbled_or_contradicting() {
    let dir = common::scratch("bag-metadata");
    let (folder, file, msgs) = write_bag(&dir, 50, 7);
    let yaml = folder.join("metadata.yaml");
    let good = std::fs::read_to_string(&yaml).unwrap();

    // missing: the folder's .mcap is read
    std::fs::remove_file(&yaml).unwrap();
    assert_eq!(read(&folder, false).0, Ok(msgs.clone()));

    // not YAML: an error naming the file, and the .mcap itself still reads
    std::fs::write(&yaml, "rosbag2_bagfile_information: [unclosed").unwrap();
    let e = read(&folder, true).0.unwrap_err();
    assert!(e.contains("metadata.yaml") && e.contains("not YAML"), "{e}");
    assert!(e.contains("can still be read"), "{e}");
    assert_eq!(read(&file, false).0, Ok(msgs.clone()));

    // lists a file that is not there
    std::fs::write(&yaml, good.replace("bag_0.mcap", "other_0.mcap")).unwrap();
    let e = read(&folder, true).0.unwrap_err();
    assert!(e.contains("other_0.mcap") && e.contains("missing"), "{e}");

    // counts more messages than the file has: `bag info` says so and exits 3
    let more = good.replace("message_count: 25", "message_count: 40");
    assert_ne!(more, good, "{good}");
    std::fs::write(&yaml, &more).unwrap();
    let (code, text) = bag_info(&folder);
    assert_eq!(code, Some(3), "{text}");
    assert!(text.contains("says 40 messages on"), "{text}");
    // and the bag as written is fine
    std::fs::write(&yaml, &good).unwrap();
    let (code, text) = bag_info(&folder);
    assert_eq!(code, Some(0), "{text}");
}

/// A chunk damaged in the middle of a bag costs that chunk only, on the command line too.
#[test]
fn bag_info_and_recover_skip_a_bad_chunk_and_read_on() {
    let dir = common::scratch("bag-badchunk");
    let (folder, file, msgs) = write_bag(&dir, 100, 11);
    let mut b = std::fs::read(&file).unwrap();
    let chunks = chunks_of(&b);
    assert!(chunks.len() >= 5, "{} chunks", chunks.len());
    let bad = &chunks[chunks.len() / 2];
    // a byte of its compressed data
    b[bad.at + 9 + bad.len - 3] ^= 0x40;
    std::fs::write(&file, &b).unwrap();
    let lost = chunk_msgs(&msgs, bad).count();

    let (code, text) = bag_info(&folder);
    assert_eq!(code, Some(3), "{text}");
    assert!(text.contains("skipped: 1 damaged chunks"), "{text}");
    assert!(
        text.contains(&format!("messages: {}", msgs.len() - lost)),
        "{text}"
    );
    assert!(text.contains(&format!("at byte {}", bad.at)), "{text}");

    let fixed = dir.join("fixed");
    let out = Command::new(common::bin())
        .args([
            "bag",
            "recover",
            folder.to_str().unwrap(),
            fixed.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{err}");
    assert!(
        err.contains(&format!("recovered {} messages", msgs.len() - lost)),
        "{err}"
    );
    assert_eq!(read(&fixed, false).0.unwrap().len(), msgs.len() - lost);
}

/// The fuzz target's entry point on the bytes of a real bag and on every prefix of one.
#[test]
fn read_mcap_on_prefixes_never_fails_a_tolerant_read_of_a_valid_head() {
    let dir = common::scratch("bag-prefix");
    let (_, file, msgs) = write_bag(&dir, 40, 3);
    let b = std::fs::read(&file).unwrap();
    let mut n = 0;
    let whole = bag::read_mcap(&b, false, |_, _| {
        n += 1;
        ControlFlow::Continue(())
    })
    .unwrap();
    assert_eq!((whole.messages, n), (msgs.len() as u64, msgs.len()));
    let mut last = 0;
    for cut in 8..b.len() {
        let s = bag::read_mcap(&b[..cut], true, |_, _| ControlFlow::Continue(())).unwrap();
        assert!(s.messages >= last, "cut {cut}: {} < {last}", s.messages);
        assert!(s.damaged.is_some(), "cut {cut}");
        last = s.messages;
    }
    assert_eq!(last, msgs.len() as u64);
}

/// A string length of 3.9 GB inside a chunk header is refused before anything is reserved
/// (mcap's parser would reserve it first), and costs that chunk only.
#[test]
fn a_huge_string_length_is_refused_before_it_is_allocated() {
    let dir = common::scratch("bag-longstring");
    let (_, file, msgs) = write_bag(&dir, 60, 5);
    let mut b = std::fs::read(&file).unwrap();
    let r = chunks_of(&b).into_iter().next().unwrap();
    b[r.at + 37..r.at + 41].copy_from_slice(&0xe8cd_3c36u32.to_le_bytes());
    let mut n = 0;
    let s = bag::read_mcap(&b, true, |_, _| {
        n += 1;
        ControlFlow::Continue(())
    })
    .unwrap();
    let lost = chunk_msgs(&msgs, &r).count();
    assert_eq!(n, msgs.len() - lost);
    assert_eq!(s.skipped_chunks, 1);
    let d = s.damaged.unwrap();
    assert!(
        d.contains("runs past its end") && d.contains(&format!("at byte {}", r.at)),
        "{d}"
    );
}
