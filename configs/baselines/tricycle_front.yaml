# Defaults of the classical followers for the tricycle_front vehicle, tuned on the v1
# world's validation tracks (configs/sweep/baselines_v1_<controller>.yaml, 8 trials per
# controller; commit 131a619; docs/baselines_results.md). The hand-set ones:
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
    margin: 0.1
    min_points: 1
    creep_speed: 0.05
steering:
  cruise_speed: 0.8542075266578653
  radius: 0.18051914014077436
  prediction_time: 0.6938284901364232
  seek_ahead: 0.7745639323507205
  seek_gain: 1.9878128664737196
  regulated_min_radius: 1.2933423796293568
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
