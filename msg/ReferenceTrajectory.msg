# A reference trajectory of one aircraft with one ADS-B error model.
std_msgs/Header header
string target
# "nacp" (current model) or "latency" (new model).
string model
# RTS-smoothed, else the 4-state filter (the thesis' baseline).
bool smoothed
float64 latency_s
ReferencePoint[] points
bool final
