"""Recordings of episodes: MCAP files as rosbag2 writes them, readable by Foxglove and rosbag2.

Pure (no rclpy): `episode_recording` records core values through the contract's payloads,
`cdr` encodes and decodes them by the contract's schemas, `mcap_file` writes and
`mcap_reading` reads the file, `info` and `render` serve `replay --info` and `--render`. The
graph path's recorder and the replay player are the nodes of `maple_design.ros`.
"""
