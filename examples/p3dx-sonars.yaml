# A Pioneer 3-DX with one front Polaroid sonar and a ring of eight HC-SR04 modules.
robot:
  preset: pioneer-p3dx
  sensors:
    - {name: front, type: sonar, model: polaroid-6500, x: 0.17, max_range: 5.0}
    - {name: ring, type: sonar_array, array: ring-8, model: hc-sr04}
