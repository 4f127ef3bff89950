# Tuned defaults of the classical followers for the tricycle_rear vehicle.
# Each section overrides the controller's Params dataclass; units as documented there.
# (stop_turn_go does not apply: this vehicle cannot turn on the spot.)
pid:
  cruise_speed: 0.6        # [m/s]
  lookahead: 0.6           # [m]
  kp: 2.0                  # [1/s]
steering:
  cruise_speed: 0.6        # [m/s]
  radius: 0.06             # [m]
pure_pursuit:
  cruise_speed: 0.6        # [m/s]
  min_lookahead: 0.4       # [m]
  max_lookahead: 1.0       # [m]
stanley:
  cruise_speed: 0.6        # [m/s]
  k: 1.5                   # [1/s]
