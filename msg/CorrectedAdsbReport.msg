# An ADS-B report moved forward by v·UL of its aircraft (adsb_latency_corrector), with the new
# error model's covariance, published as each report arrives.
# header.stamp: time of applicability (UTC); header.frame_id: the system plane, "sterea:LAT,LON".
std_msgs/Header header
uint64 sequence
# Index of this message on its topic (from 0), so that a subscriber can merge the two
# corrected topics back into ingest's order (sequence) and knows what it missed.
uint64 topic_sequence
uint8 sac
uint8 sic
uint32 target_address
# Mode 3/A code (when the report has one) and identification, as reported.
uint16 mode_3a
bool has_mode_3a
string callsign
float64 time_s
float64 x_m
float64 y_m
float64 height_m
float64 latitude_deg
float64 longitude_deg
# The report's ground vector (I160), as reported: speed, m/s, and track angle, rad clockwise
# from north.
float64 ground_speed_mps
float64 track_rad
bool has_ground_vector
# Covariance in the plane, m² (xx, xy, yx, yy): the new (latency) model with its aircraft's
# UL, or the NACp model when no UL is known yet.
float64[4] covariance_m2
# "latency" or "nacp": the error model of the covariance.
string model
# UL applied and its σ, s (0 when none).
float64 latency_s
float64 latency_sigma_s
# False: no UL known yet for this aircraft; the report is passed through unchanged.
bool corrected
# Host wall-clock times: ingest received the datagram; the corrector published this.
builtin_interfaces/Time received
builtin_interfaces/Time published
