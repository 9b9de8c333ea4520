//! Recording framings around ASTERIX data blocks, and telling them apart from the content.
//!
//! Recordings rarely hold bare data blocks only. Besides plain concatenated blocks (`.ast`,
//! `.raw`, `.bin`) and pcap captures, the framings met in practice are:
//!
//! - **FINAL** (`.ff`, the SASS-C / EUROCONTROL recording format): before each frame an
//!   8-octet header — byte count of the whole frame (2, big-endian, header and trailer
//!   included), board number, line number, recording day, time of day (3 octets, 10 ms) —
//!   then the data blocks, then a 4-octet trailer `A5 A5 A5 A5`;
//! - **GPS**: a 2200-octet file header, then each data block followed by 10 octets whose
//!   octets 6–8 are the time of day in 1/128 s;
//! - **ORADIS**: before each group of blocks a 6-octet header — byte count (2, header
//!   included) and a 4-octet time — as files and inside UDP payloads.
//!
//! [`detect`] walks the first bytes of a file under each framing and keeps the one under
//! which frames chain without a gap and their payloads are whole data blocks that parse,
//! and says why; so a framed file is never read as blocks that are really framing bytes.
//! [`split_payload`] does the same per UDP payload (plain or ORADIS).
//!
//! Hand-written: these are a few lines of byte layout each, and no maintained crate reads them.

use std::fmt;

use crate::framing::RawRecord;

/// A framing, as chosen on the command line (`--framing`) or in the ingest node's `framing`
/// parameter.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Framing {
    /// Detected from the content.
    #[default]
    Auto,
    /// Plain concatenated data blocks.
    Raw,
    /// A pcap or pcapng capture (UDP payloads, plain or ORADIS, detected per datagram).
    Pcap,
    /// FINAL frames (8-octet header, `A5A5A5A5` trailer).
    Final,
    /// GPS recording (2200-octet header, 10 octets after each block).
    Gps,
    /// ORADIS frames (6-octet header); on a pcap capture, ORADIS inside every UDP payload.
    Oradis,
}

impl Framing {
    /// All values, for messages.
    pub const NAMES: &'static str = "auto, raw, pcap, final, gps, oradis";

    /// The name used on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Framing::Auto => "auto",
            Framing::Raw => "raw",
            Framing::Pcap => "pcap",
            Framing::Final => "final",
            Framing::Gps => "gps",
            Framing::Oradis => "oradis",
        }
    }
}

impl fmt::Display for Framing {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Framing {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s.trim().to_ascii_lowercase().as_str() {
            "auto" => Ok(Framing::Auto),
            "raw" | "plain" => Ok(Framing::Raw),
            "pcap" | "pcapng" => Ok(Framing::Pcap),
            "final" | "ff" => Ok(Framing::Final),
            "gps" => Ok(Framing::Gps),
            "oradis" => Ok(Framing::Oradis),
            other => Err(format!(
                "unknown framing '{other}' (one of {})",
                Framing::NAMES
            )),
        }
    }
}

/// The framing of a file that is not a capture: how its bytes split into frames.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FileFraming {
    /// Plain data blocks.
    Raw,
    /// FINAL frames.
    Final,
    /// GPS: header, then block + 10 octets.
    Gps,
    /// ORADIS frames.
    Oradis,
}

/// Octets of the GPS file header.
pub const GPS_HEADER: usize = 2200;
/// Octets after each block in a GPS recording.
pub const GPS_TRAILER: usize = 10;
/// FINAL frame header and trailer octets.
pub const FINAL_HEADER: usize = 8;
/// The FINAL trailer.
pub const FINAL_TRAILER: [u8; 4] = [0xA5; 4];
/// ORADIS header octets.
pub const ORADIS_HEADER: usize = 6;

impl FileFraming {
    /// Octets before the first frame.
    pub fn file_header(self) -> usize {
        match self {
            FileFraming::Gps => GPS_HEADER,
            _ => 0,
        }
    }

