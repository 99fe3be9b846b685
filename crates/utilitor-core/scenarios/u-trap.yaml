scenario: {name: u-trap, duration: 1}
