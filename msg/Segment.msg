# One target's reports over a section: a straight, constant-velocity, constant-level section
# (kind "straight", the material of the bias estimators) or the whole track (kind "track",
# for the reference trajectories).
std_msgs/Header header
# "3C65A1" (Mode S address) or "A1234#0" (Mode 3/A code and track number).
string target
string kind
uint32 index
float64 start_s
float64 end_s
# SAC/SIC ("20/1") of the radars that see a straight section.
string[] radars
RadarPlot[] plots
AdsbReport[] adsb
