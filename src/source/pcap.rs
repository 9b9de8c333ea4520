//! pcap and pcapng captures (through the `pcap-file` crate): Ethernet (with 802.1Q tags),
//! Linux cooked (SLL and SLL2), raw IPv4 and BSD loopback link types; IPv4/UDP payloads,
//! optionally only to one destination port. IP fragments and non-UDP packets are skipped
//! and counted. The capture is read as a stream through a sliding window.

use std::io::Read;
use std::net::{Ipv4Addr, SocketAddr, SocketAddrV4};
use std::ops::ControlFlow;

use pcap_file::pcap::PcapParser;
use pcap_file::pcapng::{Block, PcapNgParser};
use pcap_file::{DataLink, PcapError};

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
        })
    }
}

/// A UDP datagram found in a link-layer frame.
#[derive(Debug, PartialEq, Eq)]
pub(crate) struct Udp<'a> {
    pub src: SocketAddrV4,
    pub dst: SocketAddrV4,
    pub payload: &'a [u8],
    /// Offset of the payload in the frame.
    pub offset: usize,
}

/// Why a frame carried no usable UDP datagram.
#[derive(Debug, PartialEq, Eq)]
pub(crate) enum Skip {
    Truncated,
    NotIpv4,
    NotUdp,
    Fragment,
    LinkType,
}

/// The destination port and payload of an Ethernet/IPv4/UDP frame (for tests and tools).
pub fn ethernet_udp(frame: &[u8]) -> Option<(u16, Vec<u8>)> {
    udp_of_frame(DataLink::ETHERNET, frame)
        .ok()
        .map(|u| (u.dst.port(), u.payload.to_vec()))
}

impl Skip {
    fn kind(&self) -> &'static str {
        match self {
            Skip::Truncated => "truncated_frame",
            Skip::NotIpv4 => "not_ipv4",
            Skip::NotUdp => "not_udp",
            Skip::Fragment => "ip_fragment",
            Skip::LinkType => "unsupported_link_type",
        }
    }
}

/// Extracts the IPv4/UDP payload of a frame of link type `link`.
pub(crate) fn udp_of_frame(link: DataLink, frame: &[u8]) -> Result<Udp<'_>, Skip> {
    let (ethertype, ip_start) = match link {
        DataLink::ETHERNET => {
            let mut pos = 12;
            let mut et = u16::from_be_bytes([
                *frame.get(12).ok_or(Skip::Truncated)?,
                *frame.get(13).ok_or(Skip::Truncated)?,
            ]);
            while et == 0x8100 || et == 0x88A8 {
                pos += 4;
                et = u16::from_be_bytes([
                    *frame.get(pos).ok_or(Skip::Truncated)?,
                    *frame.get(pos + 1).ok_or(Skip::Truncated)?,
                ]);
            }
            (et, pos + 2)
        }
        DataLink::LINUX_SLL => {
            let et = u16::from_be_bytes([
                *frame.get(14).ok_or(Skip::Truncated)?,
                *frame.get(15).ok_or(Skip::Truncated)?,
            ]);
            (et, 16)
        }
        DataLink::LINUX_SLL2 => {
            let et = u16::from_be_bytes([
                *frame.first().ok_or(Skip::Truncated)?,
                *frame.get(1).ok_or(Skip::Truncated)?,
            ]);
            (et, 20)
        }
        DataLink::RAW | DataLink::IPV4 => (0x0800, 0),
        DataLink::NULL | DataLink::LOOP => {
            let fam = frame.get(..4).ok_or(Skip::Truncated)?;
            let le = u32::from_le_bytes([fam[0], fam[1], fam[2], fam[3]]);
            let be = u32::from_be_bytes([fam[0], fam[1], fam[2], fam[3]]);
            (if le == 2 || be == 2 { 0x0800 } else { 0 }, 4)
        }
        _ => return Err(Skip::LinkType),
    };
    if ethertype != 0x0800 {
        return Err(Skip::NotIpv4);
    }
    let ip = frame.get(ip_start..).ok_or(Skip::Truncated)?;
    let (&vihl, _) = ip.split_first().ok_or(Skip::Truncated)?;
    if vihl >> 4 != 4 {
        return Err(Skip::NotIpv4);
    }
    let ihl = usize::from(vihl & 0xF) * 4;
    if ihl < 20 || ip.len() < ihl {
        return Err(Skip::Truncated);
    }
    let total = usize::from(u16::from_be_bytes([ip[2], ip[3]]));
    let flags_frag = u16::from_be_bytes([ip[6], ip[7]]);
    if flags_frag & 0x2000 != 0 || flags_frag & 0x1FFF != 0 {
        return Err(Skip::Fragment);
    }
    if ip[9] != 17 {
        return Err(Skip::NotUdp);
    }
    let src_ip = Ipv4Addr::new(ip[12], ip[13], ip[14], ip[15]);
    let dst_ip = Ipv4Addr::new(ip[16], ip[17], ip[18], ip[19]);
    // Trust the IP total length when it fits (Ethernet pads short frames).
    let ip_end = if total >= ihl && total <= ip.len() {
        total
    } else {
        ip.len()
    };
    let udp = ip.get(ihl..ip_end).ok_or(Skip::Truncated)?;
    if udp.len() < 8 {
        return Err(Skip::Truncated);
    }
    let sport = u16::from_be_bytes([udp[0], udp[1]]);
    let dport = u16::from_be_bytes([udp[2], udp[3]]);
    let ulen = usize::from(u16::from_be_bytes([udp[4], udp[5]]));
    if ulen < 8 || ulen > udp.len() {
        return Err(Skip::Truncated);
    }
    Ok(Udp {
        src: SocketAddrV4::new(src_ip, sport),
        dst: SocketAddrV4::new(dst_ip, dport),
        payload: &udp[8..ulen],
        offset: ip_start + ihl + 8,
    })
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

