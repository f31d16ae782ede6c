"""One pool for several races at once: each gets the episodes it would get alone."""

from __future__ import annotations

import threading

import pytest

from maple_design.episodes.batch_runner import run_batch
from maple_design.episodes.shared_pool import PoolStoppedError, SharedPool
from maple_design.episodes.spec import EpisodeSpec
from maple_design.studies.plans import Scale, SIMULATION, study_plan
from maple_design.studies.units import mission_file

SOFTWARE = ('--fsm-config --nstates 1 --s0 0 --rwm0 50',
            '--fsm-config --nstates 1 --s0 4 --att0 3')


@pytest.fixture(scope='module')
def mission(tmp_path_factory) -> str:
    plan = study_plan(3, Scale.TINY, ('aggregation',))
    return mission_file(plan, tmp_path_factory.mktemp('missions'), 'aggregation', SIMULATION)


def specs_of(mission: str, client: int, count: int) -> list[EpisodeSpec]:
    return [EpisodeSpec(mission, 1000 * client + k, SOFTWARE[(client + k) % 2], substeps=2)
            for k in range(count)]


@pytest.mark.slow
def test_threads_sharing_a_pool_get_what_each_would_get_alone(mission):
    asked = {client: specs_of(mission, client, 3 + 5 * client) for client in range(4)}
    answers: dict[int, list] = {}
    cpu: dict[int, tuple[float, float]] = {}
    with SharedPool(2, batch_size=4) as pool:
        def race(client: int) -> None:
            with pool.client():
                answers[client] = [pool.run(asked[client][:2]), pool.run(asked[client][2:])]
                cpu[client] = pool.take_cpu_s(), pool.take_cpu_s()
        threads = [threading.Thread(target=race, args=(c,)) for c in asked]
        for thread in threads:
            thread.start()
        for thread in threads:
            thread.join(timeout=300)
        simulated = pool.simulated
    for client, specs in asked.items():
        got = [result.score for part in answers[client] for result in part]
        assert got == [result.score for result in run_batch(specs)], client
    assert simulated == sum(len(specs) for specs in asked.values())
    assert all(first > 0 and again == 0 for first, again in cpu.values()), cpu


@pytest.mark.slow
def test_a_stopped_pool_fails_every_call_instead_of_hanging(mission):
    with SharedPool(1, batch_size=2) as pool:
        pool.stop()
        with pool.client(), pytest.raises(PoolStoppedError):
            pool.run(specs_of(mission, 0, 2))
