//! Arbitrary bytes through the ASTERIX decoder and the raw-file framing: must never panic
//! or loop. `cargo +nightly fuzz run decode`
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let mut d = survfuse::asterix::Decoder::default();
    d.decode(data, 0, |r| {
        let mut out = Vec::new();
        let _ = r.record.encode(&mut out);
    }, |e| {
        assert!(e.offset() <= data.len());
    });
});
