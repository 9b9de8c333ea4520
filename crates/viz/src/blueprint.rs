//! The viewer blueprint sent with the recording: the air picture (map and system plane) and
//! the aircraft table and log on the left, the radar biases, UL and reference errors on the
//! right.

use re_sdk::RecordingStream;
use re_sdk_types::blueprint::archetypes as bpa;
use re_sdk_types::blueprint::components as bpc;
use re_sdk_types::datatypes as dt;
use survfuse_core::estimate::bias::RADAR_TERMS;

use crate::error::{VizError, rr};
use crate::sinks::APP_ID;
use crate::style::term_display;
use crate::writer::TIMELINE;

/// Sends the blueprint to `rec`, active and the default; the map and plane views show the
/// last `trail_s` seconds.
pub(crate) fn send(rec: &RecordingStream, trail_s: f64) -> Result<(), VizError> {
    let (bp, storage) = re_sdk::RecordingStreamBuilder::new(APP_ID)
        .blueprint()
        .memory()
        .map_err(rr)?;
    bp.set_time_sequence("blueprint", 0);
    let trail_ns = (trail_s * 1e9) as i64;
    let view = |class: &str, name: &str, origin: &str, trail: bool| -> Result<String, VizError> {
        let id = uuid::Uuid::new_v4();
        let path = format!("view/{id}");
        bp.log(
            format!("{path}/ViewContents"),
            &bpa::ViewContents::new([bpc::QueryExpression("$origin/**".into())]),
        )
        .map_err(rr)?;
        bp.log(
            path.as_str(),
            &bpa::ViewBlueprint::new(bpc::ViewClass(class.into()))
                .with_display_name(re_sdk_types::components::Name(name.into()))
                .with_space_origin(origin),
        )
        .map_err(rr)?;
        if trail {
            bp.log(
                format!("{path}/VisibleTimeRanges"),
                &bpa::VisibleTimeRanges::new([bpc::VisibleTimeRange(dt::VisibleTimeRange {
                    timeline: TIMELINE.into(),
                    range: dt::TimeRange {
                        start: dt::TimeRangeBoundary::CursorRelative(dt::TimeInt(-trail_ns)),
                        end: dt::TimeRangeBoundary::CursorRelative(dt::TimeInt(0)),
                    },
                })]),
            )
            .map_err(rr)?;
        }
        Ok(path)
    };
    let container = |kind: bpc::ContainerKind,
                     name: &str,
                     children: Vec<String>,
                     shares: Option<Vec<f32>>|
     -> Result<(String, uuid::Uuid), VizError> {
        let id = uuid::Uuid::new_v4();
        let mut arch = bpa::ContainerBlueprint::new(kind)
            .with_display_name(re_sdk_types::components::Name(name.into()))
            .with_contents(
                children
                    .iter()
                    .map(|c| bpc::IncludedContent(c.as_str().into())),
            );
        if let Some(s) = shares {
            let s = s.into_iter().map(|x| bpc::ColumnShare(x.into()));
            arch = match kind {
                bpc::ContainerKind::Vertical => {
                    arch.with_row_shares(s.map(|c| bpc::RowShare(c.0)).collect::<Vec<_>>())
                }
                _ => arch.with_col_shares(s.collect::<Vec<_>>()),
            };
        }
        if kind == bpc::ContainerKind::Grid {
            arch = arch.with_grid_columns(bpc::GridColumns(2u32.into()));
        }
        let path = format!("container/{id}");
        bp.log(path.as_str(), &arch).map_err(rr)?;
        Ok((path, id))
    };
    let map = view("Map", "Map", "world", true)?;
    let plane = view("2D", "System plane (km, north up)", "plane", true)?;
    let table = view("TextDocument", "Aircraft", "aircraft", false)?;
    let log = view("TextLog", "Log", "log", false)?;
    let mut bias_views = Vec::new();
    for (i, term) in RADAR_TERMS.iter().enumerate() {
        let (_, unit, name) = term_display(i);
        bias_views.push(view(
            "TimeSeries",
            &format!("{name} [{unit}]"),
            &format!("bias/{term}"),
            false,
        )?);
    }
    let ul = view("TimeSeries", "UL [ms]", "latency", false)?;
    let err = view(
        "TimeSeries",
        "Reference along-track error vs truth [m]",
        "errors/along_track",
        false,
    )?;
    let (maps, _) = container(
        bpc::ContainerKind::Tabs,
        "Air picture",
        vec![map, plane],
        None,
    )?;
    let (texts, _) = container(bpc::ContainerKind::Tabs, "Aircraft", vec![table, log], None)?;
    let (left, _) = container(
        bpc::ContainerKind::Vertical,
        "Picture",
        vec![maps, texts],
        Some(vec![3.0, 1.0]),
    )?;
    let (biases, _) = container(bpc::ContainerKind::Grid, "Radar biases", bias_views, None)?;
    let (right, _) = container(
        bpc::ContainerKind::Vertical,
        "Estimates",
        vec![biases, ul, err],
        Some(vec![3.0, 1.5, 1.5]),
    )?;
    let (_, root) = container(
        bpc::ContainerKind::Horizontal,
        "survfuse",
        vec![left, right],
        Some(vec![1.2, 1.0]),
    )?;
    bp.log(
        "viewport",
        &bpa::ViewportBlueprint::new()
            .with_root_container(bpc::RootContainer(root.into()))
            .with_auto_views(bpc::AutoViews(false.into()))
            .with_auto_layout(bpc::AutoLayout(false.into())),
    )
    .map_err(rr)?;
    drop(bp);
    let msgs = storage.take();
    let Some(id) = msgs.iter().find_map(|m| match m {
        re_sdk::log::LogMsg::SetStoreInfo(i) => Some(i.info.store_id.clone()),
        _ => None,
    }) else {
        return Err(VizError::Rerun("the blueprint has no store info".into()));
    };
    rec.send_blueprint(
        msgs,
        re_sdk::external::re_log_types::BlueprintActivationCommand {
            blueprint_id: id,
            make_active: true,
            make_default: true,
        },
    );
    Ok(())
}
