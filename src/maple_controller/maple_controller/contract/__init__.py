"""The topic contract (RM1.1): names, types, QoS, frames, payloads and schemas, pure.

One place for everything two ends of a topic must agree on, with no rclpy: the nodes bind it
to rclpy in `<pkg>/ros/`, and the MCAP recorder and replay encode the same payloads to CDR
without ROS. It sits in the lowest package because the robot's interface is the robot's, and
the world's topics (/clock, /tracking/poses, /tracking/score, /arena/markers) sit beside it so
that there is one contract, not one per package.
"""
