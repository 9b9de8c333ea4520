//! The buffered side of the recording stream: point layers (map and plane) and series are
//! buffered per entity and sent as columns, one row per point, each entity styled once
//! (static); non-finite values are skipped and counted.

use std::collections::{HashMap, HashSet};

use re_sdk::RecordingStream;
use re_sdk::log::TimeColumn;
use re_sdk_types::archetypes::{
    GeoLineStrings, GeoPoints, LineStrips2D, Points2D, Scalars, SeriesLines, SeriesPoints,
};
use re_sdk_types::components::{Color, Radius};

use crate::error::{VizError, rr};
use crate::paths;
use crate::style::{Layer, layer_style, plane_km};

/// The timeline.
pub const TIMELINE: &str = "time";

/// Buffered rows per entity before they are sent.
const BATCH: usize = 8192;

#[derive(Default)]
struct PointBuf {
    times: Vec<i64>,
    xy: Vec<(f64, f64)>,
}

#[derive(Default)]
struct ScalarBuf {
    times: Vec<i64>,
    values: Vec<f64>,
}

/// The stream and what is buffered for it.
pub(crate) struct Writer {
    pub(crate) rec: RecordingStream,
    geo: HashMap<String, PointBuf>,
    plane: HashMap<String, PointBuf>,
    scalars: HashMap<String, ScalarBuf>,
    series_points: HashMap<String, ScalarBuf>,
    styled: HashSet<String>,
    /// The latest time set on the stream, ns.
    pub(crate) last_time_ns: i64,
    /// Values that could not be placed (non-finite).
    pub(crate) skipped: u64,
}

impl Writer {
    pub(crate) fn new(rec: RecordingStream) -> Self {
        Writer {
            rec,
            geo: HashMap::new(),
            plane: HashMap::new(),
            scalars: HashMap::new(),
            series_points: HashMap::new(),
            styled: HashSet::new(),
            last_time_ns: 0,
            skipped: 0,
        }
    }

    /// Sets the stream's time (for what is logged rather than sent as columns), never back.
    pub(crate) fn set_time(&mut self, ns: i64) {
        self.last_time_ns = self.last_time_ns.max(ns);
        self.rec
            .set_timestamp_nanos_since_epoch(TIMELINE, self.last_time_ns.max(ns));
    }

    /// Styles a point layer on the map and the plane, once (static).
    fn style(&mut self, layer: Layer, geo_path: &str, plane_path: &str) -> Result<(), VizError> {
        if self.styled.insert(geo_path.to_string()) {
            let (c, r) = layer_style(layer);
            self.rec
                .log_static(
                    geo_path,
                    &GeoPoints::update_fields()
                        .with_colors([c])
                        .with_radii([Radius::new_ui_points(r)]),
                )
                .map_err(rr)?;
            self.rec
                .log_static(
                    plane_path,
                    &Points2D::update_fields()
                        .with_colors([c])
                        .with_radii([Radius::new_ui_points(r)]),
                )
                .map_err(rr)?;
        }
        Ok(())
    }

    /// Buffers one point of a layer on the map and the plane.
    pub(crate) fn point(
        &mut self,
        layer: Layer,
        path: &str,
        ns: i64,
        lat_lon: (f64, f64),
        plane: (f64, f64),
    ) -> Result<bool, VizError> {
        if !(lat_lon.0.is_finite()
            && lat_lon.1.is_finite()
            && plane.0.is_finite()
            && plane.1.is_finite())
        {
            self.skipped += 1;
            return Ok(false);
        }
        let g = paths::world(path);
        let p = paths::plane(path);
        self.style(layer, &g, &p)?;
        let b = self.geo.entry(g.clone()).or_default();
        b.times.push(ns);
        b.xy.push(lat_lon);
        let full = b.times.len() >= BATCH;
        let b = self.plane.entry(p.clone()).or_default();
        b.times.push(ns);
        let (x, y) = plane_km(plane.0, plane.1);
        b.xy.push((f64::from(x), f64::from(y)));
        if full {
            self.flush_points(&g, &p)?;
        }
        Ok(true)
    }