    /// What the framing is, for summaries.
    pub fn describe(self) -> &'static str {
        match self {
            FileFraming::Raw => "plain data blocks",
            FileFraming::Final => "FINAL (8-octet frame header, A5A5A5A5 trailer)",
            FileFraming::Gps => "GPS (2200-octet file header, 10 octets after each block)",
            FileFraming::Oradis => "ORADIS (6-octet header before each frame)",
        }
    }

    /// The [`Framing`] it corresponds to.
    pub fn framing(self) -> Framing {
        match self {
            FileFraming::Raw => Framing::Raw,
            FileFraming::Final => Framing::Final,
            FileFraming::Gps => Framing::Gps,
            FileFraming::Oradis => Framing::Oradis,
        }
    }
}

/// One frame found at the start of some bytes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Frame {
    /// Octets before the payload.
    pub header: usize,
    /// Payload (data blocks) octets.
    pub payload: usize,
    /// Octets after the payload.
    pub trailer: usize,
    /// Time of day the framing stamps the frame with, seconds.
    pub time_of_day_s: Option<f64>,
}

impl Frame {
    pub fn len(&self) -> usize {
        self.header + self.payload + self.trailer
    }
}

/// What is at the start of some bytes under a framing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum FrameAt {
    /// A frame.
    Frame(Frame),
    /// At least this many bytes are needed to tell.
    NeedMore(usize),
    /// Not a frame, and why.
    Invalid(&'static str),
}

fn be16(d: &[u8], i: usize) -> usize {
    usize::from(u16::from_be_bytes([d[i], d[i + 1]]))
}

fn be24(d: &[u8], i: usize) -> u32 {
    (u32::from(d[i]) << 16) | (u32::from(d[i + 1]) << 8) | u32::from(d[i + 2])
}

/// The frame at the start of `data` under `framing`.
pub(crate) fn frame_at(framing: FileFraming, data: &[u8]) -> FrameAt {
    match framing {
        FileFraming::Final => {
            if data.len() < FINAL_HEADER {
                return FrameAt::NeedMore(FINAL_HEADER);
            }
            let len = be16(data, 0);
            if len < FINAL_HEADER + 3 + FINAL_TRAILER.len() {
                return FrameAt::Invalid("FINAL byte count shorter than header, block and trailer");
            }
            if data.len() < len {
                return FrameAt::NeedMore(len);
            }
            let payload = len - FINAL_HEADER - FINAL_TRAILER.len();
            // The trailer is the format's check; a frame without it is still taken when its
            // payload is whole data blocks (some writers pad differently).
            if data[len - 4..len] != FINAL_TRAILER
                && !chain(&data[FINAL_HEADER..FINAL_HEADER + payload]).is_clean()
            {
                return FrameAt::Invalid(
                    "FINAL trailer is not A5A5A5A5 and the payload is not whole data blocks",
                );
            }
            FrameAt::Frame(Frame {
                header: FINAL_HEADER,
                payload,
                trailer: FINAL_TRAILER.len(),
                time_of_day_s: Some(f64::from(be24(data, 5)) * 0.01),
            })
        }
        // a data block, followed in a GPS recording by 10 octets ending with its time of day
        FileFraming::Raw | FileFraming::Gps => {
            if data.len() < 3 {
                return FrameAt::NeedMore(3);
            }
            let len = be16(data, 1);
            if len < 3 {
                return FrameAt::Invalid("block LEN shorter than its header");
            }
            let gps = framing == FileFraming::Gps;
            let trailer = if gps { GPS_TRAILER } else { 0 };
            if data.len() < len + trailer {
                return FrameAt::NeedMore(len + trailer);
            }
            FrameAt::Frame(Frame {
                header: 0,
                payload: len,
                trailer,
                time_of_day_s: gps.then(|| f64::from(be24(data, len + 6)) / 128.0),
            })
        }
        FileFraming::Oradis => {
            if data.len() < ORADIS_HEADER {
                return FrameAt::NeedMore(ORADIS_HEADER);
            }
            let len = be16(data, 0);
            if len < ORADIS_HEADER + 3 {
                return FrameAt::Invalid("ORADIS byte count shorter than header and block");
            }
            if data.len() < len {
                return FrameAt::NeedMore(len);
            }
            FrameAt::Frame(Frame {
                header: ORADIS_HEADER,
                payload: len - ORADIS_HEADER,
                trailer: 0,
                time_of_day_s: None,
            })
        }
    }
}

