//! CAT002, legacy monoradar service messages (EUROCONTROL ASTERIX Part 2b, edition 1.0):
//! north markers, sector crossings, south markers and blind-zone filtering, with the full
//! time of day that CAT001's truncated times are read against.

pub use super::cat034::MessageType;
use super::cat034::{AntennaRotationPeriod, SectorNumber};
use super::declare::asterix_record;
use super::framing::Uap;
use super::item::{DataSourceId, TimeOfDay};

asterix_record! {
    /// A CAT002 record.
    pub struct Cat002Record: category 2 {
        /// Data source identifier.
        1 "I010" i010: DataSourceId,
        /// Message type.
        2 "I000" i000: MessageType,
        /// Sector number (azimuth).
        3 "I020" i020: SectorNumber,
        /// Time of day.
        4 "I030" i030: TimeOfDay,
        /// Antenna rotation period.
        5 "I041" i041: AntennaRotationPeriod,
    }
    /// The CAT002 UAP, FRN 1–14; FRN 14, random field sequencing, is not read.
    uap UAP: [Option<ItemDef>; 14] = "I002" [
        010: 2, 000: 1, 020: 1, 030: 3, 041: 2, 050: rfx, 060: rfx,
        070: [2], 100: 8, 090: 2, 080: rfx, -, SP: ex, -,
    ];
}

/// The UAP as a slice.
pub fn uap() -> &'static Uap {
    &UAP
}
