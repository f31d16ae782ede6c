"""The task list of a run: repetitions of the training set, each task with its own seed.

As irace 3.5's `generateInstances`: enough tasks for ceil(B / N_min) runs are
built up front; the training set is repeated, each repetition a fresh permutation when
instances are sampled, and every task gets an independent seed in 1..2147483647.

Keyed randomness (stream `RACE_INSTANCES`, seed = run seed):
    robot 0, step r, draw i: ordering key of instance i in repetition r;
    robot 1, step 0, draw t: seed of task t;
    robot 2, step j, draw p: ordering key of old task p when shuffled for the race of iteration j.
"""

from __future__ import annotations

from collections.abc import Sequence
import math

import numpy as np

from maple_controller.randomness import integers, Stream, uniform
from maple_design.race.candidates import Task

MAX_TASK_SEED = 2147483647
_ROBOT_PERMUTATION, _ROBOT_SEED, _ROBOT_SHUFFLE = 0, 1, 2


def generate_tasks(num_instances: int, count: int, seed: int, shuffle: bool = True,
                   deterministic: bool = False) -> tuple[Task, ...]:
    """Build the run's task list.

    Args:
        num_instances: size of the training set (instances 0..num_instances-1).
        count: tasks wanted (irace: ceil(B / N_min)).
        seed: the run seed.
        shuffle: irace's sampleInstances (permute each repetition).
        deterministic: irace's deterministic: each instance once, at most num_instances tasks.

    Returns:
        `count` tasks (fewer if deterministic), indices 0..count-1.
    """
    if num_instances < 1:
        raise ValueError(f'num_instances must be >= 1, got {num_instances}')
    repetitions = 1 if deterministic else math.ceil(count / num_instances)
    order = []
    for repetition in range(repetitions):
        if shuffle:
            keys = uniform(seed, Stream.RACE_INSTANCES, _ROBOT_PERMUTATION, repetition,
                           np.arange(num_instances))
            order.extend(int(i) for i in np.argsort(keys, kind='stable'))
        else:
            order.extend(range(num_instances))
    order = order[:count]
    seeds = integers(1, MAX_TASK_SEED, seed, Stream.RACE_INSTANCES, _ROBOT_SEED, 0,
                     np.arange(len(order)))
    pairs = enumerate(zip(order, seeds, strict=True))
    return tuple(Task(t, instance, int(s)) for t, (instance, s) in pairs)


def shuffled(tasks: Sequence[Task], seed: int, iteration: int) -> tuple[Task, ...]:
    """The previously seen tasks in the order the race of `iteration` visits them."""
    if not tasks:
        return ()
    keys = uniform(seed, Stream.RACE_INSTANCES, _ROBOT_SHUFFLE, iteration,
                   np.array([t.index for t in tasks]))
    return tuple(tasks[i] for i in np.argsort(keys, kind='stable'))
