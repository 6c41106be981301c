plant: {restitution: 1.5}
