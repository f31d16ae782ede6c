"""The live view: a trial or an episode watched in Foxglove while it runs.

Pure (no rclpy): `scene` turns the arena, the robots' poses and the score into Foxglove's
scene messages, `server` serves them over Foxglove's WebSocket protocol with foxglove-sdk.
The node that feeds them from the contract's topics is `maple_design.ros.live_view_node`.
"""
