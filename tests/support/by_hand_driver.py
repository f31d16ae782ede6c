"""Runs the README's by-hand commands (one shell each), listens to the score, stops them all.

    python by_hand_driver.py COMMANDS.json --out result.json [--scores 30]

COMMANDS.json: {"live": [...], "after": [...]}. The live commands are started in order, as in
their terminals; once `--scores` scores have arrived on /tracking/score (or after a timeout)
the names of the graph's nodes are listed, and each command gets Ctrl-C (SIGINT), newest
first. Then the after commands run one by one. Everything runs in the current directory, with
the caller's environment.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
import signal
import subprocess
import sys
import time

import rclpy
from rclpy.executors import SingleThreadedExecutor

from maple_controller.ros import topics

TIMEOUT_S = 90.0
STOP_GRACE_S = 10.0


def listen(count: int, processes: list[subprocess.Popen]) -> tuple[list[float], list[str]]:
    """Return the scores heard and the full names of the nodes of the graph at the end."""
    rclpy.init()
    node = rclpy.create_node('by_hand_listener')
    scores: list[float] = []
    node.create_subscription(topics.TRACKING_SCORE.msg_type, topics.TRACKING_SCORE.name,
                             lambda msg: scores.append(msg.data), topics.TRACKING_SCORE.qos)
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    deadline = time.monotonic() + TIMEOUT_S
    while len(scores) < count and time.monotonic() < deadline:
        if any(process.poll() is not None for process in processes):
            break
        executor.spin_once(timeout_sec=0.05)
    names = sorted(f'{namespace.rstrip("/")}/{name}'
                   for name, namespace in node.get_node_names_and_namespaces())
    rclpy.try_shutdown()
    return scores, names


def stop(processes: list[subprocess.Popen]) -> list[dict]:
    for process in reversed(processes):
        if process.poll() is None:
            process.send_signal(signal.SIGINT)
    ended = []
    for process in processes:
        try:
            output, _ = process.communicate(timeout=STOP_GRACE_S)
        except subprocess.TimeoutExpired:
            process.kill()
            output, _ = process.communicate()
        ended.append({'returncode': process.returncode, 'output': output})
    return ended


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument('commands')
    parser.add_argument('--out', required=True)
    parser.add_argument('--scores', type=int, default=30)
    args = parser.parse_args()
    commands = json.loads(Path(args.commands).read_text())
    processes = []
    for command in commands['live']:
        # exec: the shell becomes the command, so Ctrl-C (SIGINT) reaches the node itself
        processes.append(subprocess.Popen(f'exec {command}', shell=True, text=True,
                                          stdout=subprocess.PIPE, stderr=subprocess.STDOUT))
        time.sleep(0.5)
    scores, names = listen(args.scores, processes)
    live = stop(processes)
    after = [subprocess.run(command, shell=True, capture_output=True, text=True, timeout=120)
             for command in commands['after']]
    Path(args.out).write_text(json.dumps({
        'scores': scores, 'nodes': names, 'live': live,
        'after': [{'returncode': r.returncode, 'output': r.stdout + r.stderr} for r in after]}))
    return 0


if __name__ == '__main__':
    sys.exit(main())
