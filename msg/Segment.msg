# What track_association hands on, in the order it happened: a straight, constant-velocity,
# constant-level section of one target as it closes (kind "straight", the material of the
# bias estimators), or a piece of a target's track (kind "piece", for the reference
# trajectories: a track is handed on in pieces of up to ten minutes as it goes, the last
# when the track ends).
std_msgs/Header header
# Event number: every downstream node takes the events in this order.
uint64 sequence
# "3C65A1" (Mode S address) or "A1234#0" (Mode 3/A code and track number).
string target
string kind
# Which track of this target (a target seen again after its track closed gets a new one).
uint64 track_instance
uint32 index
float64 start_s
float64 end_s
# Piece: whether it is the track's last.
bool last
# SAC/SIC ("20/1") of the radars that see a straight section.
string[] radars
# Every radar's noise with this event included.
RadarNoise[] noise
RadarPlot[] plots
AdsbReport[] adsb
