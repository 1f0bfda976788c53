"""shadelab: OpenGL's fixed-function lighting, rendered headless on the CPU.

The renderer draws on Vulkan (Mesa's lavapipe when there is no GPU) and
returns images as numpy arrays of shape (height, width, 4), dtype uint8::

    import shadelab
    image = shadelab.render()                                 # the default scene
    image = shadelab.render("uv-sphere:12x8", model="gouraud")
    image = shadelab.render("Duck.glb", size=(640, 480))
    result = shadelab.compare("uv-sphere:12x8", models=["gouraud", "phong"])

The keyword options are ``shadelab render``'s flags with ``-`` written as
``_`` (``global_ambient=(0.1, 0.1, 0.1)`` for ``--global-ambient 0.1,0.1,0.1``),
with its defaults and its checks. See docs/python.md.
"""

import os
import threading

from . import _native
from ._errors import (
    DeviceLostError,
    InvalidSceneError,
    NoDeviceError,
    OpenGLUnavailableError,
    OptionError,
    SceneNotFoundError,
    ShadelabError,
)
from ._frames import Frames
from ._image import Image
from ._scene import Camera, Light, Material, Mesh, Object, Scene

__all__ = [
    "render", "compare", "analytic_sphere", "settings", "Renderer", "Frames", "Comparison",
    "Pair",
    "Image", "Scene", "Object", "Mesh", "Material", "Light", "Camera",
    "MODELS", "OPENGL_MODELS", "MESHES",
    "ShadelabError", "OptionError", "InvalidSceneError", "SceneNotFoundError",
    "NoDeviceError", "DeviceLostError", "OpenGLUnavailableError",
]

__version__ = "0.1.0"

#: shadelab's shading models.
MODELS = ("flat", "interpolation", "gouraud", "phong", "gl-flat")
#: OpenGL itself drawing the scene (Mesa's llvmpipe through EGL), where installed:
#: fixed function smooth and faceted, GL_FLAT, and GL's equation per fragment.
OPENGL_MODELS = ("opengl", "opengl-faceted", "opengl-flat", "opengl-glsl")
#: The built-in meshes (each takes the ``--mesh`` parameters, e.g. ``uv-sphere:12x8``).
MESHES = ("uv-sphere", "icosphere", "torus", "cube", "plane", "snowman", "triangle")

# Extensions that make a string a file rather than a built-in mesh name.
_FILE_SUFFIXES = (".toml", ".gltf", ".glb")
# Options that take several values, each given as its own flag.
_REPEATED = ("light", "material", "back_material", "allow_files_under")
# Options whose list value is one comma-separated flag value.
_LISTS = ("components", "overlay")


def _number(value):
    if isinstance(value, bool):
        raise TypeError("expected a number, got a bool")
    if isinstance(value, int) or (hasattr(value, "dtype") and value.dtype.kind in "iu"):
        return str(int(value))
    return repr(float(value))


def _value(name, value):
    """One option's value as the command line writes it."""
    if isinstance(value, (Light, Material)):
        return value.spec()
    if isinstance(value, os.PathLike):
        return os.fspath(value)
    if isinstance(value, str):
        return value
    if name == "size":
        if isinstance(value, int):
            return str(value)
        width, height = value
        return f"{int(width)}x{int(height)}"
    if name in _LISTS and not isinstance(value, str):
        return ",".join(str(v) for v in value)
    if hasattr(value, "__len__") or hasattr(value, "__iter__"):
        return ",".join(_number(v) for v in list(value))
    return _number(value)


def _flags(options):
    """Keyword options as the command line's flags: ``eye=(0, 0, 4)`` is
    ``--eye=0,0,4``, ``two_sided=True`` is ``--two-sided``, a list for a
    repeatable flag (``light``, ``material``) gives it once per item."""
    argv = []
    for name, value in options.items():
        if value is None or value is False:
            continue
        flag = "--" + name.replace("_", "-")
        if value is True:
            argv.append(flag)
        elif name in _REPEATED and isinstance(value, (list, tuple)):
            argv.extend(f"{flag}={_value(name, v)}" for v in value)
        else:
            argv.append(f"{flag}={_value(name, value)}")
    return argv


