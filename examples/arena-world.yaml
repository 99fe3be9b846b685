# A 10 × 10 m walled arena with a wall, a box, a post, a triangle, a moving post and a red beacon.
world:
  bounds: [-5.0, -5.0, 5.0, 5.0]
  walls:    [{from: [0, -2], to: [0, 2], thickness: 0.05}]
  boxes:    [{center: [2, 1], size: [0.6, 0.4], yaw: 0.3}]
  circles:  [{center: [-2, 1], radius: 0.3}]
  polygons: [{points: [[1, -3], [2, -3], [1.5, -2]]}]
  moving:   [{circle: {radius: 0.3}, path: [[-3, -3], [3, -3.8]], speed: 0.5, mode: bounce}]
  beacons:  [{center: [4, 4], color: red}]
