scenario: {name: corridor, duration: 1}
