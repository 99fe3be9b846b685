# The default script of the paper, §3.3: "a single packet containing bps that effectively lets the
# low-level module handle wandering in the environment while avoiding obstacles" — here in the
# real TurtleBot3 world map, with a small hobby robot and five HC-SR04 sonars across its front
# (the map is drawn for a TurtleBot3, 0.1 m in radius).
scenario:
  name: wander
  description: the default script alone - wander and avoid obstacles in the TurtleBot3 world map
  duration: 60
  seed: 1
  control_period: 0.05

world:
  maps: [{file: builtin:turtlebot3_world}]

robots:
  - name: hobby
    robot:
      preset: hobby-2wd
      sensors:
        - {name: sonar, type: sonar_array, array: front-arc-5, model: hc-sr04, critical_angle: 0.8}
    pose: [-1.6, -0.5, 0.0]
    behaviour:
      stimuli:
        - {name: front, min: [sonar_1, sonar_2, sonar_3]}
        - {name: left, min: [sonar_4]}
        - {name: right, min: [sonar_0]}
      patterns:
        - {name: cruise, stimulus: front, dof: translate, response: {constant: 0.6}, utility: {constant: 0.3}}
        - {name: slow, stimulus: front, dof: translate,
           response: {points: [[0.12, -0.1], [0.25, 0.0], [0.7, 0.6]]}, utility: {points: [[0.12, 1.0], [0.6, 0.0]]}}
        - {name: avoid_left, stimulus: left, dof: rotate,
           response: {points: [[0.08, -0.8], [0.3, 0.0]]}, utility: {points: [[0.08, 1.0], [0.3, 0.0]]}}
        - {name: avoid_right, stimulus: right, dof: rotate,
           response: {points: [[0.08, 0.8], [0.3, 0.0]]}, utility: {points: [[0.08, 1.0], [0.3, 0.0]]}}
        - {name: escape, stimulus: front, dof: rotate,
           response: {constant: 0.8}, utility: {points: [[0.12, 1.0], [0.35, 0.0]]}}
        - {name: meander, stimulus: wander, dof: rotate,
           response: {linear: {from: [-1.0, -0.4], to: [1.0, 0.4]}}, utility: {constant: 0.3}}
      packets:
        - {name: wander, patterns: [cruise, slow, avoid_left, avoid_right, escape, meander]}
      scripts:
        - {name: default, packets: [wander]}
