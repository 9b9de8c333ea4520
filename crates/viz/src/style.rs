//! How the layers look: a colour and point size per layer, a colour per radar and per
//! aircraft, the bias terms' display units, and the plane's displayed coordinates.

use re_sdk_types::components::Color;

/// A point layer, for its style.
#[derive(Clone, Copy)]
pub(crate) enum Layer {
    Plots(usize),
    Adsb,
    Tracks,
    Reference { latency: bool, rts: bool },
    Truth,
}

/// The radars' colours, in the order the radars are first seen.
const RADAR_COLORS: [(u8, u8, u8); 6] = [
    (255, 150, 20),
    (40, 170, 70),
    (170, 60, 200),
    (200, 180, 0),
    (0, 170, 170),
    (150, 90, 40),
];

/// A layer's colour and point radius (ui points).
pub(crate) fn layer_style(l: Layer) -> (Color, f32) {
    let c = |(r, g, b): (u8, u8, u8)| Color::from_rgb(r, g, b);
    match l {
        Layer::Plots(i) => (c(RADAR_COLORS[i % RADAR_COLORS.len()]), 1.5),
        Layer::Adsb => (c((120, 120, 120)), 1.5),
        Layer::Tracks => (c((30, 90, 230)), 2.5),
        Layer::Reference { latency, rts } => match (latency, rts) {
            (false, false) => (c((220, 30, 30)), 2.0),
            (false, true) => (c((240, 130, 130)), 1.5),
            (true, false) => (c((30, 80, 230)), 2.0),
            (true, true) => (c((130, 160, 245)), 1.5),
        },
        Layer::Truth => (c((20, 20, 20)), 1.0),
    }
}

/// The colour of a radar: its place among the radars seen so far, or the next one.
pub(crate) fn radar_rgb(radars: &[String], radar: &str) -> (u8, u8, u8) {
    let ci = radars
        .iter()
        .position(|x| *x == radar)
        .unwrap_or(radars.len());
    RADAR_COLORS[ci % RADAR_COLORS.len()]
}

/// A system-plane point as logged: km, y negated (Rerun's 2D views grow downwards).
pub(crate) fn plane_km(x_m: f64, y_m: f64) -> (f32, f32) {
    ((x_m / 1e3) as f32, (-y_m / 1e3) as f32)
}

const MDEG_PER_RAD: f64 = 180.0 / std::f64::consts::PI * 1e3;

/// Display factor and unit of a radar bias term.
pub(crate) fn term_display(i: usize) -> (f64, &'static str, &'static str) {
    match i {
        0 => (1.0, "m", "range bias"),
        1 => (1e6, "ppm", "range gain"),
        2 => (MDEG_PER_RAD, "mdeg", "azimuth bias"),
        3 => (MDEG_PER_RAD, "mdeg", "eccentricity × sin θ"),
        4 => (MDEG_PER_RAD, "mdeg", "eccentricity × cos θ"),
        _ => (1e3, "ms", "time offset"),
    }
}

/// The colour of an aircraft's UL series: a hue from its entity id.
pub(crate) fn aircraft_rgb(id: &str) -> (u8, u8, u8) {
    let hue = (id
        .bytes()
        .fold(0u32, |a, b| a.wrapping_mul(31).wrapping_add(u32::from(b)))
        % 360) as f32;
    hsv(hue, 0.75, 0.85)
}

fn hsv(h: f32, s: f32, v: f32) -> (u8, u8, u8) {
    let c = v * s;
    let x = c * (1.0 - ((h / 60.0) % 2.0 - 1.0).abs());
    let m = v - c;
    let (r, g, b) = match (h / 60.0) as u32 {
        0 => (c, x, 0.0),
        1 => (x, c, 0.0),
        2 => (0.0, c, x),
        3 => (0.0, x, c),
        4 => (x, 0.0, c),
        _ => (c, 0.0, x),
    };
    let q = |v: f32| ((v + m) * 255.0).round() as u8;
    (q(r), q(g), q(b))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn radars_take_the_colours_in_order_and_wrap() {
        let radars: Vec<String> = (1..=7).map(|i| format!("20_{i}")).collect();
        assert_eq!(radar_rgb(&radars, "20_1"), (255, 150, 20));
        assert_eq!(radar_rgb(&radars, "20_2"), (40, 170, 70));
        assert_eq!(radar_rgb(&radars, "20_7"), (255, 150, 20));
        // not seen yet: the next colour
        assert_eq!(radar_rgb(&radars[..1], "20_9"), (40, 170, 70));
    }

    #[test]
    fn hsv_primaries() {
        assert_eq!(hsv(0.0, 1.0, 1.0), (255, 0, 0));
        assert_eq!(hsv(120.0, 1.0, 1.0), (0, 255, 0));
        assert_eq!(hsv(240.0, 1.0, 1.0), (0, 0, 255));
        assert_eq!(hsv(0.0, 0.0, 0.5), (128, 128, 128));
    }

    #[test]
    fn the_plane_is_shown_in_km_north_up() {
        assert_eq!(plane_km(1500.0, 2500.0), (1.5, -2.5));
    }

    #[test]
    fn term_units() {
        assert_eq!(term_display(0).1, "m");
        assert_eq!(term_display(1), (1e6, "ppm", "range gain"));
        assert_eq!(term_display(5), (1e3, "ms", "time offset"));
        assert!((term_display(2).0 - 57_295.779_513).abs() < 1e-3);
    }
}
