//! PNG plots of an evaluation (plotters): a turn close-up with the ADS-B reports, both
//! reference trajectories and the truth; UL estimates against truth; along-track error
//! against time.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use super::truth_target;
use crate::associate::TrackKey;
use crate::estimate::reference::{ErrorModel, ReferenceTrajectory};
use crate::geo::SystemPlane;
use crate::report::Report;
use crate::results::AircraftLatency;
use crate::sim::truth::Truth;

/// Errors of plotting.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// The drawing backend failed.
    #[error("{path}: {message}")]
    Draw {
        /// File.
        path: String,
        /// Message.
        message: String,
    },
}

/// A white RGB canvas of `size` pixels for the bitmap backend; the font the plots use
/// (DejaVu Sans, bundled) is registered with plotters on the first call.
fn canvas(size: (u32, u32)) -> Vec<u8> {
    static FONT: std::sync::Once = std::sync::Once::new();
    FONT.call_once(|| {
        // the bytes are a valid TTF shipped by the `dejavu` crate; a failure leaves plotters
        // without fonts (text is then not drawn), not a panic
        let _ = plotters::style::register_font(
            "sans-serif",
            plotters::style::FontStyle::Normal,
            dejavu::sans::regular(),
        );
    });
    vec![255; size.0 as usize * size.1 as usize * 3]
}

/// Writes an RGB buffer as a PNG file.
fn write_png(path: &Path, rgb: &[u8], size: (u32, u32)) -> Result<(), PlotError> {
    let e = err(path);
    let file = std::fs::File::create(path).map_err(|x| e(x.to_string()))?;
    let mut enc = png::Encoder::new(std::io::BufWriter::new(file), size.0, size.1);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    let mut w = enc.write_header().map_err(|x| e(x.to_string()))?;
    w.write_image_data(rgb).map_err(|x| e(x.to_string()))?;
    w.finish().map_err(|x| e(x.to_string()))
}

/// Draws a `size` picture with `draw` on a white canvas and writes it as a PNG to `path`.
fn render(
    path: &Path,
    size: (u32, u32),
    draw: impl FnOnce(&DrawingArea<BitMapBackend<'_>, Shift>) -> Result<(), PlotError>,
) -> Result<(), PlotError> {
    let e = err(path);
    let mut buf = canvas(size);
    {
        let root = BitMapBackend::with_buffer(&mut buf, size).into_drawing_area();
        root.fill(&WHITE).map_err(|x| e(x.to_string()))?;
        draw(&root)?;
        root.present().map_err(|x| e(x.to_string()))?;
    }
    write_png(path, &buf, size)
}

fn err(path: &Path) -> impl Fn(String) -> PlotError + '_ {
    move |message| PlotError::Draw {
        path: path.display().to_string(),
        message,
    }
}

/// Colours fixed per layer: the thesis' red for the NACp reference, blue for the latency one.
pub const NACP_COLOUR: RGBColor = RGBColor(220, 30, 30);
/// Latency reference colour.
pub const LATENCY_COLOUR: RGBColor = RGBColor(30, 80, 220);
/// ADS-B report colour.
pub const ADSB_COLOUR: RGBColor = RGBColor(120, 120, 120);

/// The sharpest turn with ADS-B data: (aircraft key, turn start, turn end) in truth time.
pub fn pick_turn(truth: &Truth, refs: &[ReferenceTrajectory]) -> Option<(TrackKey, f64, f64)> {
    let mut best: Option<(f64, TrackKey, f64, f64)> = None;
    for r in refs
        .iter()
        .filter(|r| r.model == ErrorModel::Latency && !r.smoothed && r.latency_s != 0.0)
    {
        let Some(t) = truth_target(truth, &r.key) else {
            continue;
        };
        let (t0, t1) = (
            r.points.first().map_or(0.0, |p| p.t_s),
            r.points.last().map_or(0.0, |p| p.t_s),
        );
        for p in &t.trajectory.pieces {
            if p.omega_rad_s == 0.0 || p.t0_s < t0 + 30.0 || p.t1_s > t1 - 30.0 {
                continue;
            }
            // sharpness × |UL|: where the models differ most
            let score = p.omega_rad_s.abs() * r.latency_s.abs() * (p.t1_s - p.t0_s).min(60.0);
            if best.is_none_or(|b| score > b.0) {
                best = Some((score, r.key, p.t0_s, p.t1_s));
            }
        }
    }
    best.map(|(_, k, a, b)| (k, a, b))
}

