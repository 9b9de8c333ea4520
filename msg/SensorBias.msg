# The sensor biases of every radar, combined over trajectories. Latched (transient local).
std_msgs/Header header
# How trajectories were combined: "information" or "thesis_weighted_mean".
string method
# Time offsets have zero mean over the radars: only differences are observable.
string convention
RadarBias[] radars
uint32 trajectories
# True once the input has ended and every trajectory is in.
bool final
