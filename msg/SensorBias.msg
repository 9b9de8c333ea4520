# The sensor biases of every radar, combined over trajectories. Latched (transient local).
std_msgs/Header header
# How the biases were estimated: "information", "thesis" or "joint" (Combine in the core).
string method
# Time offsets have zero mean over the radars: only differences are observable.
string convention
RadarBias[] radars
# Covariance of every term of every radar (6 per radar, in the order of `radars`), row-major:
# quantities that rest on several radars' biases (an aircraft's UL) take their uncertainty
# from it.
float64[] covariance
uint32 trajectories
# Sequence number of the last Segment event taken into account: a subscriber that processes
# the events itself uses the biases of each event's own version.
uint64 version
# Whether a section was added with this version (else only the version moved on).
bool changed
# True once the input has ended and every trajectory is in.
bool final
