# Traffic in the shape drone stacks consume: one aircraft's latest latency-corrected ADS-B
# report (standard_outputs). The fields are those of mavros_msgs/ADSBVehicle (MAVLink's
# ADSB_VEHICLE), in its order and with its types, so that standard_outputs with
# traffic_type:=mavros publishes these same bytes under that type name for MAVROS.
# header.stamp: the report's time of applicability (UTC); header.frame_id: the system plane.

# altitude_type
uint8 ALT_PRESSURE_QNH = 0
uint8 ALT_GEOMETRIC = 1
# emitter_type: survfuse does not decode the emitter category, so always EMITTER_NO_INFO
uint8 EMITTER_NO_INFO = 0
# flags: which fields hold data (MAVLink ADSB_FLAGS)
uint16 FLAG_VALID_COORDS = 1
uint16 FLAG_VALID_ALTITUDE = 2
uint16 FLAG_VALID_HEADING = 4
uint16 FLAG_VALID_VELOCITY = 8
uint16 FLAG_VALID_CALLSIGN = 16
uint16 FLAG_VALID_SQUAWK = 32
uint16 FLAG_SIMULATED = 64
uint16 FLAG_VERTICAL_VELOCITY_VALID = 128

std_msgs/Header header

# Mode S (ICAO 24-bit) address
uint32 icao_address
string callsign

# WGS-84, degrees
float64 latitude
float64 longitude
# Height of the report, m (geometric by default: see altitude_type)
float32 altitude

# Track angle, degrees clockwise from north [0, 360)
float32 heading
# Ground speed, m/s
float32 hor_velocity
# Vertical rate, m/s, up positive (from the heights of successive reports)
float32 ver_velocity

uint8 altitude_type
uint8 emitter_type

# Time since the report was received (ingest's receive time to this message)
builtin_interfaces/Duration tslc
uint16 flags
# Mode 3/A code, its four octal digits written as a decimal number (7000 for 7000)
uint16 squawk
