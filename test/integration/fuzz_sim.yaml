# Stub simulator for fuzz.test: a smaller, slower camera, so that two drones, the simulator and the fuzzer fit the
# machine; the detectors still see the world's cubes (about 30 px wide from the formation height).
camera: {width: 320, height: 240, rate: 15.0}
