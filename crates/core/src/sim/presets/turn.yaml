# One aircraft, one sharp turn: the picture of the thesis' chapter 4 (the NACp reference
# lags in the turn, the latency reference follows it), with a large uncompensated latency.
# Forty radar-only aircraft (no ADS-B) fly around it so that the radars' biases can be
# estimated, as the thesis did from 25 trajectories; they have no ADS-B, so the latency
# results concern the one aircraft alone.
name: turn
description: One ADS-B aircraft with a 90 degree standard-rate turn and 0.35 s of uncompensated latency, plus 40 radar-only aircraft for the radar biases.
seed: 3
date: "2026-03-02"
start_time_of_day_s: 36000.0
duration_s: 700.0
system_reference: {lat_deg: 44.5, lon_deg: 5.0}
radars:
  - name: R1
    sac: 20
    sic: 1
    lat_deg: 44.49200
    lon_deg: 3.64846
    height_m: 620.0
    rotation_period_s: 4.8
    sigma_range_m: 40.0
    sigma_azimuth_deg: 0.04
    range_bias_m: 60.0
    range_gain: 8.0e-5
    azimuth_bias_deg: 0.08
    eccentricity_sin_deg: 0.02
    eccentricity_cos_deg: -0.015
    time_offset_s: 0.12
    udp_port: 8601
  - name: R2
    sac: 20
    sic: 2
    lat_deg: 44.49200
    lon_deg: 6.35154
    height_m: 1210.0
    rotation_period_s: 8.0
    initial_azimuth_deg: 137.0
    sigma_range_m: 60.0
    sigma_azimuth_deg: 0.06
    range_bias_m: -35.0
    range_gain: -5.0e-5
    azimuth_bias_deg: -0.05
    eccentricity_sin_deg: -0.01
    eccentricity_cos_deg: 0.025
    time_offset_s: -0.06
    udp_port: 8602
adsb_stations:
  - name: A1
    sac: 20
    sic: 101
    lat_deg: 45.29285
    lon_deg: 5.77377
    height_m: 900.0
    max_range_m: 450000.0
    udp_port: 8611
traffic:
  aircraft:
    - address: "3C65A1"
      callsign: "DLH4TT"
      mode_3a: "2345"
      latency_s: 0.35
      nacp: 9
      plan:
        start_s: 10.0
        start: {x_m: -90000.0, y_m: -20000.0}
        heading_deg: 70.0
        speed_mps: 230.0
        flight_level: 350.0
        legs:
          - {leg: straight, duration_s: 300.0}
          - {leg: turn, angle_deg: 90.0, rate_deg_s: 3.0}
          - {leg: straight, duration_s: 300.0}
  random:
    count: 40
    centre: {x_m: 0.0, y_m: 10000.0}
    radius_m: 120000.0
    length_min_m: 110000.0
    length_max_m: 130000.0
    speed_min_mps: 200.0
    speed_max_mps: 250.0
    flight_level_min: 300.0
    flight_level_max: 390.0
    turns_min: 1
    turns_max: 1
    sharp_fraction: 0.5
    sharp_rate_deg_s: 3.0
    sharp_angle_min_deg: 60.0
    sharp_angle_max_deg: 120.0
    gentle_rate_min_deg_s: 0.5
    gentle_rate_max_deg_s: 1.0
    gentle_angle_min_deg: 15.0
    gentle_angle_max_deg: 45.0
    straight_min_s: 150.0
    without_adsb_fraction: 1.0
    mode_ac_only_fraction: 0.0
    latency_min_s: 0.0
    latency_max_s: 0.0
    nacp_values: [9]
    i130_fraction: 0.0