def _job(scene, model, size, options):
    """The objects of a Python scene (or None) and the flags of one render."""
    merged = {}
    objects = None
    path = None
    if isinstance(scene, Scene):
        objects = scene._native_objects()
        merged.update(scene._options())
    elif isinstance(scene, (str, os.PathLike)):
        text = os.fspath(scene)
        is_file = (
            isinstance(scene, os.PathLike)
            or text.lower().endswith(_FILE_SUFFIXES)
            or os.sep in text
            or os.path.exists(text)
        )
        if is_file:
            path = text
        else:
            merged["mesh"] = text
    elif scene is not None:
        raise TypeError(
            "scene: expected None (the built-in scene), a file path, a built-in mesh name or a "
            f"shadelab.Scene, got {type(scene).__name__}"
        )
    merged.update(options)
    if model is not None:
        merged["model"] = model
    if size is not None:
        merged["size"] = size
    argv = _flags(merged)
    if path is not None:
        argv += ["--", path]
    return objects, argv


class Renderer:
    """One Vulkan device, its pipelines and uploaded meshes, kept for many
    renders: a sweep over shininess or a turntable costs one device start
    and one upload of each mesh. Rendering releases the GIL, so other
    Python threads run meanwhile; one renderer renders one frame at a time
    (a second thread using it waits).

    ``device`` chooses the device like ``--device`` (an index in
    ``shadelab info`` or part of its name; default ``$SHADELAB_DEVICE``, else
    the best one); ``validation`` turns on the Khronos validation layer
    (default ``$SHADELAB_VALIDATION``). Use it as a context manager, or call
    :meth:`close`, to free the device at once.
    """

    def __init__(self, *, device=None, validation=None):
        self._native = _native.Renderer(None if device is None else str(device), validation)

    @property
    def device_name(self):
        """The Vulkan device's name (``llvmpipe (LLVM ...)`` on lavapipe)."""
        return self._native.device_name

    def render(self, scene=None, *, model=None, size=None, **options):
        """Renders one image; see :func:`shadelab.render`."""
        objects, argv = _job(scene, model, size, options)
        # Loading warnings are printed to stderr, as the command prints them
        # (shadelab.settings() returns them as a list).
        native, _warnings = self._native.render(objects, argv)
        return Image._from_native(native)

    def render_many(self, frames):
        """Renders a batch in one go, frames overlapping on the device:
        ``frames`` is an iterable of scenes (anything ``render`` takes) or
        of ``(scene, options)`` pairs, ``options`` a dict of ``render``'s
        keyword options. Returns the images in order (a list of what
        :meth:`iter_many` hands over)."""
        return list(self.iter_many(frames))

    def iter_many(self, frames):
        """:meth:`render_many` as a :class:`Frames` iterator: each image is
        handed over as soon as it is read back, while the next ones render,
        and one you do not keep is freed at once. Every frame's options are
        checked (and their errors raised) before the first one renders."""
        jobs = []
        for frame in frames:
            if isinstance(frame, tuple) and len(frame) == 2 and isinstance(frame[1], dict):
                scene, options = frame
            else:
                scene, options = frame, {}
            options = dict(options)
            model = options.pop("model", None)
            size = options.pop("size", None)
            jobs.append(_job(scene, model, size, options))
        return Frames(self._native.stream_many(jobs), len(jobs))

    def turntable(self, frames, scene=None, *, model=None, size=None, **options):
        """``frames`` images of one full turn of the eye about the target,
        as ``shadelab render --turntable N`` makes them (frame 0 is the
        scene as given), in a list (see :meth:`iter_turntable`)."""
        return list(self.iter_turntable(frames, scene, model=model, size=size, **options))

    def iter_turntable(self, frames, scene=None, *, model=None, size=None, **options):
        """:meth:`turntable` as a :class:`Frames` iterator, each frame
        handed over as it is rendered: a loop that saves or reduces each
        frame keeps one or two in memory, not all of them."""
        return self._motion("turntable", frames, scene, model, size, options)

    def orbit_light(self, frames, scene=None, *, model=None, size=None, **options):
        """``frames`` images of every light circling the view axis once, as
        ``shadelab render --orbit-light N`` makes them, in a list (see
        :meth:`iter_orbit_light`)."""
        return list(self.iter_orbit_light(frames, scene, model=model, size=size, **options))

    def iter_orbit_light(self, frames, scene=None, *, model=None, size=None, **options):
        """:meth:`orbit_light` as a :class:`Frames` iterator."""
        return self._motion("orbit-light", frames, scene, model, size, options)

    def _motion(self, motion, frames, scene, model, size, options):
        objects, argv = _job(scene, model, size, options)
        count = int(frames)
        return Frames(self._native.stream_motion(objects, argv, motion, count), count)

    def compare(self, scene=None, *, models=("gouraud", "phong"), reference=None, size=None,
                mask_background=True, diff_scale="log", **options):
        """Compares shading models; see :func:`shadelab.compare`."""
        if isinstance(models, str):
            models = [m.strip() for m in models.split(",")]
        if any(str(m).strip().lower() == "all" for m in models):
            models = list(MODELS[:4])
        objects, argv = _job(scene, None, size, options)
        result = self._native.compare(
            objects, argv, [str(m) for m in models], reference, bool(mask_background),
            str(diff_scale),
        )
        return Comparison(result)

    def validation_counts(self):
        """The Khronos validation layer's (errors, warnings) on this device
        so far: (0, 0) unless it was made with ``validation=True`` (or
        ``SHADELAB_VALIDATION=1``) and the layer reported something."""
        return self._native.validation_counts()

    def close(self):
        """Frees the device now (later calls raise :class:`ShadelabError`)."""
        self._native.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


