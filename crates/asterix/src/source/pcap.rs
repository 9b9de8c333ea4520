//! pcap and pcapng captures (through the `pcap-file` crate), their link layers through
//! `etherparse`: Ethernet II (with 802.1Q/QinQ tags), IEEE 802.3 + LLC (ASTERIX straight
//! after the LLC header, or SNAP carrying IP), Linux cooked (SLL and SLL2), raw IPv4/IPv6 and
//! BSD loopback; UDP over IPv4 or IPv6, IPv4 and IPv6 fragments reassembled (bounded: a
//! datagram waits at most 30 s of capture time for its fragments), optionally only to one
//! destination port. UDP payloads are plain data blocks or ORADIS frames, detected per
//! datagram or forced. Non-UDP packets are skipped and counted. The capture is read as a
//! stream through a sliding window.

use std::io::Read;
use std::net::{IpAddr, SocketAddr};
use std::ops::ControlFlow;

use etherparse::defrag::IpDefragPool;
use etherparse::{EtherType, IpNumber, NetSlice, SlicedPacket, TransportSlice};

use pcap_file::pcap::PcapParser;
use pcap_file::pcapng::{Block, PcapNgParser};
use pcap_file::{DataLink, PcapError};

use super::framed::{PayloadFraming, payload_framing, split_payload};
use super::window::Window;
use super::{DatagramRef, DatagramSource, FileKind, SourceError, SourceStats, detect};

/// Bytes kept ahead of the read position (a record of the usual snap length fits).
const LOOKAHEAD: usize = 1 << 17;
/// A record or block that claims more than this is corrupt.
const MAX_RECORD: usize = 64 << 20;

/// A capture read as a stream through a sliding window.
pub struct PcapSource {
    name: String,
    window: Window,
    size: Option<u64>,
    port: Option<u16>,
    payload_framing: Option<PayloadFraming>,
}

impl PcapSource {
    /// A source over the capture `reader` (named `name` in messages); fails if the global
    /// header is unusable. `size` (if known) feeds progress; `port` keeps only UDP datagrams
    /// to that destination port.
    pub fn new(
        name: &str,
        reader: Box<dyn Read + Send>,
        size: Option<u64>,
        port: Option<u16>,
        payload_framing: Option<PayloadFraming>,
    ) -> Result<Self, SourceError> {
        let bad = |reason: String| SourceError::BadCapture {
            path: name.into(),
            reason,
        };
        let mut window = Window::new(reader);
        window.fill(LOOKAHEAD).map_err(|source| SourceError::Io {
            path: name.into(),
            source,
        })?;
        let data = window.data();
        match detect(data) {
            FileKind::Pcap => {
                PcapParser::new(data).map_err(|e| bad(e.to_string()))?;
            }
            FileKind::PcapNg => {
                PcapNgParser::new(data).map_err(|e| bad(e.to_string()))?;
            }
            FileKind::Raw => return Err(bad("no pcap or pcapng magic number".into())),
        }
        Ok(PcapSource {
            name: name.to_string(),
            window,
            size,
            port,
            payload_framing,
        })
    }
}

/// ASTERIX bytes found in a link-layer frame.
#[derive(Debug, PartialEq, Eq)]
pub(crate) struct Carried<'a> {
    /// Sender (UDP), if any.
    pub src: Option<SocketAddr>,
    /// Destination (UDP), if any.
    pub dst: Option<SocketAddr>,
    /// The bytes.
    pub payload: &'a [u8],
    /// Offset of the payload in the frame.
    pub offset: usize,
}

/// Why a frame carried no usable ASTERIX bytes.
#[derive(Debug, PartialEq, Eq)]
pub(crate) enum Skip {
    Truncated,
    NotIp,
    NotUdp,
    LinkType,
    /// A fragment of an IP datagram, kept for reassembly (not a loss).
    Fragment,
    /// A fragment that could not be reassembled.
    BadFragment,
}

impl Skip {
    fn kind(&self) -> &'static str {
        match self {
            Skip::Truncated => "truncated_frame",
            Skip::NotIp => "not_ip",
            Skip::NotUdp => "not_udp",
            Skip::LinkType => "unsupported_link_type",
            Skip::Fragment => "ip_fragment",
            Skip::BadFragment => "bad_ip_fragment",
        }
    }
}

