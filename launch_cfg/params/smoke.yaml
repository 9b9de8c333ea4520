# Parameters of every node for the simulator's 'smoke' preset: its system reference point and
# recording date (see `survfuse simulate --scenario smoke --print-scenario`).
/**:
  ros__parameters:
    reference_lat_deg: 44.5
    reference_lon_deg: 5.0
    date: "2026-03-02"
    domain_id: 0
