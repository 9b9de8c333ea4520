//! Entity path pieces shared by the message kinds (the full layout is in the crate
//! documentation): a track key's entity name, a sensor's, and the plane twin of a map
//! entity.

/// The entity name of a track key: lower case, `#` → `_`.
pub fn entity_id(target: &str) -> String {
    target.to_ascii_lowercase().replace(['#', '/', ' '], "_")
}

/// The entity name of a sensor: `{sac}_{sic}`.
pub(crate) fn sensor_key(sac: u8, sic: u8) -> String {
    format!("{sac}_{sic}")
}

/// The entity name of an aircraft by its Mode S address: six lower-case hex digits.
pub(crate) fn address_key(address: u32) -> String {
    format!("{address:06x}")
}

/// The map entity of a layer path (`radar/20_1/plots` → `world/radar/20_1/plots`).
pub(crate) fn world(path: &str) -> String {
    format!("world/{path}")
}

/// The system-plane entity of a layer path (`radar/20_1/plots` → `plane/radar/20_1/plots`).
pub(crate) fn plane(path: &str) -> String {
    format!("plane/{path}")
}

/// The system-plane twin of a map entity (`world/x` → `plane/x`).
pub(crate) fn plane_of_world(world_path: &str) -> String {
    format!("plane/{}", world_path.trim_start_matches("world/"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_and_twins() {
        assert_eq!(entity_id("A0017#3"), "a0017_3");
        assert_eq!(sensor_key(20, 101), "20_101");
        assert_eq!(address_key(0x3C_65A1), "3c65a1");
        assert_eq!(address_key(0xA1), "0000a1");
        assert_eq!(world("radar/20_1/plots"), "world/radar/20_1/plots");
        assert_eq!(plane("radar/20_1/plots"), "plane/radar/20_1/plots");
        assert_eq!(
            plane_of_world("world/aircraft/3c65a1/adsb"),
            "plane/aircraft/3c65a1/adsb"
        );
    }
}