/// How a run of bytes splits into data blocks.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub(crate) struct Chain {
    /// Blocks whose LEN fits.
    pub blocks: usize,
    /// Of them, blocks of a category whose structure the codec knows and whose records fill
    /// the block exactly.
    pub good: usize,
    /// Blocks of a known category whose records do not parse.
    pub bad: usize,
    /// The LENs end exactly at the end of the bytes.
    pub exact: bool,
}

impl Chain {
    /// Whole blocks, none of a known category broken.
    pub fn is_clean(&self) -> bool {
        self.exact && self.blocks > 0 && self.bad == 0
    }
}

/// Splits `data` into data blocks by their LEN and checks the ones the codec can parse.
pub(crate) fn chain(data: &[u8]) -> Chain {
    let mut c = Chain::default();
    let mut pos = 0;
    while pos < data.len() {
        let rest = &data[pos..];
        let [cat, hi, lo, ..] = *rest else {
            return c;
        };
        let len = usize::from(u16::from_be_bytes([hi, lo]));
        if len < 3 || len > rest.len() {
            return c;
        }
        c.blocks += 1;
        if crate::uap_for(cat).is_some() {
            if plausible_block(&rest[..len]).is_some() {
                c.good += 1;
            } else {
                c.bad += 1;
            }
        }
        pos += len;
    }
    c.exact = true;
    c
}

/// How a framing fits the start of a file.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
struct Fit {
    frames: usize,
    clean_frames: usize,
    good_blocks: usize,
    bad_blocks: usize,
    /// Offset where the frames stopped chaining, if they did before the end of what was seen.
    broke_at: Option<usize>,
    /// The frames reached the end of the file exactly.
    to_end: bool,
}

impl Fit {
    /// Frames chained all the way and every frame held whole blocks.
    fn sound(&self) -> bool {
        self.frames > 0
            && self.broke_at.is_none()
            && self.clean_frames == self.frames
            && self.good_blocks >= self.bad_blocks
    }
}

/// Frames examined at most per framing when detecting.
const DETECT_FRAMES: usize = 256;

fn fit(framing: FileFraming, head: &[u8], eof: bool) -> Fit {
    let mut f = Fit::default();
    let mut pos = framing.file_header();
    if head.len() < pos {
        f.broke_at = Some(head.len());
        return f;
    }
    while f.frames < DETECT_FRAMES {
        if pos == head.len() {
            f.to_end = eof;
            break;
        }
        match frame_at(framing, &head[pos..]) {
            FrameAt::Frame(fr) => {
                let c = chain(&head[pos + fr.header..pos + fr.header + fr.payload]);
                f.frames += 1;
                f.good_blocks += c.good;
                f.bad_blocks += c.bad;
                if c.is_clean() {
                    f.clean_frames += 1;
                } else if c.good == 0 {
                    // Not blocks at all: the framing is wrong here.
                    f.frames -= 1;
                    f.broke_at = Some(pos);
                    break;
                }
                pos += fr.len();
            }
            FrameAt::NeedMore(_) if !eof => break,
            FrameAt::NeedMore(_) | FrameAt::Invalid(_) => {
                f.broke_at = Some(pos);
                break;
            }
        }
    }
    f
}

/// The framing a file was found to have, and why.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Detection {
    /// The framing.
    pub framing: FileFraming,
    /// Why: what chained, from where.
    pub reason: String,
    /// False when no framing fits: the file is then read as plain blocks with
    /// resynchronisation, and the summary says so.
    pub recognised: bool,
}