/// Picks, while the references stream by, the piece a turn close-up should show (the same
/// score as [`pick_turn`]), and keeps only what that piece's plots need: its reference
/// trajectories and its ADS-B reports. Memory: the ADS-B reports of the pieces that are
/// waiting for their references, and one piece's data.
#[derive(Debug)]
pub struct PlotPicker<'a> {
    truth: &'a Truth,
    pending: std::collections::HashMap<(TrackKey, u64, u32), Vec<Report>>,
    recent: std::collections::VecDeque<ReferenceTrajectory>,
    best: Option<(f64, (TrackKey, u64, u32))>,
    refs: Vec<ReferenceTrajectory>,
    adsb: Vec<Report>,
}

impl<'a> PlotPicker<'a> {
    /// A picker against `truth`.
    pub fn new(truth: &'a Truth) -> Self {
        PlotPicker {
            truth,
            pending: Default::default(),
            recent: Default::default(),
            best: None,
            refs: Vec::new(),
            adsb: Vec::new(),
        }
    }

    /// A track piece was handed on (its references come later).
    pub fn on_piece(&mut self, p: &crate::stream::TrackPiece) {
        self.pending.insert(
            (p.key, p.instance, p.index),
            p.reports
                .iter()
                .filter(|r| !r.is_radar())
                .copied()
                .collect(),
        );
    }

    /// A reference trajectory came out.
    pub fn on_reference(&mut self, r: &ReferenceTrajectory) {
        let id = (r.key, r.instance, r.piece);
        if r.model == ErrorModel::Latency && !r.smoothed && r.latency_s != 0.0 {
            let score = pick_turn(self.truth, std::slice::from_ref(r)).map(|(_, a, b)| {
                let omega = truth_target(self.truth, &r.key)
                    .and_then(|t| {
                        t.trajectory
                            .pieces
                            .iter()
                            .find(|p| p.t0_s == a && p.t1_s == b)
                            .map(|p| p.omega_rad_s.abs())
                    })
                    .unwrap_or(0.0);
                omega * r.latency_s.abs() * (b - a).min(60.0)
            });
            if let Some(score) = score
                && self.best.is_none_or(|b| score > b.0)
            {
                self.best = Some((score, id));
                self.refs = self
                    .recent
                    .iter()
                    .filter(|x| (x.key, x.instance, x.piece) == id)
                    .cloned()
                    .collect();
                self.adsb = self.pending.get(&id).cloned().unwrap_or_default();
            }
        }
        if self.best.is_some_and(|b| b.1 == id) {
            self.refs.push(r.clone());
        }
        self.recent.push_back(r.clone());
        while self.recent.len() > 4 {
            self.recent.pop_front();
        }
        if r.model == ErrorModel::Latency && r.smoothed {
            self.pending.remove(&id);
        }
    }

    /// The picked piece's references and ADS-B reports.
    pub fn picked(&self) -> (&[ReferenceTrajectory], &[Report]) {
        (&self.refs, &self.adsb)
    }
}

