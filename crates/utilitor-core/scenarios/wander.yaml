scenario: {name: wander, duration: 1}
