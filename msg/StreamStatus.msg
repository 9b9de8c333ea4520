# Progress and end of stream of one node.
std_msgs/Header header
string node
# Messages received and published so far, per topic (parallel arrays).
string[] topics_in
uint64[] counts_in
string[] topics_out
uint64[] counts_out
# Host wall-clock times of the first and the last message this node received or published
# (zero before the first); their difference over the counts is the node's throughput.
builtin_interfaces/Time first_activity
builtin_interfaces/Time last_activity
uint64 dropped
uint64 errors
# Fraction of the input done, 0..1; negative if unknown (live input).
float64 progress
# True when the node has published everything it will publish.
bool end_of_stream
string message
