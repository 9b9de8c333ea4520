# A radar target report (ASTERIX CAT048) in the system plane.
# header.stamp: the report time on the radar's clock (UTC); header.frame_id: the system plane,
# "sterea:LAT,LON" (its reference point in degrees).
std_msgs/Header header
# Order of the report among every report ingest published (plots and ADS-B reports share
# the count), and its index on this topic: together they let a subscriber of both topics
# put the two streams back into ingest's order.
uint64 sequence
uint64 topic_sequence
# Host wall-clock time at which ingest received the datagram the report came in.
builtin_interfaces/Time received
uint8 sac
uint8 sic
# Mode S address (24 bits); valid if has_target_address.
uint32 target_address
bool has_target_address
# Mode 3/A code (12 bits, octal digits ABCD); valid if has_mode_3a.
uint16 mode_3a
bool has_mode_3a
# Aircraft identification, trailing spaces removed; empty if none.
string callsign
# Report time on the radar's clock, seconds since midnight of the recording date.
float64 time_s
# Position in the system plane (x east, y north) from the measurement as reported.
float64 x_m
float64 y_m
# Height used: Mode C pressure altitude plus the configured offset.
float64 height_m
# Measured slant range and azimuth (from north, clockwise).
float64 range_m
float64 azimuth_rad
# Jacobians of the plane position: d(x, y)/d(range), d(x, y)/d(azimuth) [m/rad], d(x, y)/d(height).
float64[2] d_range
float64[2] d_azimuth_m
float64[2] d_height
# Mode S EHS (BDS 5,0 in I048/250, the aircraft's track and turn report as its register held
# it, up to about 1.5 s old): ground speed [m/s] and true track [rad from true north,
# clockwise], valid if has_ground_vector; track angle rate [rad/s, clockwise positive], valid
# if has_track_angle_rate.
bool has_ground_vector
float64 ground_speed_mps
float64 track_angle_rad
bool has_track_angle_rate
float64 track_angle_rate_rad_s
