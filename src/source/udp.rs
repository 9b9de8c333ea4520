//! Live UDP reception: unicast, or a multicast group joined on a named interface.
//! The default bind address is 127.0.0.1: nothing listens beyond this host unless asked.

use std::net::{Ipv4Addr, SocketAddr, SocketAddrV4, UdpSocket};
use std::ops::ControlFlow;
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

use super::framed::PayloadFraming;
use super::{DatagramRef, DatagramSource, SourceError, SourceStats};

/// What to listen to: `[ADDR]:PORT[?iface=NAME_OR_IPV4]`.
///
/// - `:4000` or `127.0.0.1:4000`: unicast on loopback (the default address);
/// - `0.0.0.0:4000`: unicast on every interface (explicit);
/// - `239.1.1.1:4000?iface=eth1`: join the group on `eth1` (by name or address; without
///   `iface` the group is joined on loopback).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct UdpSpec {
    /// Address to bind (unicast) or group to join (multicast).
    pub addr: Ipv4Addr,
    /// UDP port.
    pub port: u16,
    /// Interface for the multicast join, by name or IPv4 address.
    pub interface: Option<String>,
}

impl UdpSpec {
    /// Parses the part after `udp://`.
    pub fn parse(text: &str) -> Result<Self, String> {
        let (hostport, query) = match text.split_once('?') {
            Some((h, q)) => (h, Some(q)),
            None => (text, None),
        };
        let (host, port) = hostport
            .rsplit_once(':')
            .ok_or_else(|| "expected [ADDR]:PORT".to_string())?;
        let port: u16 = port.parse().map_err(|_| format!("bad port '{port}'"))?;
        let addr = if host.is_empty() {
            Ipv4Addr::LOCALHOST
        } else {
            host.parse()
                .map_err(|_| format!("bad IPv4 address '{host}'"))?
        };
        let mut interface = None;
        if let Some(q) = query {
            for kv in q.split('&') {
                match kv.split_once('=') {
                    Some(("iface", v)) if !v.is_empty() => interface = Some(v.to_string()),
                    _ => return Err(format!("unknown option '{kv}' (expected iface=NAME)")),
                }
            }
        }
        Ok(UdpSpec {
            addr,
            port,
            interface,
        })
    }
}

/// IPv4 address of an interface given by name or by address.
pub fn interface_ipv4(name_or_addr: &str) -> Result<Ipv4Addr, String> {
    if let Ok(a) = name_or_addr.parse::<Ipv4Addr>() {
        return Ok(a);
    }
    netdev::get_interfaces()
        .into_iter()
        .find(|i| i.name == name_or_addr)
        .and_then(|i| i.ipv4.first().map(|n| n.addr()))
        .ok_or_else(|| format!("no interface '{name_or_addr}' with an IPv4 address"))
}

/// A bound UDP socket.
#[derive(Debug)]
pub struct UdpSource {
    name: String,
    socket: UdpSocket,
    idle_timeout: Option<Duration>,
    payload_framing: Option<PayloadFraming>,
}

impl UdpSource {
    /// Binds (and joins, for a multicast group). `idle_timeout_s`: stop after this long
    /// without a datagram.
    pub fn bind(spec: UdpSpec, idle_timeout_s: Option<f64>) -> Result<Self, SourceError> {
        let name = format!("udp://{}:{}", spec.addr, spec.port);
        let err = |source| SourceError::Socket {
            addr: name.clone(),
            source,
        };
        let socket = if spec.addr.is_multicast() {
            let iface = match &spec.interface {
                Some(i) => interface_ipv4(i).map_err(|reason| SourceError::BadSpec {
                    input: name.clone(),
                    reason,
                })?,
                None => Ipv4Addr::LOCALHOST,
            };
            let s = UdpSocket::bind(SocketAddrV4::new(Ipv4Addr::UNSPECIFIED, spec.port))
                .map_err(err)?;
            s.join_multicast_v4(&spec.addr, &iface).map_err(err)?;
            s
        } else {
            UdpSocket::bind(SocketAddrV4::new(spec.addr, spec.port)).map_err(err)?
        };
        socket
            .set_read_timeout(Some(Duration::from_millis(200)))
            .map_err(err)?;
        Ok(UdpSource {
            name,
            socket,
            idle_timeout: idle_timeout_s
                .filter(|t| t.is_finite() && *t > 0.0)
                .and_then(|t| Duration::try_from_secs_f64(t).ok()),
            payload_framing: None,
        })
    }

    /// Reads every payload in `framing` (plain blocks or ORADIS) instead of detecting it per
    /// datagram.
    pub fn with_payload_framing(mut self, framing: Option<PayloadFraming>) -> Self {
        self.payload_framing = framing;
        self
    }

