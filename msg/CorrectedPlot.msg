# A radar plot with its radar's current bias estimate removed (adsb_latency_corrector), published
# as each plot arrives.
# header.stamp: the corrected time (report time minus the radar's time offset), UTC;
# header.frame_id: the system plane, "sterea:LAT,LON".
std_msgs/Header header
uint64 sequence
# Index of this message on its topic (from 0), so that a subscriber can merge the two
# corrected topics back into ingest's order (sequence) and knows what it missed.
uint64 topic_sequence
uint8 sac
uint8 sic
uint32 target_address
bool has_target_address
uint16 mode_3a
bool has_mode_3a
string callsign
# Corrected time, seconds since midnight of the recording date (the radars' mean clock).
float64 time_s
float64 x_m
float64 y_m
float64 height_m
float64 latitude_deg
float64 longitude_deg
# Covariance of the corrected position in the plane, m² (xx, xy, yx, yy): the radar's
# noise and the uncertainty of the bias estimate.
float64[4] covariance_m2
# The terms removed (range_bias_m, range_gain, azimuth_bias_rad, eccentricity_sin_rad,
# eccentricity_cos_rad, time_offset_s) and the SensorBias version they come from; version 0
# with corrected true: the corrector's early biases (the radar has no SensorBias yet; its
# plots against the aircraft's ADS-B tracks, cross track: no time offset).
float64[6] bias
uint64 bias_version
# False: no bias known yet for this radar; the plot is passed through unchanged.
bool corrected
# Mode S EHS (BDS 5,0 in I048/250, the aircraft's track and turn report as its register held
# it, up to about 1.5 s old): ground speed [m/s] and true track [rad from true north,
# clockwise], valid if has_ground_vector; track angle rate [rad/s, clockwise positive], valid
# if has_track_angle_rate.
bool has_ground_vector
float64 ground_speed_mps
float64 track_angle_rad
bool has_track_angle_rate
float64 track_angle_rate_rad_s
# Host wall-clock times: ingest received the datagram; the corrector published this.
builtin_interfaces/Time received
builtin_interfaces/Time published
