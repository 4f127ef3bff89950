# A 6 m x 6 m room with two square pillars and four beacons, for
# mobrob_gym.world.map_io.load_map("configs/maps/square_room.yaml"). Units [m].
# walls: [x1, y1, x2, y2]; landmarks: [x, y]; region: rings (even-odd rule): the navigable
# region is inside the room and outside the pillars.
name: square_room
bounds: [-3.0, -3.0, 3.0, 3.0]
walls:
  - [-3.0, -3.0, 3.0, -3.0]   # room
  - [3.0, -3.0, 3.0, 3.0]
  - [3.0, 3.0, -3.0, 3.0]
  - [-3.0, 3.0, -3.0, -3.0]
  - [-1.7, 0.8, -1.3, 0.8]    # pillar at (-1.5, 1.0)
  - [-1.3, 0.8, -1.3, 1.2]
  - [-1.3, 1.2, -1.7, 1.2]
  - [-1.7, 1.2, -1.7, 0.8]
  - [1.3, -1.2, 1.7, -1.2]    # pillar at (1.5, -1.0)
  - [1.7, -1.2, 1.7, -0.8]
  - [1.7, -0.8, 1.3, -0.8]
  - [1.3, -0.8, 1.3, -1.2]
landmarks:
  - [-2.5, -2.5]
  - [2.5, -2.0]
  - [2.0, 2.5]
  - [-2.5, 2.0]
region:
  - [[-3.0, -3.0], [3.0, -3.0], [3.0, 3.0], [-3.0, 3.0]]
  - [[-1.7, 0.8], [-1.3, 0.8], [-1.3, 1.2], [-1.7, 1.2]]
  - [[1.3, -1.2], [1.7, -1.2], [1.7, -0.8], [1.3, -0.8]]
