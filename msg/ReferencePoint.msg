# One point of a reference trajectory (time on the radars' mean clock).
float64 time_s
float64 x_m
float64 y_m
float64 vx_mps
float64 vy_mps
float64 sigma_x_m
float64 sigma_y_m
float64 latitude_deg
float64 longitude_deg