/// The destination port and payload of an Ethernet/IP/UDP frame (for tests and tools).
pub fn ethernet_udp(frame: &[u8]) -> Option<(u16, Vec<u8>)> {
    match parse_frame(DataLink::ETHERNET, frame) {
        Ok(Parsed::Carried(c)) => Some((c.dst?.port(), c.payload.to_vec())),
        _ => None,
    }
}

/// A frame, parsed.
enum Parsed<'a> {
    /// ASTERIX bytes.
    Carried(Carried<'a>),
    /// An IP fragment, to be reassembled.
    Fragment(SlicedPacket<'a>),
}

/// Source and destination addresses of a sliced IP packet.
fn ip_addrs(net: &NetSlice<'_>) -> Option<(IpAddr, IpAddr)> {
    match net {
        NetSlice::Ipv4(v4) => Some((
            IpAddr::V4(v4.header().source_addr()),
            IpAddr::V4(v4.header().destination_addr()),
        )),
        NetSlice::Ipv6(v6) => Some((
            IpAddr::V6(v6.header().source_addr()),
            IpAddr::V6(v6.header().destination_addr()),
        )),
        NetSlice::Arp(_) => None,
    }
}

/// Parses a frame of link type `link` (through `etherparse`, except the IEEE 802.3/LLC and
/// SLL2 headers it does not read): Ethernet II with 802.1Q/QinQ tags, 802.3 length + LLC
/// (ASTERIX directly after the LLC header, or SNAP with an IP ether type), Linux SLL and SLL2,
/// raw IPv4/IPv6, BSD loopback; IPv4 and IPv6 with UDP.
fn parse_frame(link: DataLink, frame: &[u8]) -> Result<Parsed<'_>, Skip> {
    let sliced = match link {
        DataLink::ETHERNET => {
            let len_or_type = frame.get(12..14).ok_or(Skip::Truncated)?;
            let len_or_type = usize::from(u16::from_be_bytes([len_or_type[0], len_or_type[1]]));
            if len_or_type <= 1500 {
                return llc(frame, len_or_type);
            }
            SlicedPacket::from_ethernet(frame)
        }
        DataLink::LINUX_SLL => SlicedPacket::from_linux_sll(frame),
        DataLink::LINUX_SLL2 => {
            let et = frame.get(..2).ok_or(Skip::Truncated)?;
            let et = EtherType(u16::from_be_bytes([et[0], et[1]]));
            SlicedPacket::from_ether_type(et, frame.get(20..).ok_or(Skip::Truncated)?)
        }
        DataLink::RAW | DataLink::IPV4 | DataLink::IPV6 => SlicedPacket::from_ip(frame),
        DataLink::NULL | DataLink::LOOP => {
            let fam = frame.get(..4).ok_or(Skip::Truncated)?;
            let le = u32::from_le_bytes([fam[0], fam[1], fam[2], fam[3]]);
            let be = u32::from_be_bytes([fam[0], fam[1], fam[2], fam[3]]);
            // AF_INET is 2 everywhere; AF_INET6 is 24, 28 or 30 depending on the BSD.
            if !([2, 24, 28, 30].contains(&le) || [2, 24, 28, 30].contains(&be)) {
                return Err(Skip::NotIp);
            }
            SlicedPacket::from_ip(&frame[4..])
        }
        _ => return Err(Skip::LinkType),
    }
    .map_err(|e| match e {
        etherparse::err::packet::SliceError::Len(_) => Skip::Truncated,
        _ => Skip::NotIp,
    })?;
    carried(sliced, frame)
}

/// What a sliced packet carries.
fn carried<'a>(sliced: SlicedPacket<'a>, frame: &'a [u8]) -> Result<Parsed<'a>, Skip> {
    let Some(net) = &sliced.net else {
        return Err(Skip::NotIp);
    };
    if !net.is_ip() {
        return Err(Skip::NotIp);
    }
    if sliced.is_ip_payload_fragmented() {
        return Ok(Parsed::Fragment(sliced));
    }
    let (src, dst) = ip_addrs(net).ok_or(Skip::NotIp)?;
    match &sliced.transport {
        Some(TransportSlice::Udp(udp)) => {
            let payload = udp.payload();
            Ok(Parsed::Carried(Carried {
                src: Some(SocketAddr::new(src, udp.source_port())),
                dst: Some(SocketAddr::new(dst, udp.destination_port())),
                payload,
                offset: offset_in(frame, payload) as usize,
            }))
        }
        Some(_) => Err(Skip::NotUdp),
        None => match sliced.ip_payload() {
            Some(p) if p.ip_number == IpNumber::UDP => Err(Skip::Truncated),
            _ => Err(Skip::NotUdp),
        },
    }
}

