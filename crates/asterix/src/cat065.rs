//! CAT065, SDPS service status messages (EUROCONTROL ASTERIX Part 15, edition 1.5).

use super::cat062::ServiceId;
use super::framing::{Format, ItemDef, Uap};
use super::item::{DataSourceId, TimeOfDay, asterix_record};

const fn d(name: &'static str, format: Format) -> Option<ItemDef> {
    Some(ItemDef { name, format })
}

/// The CAT065 UAP.
pub static UAP: [Option<ItemDef>; 14] = [
    d("I065/010", Format::Fixed(2)),
    d("I065/000", Format::Fixed(1)),
    d("I065/015", Format::Fixed(1)),
    d("I065/030", Format::Fixed(3)),
    d("I065/020", Format::Fixed(1)),
    d("I065/040", Format::Fixed(1)),
    d("I065/050", Format::Fixed(1)),
    None,
    None,
    None,
    None,
    None,
    d("I065/RE", Format::Explicit),
    d("I065/SP", Format::Explicit),
];

/// The UAP as a slice.
pub fn uap() -> &'static Uap {
    &UAP
}

asterix_record! {
    /// A CAT065 record (SDPS service status).
    pub struct Cat065Record: category 65, uap UAP {
        1 "I010" /// Data source identifier (the SDPS).
        i010: DataSourceId,
        2 "I000" /// Message type: 1 SDPS status, 2 end of batch, 3 service status report.
        i000: ServiceMessageType,
        3 "I015" /// Service identification.
        i015: ServiceId,
        4 "I030" /// Time of message.
        i030: TimeOfDay,
    }
}

/// I065/000 message type.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
pub struct ServiceMessageType {
    /// 1 SDPS status, 2 end of batch, 3 service status report.
    pub message_type: u8,
}

impl super::item::Item for ServiceMessageType {
    #[inline]
    fn decode(bytes: &[u8]) -> Result<Self, &'static str> {
        Ok(ServiceMessageType {
            message_type: super::item::fixed::<1>(bytes)?[0],
        })
    }
    fn encode(&self, out: &mut Vec<u8>) -> Result<(), super::error::EncodeError> {
        out.push(self.message_type);
        Ok(())
    }
}
