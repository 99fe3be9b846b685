# Pioneer 3-DX (Adept MobileRobots / Omron): a 12 V differential-drive research robot.
#
# MEASURED (manufacturer's data sheet): mass ≈ 9 kg, wheel diameter 195 mm (r = 0.0975 m),
# wheel separation ≈ 0.33 m, 12 V battery supply, top speed ≈ 1.2 m/s.
# IDENTIFIED: theta = θ1…θ6 of the velocity-input model, as published by Martins, Celeste,
# Carelli, Soria-Castro and Bastos-Filho (2008) for a Pioneer 3-DX; used with `model: identified`.
# REPRESENTATIVE: the inertia is that of a uniform 455 × 381 mm box; the motor is a 12 V
# 9236-frame brushed DC motor (ka = kb = 0.0229 at the shaft, Ra = 0.71 Ω, J = 7.1e-6 kg·m²)
# through a 38.3:1 gearbox, which gives u_max = r·E_max/a4 ≈ 1.32 m/s at 12 V.
robot:
  name: pioneer-p3dx
  model: voltage
  theta: [0.2604, 0.2509, -0.000499, 0.9965, 0.00263, 1.0768]
  mass: 9.0
  inertia: 0.264
  wheel_radius: 0.0975
  tire_radius: 0.0975
  wheel_separation: 0.33
  com_offset: 0.0
  body_radius: 0.26
  motor:
    resistance: 0.71
    torque_constant: 0.0229
    back_emf_constant: 0.0229
    wheel_inertia: 0.0024
    rotor_inertia: 7.1e-6
    viscous_friction: 0.01
    gear_ratio: 38.3
  driver:
    gain: 1.0
    max_voltage: 12.0
