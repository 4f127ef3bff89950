# Environment config for the ackermann vehicle: gym.make("mobrob_gym/PathFollow-v0",
# config="configs/env/ackermann.yaml"). Every key maps onto mobrob_gym.envs.EnvConfig; anything
# left out keeps its default. Units in brackets.
vehicle:
  kind: ackermann
localiser:
  name: mcl
track:
  name: random          # a named track, random, random_polyline
  corridor: 0.5         # corridor half-width [m]
  random_length: 10.0   # [m]
map:
  kind: corridor
  wall_distance: 1.0    # [m]
physics:
  dt: 0.01              # physics substep [s]

scenario:
  name: nominal
substeps: 5             # physics substeps per control step (20 Hz control)
