"""`deploy`: a trial of control software on real robots in a lab, planned and run.

Pure (no rclpy): `plan` checks the inputs and says what runs where; the processes are run
by `maple_design.ros.trial_runner`.
"""
