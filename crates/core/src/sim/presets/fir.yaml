# A busy flight information region: ten Mode S radars of mixed rotation periods and two ADS-B
# ground stations over a 300 km disc around the thesis' area, about 1 300 aircraft an hour
# arriving over the whole duration (550-600 airborne at once in a 4 h run; arrivals squeeze into
# a shorter run, 880 at the middle of a 1 h one). For scale measurements:
# `survfuse simulate --scenario fir --duration-s 14400` keeps the traffic density (the aircraft
# count scales with the duration).
name: fir
description: Busy FIR - ten Mode S radars, two ADS-B stations, about 1 300 aircraft an hour (550-600 airborne at once over a 4 h run).
seed: 20261217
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
    detection_probability: 0.97
    sigma_range_m: 40.0
    sigma_azimuth_deg: 0.04
    range_bias_m: 60.0
    range_gain: 8.0e-05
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
    detection_probability: 0.97
    sigma_range_m: 60.0
    sigma_azimuth_deg: 0.06
    range_bias_m: -35.0
    range_gain: -5.0e-05
    azimuth_bias_deg: -0.05
    eccentricity_sin_deg: -0.01
    eccentricity_cos_deg: 0.025
    time_offset_s: -0.06
    udp_port: 8602
  - name: R3
    sac: 20
    sic: 3
    lat_deg: 45.90000
    lon_deg: 5.00000
    height_m: 1480.0
    rotation_period_s: 6.0
    initial_azimuth_deg: 251.0
    max_range_m: 463000.0
    detection_probability: 0.97
    sigma_range_m: 50.0
    sigma_azimuth_deg: 0.05
    range_bias_m: 25.0
    range_gain: 1.2e-04
    azimuth_bias_deg: -0.03
    eccentricity_sin_deg: 0.015
    eccentricity_cos_deg: 0.01
    time_offset_s: 0.03
    udp_port: 8603
  - name: R4
    sac: 20
    sic: 4
    lat_deg: 43.30000
    lon_deg: 5.40000
    height_m: 480.0
    rotation_period_s: 4.0
    initial_azimuth_deg: 33.0
    max_range_m: 463000.0
    detection_probability: 0.97
    sigma_range_m: 45.0
    sigma_azimuth_deg: 0.045
    range_bias_m: -50.0
    range_gain: 6.0e-05
    azimuth_bias_deg: 0.06
    eccentricity_sin_deg: -0.02
    eccentricity_cos_deg: -0.01
    time_offset_s: 0.08
    udp_port: 8604
  - name: R5
    sac: 20
    sic: 5
    lat_deg: 45.75000
    lon_deg: 3.15000
    height_m: 1050.0
    rotation_period_s: 10.0
    initial_azimuth_deg: 300.0
    max_range_m: 463000.0
    detection_probability: 0.97
    sigma_range_m: 70.0
    sigma_azimuth_deg: 0.07
    range_bias_m: 40.0
    range_gain: -9.0e-05
    azimuth_bias_deg: -0.07
    eccentricity_sin_deg: 0.01
    eccentricity_cos_deg: 0.02
    time_offset_s: -0.1
    udp_port: 8605
  - name: R6
    sac: 20
    sic: 6
    lat_deg: 43.60000
    lon_deg: 3.90000
    height_m: 320.0
    rotation_period_s: 5.0
    initial_azimuth_deg: 88.0
    max_range_m: 463000.0
    detection_probability: 0.97
    sigma_range_m: 40.0
    sigma_azimuth_deg: 0.04
    range_bias_m: 15.0
    range_gain: 4.0e-05
    azimuth_bias_deg: 0.04
    eccentricity_sin_deg: 0.025
    eccentricity_cos_deg: 0.0
    time_offset_s: 0.05
    udp_port: 8606
  - name: R7
    sac: 20
    sic: 7
    lat_deg: 46.20000
    lon_deg: 6.10000
    height_m: 1300.0
    rotation_period_s: 12.0
    initial_azimuth_deg: 190.0
    max_range_m: 463000.0
    detection_probability: 0.97
    sigma_range_m: 80.0
    sigma_azimuth_deg: 0.08
    range_bias_m: -20.0
    range_gain: 7.0e-05
    azimuth_bias_deg: -0.02
    eccentricity_sin_deg: -0.015
    eccentricity_cos_deg: -0.02
    time_offset_s: 0.0
    udp_port: 8607
  - name: R8
    sac: 20
    sic: 8
    lat_deg: 43.70000
    lon_deg: 7.20000
    height_m: 900.0
    rotation_period_s: 4.8
    initial_azimuth_deg: 222.0
    max_range_m: 463000.0
    detection_probability: 0.97
    sigma_range_m: 45.0
    sigma_azimuth_deg: 0.05
    range_bias_m: 70.0
    range_gain: -3.0e-05
    azimuth_bias_deg: 0.05
    eccentricity_sin_deg: 0.0
    eccentricity_cos_deg: 0.015
    time_offset_s: -0.04
    udp_port: 8608
  - name: R9
    sac: 20
    sic: 9
    lat_deg: 45.20000
    lon_deg: 7.60000
    height_m: 1700.0
    rotation_period_s: 8.0
    initial_azimuth_deg: 45.0
    max_range_m: 463000.0
    detection_probability: 0.97
    sigma_range_m: 60.0
    sigma_azimuth_deg: 0.06
    range_bias_m: -60.0
    range_gain: 1.0e-04
    azimuth_bias_deg: -0.06
    eccentricity_sin_deg: 0.02
    eccentricity_cos_deg: -0.025
    time_offset_s: 0.1
    udp_port: 8609
  - name: R10
    sac: 20
    sic: 10
    lat_deg: 44.90000
    lon_deg: 4.30000
    height_m: 800.0
    rotation_period_s: 6.0
    initial_azimuth_deg: 160.0
    max_range_m: 463000.0
    detection_probability: 0.97
    sigma_range_m: 50.0
    sigma_azimuth_deg: 0.05
    range_bias_m: 30.0
    range_gain: -6.0e-05
    azimuth_bias_deg: 0.03
    eccentricity_sin_deg: -0.01
    eccentricity_cos_deg: 0.01
    time_offset_s: -0.02
    udp_port: 8610
adsb_stations:
  - name: A1
    sac: 20
    sic: 101
    lat_deg: 45.29285
    lon_deg: 5.77377
    height_m: 900.0
    max_range_m: 450000.0
    detection_probability: 0.98
    udp_port: 8621
  - name: A2
    sac: 20
    sic: 102
    lat_deg: 43.80000
    lon_deg: 4.40000
    height_m: 150.0
    max_range_m: 450000.0
    detection_probability: 0.98
    udp_port: 8622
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
    count: 1300
    centre: {x_m: 0.0, y_m: 0.0}
    radius_m: 300000.0
    length_min_m: 250000.0
    length_max_m: 400000.0
    speed_min_mps: 200.0
    speed_max_mps: 250.0
    flight_level_min: 240.0
    flight_level_max: 410.0
    turns_min: 1
    turns_max: 3
    sharp_fraction: 0.4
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