    fn flush_points(&mut self, g: &str, p: &str) -> Result<(), VizError> {
        if let Some(b) = self.geo.get_mut(g).filter(|b| !b.times.is_empty()) {
            let times = std::mem::take(&mut b.times);
            let xy = std::mem::take(&mut b.xy);
            self.rec
                .send_columns(
                    g,
                    [TimeColumn::new_timestamp_nanos_since_epoch(TIMELINE, times)],
                    GeoPoints::update_fields()
                        .with_positions(xy)
                        .columns_of_unit_batches()
                        .map_err(rr)?,
                )
                .map_err(rr)?;
        }
        if let Some(b) = self.plane.get_mut(p).filter(|b| !b.times.is_empty()) {
            let times = std::mem::take(&mut b.times);
            let xy: Vec<(f32, f32)> = std::mem::take(&mut b.xy)
                .into_iter()
                .map(|(x, y)| (x as f32, y as f32))
                .collect();
            self.rec
                .send_columns(
                    p,
                    [TimeColumn::new_timestamp_nanos_since_epoch(TIMELINE, times)],
                    Points2D::update_fields()
                        .with_positions(xy)
                        .columns_of_unit_batches()
                        .map_err(rr)?,
                )
                .map_err(rr)?;
        }
        Ok(())
    }

    /// Styles a line series, once (static).
    pub(crate) fn series_style(
        &mut self,
        path: &str,
        name: &str,
        color: Color,
        width: f32,
    ) -> Result<(), VizError> {
        if self.styled.insert(path.to_string()) {
            self.rec
                .log_static(
                    path,
                    &SeriesLines::new()
                        .with_colors([color])
                        .with_names([name])
                        .with_widths([width]),
                )
                .map_err(rr)?;
        }
        Ok(())
    }

    /// Buffers one value of a line series.
    pub(crate) fn scalar(&mut self, path: &str, ns: i64, v: f64) -> Result<(), VizError> {
        if !v.is_finite() {
            self.skipped += 1;
            return Ok(());
        }
        let b = self.scalars.entry(path.to_string()).or_default();
        b.times.push(ns);
        b.values.push(v);
        if b.times.len() >= BATCH {
            self.flush_scalar(path, false)?;
        }
        Ok(())
    }

    /// Buffers one value of a point series, styled once (static).
    pub(crate) fn marker(
        &mut self,
        path: &str,
        name: &str,
        color: Color,
        ns: i64,
        v: f64,
    ) -> Result<(), VizError> {
        if !v.is_finite() {
            self.skipped += 1;
            return Ok(());
        }
        if self.styled.insert(path.to_string()) {
            self.rec
                .log_static(
                    path,
                    &SeriesPoints::new()
                        .with_colors([color])
                        .with_names([name])
                        .with_marker_sizes([2.0]),
                )
                .map_err(rr)?;
        }
        let b = self.series_points.entry(path.to_string()).or_default();
        b.times.push(ns);
        b.values.push(v);
        if b.times.len() >= BATCH {
            self.flush_scalar(path, true)?;
        }
        Ok(())
    }

    fn flush_scalar(&mut self, path: &str, points: bool) -> Result<(), VizError> {
        let map = if points {
            &mut self.series_points
        } else {
            &mut self.scalars
        };
        let Some(b) = map.get_mut(path).filter(|b| !b.times.is_empty()) else {
            return Ok(());
        };
        let times = std::mem::take(&mut b.times);
        let values = std::mem::take(&mut b.values);
        self.rec
            .send_columns(
                path,
                [TimeColumn::new_timestamp_nanos_since_epoch(TIMELINE, times)],
                Scalars::new(values).columns_of_unit_batches().map_err(rr)?,
            )
            .map_err(rr)?;
        Ok(())
    }

    /// A layer's whole line on the map and the plane (static: the latest replaces it).
    pub(crate) fn track(
        &mut self,
        path: &str,
        layer: Layer,
        geo: Vec<(f64, f64)>,
        plane: Vec<(f32, f32)>,
        radius: f32,
    ) -> Result<(), VizError> {
        let (c, _) = layer_style(layer);
        self.rec
            .log_static(
                paths::world(&format!("{path}/track")),
                &GeoLineStrings::from_lat_lon([geo])
                    .with_colors([c])
                    .with_radii([Radius::new_ui_points(radius)]),
            )
            .map_err(rr)?;
        self.rec
            .log_static(
                paths::plane(&format!("{path}/track")),
                &LineStrips2D::new([plane])
                    .with_colors([c])
                    .with_radii([Radius::new_ui_points(radius)]),
            )
            .map_err(rr)?;
        Ok(())
    }

    /// Sends every buffered point and series, in entity order.
    pub(crate) fn flush_buffers(&mut self) -> Result<(), VizError> {
        let mut geo: Vec<String> = self.geo.keys().cloned().collect();
        geo.sort();
        for g in geo {
            let p = paths::plane_of_world(&g);
            self.flush_points(&g, &p)?;
        }
        let mut s: Vec<String> = self.scalars.keys().cloned().collect();
        s.sort();
        for k in s {
            self.flush_scalar(&k, false)?;
        }
        let mut s: Vec<String> = self.series_points.keys().cloned().collect();
        s.sort();
        for k in s {
            self.flush_scalar(&k, true)?;
        }
        Ok(())
    }
}
