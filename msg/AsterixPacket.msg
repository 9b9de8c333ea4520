# One raw ASTERIX datagram (one or more data blocks), as received.
# header.stamp: receive time (UTC); header.frame_id: empty.
std_msgs/Header header
# Where it came from: a file name, "udp://127.0.0.1:8601", a pcap's source address.
string source
# Index of the datagram in its source.
uint64 sequence
# The ASTERIX bytes.
uint8[] data
