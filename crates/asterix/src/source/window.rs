//! A sliding window over a byte stream: the file sources parse from a buffer that holds only
//! what is being looked at (a block, a capture record, a resynchronisation look-ahead), so
//! reading a recording takes memory independent of its length.

use std::io::{self, Read};

/// Bytes read at a time.
const CHUNK: usize = 1 << 20;

/// A window over `reader`: `data()` is the unconsumed part read so far.
pub(crate) struct Window {
    reader: Box<dyn Read + Send>,
    buf: Vec<u8>,
    start: usize,
    /// Input offset of `buf[start]`.
    offset: u64,
    eof: bool,
}

impl Window {
    pub(crate) fn new(reader: Box<dyn Read + Send>) -> Self {
        Window {
            reader,
            buf: Vec::new(),
            start: 0,
            offset: 0,
            eof: false,
        }
    }

    /// The unconsumed bytes in the window.
    pub(crate) fn data(&self) -> &[u8] {
        &self.buf[self.start..]
    }

    /// Input offset of `data()[0]`.
    pub(crate) fn offset(&self) -> u64 {
        self.offset
    }

    /// Whether the input has ended (then `data()` is all that is left).
    pub(crate) fn eof(&self) -> bool {
        self.eof
    }

    /// Drops the first `n` bytes of `data()` (at most all of them).
    pub(crate) fn consume(&mut self, n: usize) {
        let n = n.min(self.buf.len() - self.start);
        self.start += n;
        self.offset = self.offset.saturating_add(n as u64);
    }

    /// Reads until `data()` holds at least `want` bytes or the input ends.
    pub(crate) fn fill(&mut self, want: usize) -> io::Result<()> {
        if self.buf.len() - self.start >= want || self.eof {
            return Ok(());
        }
        if self.start > 0 {
            self.buf.drain(..self.start);
            self.start = 0;
        }
        while self.buf.len() < want && !self.eof {
            let old = self.buf.len();
            let grow = (want - old).max(CHUNK);
            self.buf.resize(old + grow, 0);
            let mut filled = old;
            while filled < self.buf.len() {
                match self.reader.read(&mut self.buf[filled..]) {
                    Ok(0) => {
                        self.eof = true;
                        break;
                    }
                    Ok(k) => filled += k,
                    Err(e) if e.kind() == io::ErrorKind::Interrupted => {}
                    Err(e) => {
                        self.buf.truncate(filled);
                        return Err(e);
                    }
                }
            }
            self.buf.truncate(filled);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A reader that hands out at most 3 bytes per call.
    struct Dribble(std::io::Cursor<Vec<u8>>);
    impl Read for Dribble {
        fn read(&mut self, b: &mut [u8]) -> io::Result<usize> {
            let n = b.len().min(3);
            self.0.read(&mut b[..n])
        }
    }

    #[test]
    fn fills_consumes_and_tracks_offsets() {
        let bytes: Vec<u8> = (0..=255u8).cycle().take(5000).collect();
        let mut w = Window::new(Box::new(Dribble(std::io::Cursor::new(bytes.clone()))));
        w.fill(10).unwrap();
        assert!(w.data().len() >= 10);
        assert_eq!(&w.data()[..10], &bytes[..10]);
        w.consume(7);
        assert_eq!(w.offset(), 7);
        w.fill(4000).unwrap();
        assert_eq!(&w.data()[..4000], &bytes[7..4007]);
        w.fill(10_000).unwrap();
        assert!(w.eof());
        assert_eq!(w.data(), &bytes[7..]);
        w.consume(usize::MAX);
        assert_eq!(w.offset(), 5000);
        assert!(w.data().is_empty());
    }
}
