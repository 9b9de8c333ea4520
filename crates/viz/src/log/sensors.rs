//! Sensor positions: radars and ADS-B stations on the map and the plane (static).

use re_sdk_types::archetypes::{GeoPoints, Points2D};
use re_sdk_types::components::{Color, Radius};
use survfuse_core::sensors::Sensors;

use crate::error::{VizError, rr};
use crate::logger::Logger;
use crate::paths;
use crate::style::plane_km;

impl Logger {
    /// Sensor positions (static).
    pub fn sensors(&mut self, sensors: &Sensors) -> Result<(), VizError> {
        for s in sensors.iter() {
            let id = s.id();
            let kind = match s.kind {
                survfuse_core::sensors::SensorKind::Radar => "radar",
                _ => "adsb_station",
            };
            let name = format!("{kind}/{}", paths::sensor_key(id.sac, id.sic));
            let label = s
                .name
                .clone()
                .unwrap_or_else(|| format!("{}/{}", id.sac, id.sic));
            self.sensor(&name, s.lat_deg, s.lon_deg, &label)?;
        }
        Ok(())
    }

    /// A sensor's position (static), labelled on the plane.
    pub(crate) fn sensor(
        &mut self,
        name: &str,
        lat: f64,
        lon: f64,
        label: &str,
    ) -> Result<(), VizError> {
        let pp = self
            .o
            .plane
            .project(&survfuse_core::geo::Geodetic::from_degrees(lat, lon, 0.0));
        let c = Color::from_rgb(230, 0, 200);
        self.w
            .rec
            .log_static(
                paths::world(&format!("{name}/position")),
                &GeoPoints::from_lat_lon([(lat, lon)])
                    .with_colors([c])
                    .with_radii([Radius::new_ui_points(6.0)]),
            )
            .map_err(rr)?;
        self.w
            .rec
            .log_static(
                paths::plane(&format!("{name}/position")),
                &Points2D::new([plane_km(pp.x_m, pp.y_m)])
                    .with_colors([c])
                    .with_radii([Radius::new_ui_points(6.0)])
                    .with_labels([label]),
            )
            .map_err(rr)?;
        Ok(())
    }
}
