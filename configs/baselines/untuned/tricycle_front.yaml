# Hand-set (untuned) defaults of the classical followers for the tricycle_front vehicle.
# (reached as "<controller>:untuned", e.g. pid:untuned; the tuned ones: configs/baselines/)
# Each section overrides the controller's Params dataclass; units as documented there.
# (stop_turn_go does not apply: this vehicle cannot turn on the spot.)
pid:
  cruise_speed: 0.6        # [m/s]
  lookahead: 0.6           # [m]
  kp: 2.0                  # [1/s]
  safety: &safety          # the safety stop (baselines/safety.py), on with a scan field
    enabled: true
    stop_distance: 0.2     # [m] gap ahead of the footprint: speed 0
    slow_distance: 0.4     # [m] braking starts here (at least)
    time_to_collision: 1.0 # [s] ... or this long before the stop line, at speed
    margin: 0.2            # [m] added to the footprint's half-width
    min_points: 1          # [-] returns in the zone needed to act
    creep_speed: 0.05      # [m/s] a scaled speed below this is 0
    hold_dropped: true     # a dropped beam keeps its previous scan's return
steering:
  cruise_speed: 0.6        # [m/s]
  radius: 0.06             # [m]
  safety: *safety
pure_pursuit:
  cruise_speed: 0.6        # [m/s]
  min_lookahead: 0.4       # [m]
  max_lookahead: 1.0       # [m]
  safety: *safety
stanley:
  cruise_speed: 0.6        # [m/s]
  k: 1.5                   # [1/s]
  safety: *safety
