# RM1.1, the reference model every design is made with (docs/reference-model.md, "RM1.1").
# Choosing it is the same as giving no robot_model at all.
description: The e-puck reference model RM1.1, as simulated by default.
sensor_noise: 0.05
wheel_noise_std_dev: 0.05
wheel_gains: [1.0, 1.0]
proximity_gain: 1.0
light_gain: 1.0
proximity_angle_error_deg: 0.0
