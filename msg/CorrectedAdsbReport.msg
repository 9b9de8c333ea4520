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
# UL; before the aircraft has one, the latency model with its provisional UL (learned from
# its radar plots so far, the fleet's UL as the prior) or with the fleet's UL (the mean UL
# of the aircraft that have one, σ their spread), or the NACp model when there is neither
# (or the corrector runs with fleet_prior:=false and provisional_ul:=false).
float64[4] covariance_m2
# "latency", "provisional", "fleet" or "nacp": the error model of the covariance and where
# the UL applied comes from (the provisional UL is also applied after the aircraft's own is
# known while it is the more precise of the two).
string model
# UL applied and its σ, s (0 when none).
float64 latency_s
float64 latency_sigma_s
# True: the aircraft's own UL is known (model "latency", or "provisional" when that is the
# more precise). False: not yet; the report is moved by its provisional UL, by the fleet's,
# or passed through unchanged (model "nacp").
bool corrected
# Host wall-clock times: ingest received the datagram; the corrector published this.
builtin_interfaces/Time received
builtin_interfaces/Time published