/// Where frames go: the filter and the consumer.
struct Sink<'n, 'f> {
    name: &'n str,
    port: Option<u16>,
    f: &'f mut dyn FnMut(DatagramRef<'_>) -> ControlFlow<()>,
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
        match udp_of_frame(link, data) {
            Ok(udp) => {
                if self.port.is_some_and(|p| p != udp.dst.port()) {
                    *stats.skipped.entry("filtered_port").or_default() += 1;
                    return ControlFlow::Continue(());
                }
                stats.datagrams += 1;
                stats.bytes += udp.payload.len() as u64;
                (self.f)(DatagramRef {
                    index,
                    file_offset: Some(offset + udp.offset as u64),
                    receive_time_s: Some(time_s),
                    source: Some(SocketAddr::V4(udp.src)),
                    destination: Some(SocketAddr::V4(udp.dst)),
                    payload: udp.payload,
                })
            }
            Err(skip) => {
                let kind = skip.kind();
                stats.issue(
                    kind,
                    format!("{}: packet {index} (byte {offset}): {kind}", self.name),
                );
                ControlFlow::Continue(())
            }
        }
    }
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
            f,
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
                loop {
                    w.fill(LOOKAHEAD).map_err(io)?;
                    let data = w.data();
                    if data.is_empty() {
                        break;
                    }
                    let pos = w.offset();
                    match parser.next_packet(data) {
                        Ok((rem, packet)) => {
                            let used = data.len() - rem.len();
                            let frame = Frame {
                                index,
                                link,
                                data: &packet.data,
                                offset: pos + offset_in(data, &packet.data),
                                time_s: packet.timestamp.as_secs_f64(),
                            };
                            let flow = sink.emit(&mut stats, frame);
                            w.consume(used);
                            if flow.is_break() {
                                break;
                            }
                            index += 1;
                        }
                        Err(e) => match on_error(&e, w) {
                            Step::More(want) => w.fill(want).map_err(io)?,
                            Step::Corrupt => {
                                let place = format!("{name}: packet {index} (byte {pos}): {e}");
                                skip_rest(w, &mut stats, "bad_packet_record", place).map_err(io)?;
                                break;
                            }
                        },
                    }
                }
            }
            FileKind::PcapNg => {
                let (rest, mut parser) =
                    PcapNgParser::new(w.data()).map_err(|e| bad(e.to_string()))?;
                let header = w.data().len() - rest.len();
                w.consume(header);
                let mut index = 0u64;
                loop {
                    w.fill(LOOKAHEAD).map_err(io)?;
                    let data = w.data();
                    if data.is_empty() {
                        break;
                    }
                    let pos = w.offset();
                    match parser.next_block(data) {
                        Ok((rem, block)) => {
                            let used = data.len() - rem.len();
                            let packet = match &block {
                                Block::EnhancedPacket(p) => Some((
                                    p.interface_id as usize,
                                    p.timestamp.as_secs_f64(),
                                    &p.data,
                                )),
                                Block::SimplePacket(p) => Some((0, 0.0, &p.data)),
                                Block::Packet(p) => Some((
                                    p.interface_id as usize,
                                    p.timestamp as f64 * 1e-6,
                                    &p.data,
                                )),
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
                                        format!("{name}: packet {index} (byte {pos}): no interface {iface}"),
                                    ),
                                }
                                index += 1;
                            }
                            drop(block);
                            w.consume(used);
                            if flow.is_break() {
                                break;
                            }
                        }
                        Err(e) => match on_error(&e, w) {
                            Step::More(want) => w.fill(want).map_err(io)?,
                            Step::Corrupt => {
                                let place = format!("{name}: block at byte {pos}: {e}");
                                skip_rest(w, &mut stats, "bad_block", place).map_err(io)?;
                                break;
                            }
                        },
                    }
                }
            }
            FileKind::Raw => return Err(bad("no pcap or pcapng magic number".into())),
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

    #[test]
    fn ethernet_vlan_sll_and_fragments() {
        let ip = ipv4_udp(b"abc", 0);
        let mut eth = vec![0u8; 12];
        eth.extend_from_slice(&[0x81, 0x00, 0, 5, 0x08, 0x00]);
        eth.extend_from_slice(&ip);
        eth.extend_from_slice(&[0; 10]); // padding
        let u = udp_of_frame(DataLink::ETHERNET, &eth).unwrap();
        assert_eq!(u.payload, b"abc");
        assert_eq!(u.dst.port(), 8081);
        let mut sll = vec![0u8; 14];
        sll.extend_from_slice(&[0x08, 0x00]);
        sll.extend_from_slice(&ip);
        assert_eq!(
            udp_of_frame(DataLink::LINUX_SLL, &sll).unwrap().payload,
            b"abc"
        );
        let frag = ipv4_udp(b"abc", 0x2000);
        assert_eq!(udp_of_frame(DataLink::RAW, &frag), Err(Skip::Fragment));
        assert_eq!(udp_of_frame(DataLink::RAW, &ip[..25]), Err(Skip::Truncated));
    }
}
