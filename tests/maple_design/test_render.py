"""The episode renderer draws the watched episode of a batch to a PNG or an animated GIF."""

from __future__ import annotations

from matplotlib.image import imread
import numpy as np
from PIL import Image
import pytest

from maple_design.episodes.batch_runner import run_batch
from maple_design.episodes.missions import cached_mission
from maple_design.episodes.render import (
    check_render_path,
    EpisodeRenderer,
    gif_frame_steps,
    RenderError,
)
from maple_design.episodes.spec import EpisodeSpec
from support.design_runs import shortened_mission

EXPLORE = '--fsm-config --nstates 1 --s0 0 --rwm0 50'


@pytest.fixture
def short_foraging(tmp_path):
    # foraging as shipped, 5 s long (50 control steps)
    return str(shortened_mission(tmp_path, 'foraging', 5))


def render(tmp_path, mission, name, episode=1):
    specs = [EpisodeSpec(mission, seed, EXPLORE) for seed in (4, 5)]
    renderer = EpisodeRenderer(tmp_path / name, cached_mission(mission), episode, 'a title')
    return renderer, run_batch(specs, renderer)


def test_a_png_of_the_watched_episode_is_written_and_opens(tmp_path, short_foraging):
    renderer, results = render(tmp_path, short_foraging, 'episode.png')
    image = imread(tmp_path / 'episode.png')
    assert image.ndim == 3 and image.shape[0] > 200 and image.shape[1] > 200
    assert np.ptp(image[..., :3]) > 0.5, 'the picture is not blank'
    trace = renderer.trace()
    assert trace.position_m.shape == (51, 20, 2) and trace.yaw_rad.shape == (51, 20)
    assert trace.score[-1] == results[1].score  # episode 1 of the batch, steps 0..50


def test_a_gif_has_one_frame_every_ten_steps_and_the_last(tmp_path, short_foraging):
    render(tmp_path, short_foraging, 'episode.gif', episode=0)
    path = tmp_path / 'episode.gif'
    assert path.stat().st_size > 0
    with Image.open(path) as gif:
        assert gif.n_frames == len(gif_frame_steps(50, 10)) == 6


def test_frame_steps_always_end_on_the_last_step():
    assert gif_frame_steps(50, 10) == [0, 10, 20, 30, 40, 50]
    assert gif_frame_steps(45, 10) == [0, 10, 20, 30, 40, 45]
    assert gif_frame_steps(0, 10) == [0]


def test_an_unfinished_batch_draws_nothing(tmp_path, short_foraging):
    renderer = EpisodeRenderer(tmp_path / 'x.png', cached_mission(short_foraging))
    renderer.close(completed=False)
    assert not (tmp_path / 'x.png').exists()


@pytest.mark.parametrize('name', ['out.jpg', 'out', 'out.png.txt'])
def test_only_png_and_gif_files_are_rendered(tmp_path, name):
    with pytest.raises(RenderError, match=r'expected a name ending in \.png or \.gif'):
        check_render_path(tmp_path / name)
