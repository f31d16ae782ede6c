# PSEUDO-REALITY: the stand-in for the paper's physical e-pucks (Study 1, docs/studies.md).
# It differs from RM1.1 on purpose, in the ways real robots differ from their simulated model:
# noisier sensors and motors, weaker infrared reflections and light response, unequal wheel
# gains (the robot drifts), and a proximity ring mounted a few degrees off.
description: A deliberately different e-puck, the reality of the reality-gap study.
sensor_noise: 0.1              # U(+-0.1) on proximity, light and ground (RM1.1: 0.05)
wheel_noise_std_dev: 0.15      # v * (1 + N(0, 0.15)) each step (RM1.1: 0.05)
wheel_gains: [0.9, 0.97]       # [left, right] speed actually reached per commanded m/s
proximity_gain: 0.75           # proximity readings scaled before the noise (RM1.1: 1)
light_gain: 0.85               # light readings scaled before the noise (RM1.1: 1)
proximity_angle_error_deg: 7.0 # the proximity ring is rotated by this much (RM1.1: 0)
