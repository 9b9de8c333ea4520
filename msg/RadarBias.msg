# One radar's estimated biases and noise.
uint8 sac
uint8 sic
# range_bias_m, range_gain, azimuth_bias_rad, eccentricity_sin_rad, eccentricity_cos_rad, time_offset_s.
float64[6] estimate
float64[6] sigma
uint32 trajectories
# The radar's noise as estimated from its plots.
float64 sigma_range_m
float64 sigma_azimuth_rad
float64 sigma_height_m
