# The radar plots of one ASTERIX datagram (one radar, one sector), published by
# asterix_ingest on /surveillance/radar/plot_arrays when its publish_arrays is set: one
# DDS sample for the datagram instead of one per plot, for high rates.
# Header: the datagram's receive time (else its latest record time) and the system plane.
std_msgs/Header header
# Index of this array on its topic (from 0), as topic_sequence is of a report.
uint64 sequence

RadarPlot[] plots
