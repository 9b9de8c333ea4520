//! The blueprint sent with every recording, and what an empty recording holds.

use super::*;

/// The layout as [`Store::blueprint_outline`](crate::testing::Store::blueprint_outline)
/// writes it: containers and views from the root down, without their random ids.
const OUTLINE: &str = concat!(
    "viewport auto_views=[false] auto_layout=[false]\n",
    "  [Horizontal] 'survfuse' cols=[1.2, 1.0]\n",
    "    [Vertical] 'Picture' rows=[3.0, 1.0]\n",
    "      [Tabs] 'Air picture'\n",
    "        Map 'Map' origin=world query=[\"$origin/**\"] range=time:CursorRelative(TimeInt(-120000000000))..CursorRelative(TimeInt(0))\n",
    "        2D 'System plane (km, north up)' origin=plane query=[\"$origin/**\"] range=time:CursorRelative(TimeInt(-120000000000))..CursorRelative(TimeInt(0))\n",
    "      [Tabs] 'Aircraft'\n",
    "        TextDocument 'Aircraft' origin=aircraft query=[\"$origin/**\"]\n",
    "        TextLog 'Log' origin=log query=[\"$origin/**\"]\n",
    "    [Vertical] 'Estimates' rows=[3.0, 1.5, 1.5]\n",
    "      [Grid] 'Radar biases' grid=[2]\n",
    "        TimeSeries 'range bias [m]' origin=bias/range_bias_m query=[\"$origin/**\"]\n",
    "        TimeSeries 'range gain [ppm]' origin=bias/range_gain query=[\"$origin/**\"]\n",
    "        TimeSeries 'azimuth bias [mdeg]' origin=bias/azimuth_bias_rad query=[\"$origin/**\"]\n",
    "        TimeSeries 'eccentricity × sin θ [mdeg]' origin=bias/eccentricity_sin_rad query=[\"$origin/**\"]\n",
    "        TimeSeries 'eccentricity × cos θ [mdeg]' origin=bias/eccentricity_cos_rad query=[\"$origin/**\"]\n",
    "        TimeSeries 'time offset [ms]' origin=bias/time_offset_s query=[\"$origin/**\"]\n",
    "      TimeSeries 'UL [ms]' origin=latency query=[\"$origin/**\"]\n",
    "      TimeSeries 'Reference along-track error vs truth [m]' origin=errors/along_track query=[\"$origin/**\"]\n",
);

#[test]
fn the_blueprint_lays_out_the_views_and_is_made_default() {
    let (_, r) = record("blueprint", |_| Ok(()));
    assert_eq!(r.blueprint.blueprint_outline(), OUTLINE);
    assert!(r.blueprint_made_default);
    assert_eq!(
        r.blueprint.application_ids.iter().collect::<Vec<_>>(),
        ["survfuse"]
    );
    // every view and container once, nothing else
    let e = r.blueprint.entities();
    let count = |prefix: &str, suffix: &str| {
        e.keys()
            .filter(|k| k.starts_with(prefix) && k.ends_with(suffix))
            .count()
    };
    assert_eq!(count("container/", ""), 6);
    assert_eq!(count("view/", "/ViewContents"), 12);
    assert_eq!(count("view/", "/VisibleTimeRanges"), 2);
    assert_eq!(count("view/", ""), 12 * 2 + 2);
    assert_eq!(count("viewport", ""), 1);
    assert_eq!(e.len(), 6 + 12 * 2 + 2 + 1 + 1, "{:?}", e.keys());
    for (k, v) in &e {
        if k != "__properties" {
            assert_eq!((v.rows, v.static_rows), (1, 0), "{k}");
        }
    }
}

#[test]
fn an_empty_recording_holds_only_its_properties() {
    let (c, r) = record("empty", |_| Ok(()));
    assert_eq!(c, VizCounts::default());
    assert_eq!(listing(&r.recording), "");
    assert_eq!(
        r.recording.application_ids.iter().collect::<Vec<_>>(),
        [crate::APP_ID]
    );
}
