# A reference trajectory of one piece of an aircraft's track with one ADS-B error model.
std_msgs/Header header
string target
# "nacp" (current model) or "latency" (new model).
string model
# RTS-smoothed, else the 4-state filter (the thesis' baseline).
bool smoothed
float64 latency_s
# Which track of the target, and the piece within it.
uint64 track_instance
uint32 piece
# Whether it is the track's last piece.
bool last
ReferencePoint[] points