    /// The bound local address.
    pub fn local_addr(&self) -> Option<SocketAddr> {
        self.socket.local_addr().ok()
    }
}

impl DatagramSource for UdpSource {
    fn name(&self) -> &str {
        &self.name
    }

    fn run(
        &mut self,
        f: &mut dyn FnMut(DatagramRef<'_>) -> ControlFlow<()>,
    ) -> Result<SourceStats, SourceError> {
        let mut stats = SourceStats::default();
        let mut buf = vec![0u8; 65536];
        let mut last = Instant::now();
        let local = self.socket.local_addr().ok();
        loop {
            match self.socket.recv_from(&mut buf) {
                Ok((n, from)) => {
                    last = Instant::now();
                    let t = SystemTime::now()
                        .duration_since(UNIX_EPOCH)
                        .map(|d| d.as_secs_f64())
                        .ok();
                    let d = DatagramRef {
                        index: stats.datagrams,
                        file_offset: None,
                        receive_time_s: t,
                        recorded_time_of_day_s: None,
                        source: Some(from),
                        destination: local,
                        payload: &buf[..n],
                    };
                    stats.datagrams += 1;
                    let flow = super::pcap::deliver_payload(
                        &mut stats,
                        &self.name,
                        self.payload_framing,
                        d,
                        f,
                    );
                    if flow.is_break() {
                        break;
                    }
                }
                Err(e)
                    if matches!(
                        e.kind(),
                        std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
                    ) =>
                {
                    if self.idle_timeout.is_some_and(|t| last.elapsed() >= t) {
                        break;
                    }
                    // Give the callback a chance to stop (e.g. on Ctrl-C) with an empty datagram.
                    let d = DatagramRef {
                        index: stats.datagrams,
                        file_offset: None,
                        receive_time_s: None,
                        recorded_time_of_day_s: None,
                        source: None,
                        destination: local,
                        payload: &[],
                    };
                    if f(d).is_break() {
                        break;
                    }
                }
                Err(e) => {
                    return Err(SourceError::Socket {
                        addr: self.name.clone(),
                        source: e,
                    });
                }
            }
        }
        Ok(stats)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_specs() {
        assert_eq!(
            UdpSpec::parse(":4000").unwrap(),
            UdpSpec {
                addr: Ipv4Addr::LOCALHOST,
                port: 4000,
                interface: None
            }
        );
        let m = UdpSpec::parse("239.1.1.1:8600?iface=lo").unwrap();
        assert!(m.addr.is_multicast());
        assert_eq!(m.interface.as_deref(), Some("lo"));
        assert!(UdpSpec::parse("4000").is_err());
        assert!(UdpSpec::parse("host:4000").is_err());
        assert!(UdpSpec::parse(":4000?x=1").is_err());
    }

    #[test]
    fn receives_on_loopback() {
        let mut src = UdpSource::bind(UdpSpec::parse("127.0.0.1:0").unwrap(), Some(0.5)).unwrap();
        let to = src.local_addr().unwrap();
        let tx = UdpSocket::bind("127.0.0.1:0").unwrap();
        tx.send_to(&[34, 0, 7, 0xC0, 1, 2, 1], to).unwrap();
        let mut got = Vec::new();
        src.run(&mut |d| {
            if !d.payload.is_empty() {
                got.push(d.payload.to_vec());
            }
            ControlFlow::Continue(())
        })
        .unwrap();
        assert_eq!(got, vec![vec![34, 0, 7, 0xC0, 1, 2, 1]]);
    }

    #[test]
    fn unwraps_oradis_payloads_per_datagram() {
        let mut src = UdpSource::bind(UdpSpec::parse("127.0.0.1:0").unwrap(), Some(0.5)).unwrap();
        let to = src.local_addr().unwrap();
        let tx = UdpSocket::bind("127.0.0.1:0").unwrap();
        let block = [34u8, 0, 7, 0xC0, 1, 2, 1];
        // two ORADIS frames in one datagram, then a plain one
        let mut oradis = Vec::new();
        for _ in 0..2 {
            oradis.extend_from_slice(&[0, 13, 0, 0, 0, 9]);
            oradis.extend_from_slice(&block);
        }
        tx.send_to(&oradis, to).unwrap();
        tx.send_to(&block, to).unwrap();
        let mut got = Vec::new();
        let stats = src
            .run(&mut |d| {
                if !d.payload.is_empty() {
                    got.push(d.payload.to_vec());
                }
                ControlFlow::Continue(())
            })
            .unwrap();
        assert_eq!(got, vec![block.to_vec(); 3]);
        assert_eq!(stats.payload_framings.get("oradis"), Some(&1));
        assert_eq!(stats.payload_framings.get("plain"), Some(&1));
        assert_eq!(stats.datagrams, 2);
    }
}
