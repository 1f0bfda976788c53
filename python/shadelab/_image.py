"""The image type: a numpy array that shows itself in Jupyter."""

import os
import tempfile

import numpy as np

from . import _native

__all__ = ["Image"]


class Image(np.ndarray):
    """A rendered image: a ``numpy.ndarray`` of shape (height, width, 4)
    (RGBA) or (height, width, 3) (RGB, for difference maps), dtype
    ``uint8``, rows top to bottom, as ``shadelab render`` writes it.

    Everything numpy does works on it; in addition it shows itself in
    Jupyter (``_repr_png_``), encodes to PNG (``to_png``, ``save``) and
    converts to a PIL image (``to_pil``, which needs Pillow).
    """

    @classmethod
    def _from_native(cls, native):
        # `native` is the renderer's own buffer, lent through numpy's array
        # interface (shape included): the array views it without a copy and
        # keeps it alive.
        return np.asarray(native).view(cls)

    @property
    def width(self):
        """Width in pixels."""
        return self.shape[1]

    @property
    def height(self):
        """Height in pixels."""
        return self.shape[0]

    def _is_picture(self):
        return self.ndim == 3 and self.shape[2] in (3, 4) and self.dtype == np.uint8

    def to_png(self):
        """The image as PNG bytes, encoded as ``shadelab render`` encodes
        its files (RGB images are written with opaque alpha)."""
        if not self._is_picture():
            raise ValueError(
                f"a PNG needs a (height, width, 3 or 4) uint8 array, got shape {self.shape} "
                f"of {self.dtype}"
            )
        pixels = np.ascontiguousarray(self, dtype=np.uint8)
        if pixels.shape[2] == 3:
            alpha = np.full(pixels.shape[:2] + (1,), 255, dtype=np.uint8)
            pixels = np.concatenate([pixels, alpha], axis=2)
        return _native.encode_png(self.shape[1], self.shape[0], pixels.tobytes())

    def _repr_png_(self):
        # Jupyter shows this; an array that is no longer a picture (a slice
        # of one row, a float result) falls back to numpy's text.
        return self.to_png() if self._is_picture() else None

    def save(self, path):
        """Writes the image as a PNG file, atomically (a temporary file in
        the same folder, then a rename): a failed write leaves no partial
        file."""
        data = self.to_png()
        path = os.fspath(path)
        folder = os.path.dirname(os.path.abspath(path))
        fd, temporary = tempfile.mkstemp(prefix=".shadelab-", suffix=".tmp", dir=folder)
        try:
            with os.fdopen(fd, "wb") as f:
                f.write(data)
            os.replace(temporary, path)
        except BaseException:
            if os.path.exists(temporary):
                os.unlink(temporary)
            raise

    def to_pil(self):
        """The image as a ``PIL.Image.Image`` (RGBA or RGB). Pillow is only
        needed for this: ``pip install pillow``."""
        try:
            from PIL import Image as PILImage
        except ImportError as error:
            raise ImportError(
                "Image.to_pil() needs Pillow (pip install pillow); the image itself is a "
                "numpy array"
            ) from error
        if not self._is_picture():
            raise ValueError(f"not an RGB or RGBA uint8 image: shape {self.shape} of {self.dtype}")
        mode = "RGBA" if self.shape[2] == 4 else "RGB"
        return PILImage.fromarray(np.ascontiguousarray(self.view(np.ndarray)), mode)
