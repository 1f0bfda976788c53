"""Frame sequences: iterators that hand frames over as they render, images
lent to numpy without a copy, and a renderer that is never left waiting."""

import gc
import json
import subprocess
import sys

import numpy as np
import pytest

import shadelab
from conftest import assert_same_image


def test_iterators_give_the_frames_of_the_lists(renderer):
    frames = renderer.iter_turntable(4, "torus", size=40, model="gouraud")
    assert isinstance(frames, shadelab.Frames)
    assert frames.__length_hint__() == 4
    streamed = list(frames)
    assert frames.__length_hint__() == 0
    listed = renderer.turntable(4, "torus", size=40, model="gouraud")
    assert len(streamed) == len(listed) == 4
    for i, (a, b) in enumerate(zip(streamed, listed)):
        assert isinstance(a, shadelab.Image) and a.shape == (40, 40, 4)
        assert_same_image(f"iter-turntable-{i}", a, b)
    orbit = list(renderer.iter_orbit_light(3, size=24))  # all taken before the list call
    for i, (a, b) in enumerate(zip(orbit, renderer.orbit_light(3, size=24))):
        assert_same_image(f"iter-orbit-{i}", a, b)
    jobs = ["cube", ("torus", {"model": "flat", "size": 32})]
    streamed = list(renderer.iter_many(jobs))
    for i, (a, b) in enumerate(zip(streamed, renderer.render_many(jobs))):
        assert_same_image(f"iter-many-{i}", a, b)
    # The renderer is free again once the last frame is taken.
    assert renderer.render("cube", size=16).shape == (16, 16, 4)


def test_bad_options_raise_when_the_iterator_is_made(renderer):
    with pytest.raises(shadelab.OptionError, match="frames"):
        renderer.iter_turntable(0)
    with pytest.raises(shadelab.OptionError, match="model"):
        renderer.iter_many(["cube", ("torus", {"model": "raytraced"})])
    with pytest.raises(shadelab.ShadelabError, match="OpenGL"):
        renderer.iter_turntable(2, "cube", model="opengl")
    # Nothing was started, so nothing holds the renderer.
    assert renderer.render("cube", size=16).shape == (16, 16, 4)


def test_a_renderer_busy_with_an_iterator_raises_instead_of_waiting():
    # The loop consuming the frames is the one calling render: waiting for
    # the frame thread would wait forever.
    with shadelab.Renderer() as r:
        frames = r.iter_turntable(20, "torus", size=32)
        first = next(frames)
        with pytest.raises(shadelab.ShadelabError, match="iterator"):
            r.render("cube", size=16)
        with pytest.raises(shadelab.ShadelabError, match="iterator"):
            r.iter_turntable(2, size=16)
        frames.close()
        assert first.shape == (32, 32, 4)  # a frame taken stays valid
        with pytest.raises(StopIteration):
            next(frames)
        assert r.render("cube", size=16).shape == (16, 16, 4)

        # An iterator dropped half-way lets go of the renderer too.
        frames = r.iter_turntable(20, "torus", size=32)
        next(frames)
        del frames
        gc.collect()
        assert r.render("cube", size=16).shape == (16, 16, 4)

        # Taking the last frame frees the renderer at once, before the
        # iterator is asked for more.
        for _ in range(5):
            frames = r.iter_turntable(2, "torus", size=16)
            next(frames), next(frames)
            assert r.render("cube", size=16).shape == (16, 16, 4)
        assert list(r.iter_many([])) == []

        # And closing the renderer stops an iterator still rendering.
        frames = r.iter_turntable(50, "torus", size=32)
        next(frames)
    with pytest.raises(StopIteration):
        next(frames)


def test_frames_are_numpy_views_of_the_renderers_own_buffer(renderer):
    # No bytearray copy in between: the array's memory is the native
    # buffer's, and it stays alive (and writable) as long as a view of it.
    image = renderer.render("cube", size=24)
    owner = image.base
    while isinstance(owner, np.ndarray):
        owner = owner.base
    assert type(owner).__name__ == "Pixels", type(owner)
    row = image[3]
    del image, owner
    gc.collect()
    row[:] = 7
    assert int(row.sum()) == 7 * 24 * 4
    difference = renderer.compare("cube", size=24).pairs[0].difference_map
    assert difference.ndim == 3 and difference.shape[2] == 3 and difference.dtype == np.uint8


PEAK = """
import json, resource, sys
import shadelab
kind, count = sys.argv[1], int(sys.argv[2])
with shadelab.Renderer() as r:
    r.render("torus", size=512)
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    if kind == "list":
        frames = r.turntable(count, "torus", size=512)
        assert len(frames) == count
    else:
        total = 0
        for frame in r.iter_turntable(count, "torus", size=512):
            total += int(frame[256, 256, 0])
    after = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
print(json.dumps({"grown_mib": (after - before) / 1024}))
"""


def peak_growth_mib(kind, count):
    out = subprocess.run([sys.executable, "-c", PEAK, kind, str(count)], check=True,
                         capture_output=True, text=True, timeout=300)
    return json.loads(out.stdout.strip().splitlines()[-1])["grown_mib"]


def test_memory_a_sequence_needs():
    # 40 frames of 512x512 RGBA are 40 MiB. Kept in a list they need that
    # once (a copy per frame, or all frames collected before any is handed
    # over, would need 80); streamed and dropped, a few frames' worth.
    frame_mib = 512 * 512 * 4 / 2**20
    listed = peak_growth_mib("list", 40)
    assert listed < 40 * frame_mib * 1.4, f"a 40-frame list grew the peak by {listed:.1f} MiB"
    streamed = peak_growth_mib("iter", 40)
    assert streamed < 10 * frame_mib, f"40 streamed frames grew the peak by {streamed:.1f} MiB"
