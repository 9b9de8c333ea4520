//! CDR serialization of our messages as ROS 2 puts them on the wire and into bags: a 4-byte
//! encapsulation header (`00 01 00 00`, plain CDR little endian; `00 00` big endian is read
//! too), then the XCDR1 body — the same serde path as DDS (`cdr-encoding`, which RustDDS
//! uses), so bag bytes and DDS payloads are identical.

use byteorder::{BigEndian, LittleEndian};
use serde::{Serialize, de::DeserializeOwned};

use super::msg::Time;

/// The encapsulation header of little-endian plain CDR.
pub const CDR_LE: [u8; 4] = [0x00, 0x01, 0x00, 0x00];

/// CDR errors.
#[derive(Debug, thiserror::Error)]
pub enum CdrError {
    /// Shorter than the encapsulation header.
    #[error("{0} bytes: too short for a CDR encapsulation header")]
    Short(usize),
    /// An encapsulation we do not read (XCDR2, parameter lists).
    #[error("unsupported CDR encapsulation {0:02x} {1:02x} (plain CDR 00 00 or 00 01 expected)")]
    Encapsulation(u8, u8),
    /// The body does not decode as the message type.
    #[error("CDR body does not decode: {0}")]
    Body(String),
}

/// Serializes `m` with the encapsulation header.
pub fn encode<T: Serialize>(m: &T) -> Result<Vec<u8>, CdrError> {
    let body =
        cdr_encoding::to_vec::<T, LittleEndian>(m).map_err(|e| CdrError::Body(e.to_string()))?;
    let mut out = Vec::with_capacity(body.len() + 4);
    out.extend_from_slice(&CDR_LE);
    out.extend_from_slice(&body);
    Ok(out)
}

/// The length of `m`'s CDR encoding (with the encapsulation header), counted without
/// building it; 0 if it does not serialize.
pub fn encoded_len<T: Serialize>(m: &T) -> usize {
    struct Count(usize);
    impl std::io::Write for Count {
        fn write(&mut self, b: &[u8]) -> std::io::Result<usize> {
            self.0 += b.len();
            Ok(b.len())
        }
        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }
    let mut c = Count(0);
    match cdr_encoding::to_writer::<T, LittleEndian, _>(&mut c, m) {
        Ok(()) => c.0 + CDR_LE.len(),
        Err(_) => 0,
    }
}

/// Deserializes a message with its encapsulation header.
pub fn decode<T: DeserializeOwned>(bytes: &[u8]) -> Result<T, CdrError> {
    if bytes.len() < 4 {
        return Err(CdrError::Short(bytes.len()));
    }
    let body = &bytes[4..];
    let r = match (bytes[0], bytes[1]) {
        (0x00, 0x01) => cdr_encoding::from_bytes::<T, LittleEndian>(body),
        (0x00, 0x00) => cdr_encoding::from_bytes::<T, BigEndian>(body),
        (a, b) => return Err(CdrError::Encapsulation(a, b)),
    };
    r.map(|(m, _)| m).map_err(|e| CdrError::Body(e.to_string()))
}

/// The `header.stamp` of a serialized message whose first field is a `std_msgs/Header`.
pub fn header_stamp(bytes: &[u8]) -> Option<Time> {
    let b = bytes.get(4..12)?;
    let (sec, nanosec) = match (bytes[0], bytes[1]) {
        (0x00, 0x01) => (
            i32::from_le_bytes([b[0], b[1], b[2], b[3]]),
            u32::from_le_bytes([b[4], b[5], b[6], b[7]]),
        ),
        (0x00, 0x00) => (
            i32::from_be_bytes([b[0], b[1], b[2], b[3]]),
            u32::from_be_bytes([b[4], b[5], b[6], b[7]]),
        ),
        _ => return None,
    };
    Some(Time { sec, nanosec })
}

/// The `header.frame_id` of a serialized message that starts with a `std_msgs/Header`.
pub fn header_frame(bytes: &[u8]) -> Option<String> {
    let b = bytes.get(12..16)?;
    let len = match (bytes.first()?, bytes.get(1)?) {
        (0x00, 0x01) => u32::from_le_bytes([b[0], b[1], b[2], b[3]]),
        (0x00, 0x00) => u32::from_be_bytes([b[0], b[1], b[2], b[3]]),
        _ => return None,
    } as usize;
    // the length counts the terminating NUL
    let text = bytes.get(16..16 + len.checked_sub(1)?)?;
    std::str::from_utf8(text).ok().map(str::to_string)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::msg::{AsterixPacket, Header};

    #[test]
    fn the_counted_length_is_the_encoding_s() {
        use crate::msg::{AdsbReport, RadarPlot, Segment};
        let m = Segment {
            target: "3C65A1".into(),
            kind: "straight".into(),
            radars: vec!["20/1".into(), "20/2".into()],
            plots: vec![RadarPlot::default(); 7],
            adsb: vec![
                AdsbReport {
                    callsign: "AFR12".into(),
                    ..Default::default()
                };
                3
            ],
            ..Default::default()
        };
        assert_eq!(encoded_len(&m), encode(&m).unwrap().len());
        let p = AsterixPacket {
            data: vec![1, 2, 3],
            ..Default::default()
        };
        assert_eq!(encoded_len(&p), encode(&p).unwrap().len());
    }

    #[test]
    fn round_trip_and_stamp() {
        let m = AsterixPacket {
            header: Header {
                stamp: Time {
                    sec: 1_772_409_600,
                    nanosec: 125,
                },
                frame_id: String::new(),
            },
            source: "f.ast".into(),
            sequence: 7,
            data: vec![48, 0, 3],
        };
        let b = encode(&m).unwrap();
        assert_eq!(&b[..4], &CDR_LE);
        assert_eq!(decode::<AsterixPacket>(&b).unwrap(), m);
        assert_eq!(header_stamp(&b), Some(m.header.stamp));
        assert!(matches!(
            decode::<AsterixPacket>(&b[..2]),
            Err(CdrError::Short(2))
        ));
        let mut x = b.clone();
        x[1] = 0x03;
        assert!(matches!(
            decode::<AsterixPacket>(&x),
            Err(CdrError::Encapsulation(0, 3))
        ));
        assert!(matches!(
            decode::<AsterixPacket>(&b[..10]),
            Err(CdrError::Body(_))
        ));
    }
}