_shared = None
_shared_lock = threading.Lock()


def _renderer():
    """The renderer the module-level functions share, made on first use."""
    global _shared
    with _shared_lock:
        if _shared is None:
            _shared = Renderer()
        return _shared


def _forget_renderer():
    global _shared
    with _shared_lock:
        _shared = None


def _with_shared(call):
    try:
        return call(_renderer())
    except DeviceLostError:
        # A lost device is not kept: the next call starts a new one.
        _forget_renderer()
        raise


def render(scene=None, *, model=None, size=None, **options):
    """Renders a scene and returns it as an :class:`Image`, a numpy array of
    shape (height, width, 4), dtype uint8.

    ``scene`` is ``None`` (the built-in scene), a scene file (``.toml``), a
    glTF model (``.gltf``, ``.glb``), a built-in mesh (``"torus"``,
    ``"uv-sphere:12x8"``; see :data:`MESHES`) drawn in the built-in scene,
    or a :class:`Scene` built in Python.

    ``model`` is one of :data:`MODELS` or :data:`OPENGL_MODELS` (default:
    phong, or what the scene file says); ``size`` is (width, height) or N
    (default: the scene file's, else 512 high at the camera's aspect, else
    512x512). The other options are ``shadelab render``'s flags with the
    same names (``_`` for ``-``), defaults and checks: ``eye``, ``target``,
    ``up``, ``fov``, ``ortho``, ``light``, ``material``, ``back_material``,
    ``mesh``, ``components``, ``global_ambient``, ``local_viewer``,
    ``two_sided``, ``separate_specular``, ``specular``, ``normals``,
    ``colour_material``, ``cull_face``, ``front_face``, ``background``,
    ``samples``, ``srgb``, ``overlay``, ``view``, ``gltf_scene``,
    ``camera_index``, ``normal_weighting``, ``crease_angle``,
    ``allow_files_under``, ``max_input_size``.

    The module's functions share one :class:`Renderer`, made on first use.
    """
    return _with_shared(lambda r: r.render(scene, model=model, size=size, **options))


