# One aircraft's ADS-B uncompensated latency (UL > 0: the reported position lies behind the
# aircraft), relative to the radars' mean clock.
std_msgs/Header header
string target
uint32 target_address
bool has_target_address
string callsign
float64 latency_s
float64 sigma_s
uint32 pieces
float64 coverage_s
bool final