/// Draws the turn close-up.
#[allow(clippy::too_many_arguments)]
pub fn turn_closeup(
    path: &Path,
    truth: &Truth,
    plane: &SystemPlane,
    refs: &[ReferenceTrajectory],
    adsb: &[Report],
    key: TrackKey,
    turn: (f64, f64),
) -> Result<(), PlotError> {
    let e = err(path);
    let tt = truth_target(truth, &key).ok_or_else(|| e("no truth for the aircraft".into()))?;
    let dt = truth.mean_radar_time_offset_s();
    let tplane = truth.plane();
    let (a, b) = (turn.0 - 40.0, turn.1 + 40.0);
    let to_plane = |p: &crate::geo::PlanePoint| {
        if tplane.reference == plane.reference {
            *p
        } else {
            plane.project(&tplane.unproject(p, 0.0))
        }
    };
    let truth_pts: Vec<(f64, f64)> = (0..=400)
        .filter_map(|i| {
            let t = a + (b - a) * f64::from(i) / 400.0;
            tt.trajectory.state(t).map(|s| {
                let p = to_plane(&s.position);
                (p.x_m / 1e3, p.y_m / 1e3)
            })
        })
        .collect();
    let sel = |m: ErrorModel, smoothed: bool| -> Vec<(f64, f64)> {
        refs.iter()
            .filter(|r| r.key == key && r.model == m && r.smoothed == smoothed)
            .flat_map(|r| r.points.iter())
            .filter(|p| p.t_s - dt >= a && p.t_s - dt <= b)
            .map(|p| (p.x_m / 1e3, p.y_m / 1e3))
            .collect()
    };
    let (nacp, lat) = (
        sel(ErrorModel::Nacp, false),
        sel(ErrorModel::Latency, false),
    );
    let (nacp_s, lat_s) = (sel(ErrorModel::Nacp, true), sel(ErrorModel::Latency, true));
    let raw: Vec<(f64, f64)> = adsb
        .iter()
        .filter(|r| r.t_s >= a && r.t_s <= b)
        .map(|r| (r.position.x_m / 1e3, r.position.y_m / 1e3))
        .collect();
    let all: Vec<&(f64, f64)> = truth_pts.iter().chain(&nacp).chain(&lat).collect();
    if all.is_empty() {
        return Err(e("nothing to draw".into()));
    }
    let (x0, x1, y0, y1) = all.iter().fold(
        (f64::MAX, f64::MIN, f64::MAX, f64::MIN),
        |(a, b, c, d), p| (a.min(p.0), b.max(p.0), c.min(p.1), d.max(p.1)),
    );
    let span = (x1 - x0).max(y1 - y0) * 1.08;
    let overview = ((x0 + x1) / 2.0, (y0 + y1) / 2.0, span / 2.0);
    // the close-up: 1.2 km around the truth a few seconds into the turn
    let entry = tt
        .trajectory
        .state(turn.0 + 6.0)
        .map(|s| to_plane(&s.position))
        .ok_or_else(|| e("turn outside the truth".into()))?;
    let close = (entry.x_m / 1e3, entry.y_m / 1e3, 0.6);
    let ul_ms = refs
        .iter()
        .find(|r| r.key == key && r.model == ErrorModel::Latency)
        .map_or(0.0, |r| r.latency_s * 1e3);
    let size = (1800, 900);
    render(path, size, |root| {
        let root = root
        .titled(&format!("Turn of {key}: reference trajectories with the NACp (red) and latency (blue) ADS-B models — UL {ul_ms:.0} ms"), ("sans-serif", 26))
        .map_err(|x| e(x.to_string()))?;
        let (left, right) = root.split_horizontally(900);
        for (area, (cx, cy, half), caption) in [
            (left, overview, "the turn"),
            (
                right,
                close,
                "close-up at the turn entry: × truth, ▲ references at the same instants, 1 s apart",
            ),
        ] {
            let mut chart = ChartBuilder::on(&area)
                .caption(caption, ("sans-serif", 20))
                .margin(15)
                .x_label_area_size(45)
                .y_label_area_size(60)
                .build_cartesian_2d((cx - half)..(cx + half), (cy - half)..(cy + half))
                .map_err(|x| e(x.to_string()))?;
            chart
                .configure_mesh()
                .x_desc("x east (km, system plane)")
                .y_desc("y north (km)")
                .draw()
                .map_err(|x| e(x.to_string()))?;
            let inside = |p: &(f64, f64)| (p.0 - cx).abs() <= half && (p.1 - cy).abs() <= half;
            chart
                .draw_series(
                    raw.iter()
                        .filter(|p| inside(p))
                        .map(|p| Circle::new(*p, 4, ADSB_COLOUR.filled())),
                )
                .map_err(|x| e(x.to_string()))?
                .label("ADS-B reports (as received)")
                .legend(|(x, y)| Circle::new((x + 10, y), 4, ADSB_COLOUR.filled()));
            type Layer<'a> = (&'a Vec<(f64, f64)>, ShapeStyle, &'a str);
            let lines: [Layer; 5] = [
                (&truth_pts, BLACK.stroke_width(2), "truth"),
                (
                    &nacp,
                    NACP_COLOUR.stroke_width(3),
                    "reference, NACp model (filter)",
                ),
                (
                    &lat,
                    LATENCY_COLOUR.stroke_width(3),
                    "reference, latency model (filter)",
                ),
                (
                    &nacp_s,
                    NACP_COLOUR.mix(0.5).stroke_width(1),
                    "NACp model, RTS smoother",
                ),
                (
                    &lat_s,
                    LATENCY_COLOUR.mix(0.5).stroke_width(1),
                    "latency model, RTS smoother",
                ),
            ];
            for (pts, style, label) in lines {
                chart
                    .draw_series(LineSeries::new(
                        pts.iter().copied().filter(|p| inside(p)),
                        style,
                    ))
                    .map_err(|x| e(x.to_string()))?
                    .label(label)
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
            }
            // positions at the same instants (every second): the along-track lag shows as a gap
            // between a reference's marker and the truth's
            if half <= close.2 * 2.0 {
                let at = |pts: &[(f64, f64, f64)], t: f64| -> Option<(f64, f64)> {
                    let i = pts.partition_point(|p| p.0 < t);
                    let (a, b) = (pts.get(i.checked_sub(1)?)?, pts.get(i)?);
                    let f = (t - a.0) / (b.0 - a.0).max(1e-9);
                    Some((a.1 + f * (b.1 - a.1), a.2 + f * (b.2 - a.2)))
                };
                let timed = |m: ErrorModel| -> Vec<(f64, f64, f64)> {
                    refs.iter()
                        .filter(|r| r.key == key && r.model == m && !r.smoothed)
                        .flat_map(|r| r.points.iter())
                        .map(|p| (p.t_s - dt, p.x_m / 1e3, p.y_m / 1e3))
                        .collect()
                };
                let (tn, tl) = (timed(ErrorModel::Nacp), timed(ErrorModel::Latency));
                let mut t = (turn.0 - 30.0).floor();
                while t <= turn.1 + 30.0 {
                    if let Some(s) = tt.trajectory.state(t) {
                        let p = to_plane(&s.position);
                        let tp = (p.x_m / 1e3, p.y_m / 1e3);
                        if inside(&tp) {
                            chart
                                .draw_series(std::iter::once(Cross::new(
                                    tp,
                                    7,
                                    BLACK.stroke_width(2),
                                )))
                                .map_err(|x| e(x.to_string()))?;
                            for (pts, colour) in [(&tn, NACP_COLOUR), (&tl, LATENCY_COLOUR)] {
                                if let Some(q) = at(pts, t) {
                                    chart
                                        .draw_series(std::iter::once(TriangleMarker::new(
                                            q,
                                            8,
                                            colour.filled(),
                                        )))
                                        .map_err(|x| e(x.to_string()))?;
                                    chart
                                        .draw_series(std::iter::once(PathElement::new(
                                            vec![tp, q],
                                            colour.mix(0.6).stroke_width(1),
                                        )))
                                        .map_err(|x| e(x.to_string()))?;
                                }
                            }
                        }
                    }
                    t += 1.0;
                }
            }
            if half > close.2 * 2.0 {
                let (a, b, h) = close;
                chart
                    .draw_series(std::iter::once(Rectangle::new(
                        [(a - h, b - h), (a + h, b + h)],
                        BLACK.stroke_width(1),
                    )))
                    .map_err(|x| e(x.to_string()))?;
            }
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .position(SeriesLabelPosition::UpperLeft)
                .draw()
                .map_err(|x| e(x.to_string()))?;
        }
        Ok(())
    })
}

