//! CAT063, sensor status messages from an SDPS (EUROCONTROL ASTERIX Part 10, edition 1.6).

use super::cat062::ServiceId;
use super::declare::asterix_record;
use super::framing::Uap;
use super::item::{DataSourceId, TimeOfDay};

asterix_record! {
    /// A CAT063 record (the status of one sensor as the SDPS sees it).
    pub struct Cat063Record: category 63 {
        /// Data source identifier (the SDPS).
        1 "I010" i010: DataSourceId,
        /// Service identification.
        2 "I015" i015: ServiceId,
        /// Time of message.
        3 "I030" i030: TimeOfDay,
        /// Sensor identifier.
        4 "I050" i050: DataSourceId,
    }
    /// The CAT063 UAP, FRN 1–14.
    uap UAP: [Option<ItemDef>; 14] = "I063" [
        010: 2, 015: 1, 030: 3, 050: 2, 060: fx, 070: 2, 080: 4,
        081: 2, 090: 4, 091: 2, 092: 2, -, RE: ex, SP: ex,
    ];
}

/// The UAP as a slice.
pub fn uap() -> &'static Uap {
    &UAP
}
