# Defaults of the classical followers for the ackermann vehicle, tuned on the v1
# world's validation tracks (configs/sweep/baselines_v1_<controller>.yaml, 8 trials per
# controller; commit 58dc43e; docs/baselines_results.md). The hand-set ones:
# configs/baselines/untuned/ (names pid:untuned, ...). Each section overrides the
# controller's Params dataclass; units as documented there.
pid:
  cruise_speed: 0.6652938252250502
  lookahead: 0.4419293110427198
  kp: 2.947892847954422
  kd: 0.04300598622271392
  speed_gain: 1.4170033755743758
  regulated_min_radius: 1.1219929099857855
  safety:
    enabled: True
    stop_distance: 0.2
    slow_distance: 0.4
    time_to_collision: 1.0
    margin: 0.2
    min_points: 1
    creep_speed: 0.05
    hold_dropped: True
steering:
  cruise_speed: 0.6
  radius: 0.06
  prediction_time: 0.6
  seek_ahead: 0.3
  seek_gain: 2.5
  regulated_min_radius: 0.9
  safety:
    enabled: True
    stop_distance: 0.2
    slow_distance: 0.4
    time_to_collision: 1.0
    margin: 0.2
    min_points: 1
    creep_speed: 0.05
    hold_dropped: True
pure_pursuit:
  cruise_speed: 0.8447097256648952
  min_lookahead: 0.2080873589761303
  max_lookahead: 1.6158818301027318
  lookahead_time: 0.6306939495523111
  regulated_min_radius: 1.8050182223702287
  safety:
    enabled: True
    stop_distance: 0.2
    slow_distance: 0.4
    time_to_collision: 1.0
    margin: 0.2
    min_points: 1
    creep_speed: 0.05
    hold_dropped: True
stanley:
  cruise_speed: 0.6652938252250502
  k: 1.8155489158292304
  k_heading: 0.7150299311135696
  speed_gain: 1.4170033755743758
  regulated_min_radius: 1.1219929099857855
  safety:
    enabled: True
    stop_distance: 0.2
    slow_distance: 0.4
    time_to_collision: 1.0
    margin: 0.2
    min_points: 1
    creep_speed: 0.05
    hold_dropped: True