/// An IEEE 802.3 frame (length `len` instead of an ether type): LLC, then either SNAP with an
/// IP ether type, or ASTERIX data blocks directly (as French and other radar networks send
/// them, with no IP at all).
fn llc(frame: &[u8], len: usize) -> Result<Parsed<'_>, Skip> {
    let end = (14 + len).min(frame.len());
    let body = frame.get(14..end).ok_or(Skip::Truncated)?;
    let [dsap, ssap, control, ..] = *body else {
        return Err(Skip::Truncated);
    };
    // Control field: 1 octet for U frames (low bits 11), 2 for I and S frames.
    let llc_len = if control & 0x03 == 0x03 { 3 } else { 4 };
    if dsap == 0xAA && ssap == 0xAA {
        let snap = body.get(llc_len..llc_len + 5).ok_or(Skip::Truncated)?;
        let et = EtherType(u16::from_be_bytes([snap[3], snap[4]]));
        let ip = &body[llc_len + 5..];
        let sliced = SlicedPacket::from_ether_type(et, ip).map_err(|_| Skip::NotIp)?;
        return carried(sliced, frame);
    }
    let payload = body.get(llc_len..).ok_or(Skip::Truncated)?;
    Ok(Parsed::Carried(Carried {
        src: None,
        dst: None,
        payload,
        offset: 14 + llc_len,
    }))
}

/// A captured frame.
struct Frame<'a> {
    index: u64,
    link: DataLink,
    data: &'a [u8],
    /// Input offset of the frame's first byte.
    offset: u64,
    time_s: f64,
}

/// How long fragments of an IP datagram wait for the rest, seconds of capture time.
const FRAGMENT_TIMEOUT_S: f64 = 30.0;
/// Datagrams being reassembled at once, at most (beyond, the oldest are dropped).
const MAX_REASSEMBLIES: usize = 1024;

/// Where frames go: the filter, IP reassembly, payload framing and the consumer.
struct Sink<'n, 'f> {
    name: &'n str,
    port: Option<u16>,
    payload_framing: Option<PayloadFraming>,
    f: &'f mut dyn FnMut(DatagramRef<'_>) -> ControlFlow<()>,
    defrag: IpDefragPool<f64, ()>,
    /// Fragments in the pool, roughly (to bound it).
    pending: usize,
    /// Capture time of the last expiry pass.
    last_expiry_s: f64,
}

impl Sink<'_, '_> {
    fn emit(&mut self, stats: &mut SourceStats, frame: Frame<'_>) -> ControlFlow<()> {
        let Frame {
            index,
            link,
            data,
            offset,
            time_s,
        } = frame;
        let parsed = parse_frame(link, data);
        let carried = match parsed {
            Ok(Parsed::Carried(c)) => c,
            Ok(Parsed::Fragment(sliced)) => {
                return self.fragment(stats, &sliced, index, offset, time_s);
            }
            Err(skip) => {
                let kind = skip.kind();
                stats.issue(
                    kind,
                    format!("{}: packet {index} (byte {offset}): {kind}", self.name),
                );
                return ControlFlow::Continue(());
            }
        };
        self.deliver(
            stats,
            index,
            offset + carried.offset as u64,
            time_s,
            &carried,
        )
    }

    fn deliver(
        &mut self,
        stats: &mut SourceStats,
        index: u64,
        payload_offset: u64,
        time_s: f64,
        c: &Carried<'_>,
    ) -> ControlFlow<()> {
        if let (Some(p), Some(dst)) = (self.port, c.dst)
            && p != dst.port()
        {
            *stats.skipped.entry("filtered_port").or_default() += 1;
            return ControlFlow::Continue(());
        }
        if self.port.is_some() && c.dst.is_none() {
            *stats.skipped.entry("filtered_port").or_default() += 1;
            return ControlFlow::Continue(());
        }
        stats.datagrams += 1;
        deliver_payload(
            stats,
            self.name,
            self.payload_framing,
            DatagramRef {
                line: 0,
                index,
                file_offset: Some(payload_offset),
                receive_time_s: Some(time_s),
                recorded_time_of_day_s: None,
                source: c.src,
                destination: c.dst,
                payload: c.payload,
            },
            self.f,
        )
    }

