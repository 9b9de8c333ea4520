# The thesis' setting (chapter 4): two Mode S radars about 215 km apart, one ADS-B ground
# station about 190 km and 100 km from them, en-route traffic over an hour with trajectories
# of 260-280 km and sharp and gentle turns, all in the common coverage.
name: thesis
description: Two Mode S radars 215 km apart and one ADS-B station (190 and 107 km from them); 48 aircraft over one hour.
seed: 20210615
date: "2026-03-02"
start_time_of_day_s: 28800.0
duration_s: 3600.0
system_reference: {lat_deg: 44.5, lon_deg: 5.0}
radars:
  - name: R1
    sac: 20
    sic: 1
    lat_deg: 44.49200
    lon_deg: 3.64846
    height_m: 620.0
    rotation_period_s: 4.8
    initial_azimuth_deg: 0.0
    max_range_m: 463000.0
    # the thesis' radars see up to the zenith (no cone of silence); no trajectory here
    # passes steeper than 70 degrees over them, so every plot is placeable
    max_elevation_deg: 90.0
    detection_probability: 0.98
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
    max_range_m: 463000.0
    max_elevation_deg: 90.0
    detection_probability: 0.97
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
    detection_probability: 0.98
    udp_port: 8611
adsb:
  period_min_s: 0.5
  period_max_s: 1.0
  period_jitter_s: 0.05
  gnss_sigma_m: 3.0
  gnss_correlation_s: 0.0
  ground_speed_sigma_mps: 0.5
  track_sigma_deg: 0.3
  transmission_delay_s: 0.1
traffic:
  random:
    count: 48
    centre: {x_m: 0.0, y_m: 10000.0}
    radius_m: 150000.0
    length_min_m: 260000.0
    length_max_m: 280000.0
    speed_min_mps: 200.0
    speed_max_mps: 250.0
    flight_level_min: 300.0
    flight_level_max: 390.0
    turns_min: 1
    turns_max: 2
    sharp_fraction: 0.5
    sharp_rate_deg_s: 3.0
    sharp_angle_min_deg: 60.0
    sharp_angle_max_deg: 120.0
    gentle_rate_min_deg_s: 0.5
    gentle_rate_max_deg_s: 1.0
    gentle_angle_min_deg: 15.0
    gentle_angle_max_deg: 45.0
    straight_min_s: 180.0
    without_adsb_fraction: 0.08
    mode_ac_only_fraction: 0.04
    latency_min_s: -0.2
    latency_max_s: 0.4
    nacp_values: [7, 8, 9, 10]
    i130_fraction: 0.25
