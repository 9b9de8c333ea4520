//! Live UDP reception: unicast, or a multicast group joined on a named interface.
//! The default bind address is 127.0.0.1: nothing listens beyond this host unless asked.

use std::net::{Ipv4Addr, SocketAddr, SocketAddrV4, UdpSocket};
use std::ops::ControlFlow;
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

use super::framed::PayloadFraming;
use super::{DatagramRef, DatagramSource, SourceError, SourceStats};

/// What to listen to: `[ADDR]:PORT[?iface=NAME_OR_IPV4][&allow=NETS][&source=IPV4]`.
///
/// - `:4000` or `127.0.0.1:4000`: unicast on loopback (the default address);
/// - `0.0.0.0:4000`: unicast on every interface (explicit);
/// - `239.1.1.1:4000?iface=eth1`: join the group on `eth1` (by name or address; without
///   `iface` the group is joined on loopback);
/// - `allow=10.1.0.0/16,192.0.2.7`: take datagrams only from these senders (addresses or
///   networks); the others are dropped and counted as `filtered sender`;
/// - `239.1.1.1:4000?iface=eth1&source=10.1.2.3`: source-specific multicast — the group is
///   joined for that sender only (IGMPv3), so the kernel drops the others.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct UdpSpec {
    /// Address to bind (unicast) or group to join (multicast).
    pub addr: Ipv4Addr,
    /// UDP port.
    pub port: u16,
    /// Interface for the multicast join, by name or IPv4 address.
    pub interface: Option<String>,
    /// Senders taken (empty: all).
    pub allow: Vec<Ipv4Net>,
    /// The one sender of a source-specific multicast join.
    pub source: Option<Ipv4Addr>,
}

/// An IPv4 network: an address and a prefix length (`/32` for one host).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Ipv4Net {
    /// Network address.
    pub addr: Ipv4Addr,
    /// Prefix length, 0–32.
    pub prefix: u8,
}

impl Ipv4Net {
    /// `ADDR` or `ADDR/BITS`.
    pub fn parse(text: &str) -> Result<Self, String> {
        let (a, bits) = match text.split_once('/') {
            Some((a, b)) => (
                a,
                b.parse::<u8>()
                    .ok()
                    .filter(|b| *b <= 32)
                    .ok_or_else(|| format!("bad prefix length '{b}' in '{text}' (0–32)"))?,
            ),
            None => (text, 32),
        };
        let addr: Ipv4Addr = a
            .parse()
            .map_err(|_| format!("bad IPv4 address '{a}' in '{text}'"))?;
        Ok(Ipv4Net { addr, prefix: bits })
    }

    /// Whether `ip` is in the network.
    pub fn contains(&self, ip: Ipv4Addr) -> bool {
        let mask = u32::MAX
            .checked_shl(32 - u32::from(self.prefix))
            .unwrap_or(0);
        u32::from(ip) & mask == u32::from(self.addr) & mask
    }
}