    fn fragment(
        &mut self,
        stats: &mut SourceStats,
        sliced: &SlicedPacket<'_>,
        index: u64,
        offset: u64,
        time_s: f64,
    ) -> ControlFlow<()> {
        *stats
            .payload_framings
            .entry(Skip::Fragment.kind())
            .or_default() += 1;
        let addrs = sliced.net.as_ref().and_then(ip_addrs);
        let done = match self.defrag.process_sliced_packet(sliced, time_s, ()) {
            Ok(done) => done,
            Err(e) => {
                let place = format!("{}: packet {index} (byte {offset})", self.name);
                stats.issue(Skip::BadFragment.kind(), format!("{place}: {e}"));
                return ControlFlow::Continue(());
            }
        };
        let Some(whole) = done else {
            self.pending += 1;
            if time_s - self.last_expiry_s > FRAGMENT_TIMEOUT_S {
                self.last_expiry_s = time_s;
                self.expire(stats, time_s - FRAGMENT_TIMEOUT_S);
            }
            if self.pending > MAX_REASSEMBLIES {
                // Too many at once (a flood of first fragments): keep only the newest.
                self.expire(stats, time_s);
            }
            return ControlFlow::Continue(());
        };
        self.pending = self.pending.saturating_sub(1);
        let udp = etherparse::UdpSlice::from_slice(&whole.payload);
        let flow = match (whole.ip_number == IpNumber::UDP, udp, addrs) {
            (true, Ok(udp), Some((src, dst))) => {
                *stats.payload_framings.entry("reassembled").or_default() += 1;
                let c = Carried {
                    src: Some(SocketAddr::new(src, udp.source_port())),
                    dst: Some(SocketAddr::new(dst, udp.destination_port())),
                    payload: udp.payload(),
                    offset: 0,
                };
                self.deliver(stats, index, offset, time_s, &c)
            }
            (udp, ..) => {
                let (kind, what) = if udp {
                    (Skip::BadFragment, "reassembled UDP datagram is truncated")
                } else {
                    (Skip::NotUdp, "reassembled, not UDP")
                };
                let place = format!("{}: packet {index} (byte {offset})", self.name);
                stats.issue(kind.kind(), format!("{place}: {what}"));
                ControlFlow::Continue(())
            }
        };
        self.defrag.return_buf(whole);
        flow
    }

    /// Drops the reassemblies whose first fragment came before `cutoff` (capture time),
    /// counting each as a lost datagram.
    fn expire(&mut self, stats: &mut SourceStats, cutoff: f64) {
        let dropped = std::cell::Cell::new(0u64);
        self.defrag.retain(|t| {
            let keep = *t >= cutoff;
            if !keep {
                dropped.set(dropped.get() + 1);
            }
            keep
        });
        let n = dropped.get();
        self.pending = self.pending.saturating_sub(n as usize);
        for _ in 0..n {
            stats.issue(
                "incomplete_ip_datagram",
                format!(
                    "{}: an IP datagram whose fragments did not all arrive within {FRAGMENT_TIMEOUT_S} s was dropped",
                    self.name
                ),
            );
        }
    }

    /// At the end of the input: every reassembly still open is a lost datagram.
    fn finish(&mut self, stats: &mut SourceStats) {
        self.expire(stats, f64::INFINITY);
    }
}

