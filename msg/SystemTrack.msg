# A system track of the fused air picture (fusion_tracker): one per track and output instant
# (every output period of data time, or on every update).
# header.stamp: the time of the estimate (the output instant), UTC;
# header.frame_id: the system plane, "sterea:LAT,LON".
std_msgs/Header header
# Track number, 1-65535, stable for the track's life (CAT062 I040).
uint16 track_number
# Seconds since midnight of the recording date.
float64 time_s
float64 x_m
float64 y_m
float64 latitude_deg
float64 longitude_deg
float64 vx_mps
float64 vy_mps
# Covariance of (x, y, vx, vy), row-major, SI.
float64[16] covariance
# Turn rate (clockwise positive), rad/s, and the probability of the coordinated-turn model.
float64 turn_rate_rad_s
float64 turn_probability
# Mode of movement: "straight", "right" or "left" (CAT062 I200).
string turn
uint32 target_address
bool has_target_address
uint16 mode_3a
bool has_mode_3a
string callsign
# Last measured height, m, and the flight level it gives (pressure altitude / 100 ft).
float64 height_m
float64 flight_level
bool has_height
float64 vertical_rate_mps
# Contributing sensors: SAC/SIC as "SAC/SIC", age of each one's last update (s), radar or not.
string[] sensors
float64[] sensor_ages_s
bool[] sensor_is_radar
uint64 updates
float64 last_update_s
float64 created_s
# Host wall-clock times: ingest received the report of the last update; this was published.
builtin_interfaces/Time received
builtin_interfaces/Time published
