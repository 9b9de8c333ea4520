//! Arbitrary bytes as an MCAP file through the bag reader, strict and tolerant: must never
//! panic, loop or allocate beyond its record limit; a tolerant read never delivers fewer
//! messages than a strict one.
//! `cargo +nightly fuzz run bag_read fuzz/corpus/bag_read fuzz/seeds/bag_read` (the book's
//! testing page, `docs/src/testing.md`, Fuzzing).
#![no_main]

use std::ops::ControlFlow;

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let count = |tolerant| {
        let mut n = 0u64;
        let r = survfuse::bag::read_mcap(data, tolerant, |topics, m| {
            assert!(m.topic < topics.len());
            n += 1;
            ControlFlow::Continue(())
        });
        (r.map(|s| s.messages), n)
    };
    let (strict, ns) = count(false);
    let (tolerant, nt) = count(true);
    if let Ok(s) = strict {
        assert_eq!(s, ns);
        assert_eq!(tolerant.as_ref().ok(), Some(&s));
    }
    assert!(nt >= ns, "a tolerant read delivered {nt}, a strict one {ns}");
});
