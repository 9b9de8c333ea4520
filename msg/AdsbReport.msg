# An ADS-B target report (ASTERIX CAT021) in the system plane.
# header.stamp: time of applicability of the position (UTC); header.frame_id: the system plane,
# "sterea:LAT,LON".
std_msgs/Header header
# Order among every report ingest published, and index on this topic (see RadarPlot).
uint64 sequence
uint64 topic_sequence
# Host wall-clock time at which ingest received the datagram the report came in.
builtin_interfaces/Time received
uint8 sac
uint8 sic
uint32 target_address
bool has_target_address
uint16 mode_3a
bool has_mode_3a
string callsign
# Time stamp (I021/071, else 073), seconds since midnight of the recording date.
float64 time_s
float64 x_m
float64 y_m
float64 height_m
float64 latitude_deg
float64 longitude_deg
# NACp (I021/090); valid if has_nacp.
uint8 nacp
bool has_nacp
# LSB of the position item decoded (I021/130: 180/2^23, I021/131: 180/2^30), degrees.
float64 position_lsb_deg
# Airborne ground vector (I021/160); valid if has_ground_vector.
float64 ground_speed_mps
float64 track_rad
bool has_ground_vector