def compare(scene=None, *, models=("gouraud", "phong"), reference=None, size=None,
            mask_background=True, diff_scale="log", **options):
    """Renders one scene under several models and measures each against the
    reference (default: the last model), as ``shadelab compare`` does:
    returns a :class:`Comparison` with the renders, the difference and FLIP
    maps and the metrics ``shadelab compare --json`` writes. ``models`` may
    name OpenGL's models (``opengl``, ...) where OpenGL is installed.
    ``diff_scale`` is ``"log"`` or N levels (linear); ``mask_background``
    leaves pixels that are background in both images out of the metrics."""
    return _with_shared(lambda r: r.compare(
        scene, models=models, reference=reference, size=size,
        mask_background=mask_background, diff_scale=diff_scale, **options))


def analytic_sphere(scene=None, *, size=None, with_coverage=False, **options):
    """The exact image of the unit sphere at the origin under the scene's
    camera and lights, lit with its first object's material: each pixel
    centre ray-cast onto the true sphere and the equation evaluated in f64
    with the exact normal, then rounded to 8 bits (what ``shadelab sweep``
    measures the models against). Pixels off the sphere hold the
    background colour; ``with_coverage=True`` also returns an (H, W) bool
    array that is True on the sphere."""
    import numpy as np

    objects, argv = _job(scene, None, size, options)
    native, coverage = _native.analytic_sphere(objects, argv)
    image = Image._from_native(native)
    if with_coverage:
        mask = np.frombuffer(coverage, dtype=np.uint8).reshape(image.shape[:2]).astype(bool)
        return image, mask
    return image


def settings(scene=None, *, model=None, size=None, **options):
    """What a render would use, without rendering: a dict with ``size``,
    ``samples``, ``srgb``, ``model``, ``triangles`` and the loading
    ``warnings``. Raises the errors ``render`` would for bad options or
    scenes."""
    objects, argv = _job(scene, model, size, options)
    return _native.settings(objects, argv)


class Pair:
    """One model measured against the reference.

    ``metrics`` holds what ``shadelab compare --json`` writes for the pair:
    ``max_difference``, ``max_at``, ``mean_absolute_error``, ``rmse``,
    ``psnr_db`` (None when identical), ``over`` (share of pixels over 1, 2,
    4 and 8 levels), ``counted_pixels``, ``masked_pixels``; ``flip`` the
    FLIP error's ``mean`` and percentiles (None above 4096x4096 pixels,
    where ``shadelab compare`` skips FLIP too). ``difference_map`` and
    ``flip_map`` (None when FLIP is skipped) are RGB images with their
    colour bars."""

    def __init__(self, test, reference, native):
        import json

        self.test = test
        self.reference = reference
        self.metrics = json.loads(native["metrics"])
        self.flip = json.loads(native["flip"])
        self.difference_map = Image._from_native(native["difference_map"])
        # FLIP is skipped above 4096x4096 pixels, as `shadelab compare` skips it.
        self.flip_map = (None if native["flip_map"] is None
                         else Image._from_native(native["flip_map"]))

    def __repr__(self):
        m = self.metrics
        flip = "skipped" if self.flip is None else f"{self.flip['mean']:.4f}"
        return (f"Pair({self.test} vs {self.reference}: max {m['max_difference']}, "
                f"mean {m['mean_absolute_error']:.3f}, FLIP {flip})")


class Comparison:
    """What :func:`compare` returns: ``renders`` (model name to
    :class:`Image`, in the order given), ``reference`` (its name),
    ``pairs`` (one :class:`Pair` per other model) and ``side_by_side`` (the
    labelled renders in a row, an RGB image; also what Jupyter shows)."""

    def __init__(self, native):
        renders = [(name, Image._from_native(image)) for name, image in native["renders"]]
        self.renders = dict(renders)
        self.reference = renders[native["reference"]][0]
        self.side_by_side = Image._from_native(native["side_by_side"])
        self.pairs = [Pair(renders[p["test"]][0], self.reference, p) for p in native["pairs"]]

    def __getitem__(self, name):
        return self.renders[name]

    def pair(self, test):
        """The pair measuring model ``test`` against the reference."""
        for p in self.pairs:
            if p.test == test:
                return p
        raise KeyError(f"{test} is not measured against {self.reference}")

    def _repr_png_(self):
        return self.side_by_side.to_png()

    def __repr__(self):
        return f"Comparison(reference {self.reference}: " + "; ".join(map(repr, self.pairs)) + ")"
