//! CAT063, sensor status messages from an SDPS (EUROCONTROL ASTERIX Part 10, edition 1.6).

use super::cat062::ServiceId;
use super::framing::{Format, ItemDef, Uap};
use super::item::{DataSourceId, TimeOfDay, asterix_record};

const fn d(name: &'static str, format: Format) -> Option<ItemDef> {
    Some(ItemDef { name, format })
}

/// The CAT063 UAP.
pub static UAP: [Option<ItemDef>; 14] = [
    d("I063/010", Format::Fixed(2)),
    d("I063/015", Format::Fixed(1)),
    d("I063/030", Format::Fixed(3)),
    d("I063/050", Format::Fixed(2)),
    d("I063/060", Format::Extended),
    d("I063/070", Format::Fixed(2)),
    d("I063/080", Format::Fixed(4)),
    d("I063/081", Format::Fixed(2)),
    d("I063/090", Format::Fixed(4)),
    d("I063/091", Format::Fixed(2)),
    d("I063/092", Format::Fixed(2)),
    None,
    d("I063/RE", Format::Explicit),
    d("I063/SP", Format::Explicit),
];

/// The UAP as a slice.
pub fn uap() -> &'static Uap {
    &UAP
}

asterix_record! {
    /// A CAT063 record (the status of one sensor as the SDPS sees it).
    pub struct Cat063Record: category 63, uap UAP {
        1 "I010" /// Data source identifier (the SDPS).
        i010: DataSourceId,
        2 "I015" /// Service identification.
        i015: ServiceId,
        3 "I030" /// Time of message.
        i030: TimeOfDay,
        4 "I050" /// Sensor identifier.
        i050: DataSourceId,
    }
}
