# An example track file (load with mobrob_gym.paths.load_track, or pass the same mapping as
# track={...} to the env). Units: metres. "arcs" rounds every corner of the polyline with a
# circular arc of `radius` tangent to both legs (too large a radius for a corner is an error
# that names the corner and the largest radius that fits). Other kinds: polyline (sharp
# corners) and spline (a C2 cubic through the waypoints).
kind: arcs
waypoints:
  - [0.0, 0.0]
  - [6.0, 0.0]
  - [6.0, 3.0]
  - [3.0, 3.0]
  - [3.0, 5.0]
  - [0.0, 5.0]
radius: 0.8      # [m] corner arcs
closed: true
corridor: 0.5    # [m] corridor half-width