impl std::fmt::Display for Ipv4Net {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.addr, self.prefix)
    }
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
        let mut allow = Vec::new();
        let mut source = None;
        if let Some(q) = query {
            for kv in q.split('&') {
                match kv.split_once('=') {
                    Some(("iface", v)) if !v.is_empty() => interface = Some(v.to_string()),
                    Some(("allow", v)) if !v.is_empty() => {
                        for n in v.split(',') {
                            allow.push(Ipv4Net::parse(n)?);
                        }
                    }
                    Some(("source", v)) if !v.is_empty() => {
                        source = Some(
                            v.parse::<Ipv4Addr>()
                                .map_err(|_| format!("bad source address '{v}'"))?,
                        )
                    }
                    _ => {
                        return Err(format!(
                            "unknown option '{kv}' (expected iface=NAME, allow=NETS or \
                             source=IPV4)"
                        ));
                    }
                }
            }
        }
        if source.is_some() && !addr.is_multicast() {
            return Err(format!(
                "source= is for a multicast group; {addr} is not one (use allow= to filter \
                 unicast senders)"
            ));
        }
        Ok(UdpSpec {
            addr,
            port,
            interface,
            allow,
            source,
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

/// How often the callback hears from a source with nothing to deliver.
const POLL: Duration = Duration::from_millis(200);

/// IP_MULTICAST_IF: the interface multicast datagrams leave by (std has no setter for it).
pub fn set_multicast_if(socket: &UdpSocket, interface: Ipv4Addr) -> std::io::Result<()> {
    let addr = libc::in_addr {
        s_addr: u32::from_ne_bytes(interface.octets()),
    };
    setsockopt(socket, libc::IP_MULTICAST_IF, &addr)
}

/// `setsockopt(IPPROTO_IP, name, value)`.
fn setsockopt<T>(socket: &UdpSocket, name: libc::c_int, value: &T) -> std::io::Result<()> {
    use std::os::fd::AsRawFd;
    // SAFETY: a valid socket descriptor, and a pointer to a live `T` with its size; `name`
    // is one of the options above, which take exactly these structures.
    let r = unsafe {
        libc::setsockopt(
            socket.as_raw_fd(),
            libc::IPPROTO_IP,
            name,
            (value as *const T).cast(),
            std::mem::size_of::<T>() as libc::socklen_t,
        )
    };
    if r == 0 {
        Ok(())
    } else {
        Err(std::io::Error::last_os_error())
    }
}

/// IP_ADD_SOURCE_MEMBERSHIP: joins `group` on `iface` for datagrams from `source` only (std
/// has no call for it).
fn join_source_specific(
    socket: &UdpSocket,
    group: Ipv4Addr,
    iface: Ipv4Addr,
    source: Ipv4Addr,
) -> std::io::Result<()> {
    let addr = |a: Ipv4Addr| libc::in_addr {
        s_addr: u32::from_ne_bytes(a.octets()),
    };
    let mreq = libc::ip_mreq_source {
        imr_multiaddr: addr(group),
        imr_interface: addr(iface),
        imr_sourceaddr: addr(source),
    };
    setsockopt(socket, libc::IP_ADD_SOURCE_MEMBERSHIP, &mreq)
}

/// A bound UDP socket.
#[derive(Debug)]
pub struct UdpSource {
    name: String,
    socket: UdpSocket,
    allow: Vec<Ipv4Net>,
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
            match spec.source {
                Some(source) => join_source_specific(&s, spec.addr, iface, source).map_err(err)?,
                None => s.join_multicast_v4(&spec.addr, &iface).map_err(err)?,
            }
            s
        } else {
            UdpSocket::bind(SocketAddrV4::new(spec.addr, spec.port)).map_err(err)?
        };
        socket.set_read_timeout(Some(POLL)).map_err(err)?;
        Ok(UdpSource {
            name,
            socket,
            allow: spec.allow,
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

    fn is_live(&self) -> bool {
        true
    }

    fn run(
        &mut self,
        f: &mut dyn FnMut(DatagramRef<'_>) -> ControlFlow<()>,
    ) -> Result<SourceStats, SourceError> {
        let mut stats = SourceStats::default();
        let mut buf = vec![0u8; 65536];
        let mut last = Instant::now();
        let mut last_call = last;
        let local = self.socket.local_addr().ok();
        let empty = |destination| DatagramRef {
            line: 0,
            index: 0,
            file_offset: None,
            receive_time_s: None,
            recorded_time_of_day_s: None,
            source: None,
            destination,
            payload: &[],
        };
        loop {
            match self.socket.recv_from(&mut buf) {
                Ok((n, from)) => {
                    let allowed = match from.ip() {
                        std::net::IpAddr::V4(ip) => {
                            self.allow.is_empty() || self.allow.iter().any(|a| a.contains(ip))
                        }
                        std::net::IpAddr::V6(_) => self.allow.is_empty(),
                    };
                    if !allowed {
                        stats.issue(
                            "filtered sender",
                            format!(
                                "{}: a datagram from {from}, not an allowed sender",
                                self.name
                            ),
                        );
                        // a flood of refused datagrams neither keeps the source from going
                        // idle nor keeps the callback from stopping it
                        if self.idle_timeout.is_some_and(|t| last.elapsed() >= t) {
                            break;
                        }
                        if last_call.elapsed() >= POLL && f(empty(local)).is_break() {
                            break;
                        }
                        last_call = Instant::now();
                        continue;
                    }
                    last = Instant::now();
                    last_call = last;
                    let t = SystemTime::now()
                        .duration_since(UNIX_EPOCH)
                        .map(|d| d.as_secs_f64())
                        .ok();
                    let d = DatagramRef {
                        line: 0,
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
                    last_call = Instant::now();
                    if f(empty(local)).is_break() {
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
                interface: None,
                allow: Vec::new(),
                source: None,
            }
        );
        let a = UdpSpec::parse("0.0.0.0:4000?allow=10.1.0.0/16,192.0.2.7").unwrap();
        assert_eq!(
            a.allow,
            vec![
                Ipv4Net::parse("10.1.0.0/16").unwrap(),
                Ipv4Net::parse("192.0.2.7/32").unwrap()
            ]
        );
        let m = UdpSpec::parse("239.1.1.1:8600?iface=lo&source=10.1.2.3").unwrap();
        assert_eq!(m.source, Some(Ipv4Addr::new(10, 1, 2, 3)));
        for bad in [
            ":4000?allow=10.1.0.0/33",
            ":4000?allow=10.1.0/8",
            ":4000?allow=",
            ":4000?source=10.1.2.3",
            "239.1.1.1:8600?source=x",
        ] {
            assert!(UdpSpec::parse(bad).is_err(), "{bad}");
        }
        let m = UdpSpec::parse("239.1.1.1:8600?iface=lo").unwrap();
        assert!(m.addr.is_multicast());
        assert_eq!(m.interface.as_deref(), Some("lo"));
        assert!(UdpSpec::parse("4000").is_err());
        assert!(UdpSpec::parse("host:4000").is_err());
        assert!(UdpSpec::parse(":4000?x=1").is_err());
    }

    #[test]
    fn networks_contain_their_addresses() {
        let n = Ipv4Net::parse("10.1.0.0/16").unwrap();
        assert!(n.contains(Ipv4Addr::new(10, 1, 255, 3)));
        assert!(!n.contains(Ipv4Addr::new(10, 2, 0, 1)));
        let host = Ipv4Net::parse("192.0.2.7").unwrap();
        assert!(host.contains(Ipv4Addr::new(192, 0, 2, 7)));
        assert!(!host.contains(Ipv4Addr::new(192, 0, 2, 6)));
        assert!(
            Ipv4Net::parse("0.0.0.0/0")
                .unwrap()
                .contains(Ipv4Addr::BROADCAST)
        );
        assert_eq!(n.to_string(), "10.1.0.0/16");
    }

    /// What a source delivered (payloads with their senders) and its statistics.
    fn listen(src: &mut UdpSource) -> (Vec<(Vec<u8>, Ipv4Addr)>, SourceStats) {
        let mut got = Vec::new();
        let stats = src
            .run(&mut |d| {
                if let Some(std::net::SocketAddr::V4(from)) = d.source {
                    got.push((d.payload.to_vec(), *from.ip()));
                }
                ControlFlow::Continue(())
            })
            .unwrap();
        (got, stats)
    }

    /// Loopback senders on 127.0.0.2 and 127.0.0.3: only the allowed one gets through, the
    /// other is counted and is not lost data.
    #[test]
    fn an_allow_list_keeps_other_senders_out() {
        let mut src = UdpSource::bind(
            UdpSpec::parse("127.0.0.1:0?allow=127.0.0.2").unwrap(),
            Some(0.5),
        )
        .unwrap();
        let to = src.local_addr().unwrap();
        let good = UdpSocket::bind("127.0.0.2:0").unwrap();
        let bad = UdpSocket::bind("127.0.0.3:0").unwrap();
        let block = [34u8, 0, 7, 0xC0, 1, 2, 1];
        good.send_to(&block, to).unwrap();
        bad.send_to(&[34, 0, 7, 0xC0, 9, 9, 9], to).unwrap();
        good.send_to(&block, to).unwrap();
        let (got, stats) = listen(&mut src);
        let two = Ipv4Addr::new(127, 0, 0, 2);
        assert_eq!(got, vec![(block.to_vec(), two); 2]);
        assert_eq!(stats.skipped.get("filtered sender"), Some(&1));
        assert!(
            stats.issues[0].message.contains("127.0.0.3"),
            "{:?}",
            stats.issues
        );
        assert!(!stats.lost_data());
        assert_eq!(stats.datagrams, 2);
    }

    /// A source-specific join on loopback: the kernel delivers the group's datagrams from
    /// the named sender only.
    #[test]
    fn a_source_specific_join_hears_one_sender() {
        let probe = UdpSocket::bind("127.0.0.1:0").unwrap();
        let port = probe.local_addr().unwrap().port();
        drop(probe);
        let group = Ipv4Addr::new(239, 7, 7, 9);
        let mut src = UdpSource::bind(
            UdpSpec::parse(&format!("{group}:{port}?iface=127.0.0.1&source=127.0.0.2")).unwrap(),
            Some(0.5),
        )
        .unwrap();
        let send = |from: &str, payload: &[u8]| {
            let s = UdpSocket::bind(format!("{from}:0")).unwrap();
            set_multicast_if(&s, Ipv4Addr::LOCALHOST).unwrap();
            s.send_to(payload, SocketAddrV4::new(group, port)).unwrap();
        };
        let block = [34u8, 0, 7, 0xC0, 1, 2, 1];
        send("127.0.0.3", &[34, 0, 7, 0xC0, 9, 9, 9]);
        send("127.0.0.2", &block);
        let (got, stats) = listen(&mut src);
        assert_eq!(got, vec![(block.to_vec(), Ipv4Addr::new(127, 0, 0, 2))]);
        assert_eq!(stats.datagrams, 1);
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
