"""The swarm-size bench: its missions differ from the shipped one in robots and duration only."""

from __future__ import annotations

from maple_sim.arena.mission import load_mission
from support.bench_modules import bench_module


def test_the_bench_missions_change_only_the_robot_count_and_the_duration(tmp_path):
    with bench_module('bench_swarm_size') as bench:
        path = bench.mission_file(tmp_path, 'foraging', 80, 300)
    shipped, edited = load_mission('foraging'), load_mission(path)
    assert (edited.num_robots, edited.duration_steps) == (80, 300)
    assert (edited.arena, edited.floor, edited.objective) == (shipped.arena, shipped.floor,
                                                              shipped.objective)


def test_the_bench_prints_one_line_per_swarm_size(capsys):
    with bench_module('bench_swarm_size') as bench:
        bench.main(['--robots', '10,20', '--episodes', '1', '--steps', '3', '--substeps', '1'])
    lines = capsys.readouterr().out.splitlines()
    assert len(lines) == 3 and lines[2].strip().startswith('20 robots:')
    assert '1.00x the 20-robot figure' in lines[2]
