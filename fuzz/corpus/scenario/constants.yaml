constants: {k: 4}
plant: {force: "-k*x1 + sin(t)"}
