# IVWAN (Intelligent Vehicle With Autonomous Navigation), the robot of Delgado-Mata, Velázquez and
# Gutiérrez, "Behavioural Architecture for a Differential-Drive Mobile Robot": a type (2,0) robot
# with two front traction wheels, each on its own high-power DC motor, and a rear caster.
#
# The paper publishes the structure and one number, a top speed of 20 km/h; the values below are
# REPRESENTATIVE, chosen for a robot of its size and to give that top speed at 24 V:
# u_max = r·E_max/a4 = 0.20·24/0.8375 = 5.73 m/s = 20.6 km/h.
robot:
  name: ivwan
  mass: 120.0              # m, kg
  inertia: 20.8            # I about G, kg·m²
  wheel_radius: 0.20       # r, m
  tire_radius: 0.20        # r̂, m
  wheel_separation: 0.70   # d, m
  com_offset: 0.05         # b, m, B→G along the heading
  body_radius: 0.45        # m
  motor:
    resistance: 0.3        # Ra, Ω
    torque_constant: 0.8   # ka, N·m/A (at the wheel: direct drive)
    back_emf_constant: 0.8 # kb, V·s/rad
    wheel_inertia: 0.2     # Ie, kg·m²
    viscous_friction: 0.1  # De, N·m·s/rad
    gear_ratio: 1.0
  driver:
    gain: 1.0
    max_voltage: 24.0
