# Defaults of the classical followers for the differential vehicle, tuned on the v1
# world's validation tracks (configs/sweep/baselines_v1_<controller>.yaml, 8 trials per
# controller; commit 131a619; docs/baselines_results.md). The hand-set ones:
# configs/baselines/untuned/ (names pid:untuned, ...). Each section overrides the
# controller's Params dataclass; units as documented there.
stop_turn_go:
  cruise_speed: 0.7521258791466592
  turn_speed: 2.7619006017205754
  decel: 0.6938284901364232
  correction_gain: 2.9091569012525733
  reaim_angle: 0.32254868347159993
  safety:
    enabled: True
    stop_distance: 0.2
    slow_distance: 0.4
    time_to_collision: 1.0
    margin: 0.1
    min_points: 1
    creep_speed: 0.05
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
    margin: 0.1
    min_points: 1
    creep_speed: 0.05
steering:
  cruise_speed: 0.6652938252250502
  radius: 0.1351857838389543
  prediction_time: 0.4064469832820399
  seek_ahead: 0.20034730118633248
  seek_gain: 5.433695521974522
  regulated_min_radius: 1.1219929099857855
  safety:
    enabled: True
    stop_distance: 0.2
    slow_distance: 0.4
    time_to_collision: 1.0
    margin: 0.1
    min_points: 1
    creep_speed: 0.05
pure_pursuit:
  cruise_speed: 0.6979037642080539
  min_lookahead: 0.5096934757736866
  max_lookahead: 1.2017653654382034
  lookahead_time: 0.8968334181569404
  regulated_min_radius: 0.5281847006545327
  safety:
    enabled: True
    stop_distance: 0.2
    slow_distance: 0.4
    time_to_collision: 1.0
    margin: 0.1
    min_points: 1
    creep_speed: 0.05
stanley:
  cruise_speed: 0.8447097256648952
  k: 0.3833364182173446
  front_distance: 0.3
  k_heading: 0.5303275961604885
  speed_gain: 1.248929768321907
  regulated_min_radius: 1.8050182223702287
  safety:
    enabled: True
    stop_distance: 0.2
    slow_distance: 0.4
    time_to_collision: 1.0
    margin: 0.1
    min_points: 1
    creep_speed: 0.05