/// Detects the framing of a (non-capture) file from its first bytes `head`; `eof` says
/// whether `head` is the whole file.
pub fn detect(head: &[u8], eof: bool) -> Detection {
    // Ties go to the simplest reading.
    let order = [
        FileFraming::Raw,
        FileFraming::Final,
        FileFraming::Gps,
        FileFraming::Oradis,
    ];
    let fits: Vec<(FileFraming, Fit)> = order.iter().map(|&k| (k, fit(k, head, eof))).collect();
    let key = |f: &Fit| (f.good_blocks, f.clean_frames);
    let best_sound =
        fits.iter()
            .filter(|(_, f)| f.sound())
            .fold(None::<&(FileFraming, Fit)>, |best, c| match best {
                Some(b) if key(&b.1) >= key(&c.1) => Some(b),
                _ => Some(c),
            });
    let describe = |k: FileFraming, f: &Fit| {
        let start = k.file_header();
        let whole = if f.to_end {
            "to the end of the file"
        } else {
            "through the bytes examined"
        };
        format!(
            "{}: {} frames from byte {start} chain {whole}, holding {} data blocks that parse",
            k.describe(),
            f.frames,
            f.good_blocks
        )
    };
    if let Some((k, f)) = best_sound {
        return Detection {
            framing: *k,
            reason: describe(*k, f),
            recognised: true,
        };
    }
    // Nothing chains cleanly: take the framing that went furthest, and say where it broke.
    let mut furthest = (FileFraming::Raw, Fit::default());
    for &(k, f) in &fits {
        if key(&f) > key(&furthest.1) {
            furthest = (k, f);
        }
    }
    let (k, f) = (&furthest.0, &furthest.1);
    if f.good_blocks > 0 {
        let at = f
            .broke_at
            .map(|b| format!(", then stop chaining at byte {b}"));
        Detection {
            framing: *k,
            reason: format!(
                "{}: {} frames from byte {} hold {} data blocks that parse{}",
                k.describe(),
                f.frames,
                k.file_header(),
                f.good_blocks,
                at.unwrap_or_default()
            ),
            recognised: true,
        }
    } else {
        Detection {
            framing: FileFraming::Raw,
            reason: "no framing recognised: neither plain data blocks nor FINAL, GPS or ORADIS \
                     frames chain from the start with blocks that parse; read as plain blocks \
                     with resynchronisation"
                .into(),
            recognised: false,
        }
    }
}

/// How a datagram's payload is framed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PayloadFraming {
    /// Plain data blocks.
    Plain,
    /// ORADIS frames.
    Oradis,
}

impl PayloadFraming {
    /// Name for counters.
    pub fn name(self) -> &'static str {
        match self {
            PayloadFraming::Plain => "plain",
            PayloadFraming::Oradis => "oradis",
        }
    }
}

/// The framing of one UDP payload: `forced` if given, else ORADIS when the payload is whole
/// ORADIS frames holding whole blocks and not whole plain blocks, else plain.
pub fn payload_framing(payload: &[u8], forced: Option<PayloadFraming>) -> PayloadFraming {
    if let Some(f) = forced {
        return f;
    }
    let plain = chain(payload);
    if plain.is_clean() {
        return PayloadFraming::Plain;
    }
    let (parts, rest) = split_payload(payload, PayloadFraming::Oradis);
    if rest > 0 {
        return PayloadFraming::Plain;
    }
    let mut good = 0;
    for (_, part) in parts {
        let c = chain(part);
        if !c.exact {
            return PayloadFraming::Plain;
        }
        good += c.good;
    }
    if good > plain.good {
        PayloadFraming::Oradis
    } else {
        PayloadFraming::Plain
    }
}

/// The data-block parts of a payload under `framing`: (offset in the payload, bytes).
/// Under ORADIS, a header whose byte count does not fit ends the split; the rest is
/// returned as the second value (bytes not handed out).
pub fn split_payload(payload: &[u8], framing: PayloadFraming) -> (Vec<(usize, &[u8])>, usize) {
    match framing {
        PayloadFraming::Plain => (vec![(0, payload)], 0),
        PayloadFraming::Oradis => {
            let mut parts = Vec::new();
            let mut pos = 0;
            while pos < payload.len() {
                match frame_at(FileFraming::Oradis, &payload[pos..]) {
                    FrameAt::Frame(fr) => {
                        parts.push((pos + fr.header, &payload[pos + fr.header..pos + fr.len()]));
                        pos += fr.len();
                    }
                    _ => break,
                }
            }
            (parts, payload.len() - pos)
        }
    }
}

