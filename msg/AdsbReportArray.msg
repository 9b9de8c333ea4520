# The ADS-B reports of one ASTERIX datagram, published by asterix_ingest on
# /surveillance/adsb/report_arrays when its publish_arrays is set: one DDS sample for the
# datagram instead of one per report, for high rates.
# Header: the datagram's receive time (else its latest record time) and the system plane.
std_msgs/Header header
# Index of this array on its topic (from 0), as topic_sequence is of a report.
uint64 sequence

AdsbReport[] reports
