# The radar biases estimated over one straight section (one trajectory).
std_msgs/Header header
string target
uint32 segment
float64 start_s
float64 end_s
# Radars ("SAC/SIC") in block order: six terms each, then ADS-B sensors with their terms.
string[] radars
string[] adsb
# Name of each estimate, "20/1:range_bias_m", ...; values in SI units.
string[] terms
float64[] estimate
# Covariance of the estimates, row-major.
float64[] covariance
float64[] prior_sigma
float64[2] velocity_mps
uint32 used
uint32 gated