/// Hands a datagram's payload to `f`, split by its payload framing (plain data blocks, or
/// ORADIS frames, forced or detected per datagram), counting the framings seen.
pub(crate) fn deliver_payload(
    stats: &mut SourceStats,
    name: &str,
    forced: Option<PayloadFraming>,
    d: DatagramRef<'_>,
    f: &mut dyn FnMut(DatagramRef<'_>) -> ControlFlow<()>,
) -> ControlFlow<()> {
    if d.payload.is_empty() {
        return f(d);
    }
    let framing = payload_framing(d.payload, forced);
    *stats.payload_framings.entry(framing.name()).or_default() += 1;
    if framing == PayloadFraming::Plain {
        stats.bytes += d.payload.len() as u64;
        return f(d);
    }
    let (parts, rest) = split_payload(d.payload, framing);
    if rest > 0 {
        let at = d
            .file_offset
            .map(|o| format!(" (byte {o})"))
            .unwrap_or_default();
        stats.issue(
            "bad_oradis_header",
            format!(
                "{name}: datagram {}{at}: ORADIS byte count does not fit; {rest} bytes skipped",
                d.index
            ),
        );
        stats.skipped_bytes += rest as u64;
    }
    for (off, part) in parts {
        stats.bytes += part.len() as u64;
        let flow = f(DatagramRef {
            file_offset: d.file_offset.map(|o| o + off as u64),
            payload: part,
            ..d
        });
        if flow.is_break() {
            return flow;
        }
    }
    ControlFlow::Continue(())
}

/// Offset of `inner` within `outer` when `inner` is a sub-slice of it, else 0.
fn offset_in(outer: &[u8], inner: &[u8]) -> u64 {
    let (o, i) = (outer.as_ptr() as usize, inner.as_ptr() as usize);
    if i >= o && i + inner.len() <= o + outer.len() {
        (i - o) as u64
    } else {
        0
    }
}

/// What to do after a parse error at the window's start.
enum Step {
    /// The record may be whole once more bytes are read.
    More(usize),
    /// Corrupt: skip the rest of the input.
    Corrupt,
}

/// Walks the records of a capture in the window: `record(data, pos)` reads the one at the
/// start of `data` (at file offset `pos`), hands its packet on, and says how many bytes it
/// took and whether to go on. Returns the offset and error of the corrupt record that ended
/// the walk, if one did.
fn walk(
    w: &mut Window,
    mut record: impl FnMut(&[u8], u64) -> Result<(usize, ControlFlow<()>), PcapError>,
) -> std::io::Result<Option<(u64, PcapError)>> {
    loop {
        w.fill(LOOKAHEAD)?;
        let data = w.data();
        if data.is_empty() {
            return Ok(None);
        }
        let pos = w.offset();
        match record(data, pos) {
            Ok((used, flow)) => {
                w.consume(used);
                if flow.is_break() {
                    return Ok(None);
                }
            }
            Err(e) => match on_error(&e, w) {
                Step::More(want) => w.fill(want)?,
                Step::Corrupt => return Ok(Some((pos, e))),
            },
        }
    }
}

fn on_error(e: &PcapError, w: &Window) -> Step {
    let have = w.data().len();
    if matches!(e, PcapError::IncompleteBuffer) && !w.eof() && have < MAX_RECORD {
        Step::More((have * 2).max(LOOKAHEAD))
    } else {
        Step::Corrupt
    }
}

/// Gives up on the rest of the input after a corrupt record or block at `place`: skips and
/// counts every byte left and records the issue.
fn skip_rest(
    w: &mut Window,
    stats: &mut SourceStats,
    kind: &'static str,
    place: String,
) -> Result<(), std::io::Error> {
    let mut n = 0u64;
    loop {
        n += w.data().len() as u64;
        w.consume(usize::MAX);
        if w.eof() {
            break;
        }
        w.fill(LOOKAHEAD)?;
        if w.data().is_empty() {
            break;
        }
    }
    stats.issue(kind, format!("{place}; {n} bytes to the end skipped"));
    stats.skipped_bytes += n;
    Ok(())
}

impl DatagramSource for PcapSource {
    fn name(&self) -> &str {
        &self.name
    }

    fn size_hint(&self) -> Option<u64> {
        self.size
    }

    fn run(
        &mut self,
        f: &mut dyn FnMut(DatagramRef<'_>) -> ControlFlow<()>,
    ) -> Result<SourceStats, SourceError> {
        let mut stats = SourceStats::default();
        let name = self.name.as_str();
        stats.framing = match self.payload_framing {
            Some(PayloadFraming::Oradis) => "capture, ORADIS frames in every UDP payload".into(),
            Some(PayloadFraming::Plain) => "capture, plain data blocks in every UDP payload".into(),
            None => "capture, UDP payload framing (plain or ORADIS) detected per datagram".into(),
        };
        let bad = |reason: String| SourceError::BadCapture {
            path: name.into(),
            reason,
        };
        let io = |source| SourceError::Io {
            path: name.into(),
            source,
        };
        let mut sink = Sink {
            name,
            port: self.port,
            payload_framing: self.payload_framing,
            f,
            defrag: IpDefragPool::new(),
            pending: 0,
            last_expiry_s: f64::NEG_INFINITY,
        };
        let w = &mut self.window;
        w.fill(LOOKAHEAD).map_err(io)?;
        match detect(w.data()) {
            FileKind::Pcap => {
                let (rest, parser) = PcapParser::new(w.data()).map_err(|e| bad(e.to_string()))?;
                let link = parser.header().datalink;
                let header = w.data().len() - rest.len();
                w.consume(header);
                let mut index = 0u64;
                let corrupt = walk(w, |data, pos| {
                    let (rem, packet) = parser.next_packet(data)?;
                    let frame = Frame {
                        index,
                        link,
                        data: &packet.data,
                        offset: pos + offset_in(data, &packet.data),
                        time_s: packet.timestamp.as_secs_f64(),
                    };
                    let flow = sink.emit(&mut stats, frame);
                    index += u64::from(flow.is_continue());
                    Ok((data.len() - rem.len(), flow))
                })
                .map_err(io)?;
                if let Some((pos, e)) = corrupt {
                    let place = format!("{name}: packet {index} (byte {pos}): {e}");
                    skip_rest(w, &mut stats, "bad_packet_record", place).map_err(io)?;
                }
            }
            FileKind::PcapNg => {
                let (rest, mut parser) =
                    PcapNgParser::new(w.data()).map_err(|e| bad(e.to_string()))?;
                let header = w.data().len() - rest.len();
                w.consume(header);
                let mut index = 0u64;
                let corrupt = walk(w, |data, pos| {
                    let (rem, block) = parser.next_block(data)?;
                    let packet = match &block {
                        Block::EnhancedPacket(p) => {
                            Some((p.interface_id as usize, p.timestamp.as_secs_f64(), &p.data))
                        }
                        Block::SimplePacket(p) => Some((0, 0.0, &p.data)),
                        Block::Packet(p) => {
                            Some((p.interface_id as usize, p.timestamp as f64 * 1e-6, &p.data))
                        }
                        _ => None,
                    };
                    let mut flow = ControlFlow::Continue(());
                    if let Some((iface, time, frame)) = packet {
                        match parser.interfaces().get(iface).map(|i| i.linktype) {
                            Some(link) => {
                                let frame = Frame {
                                    index,
                                    link,
                                    data: frame,
                                    offset: pos + offset_in(data, frame),
                                    time_s: time,
                                };
                                flow = sink.emit(&mut stats, frame);
                            }
                            None => stats.issue(
                                "unknown_interface",
                                format!(
                                    "{name}: packet {index} (byte {pos}): no interface {iface}"
                                ),
                            ),
                        }
                        index += 1;
                    }
                    Ok((data.len() - rem.len(), flow))
                })
                .map_err(io)?;
                if let Some((pos, e)) = corrupt {
                    let place = format!("{name}: block at byte {pos}: {e}");
                    skip_rest(w, &mut stats, "bad_block", place).map_err(io)?;
                }
            }
            FileKind::Raw => return Err(bad("no pcap or pcapng magic number".into())),
        }
        sink.finish(&mut stats);
        if stats.payload_framings.contains_key("oradis") {
            stats.framing = format!(
                "{}: {} plain, {} ORADIS",
                stats.framing,
                stats.payload_framings.get("plain").copied().unwrap_or(0),
                stats.payload_framings["oradis"]
            );
        }
        Ok(stats)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ipv4_udp(payload: &[u8], frag: u16) -> Vec<u8> {
        let mut ip = vec![
            0x45,
            0,
            0,
            0,
            0,
            0,
            (frag >> 8) as u8,
            frag as u8,
            64,
            17,
            0,
            0,
            127,
            0,
            0,
            1,
            127,
            0,
            0,
            2,
        ];
        let total = (20 + 8 + payload.len()) as u16;
        ip[2..4].copy_from_slice(&total.to_be_bytes());
        ip.extend_from_slice(&[0x1F, 0x90, 0x1F, 0x91]);
        ip.extend_from_slice(&((8 + payload.len()) as u16).to_be_bytes());
        ip.extend_from_slice(&[0, 0]);
        ip.extend_from_slice(payload);
        ip
    }

    fn udp_payload(link: DataLink, frame: &[u8]) -> Result<Vec<u8>, Skip> {
        match parse_frame(link, frame)? {
            Parsed::Carried(c) => Ok(c.payload.to_vec()),
            Parsed::Fragment(_) => Err(Skip::Fragment),
        }
    }

    #[test]
    fn ethernet_vlan_sll_llc_and_fragments() {
        let ip = ipv4_udp(b"abc", 0);
        let mut eth = vec![0u8; 12];
        eth.extend_from_slice(&[0x81, 0x00, 0, 5, 0x08, 0x00]);
        eth.extend_from_slice(&ip);
        eth.extend_from_slice(&[0; 10]); // padding
        let Ok(Parsed::Carried(u)) = parse_frame(DataLink::ETHERNET, &eth) else {
            panic!("no UDP")
        };
        assert_eq!(u.payload, b"abc");
        assert_eq!(u.dst.unwrap().port(), 8081);
        assert_eq!(&eth[u.offset..u.offset + 3], b"abc");
        // QinQ
        let mut qinq = vec![0u8; 12];
        qinq.extend_from_slice(&[0x88, 0xA8, 0, 7, 0x81, 0x00, 0, 5, 0x08, 0x00]);
        qinq.extend_from_slice(&ip);
        assert_eq!(udp_payload(DataLink::ETHERNET, &qinq).unwrap(), b"abc");
        // SLL: packet type 0 (to us), ARPHRD_ETHER, address length 6, address, protocol
        let mut sll = vec![0, 0, 0, 1, 0, 6, 2, 0, 0, 0, 0, 1, 0, 0];
        sll.extend_from_slice(&[0x08, 0x00]);
        sll.extend_from_slice(&ip);
        assert_eq!(udp_payload(DataLink::LINUX_SLL, &sll).unwrap(), b"abc");
        let mut sll2 = vec![0x08, 0x00];
        sll2.extend_from_slice(&[0; 18]);
        sll2.extend_from_slice(&ip);
        assert_eq!(udp_payload(DataLink::LINUX_SLL2, &sll2).unwrap(), b"abc");
        // 802.3 length + LLC (U frame), ASTERIX straight after it, padded to 60 octets
        let mut llc = vec![0u8; 12];
        let body = [0x2A, 0xA0, 0x03, 34, 0, 7, 0xC0, 1, 2, 1];
        llc.extend_from_slice(&(body.len() as u16).to_be_bytes());
        llc.extend_from_slice(&body);
        llc.resize(60, 0);
        assert_eq!(
            udp_payload(DataLink::ETHERNET, &llc).unwrap(),
            [34, 0, 7, 0xC0, 1, 2, 1]
        );
        let frag = ipv4_udp(b"abc", 0x2000);
        assert_eq!(udp_payload(DataLink::RAW, &frag), Err(Skip::Fragment));
        assert_eq!(udp_payload(DataLink::RAW, &ip[..25]), Err(Skip::Truncated));
    }

    #[test]
    fn ipv6_udp() {
        let payload = [34u8, 0, 7, 0xC0, 1, 2, 1];
        let mut ip = vec![0x60, 0, 0, 0];
        ip.extend_from_slice(&((8 + payload.len()) as u16).to_be_bytes());
        ip.extend_from_slice(&[17, 64]);
        ip.extend_from_slice(&[0; 15]);
        ip.push(1); // ::1
        ip.extend_from_slice(&[0; 15]);
        ip.push(1);
        ip.extend_from_slice(&[0x1F, 0x90, 0x1F, 0x91]);
        ip.extend_from_slice(&((8 + payload.len()) as u16).to_be_bytes());
        ip.extend_from_slice(&[0, 0]);
        ip.extend_from_slice(&payload);
        let Ok(Parsed::Carried(c)) = parse_frame(DataLink::RAW, &ip) else {
            panic!("no UDP")
        };
        assert_eq!(c.payload, payload);
        assert_eq!(c.src.unwrap().to_string(), "[::1]:8080");
    }
}
