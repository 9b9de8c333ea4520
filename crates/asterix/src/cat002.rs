//! CAT002, legacy monoradar service messages (EUROCONTROL ASTERIX Part 2b, edition 1.0):
//! north markers, sector crossings, south markers and blind-zone filtering, with the full
//! time of day that CAT001's truncated times are read against.

use serde::Serialize;

use super::cat034::{AntennaRotationPeriod, SectorNumber};
use super::error::EncodeError;
use super::framing::{Format, ItemDef, Uap};
use super::item::{DataSourceId, Item, TimeOfDay, asterix_record, fixed};

const fn d(name: &'static str, format: Format) -> Option<ItemDef> {
    Some(ItemDef { name, format })
}

/// The CAT002 UAP, FRN 1–14.
pub static UAP: [Option<ItemDef>; 14] = [
    d("I002/010", Format::Fixed(2)),
    d("I002/000", Format::Fixed(1)),
    d("I002/020", Format::Fixed(1)),
    d("I002/030", Format::Fixed(3)),
    d("I002/041", Format::Fixed(2)),
    d("I002/050", Format::RepetitiveFx),
    d("I002/060", Format::RepetitiveFx),
    d("I002/070", Format::Repetitive(2)),
    d("I002/100", Format::Fixed(8)),
    d("I002/090", Format::Fixed(2)),
    d("I002/080", Format::RepetitiveFx),
    None,
    d("I002/SP", Format::Explicit),
    None, // RFS (random field sequencing): not read
];

/// The UAP as a slice.
pub fn uap() -> &'static Uap {
    &UAP
}

asterix_record! {
    /// A CAT002 record.
    pub struct Cat002Record: category 2, uap UAP {
        1 "I010" /// Data source identifier.
        i010: DataSourceId,
        2 "I000" /// Message type.
        i000: MessageType,
        3 "I020" /// Sector number (azimuth).
        i020: SectorNumber,
        4 "I030" /// Time of day.
        i030: TimeOfDay,
        5 "I041" /// Antenna rotation period.
        i041: AntennaRotationPeriod,
    }
}

/// I002/000 message type.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct MessageType {
    /// 1 north marker, 2 sector crossing, 3 south marker, 8 activation of blind-zone
    /// filtering, 9 stop of blind-zone filtering.
    pub message_type: u8,
}

impl MessageType {
    /// North marker.
    pub const NORTH_MARKER: u8 = 1;
    /// Sector crossing.
    pub const SECTOR_CROSSING: u8 = 2;
}

impl Item for MessageType {
    #[inline]
    fn decode(bytes: &[u8]) -> Result<Self, &'static str> {
        Ok(MessageType {
            message_type: fixed::<1>(bytes)?[0],
        })
    }
    fn encode(&self, out: &mut Vec<u8>) -> Result<(), EncodeError> {
        out.push(self.message_type);
        Ok(())
    }
}
