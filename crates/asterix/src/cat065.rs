//! CAT065, SDPS service status messages (EUROCONTROL ASTERIX Part 15, edition 1.5).

use super::cat062::ServiceId;
use super::declare::{asterix_record, item};
use super::framing::Uap;
use super::item::{DataSourceId, TimeOfDay};

asterix_record! {
    /// A CAT065 record (SDPS service status).
    pub struct Cat065Record: category 65 {
        /// Data source identifier (the SDPS).
        1 "I010" i010: DataSourceId,
        /// Message type: 1 SDPS status, 2 end of batch, 3 service status report.
        2 "I000" i000: ServiceMessageType,
        /// Service identification.
        3 "I015" i015: ServiceId,
        /// Time of message.
        4 "I030" i030: TimeOfDay,
    }
    /// The CAT065 UAP, FRN 1–14.
    uap UAP: [Option<ItemDef>; 14] = "I065" [
        010: 2, 000: 1, 015: 1, 030: 3, 020: 1, 040: 1, 050: 1,
        -, -, -, -, -, RE: ex, SP: ex,
    ];
}

/// The UAP as a slice.
pub fn uap() -> &'static Uap {
    &UAP
}

item! {
    /// I065/000 message type.
    pub struct ServiceMessageType: fixed 1, "I065/000" {
        /// 1 SDPS status, 2 end of batch, 3 service status report.
        message_type: u8 = code(8/1),
    }
}
