# A Pioneer 3-DX with its 16-sonar ring (poses from ARIA p3dx.p), a bumper, a colour camera and odometry.
robot:
  preset: pioneer-p3dx
  sensors:
    - {name: ring, type: sonar_array, array: pioneer-p3dx-16}
    - {name: bump, type: bumper}
    - {name: cam, type: camera}
    - {name: odom, type: odometry}