/// Draws UL estimates against truth, with ±σ bars.
pub fn latency_vs_truth(path: &Path, rows: &[AircraftLatency]) -> Result<(), PlotError> {
    let e = err(path);
    let pts: Vec<(f64, f64, f64)> = rows
        .iter()
        .filter_map(|r| {
            r.truth_s
                .map(|t| (t * 1e3, r.latency_s * 1e3, r.sigma_s * 1e3))
        })
        .collect();
    if pts.is_empty() {
        return Err(e("no UL with truth".into()));
    }
    let lo = pts
        .iter()
        .map(|p| p.0.min(p.1 - p.2))
        .fold(f64::MAX, f64::min)
        - 20.0;
    let hi = pts
        .iter()
        .map(|p| p.0.max(p.1 + p.2))
        .fold(f64::MIN, f64::max)
        + 20.0;
    let rms = (pts.iter().map(|p| (p.1 - p.0).powi(2)).sum::<f64>() / pts.len() as f64).sqrt();
    let size = (900, 850);
    render(path, size, |root| {
        let mut chart = ChartBuilder::on(root)
        .caption(format!("Uncompensated latency per aircraft: estimate vs truth (RMS error {rms:.1} ms, {} aircraft)", pts.len()), ("sans-serif", 20))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d(lo..hi, lo..hi)
        .map_err(|x| e(x.to_string()))?;
        chart
            .configure_mesh()
            .x_desc("truth UL (ms, radars' mean clock)")
            .y_desc("estimated UL (ms)")
            .draw()
            .map_err(|x| e(x.to_string()))?;
        chart
            .draw_series(LineSeries::new(vec![(lo, lo), (hi, hi)], BLACK.mix(0.5)))
            .map_err(|x| e(x.to_string()))?;
        chart
            .draw_series(pts.iter().map(|p| {
                ErrorBar::new_vertical(p.0, p.1 - p.2, p.1, p.1 + p.2, LATENCY_COLOUR.filled(), 6)
            }))
            .map_err(|x| e(x.to_string()))?;
        Ok(())
    })
}

