# One radar's noise as estimated from its plots (neighbour residuals in straight sections).
uint8 sac
uint8 sic
float64 sigma_range_m
float64 sigma_azimuth_rad
float64 sigma_height_m
# Residuals the estimate rests on.
uint64 samples
