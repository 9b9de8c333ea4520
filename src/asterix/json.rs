//! JSON-lines output of decoded records: one object per record, the place first
//! (`datagram`, `offset`, `receive_time_s`, `recorded_time_of_day_s`, `source`), then `category` and every item
//! keyed by its name (`"I040"`), fields in SI units with the unit in the name, codes by
//! their mnemonic.
//!
//! ```
//! use survfuse::asterix::json::{Place, write_line};
//! use survfuse::asterix::{Record, cat034::Cat034Record, item::DataSourceId};
//! let r = Record::Cat034(Cat034Record { i010: Some(DataSourceId { sac: 1, sic: 2 }), ..Default::default() });
//! let mut out = Vec::new();
//! write_line(&mut out, &Place { datagram: 0, offset: 3, receive_time_s: None, recorded_time_of_day_s: None, source: None }, &r).unwrap();
//! assert_eq!(String::from_utf8(out).unwrap(), "{\"datagram\":0,\"offset\":3,\"category\":34,\"I010\":{\"sac\":1,\"sic\":2}}\n");
//! ```

use std::io::Write;
use std::net::SocketAddr;

use serde::ser::{SerializeMap, Serializer};

use super::Record;

/// Where a record came from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Place {
    /// Datagram (packet, block) index.
    pub datagram: u64,
    /// Byte offset of the record.
    pub offset: u64,
    /// Receive time, Unix seconds, if known.
    pub receive_time_s: Option<f64>,
    /// Time of day the recording framing stamped the frame with (FINAL, GPS), seconds.
    pub recorded_time_of_day_s: Option<f64>,
    /// Sender, if known.
    pub source: Option<SocketAddr>,
}

struct Line<'a> {
    place: &'a Place,
    record: &'a Record,
}

impl serde::Serialize for Line<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut m = s.serialize_map(None)?;
        m.serialize_entry("datagram", &self.place.datagram)?;
        m.serialize_entry("offset", &self.place.offset)?;
        if let Some(t) = self.place.receive_time_s {
            m.serialize_entry("receive_time_s", &t)?;
        }
        if let Some(t) = self.place.recorded_time_of_day_s {
            m.serialize_entry("recorded_time_of_day_s", &t)?;
        }
        if let Some(a) = &self.place.source {
            m.serialize_entry("source", &a.to_string())?;
        }
        m.serialize_entry("category", &self.record.category())?;
        self.record.serialize_entries(&mut m)?;
        m.end()
    }
}

/// Writes one record as a JSON line.
pub fn write_line(out: &mut impl Write, place: &Place, record: &Record) -> std::io::Result<()> {
    serde_json::to_writer(&mut *out, &Line { place, record }).map_err(std::io::Error::from)?;
    out.write_all(b"\n")
}