/// Draws the along-track error of both references of one aircraft against time.
pub fn error_vs_time(
    path: &Path,
    truth: &Truth,
    plane: &SystemPlane,
    refs: &[ReferenceTrajectory],
    key: TrackKey,
) -> Result<(), PlotError> {
    let e = err(path);
    let tt = truth_target(truth, &key).ok_or_else(|| e("no truth".into()))?;
    let dt = truth.mean_radar_time_offset_s();
    let tplane = truth.plane();
    let series = |m: ErrorModel| -> Vec<(f64, f64)> {
        refs.iter()
            .filter(|r| r.key == key && r.model == m && !r.smoothed)
            .flat_map(|r| r.points.iter())
            .filter_map(|p| {
                let st = tt.trajectory.state(p.t_s - dt)?;
                let tp = if tplane.reference == plane.reference {
                    st.position
                } else {
                    plane.project(&tplane.unproject(&st.position, 0.0))
                };
                let (along, _) = crate::estimate::cv::to_along_cross(
                    st.track_rad,
                    p.x_m - tp.x_m,
                    p.y_m - tp.y_m,
                );
                Some((p.t_s, along))
            })
            .collect()
    };
    let (n, l) = (series(ErrorModel::Nacp), series(ErrorModel::Latency));
    let all: Vec<&(f64, f64)> = n.iter().chain(&l).collect();
    if all.is_empty() {
        return Err(e("nothing to draw".into()));
    }
    let (t0, t1) = all
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), p| (a.min(p.0), b.max(p.0)));
    let ymax = all
        .iter()
        .map(|p| p.1.abs())
        .fold(0.0f64, f64::max)
        .clamp(10.0, 400.0)
        * 1.1;
    let size = (1200, 600);
    render(path, size, |root| {
        let mut chart = ChartBuilder::on(root)
        .caption(format!("Along-track error of the references of {key} (negative: behind the aircraft; shaded: turns)"), ("sans-serif", 20))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d(t0..t1, -ymax..ymax)
        .map_err(|x| e(x.to_string()))?;
        chart
            .configure_mesh()
            .x_desc("time (s since midnight UTC)")
            .y_desc("along-track error (m)")
            .draw()
            .map_err(|x| e(x.to_string()))?;
        for p in tt.trajectory.pieces.iter().filter(|p| p.omega_rad_s != 0.0) {
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(p.t0_s + dt, -ymax), (p.t1_s + dt, ymax)],
                    RGBColor(240, 220, 120).mix(0.4).filled(),
                )))
                .map_err(|x| e(x.to_string()))?;
        }
        for (points, colour, label) in [
            (&n, NACP_COLOUR, "NACp model"),
            (&l, LATENCY_COLOUR, "latency model"),
        ] {
            chart
                .draw_series(LineSeries::new(
                    points.iter().copied(),
                    colour.stroke_width(2),
                ))
                .map_err(|x| e(x.to_string()))?
                .label(label)
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
                });
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()
            .map_err(|x| e(x.to_string()))?;
        Ok(())
    })
}

/// Writes the three plots into `dir`; returns the files written.
pub fn write_all(
    dir: &Path,
    truth: &Truth,
    plane: &SystemPlane,
    refs: &[ReferenceTrajectory],
    reports: &[Report],
    rows: &[AircraftLatency],
) -> Result<Vec<PathBuf>, PlotError> {
    std::fs::create_dir_all(dir).map_err(|x| err(dir)(x.to_string()))?;
    let mut out = Vec::new();
    if let Some((key, a, b)) = pick_turn(truth, refs) {
        let adsb: Vec<Report> = reports
            .iter()
            .filter(|r| {
                !r.is_radar() && matches!(key, TrackKey::Address(x) if r.address == Some(x))
            })
            .copied()
            .collect();
        let p = dir.join("turn_closeup.png");
        turn_closeup(&p, truth, plane, refs, &adsb, key, (a, b))?;
        out.push(p);
        let p = dir.join("along_track_error.png");
        error_vs_time(&p, truth, plane, refs, key)?;
        out.push(p);
    }
    if rows.iter().any(|r| r.truth_s.is_some()) {
        let p = dir.join("latency_vs_truth.png");
        latency_vs_truth(&p, rows)?;
        out.push(p);
    }
    Ok(out)
}