/// Length of a plausible block at the start of `data`: LEN fits, and for a known category
/// every record parses and the records fill the block exactly.
pub(crate) fn plausible_block(data: &[u8]) -> Option<usize> {
    let [cat, hi, lo, ..] = *data else {
        return None;
    };
    let len = u16::from_be_bytes([hi, lo]) as usize;
    if len < 4 || len > data.len() {
        return None;
    }
    let mut pos = 3;
    while pos < len {
        let rest = &data[pos..len];
        let uap = crate::uap_for_record(cat, rest)?;
        let rec = RawRecord::parse(cat, uap, rest, pos).ok()?;
        pos += rec.bytes.len();
    }
    Some(len)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A CAT034 block: SAC 1 SIC 2, north marker.
    const BLOCK: [u8; 7] = [34, 0, 7, 0xC0, 1, 2, 1];

    fn final_frame(tod_10ms: u32) -> Vec<u8> {
        let len = (FINAL_HEADER + BLOCK.len() + 4) as u16;
        let mut v = len.to_be_bytes().to_vec();
        v.extend_from_slice(&[0, 0, 1]);
        v.extend_from_slice(&tod_10ms.to_be_bytes()[1..]);
        v.extend_from_slice(&BLOCK);
        v.extend_from_slice(&FINAL_TRAILER);
        v
    }

    fn gps_file(n: usize) -> Vec<u8> {
        let mut v = vec![0xCD; GPS_HEADER];
        for i in 0..n {
            v.extend_from_slice(&BLOCK);
            let t = (i as u32 + 1) * 128;
            v.extend_from_slice(&[0, 0, 0, 0, 0, 0]);
            v.extend_from_slice(&t.to_be_bytes()[1..]);
            v.push(0);
        }
        v
    }

    fn oradis(blocks: &[&[u8]]) -> Vec<u8> {
        let mut v = Vec::new();
        for b in blocks {
            v.extend_from_slice(&((b.len() + 6) as u16).to_be_bytes());
            v.extend_from_slice(&[0, 0, 0, 0]);
            v.extend_from_slice(b);
        }
        v
    }

    #[test]
    fn detects_each_framing_and_says_why() {
        let raw: Vec<u8> = BLOCK.repeat(5);
        let d = detect(&raw, true);
        assert_eq!(d.framing, FileFraming::Raw);
        assert!(
            d.reason.contains("5 frames") && d.reason.contains("to the end"),
            "{}",
            d.reason
        );

        let ff: Vec<u8> = (0..4).flat_map(final_frame).collect();
        let d = detect(&ff, true);
        assert_eq!(d.framing, FileFraming::Final, "{}", d.reason);
        assert!(d.reason.contains("4 data blocks"));

        let d = detect(&gps_file(3), true);
        assert_eq!(d.framing, FileFraming::Gps, "{}", d.reason);
        assert!(d.reason.contains("from byte 2200"));

        let d = detect(&oradis(&[&BLOCK, &BLOCK]), true);
        assert_eq!(d.framing, FileFraming::Oradis, "{}", d.reason);

        let d = detect(&[0xFF; 100], true);
        assert!(!d.recognised);
    }

    #[test]
    fn frame_times() {
        let FrameAt::Frame(f) = frame_at(FileFraming::Final, &final_frame(360_000)) else {
            panic!()
        };
        assert_eq!(f.time_of_day_s, Some(3600.0));
        let g = gps_file(2);
        let FrameAt::Frame(f) = frame_at(FileFraming::Gps, &g[GPS_HEADER + 17..]) else {
            panic!()
        };
        assert_eq!(f.time_of_day_s, Some(2.0));
    }

    #[test]
    fn payloads_plain_or_oradis() {
        let two = [BLOCK, BLOCK].concat();
        assert_eq!(payload_framing(&two, None), PayloadFraming::Plain);
        let o = oradis(&[&two, &BLOCK]);
        assert_eq!(payload_framing(&o, None), PayloadFraming::Oradis);
        let (parts, rest) = split_payload(&o, PayloadFraming::Oradis);
        assert_eq!(rest, 0);
        assert_eq!(parts, vec![(6, &two[..]), (6 + 14 + 6, &BLOCK[..])]);
        // a broken ORADIS header ends the split and reports what was left
        let mut cut = o.clone();
        cut.truncate(o.len() - 2);
        let (parts, rest) = split_payload(&cut, PayloadFraming::Oradis);
        assert_eq!((parts.len(), rest), (1, 11));
    }
}
