# Tuned defaults of the classical followers for the differential-drive robot
# (wheel base 0.30 m, max_speed 1.0 m/s, max yaw rate 3.0 rad/s).
# Each section overrides the controller's Params dataclass; units as documented there.
stop_turn_go:
  cruise_speed: 0.5        # [m/s]
  turn_speed: 1.5          # [rad/s]
pid:
  cruise_speed: 0.6        # [m/s]
  lookahead: 0.6           # [m]
  kp: 2.0                  # [1/s]
steering:
  cruise_speed: 0.6        # [m/s]
  radius: 0.06             # [m]
pure_pursuit:
  cruise_speed: 0.6        # [m/s]
  min_lookahead: 0.3       # [m]
  max_lookahead: 0.9       # [m]
stanley:
  cruise_speed: 0.6        # [m/s]
  k: 1.5                   # [1/s]
  front_distance: 0.3      # [m] virtual front point
