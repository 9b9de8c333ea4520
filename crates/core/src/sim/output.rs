//! Writers of the simulator's files: raw ASTERIX (`asterix.ast`), a pcap of the same
//! datagrams as UDP to loopback (`asterix.pcap`), the sensor table (`sensors.json`), the
//! truth (`truth.jsonl`) and a manifest echoing the scenario (`manifest.json`).

use std::io::Write;
use std::path::Path;

use pcap_file::pcap::{PcapHeader, PcapPacket, PcapWriter};

use super::Datagram;

/// Ethernet + IPv4 + UDP frame carrying `payload` from 127.0.0.1:`src_port` to
/// 127.0.0.1:`dst_port` (zero MAC addresses, checksums computed).
pub fn udp_frame(payload: &[u8], src_port: u16, dst_port: u16, ip_id: u16) -> Vec<u8> {
    let mut f = Vec::with_capacity(42 + payload.len());
    f.extend_from_slice(&[0; 12]);
    f.extend_from_slice(&[0x08, 0x00]);
    let total = (20 + 8 + payload.len()) as u16;
    let src = [127, 0, 0, 1];
    let dst = [127, 0, 0, 1];
    let mut ip = [0u8; 20];
    ip[0] = 0x45;
    ip[2..4].copy_from_slice(&total.to_be_bytes());
    ip[4..6].copy_from_slice(&ip_id.to_be_bytes());
    ip[6] = 0x40; // don't fragment
    ip[8] = 64;
    ip[9] = 17;
    ip[12..16].copy_from_slice(&src);
    ip[16..20].copy_from_slice(&dst);
    let csum = checksum(&[&ip[..]], 0);
    ip[10..12].copy_from_slice(&csum.to_be_bytes());
    f.extend_from_slice(&ip);
    let ulen = (8 + payload.len()) as u16;
    let mut udp = [0u8; 8];
    udp[0..2].copy_from_slice(&src_port.to_be_bytes());
    udp[2..4].copy_from_slice(&dst_port.to_be_bytes());
    udp[4..6].copy_from_slice(&ulen.to_be_bytes());
    // pseudo header: src, dst, zero, protocol, UDP length
    let pseudo = [
        src[0],
        src[1],
        src[2],
        src[3],
        dst[0],
        dst[1],
        dst[2],
        dst[3],
        0,
        17,
        (ulen >> 8) as u8,
        ulen as u8,
    ];
    let mut c = checksum(&[&pseudo[..], &udp[..], payload], 0);
    if c == 0 {
        c = 0xFFFF;
    }
    udp[6..8].copy_from_slice(&c.to_be_bytes());
    f.extend_from_slice(&udp);
    f.extend_from_slice(payload);
    f
}

/// The Internet checksum over the concatenation of `parts`.
fn checksum(parts: &[&[u8]], init: u32) -> u16 {
    let mut sum = init;
    let mut odd: Option<u8> = None;
    for p in parts {
        for &b in *p {
            match odd.take() {
                Some(hi) => sum += u32::from(u16::from_be_bytes([hi, b])),
                None => odd = Some(b),
            }
        }
    }
    if let Some(hi) = odd {
        sum += u32::from(u16::from_be_bytes([hi, 0]));
    }
    while sum >> 16 != 0 {
        sum = (sum & 0xFFFF) + (sum >> 16);
    }
    !(sum as u16)
}

/// Writes the datagrams as one raw file of concatenated blocks.
pub fn write_raw(path: &Path, datagrams: &[Datagram]) -> std::io::Result<()> {
    let mut w = std::io::BufWriter::new(std::fs::File::create(path)?);
    for d in datagrams {
        w.write_all(&d.bytes)?;
    }
    w.flush()
}

/// Writes the datagrams as a pcap (microsecond timestamps: the true emission time as Unix
/// time, from `date_days`).
pub fn write_pcap(path: &Path, datagrams: &[Datagram], date_days: i64) -> std::io::Result<()> {
    let w = std::io::BufWriter::new(std::fs::File::create(path)?);
    let header = PcapHeader {
        endianness: pcap_file::Endianness::Little,
        ..Default::default()
    };
    let mut pw = PcapWriter::with_header(w, header).map_err(std::io::Error::other)?;
    for (i, d) in datagrams.iter().enumerate() {
        let frame = udp_frame(&d.bytes, d.src_port, d.dst_port, i as u16);
        let unix_s = date_days as f64 * crate::time::DAY_S + d.t_emit_s;
        let micros = (unix_s * 1e6).round().max(0.0) as u64;
        let ts = std::time::Duration::from_micros(micros);
        pw.write_packet(&PcapPacket::new(ts, frame.len() as u32, &frame))
            .map_err(std::io::Error::other)?;
    }
    pw.into_writer().flush()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frames_parse_back() {
        let f = udp_frame(b"hello", 40000, 8601, 7);
        let u = survfuse_asterix::source::pcap_udp_of_ethernet(&f).unwrap();
        assert_eq!(u, (8601, b"hello".to_vec()));
        // IPv4 header checksum verifies to zero
        assert_eq!(checksum(&[&f[14..34]], 0), 0);
    }
}
