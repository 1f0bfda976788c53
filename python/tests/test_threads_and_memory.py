"""The GIL is released while rendering, and renders do not leak."""

import threading
import time

import numpy as np
import pytest

import shadelab


HEAVY = dict(size=1536, samples=4)


@pytest.mark.parametrize("how", ["render", "iterator"])
def test_another_python_thread_runs_during_a_render(renderer, how):
    # A render long enough to see (a fine mesh, a large image) on a second
    # thread, while this one keeps noting the time in a pure-Python loop.
    # With the GIL released this loop runs all through the render; held, it
    # stops for the whole render: the longest gap between two notes inside
    # the render's window is then about the render's duration. The
    # iterator's next() waits for its render thread the same way.
    renderer.render("uv-sphere:8x6", size=16)  # device and pipelines ready
    window = {}

    def work():
        window["start"] = time.perf_counter()
        if how == "render":
            renderer.render("uv-sphere:512x256", **HEAVY)
        else:
            frames = renderer.iter_turntable(1, "uv-sphere:512x256", **HEAVY)
            assert len(list(frames)) == 1
        window["end"] = time.perf_counter()

    ticks = []
    thread = threading.Thread(target=work)
    thread.start()
    while thread.is_alive():
        ticks.append(time.perf_counter())
    thread.join()
    start, end = window["start"], window["end"]
    duration = end - start
    assert duration > 0.2, f"the render took only {duration:.3f} s; make it larger"
    inside = [start] + [t for t in ticks if start < t < end] + [end]
    longest = max(b - a for a, b in zip(inside, inside[1:]))
    assert longest < duration / 2, (
        f"this thread stood still for {longest:.3f} s of a {duration:.3f} s render"
    )


def test_two_threads_share_one_renderer(renderer):
    results = {}

    def work(name, mesh):
        results[name] = renderer.render(mesh, size=48)

    threads = [threading.Thread(target=work, args=(m, m)) for m in ("torus", "cube", "snowman")]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for mesh, image in results.items():
        assert np.array_equal(image, renderer.render(mesh, size=48)), mesh


def rss_bytes():
    with open("/proc/self/statm") as f:
        pages = int(f.read().split()[1])
    import os

    return pages * os.sysconf("SC_PAGE_SIZE")


def test_a_thousand_renders_do_not_grow_memory():
    with shadelab.Renderer() as r:
        for _ in range(100):
            r.render("uv-sphere:24x12", size=64)
        before = rss_bytes()
        for i in range(1000):
            image = r.render("uv-sphere:24x12", size=64, eye=(0, 0, 3 + (i % 7) * 0.1))
            assert image.shape == (64, 64, 4)
        grown = rss_bytes() - before
    # Each render makes a 16 KiB image and a new mesh: a leak of either
    # would be 16 MB or more over a thousand renders.
    assert grown < 8 * 1024 * 1024, f"resident memory grew by {grown / 2**20:.1f} MiB"
