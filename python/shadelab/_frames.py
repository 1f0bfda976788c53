"""Frames handed over as they are rendered."""

from ._image import Image

__all__ = ["Frames"]


class Frames:
    """An iterator over the images of a sequence (:meth:`Renderer.iter_turntable`,
    :meth:`Renderer.iter_orbit_light`, :meth:`Renderer.iter_many`), in order.

    A thread of the renderer's renders the sequence, two frames in flight,
    and hands each image over as it is read back; the loop's own work on a
    frame overlaps the rendering of the next ones, and a frame not kept is
    freed at once. Until the last frame has been taken (or :meth:`close` is
    called, or the iterator is garbage-collected, or used as a context
    manager and left) the renderer is busy: its other methods raise
    :class:`ShadelabError` rather than wait for a loop that waits for them.
    An error while rendering is raised by the ``next`` that would have got
    the frame.
    """

    def __init__(self, native, count):
        self._native = native
        self._left = count

    def __iter__(self):
        return self

    def __next__(self):
        pixels = next(self._native)
        self._left -= 1
        return Image._from_native(pixels)

    def __length_hint__(self):
        return max(self._left, 0)

    def close(self):
        """Stops rendering (the frames in flight finish) and frees the
        renderer for other calls."""
        self._native.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
