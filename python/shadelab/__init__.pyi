"""Type hints for shadelab (docs/python.md describes each call)."""

import os
from typing import Any, Iterable, Literal, Mapping, Sequence, Union, overload

import numpy as np
import numpy.typing as npt

from ._errors import (
    DeviceLostError as DeviceLostError,
    InvalidSceneError as InvalidSceneError,
    NoDeviceError as NoDeviceError,
    OpenGLUnavailableError as OpenGLUnavailableError,
    OptionError as OptionError,
    SceneNotFoundError as SceneNotFoundError,
    ShadelabError as ShadelabError,
)

__version__: str

MODELS: tuple[str, ...]
OPENGL_MODELS: tuple[str, ...]
MESHES: tuple[str, ...]

ModelName = Literal[
    "flat", "interpolation", "gouraud", "phong", "gl-flat",
    "opengl", "opengl-faceted", "opengl-flat", "opengl-glsl",
]
Size = Union[int, tuple[int, int]]
ArrayLike = npt.ArrayLike
SceneSource = Union[None, str, os.PathLike[str], "Scene"]

class Image(np.ndarray[Any, np.dtype[np.uint8]]):
    """(height, width, 4) RGBA or (height, width, 3) RGB uint8 pixels."""
    @property
    def width(self) -> int: ...
    @property
    def height(self) -> int: ...
    def to_png(self) -> bytes: ...
    def save(self, path: Union[str, os.PathLike[str]]) -> None: ...
    def to_pil(self) -> Any: ...
    def _repr_png_(self) -> Union[bytes, None]: ...

class Mesh:
    positions: npt.NDArray[np.float32]
    normals: npt.NDArray[np.float32]
    indices: npt.NDArray[np.uint32]
    texcoords: Union[npt.NDArray[np.float32], None]
    colours: Union[npt.NDArray[np.float32], None]
    def __init__(self, positions: ArrayLike, normals: ArrayLike, indices: ArrayLike,
                 texcoords: Union[ArrayLike, None] = ..., colours: Union[ArrayLike, None] = ...) -> None: ...
    @classmethod
    def from_arrays(cls, positions: ArrayLike, normals: ArrayLike, indices: ArrayLike,
                    texcoords: Union[ArrayLike, None] = ..., colours: Union[ArrayLike, None] = ...) -> "Mesh": ...
    @property
    def triangle_count(self) -> int: ...

Colour = Union[float, Sequence[float], ArrayLike]

class Material:
    def __init__(self, colour: Union[Colour, None] = ..., *, ambient: Union[Colour, None] = ...,
                 diffuse: Union[Colour, None] = ..., specular: Union[Colour, None] = ...,
                 emission: Union[Colour, None] = ..., shininess: Union[float, None] = ...,
                 alpha: Union[float, None] = ...) -> None: ...
    def spec(self) -> str: ...

class Light:
    def __init__(self, kind: Literal["directional", "point", "spot"], *,
                 position: Union[ArrayLike, None] = ..., direction: Union[ArrayLike, None] = ...,
                 colour: Union[Colour, None] = ..., ambient: Union[Colour, None] = ...,
                 diffuse: Union[Colour, None] = ..., specular: Union[Colour, None] = ...,
                 attenuation: Union[ArrayLike, None] = ..., cutoff: Union[float, None] = ...,
                 exponent: Union[float, None] = ...,
                 space: Union[Literal["world", "eye"], None] = ...) -> None: ...
    @classmethod
    def point(cls, position: ArrayLike, **keys: Any) -> "Light": ...
    @classmethod
    def directional(cls, direction: ArrayLike, **keys: Any) -> "Light": ...
    @classmethod
    def spot(cls, position: ArrayLike, direction: Union[ArrayLike, None] = ..., **keys: Any) -> "Light": ...
    def spec(self) -> str: ...

class Camera:
    def __init__(self, eye: Union[ArrayLike, None] = ..., target: Union[ArrayLike, None] = ...,
                 up: Union[ArrayLike, None] = ..., fov: Union[float, None] = ...,
                 ortho: Union[bool, float, None] = ...) -> None: ...

class Object:
    def __init__(self, mesh: Union[str, Mesh] = ..., material: Union[Material, str, None] = ..., *,
                 back_material: Union[Material, str, None] = ...,
                 transform: Union[ArrayLike, None] = ...) -> None: ...

class Scene:
    objects: list[Object]
    def __init__(self, objects: Union[Object, Iterable[Object]], *,
                 lights: Union[Light, str, Sequence[Union[Light, str]], None] = ...,
                 camera: Union[Camera, None] = ...,
                 background: Union[ArrayLike, None] = ..., **options: Any) -> None: ...

class Pair:
    test: str
    reference: str
    metrics: dict[str, Any]
    flip: Union[dict[str, float], None]
    difference_map: Image
    flip_map: Union[Image, None]

class Comparison:
    renders: dict[str, Image]
    reference: str
    pairs: list[Pair]
    side_by_side: Image
    def __getitem__(self, name: str) -> Image: ...
    def pair(self, test: str) -> Pair: ...
    def _repr_png_(self) -> bytes: ...

class Frames:
    """The images of a sequence, handed over as they are rendered."""
    def __iter__(self) -> "Frames": ...
    def __next__(self) -> Image: ...
    def __length_hint__(self) -> int: ...
    def close(self) -> None: ...
    def __enter__(self) -> "Frames": ...
    def __exit__(self, *exc: Any) -> None: ...

FrameSource = Union[SceneSource, tuple[SceneSource, Mapping[str, Any]]]

class Renderer:
    def __init__(self, *, device: Union[str, int, None] = ..., validation: Union[bool, None] = ...) -> None: ...
    @property
    def device_name(self) -> str: ...
    def render(self, scene: SceneSource = ..., *, model: Union[ModelName, str, None] = ...,
               size: Union[Size, None] = ..., **options: Any) -> Image: ...
    def render_many(self, frames: Iterable[FrameSource]) -> list[Image]: ...
    def iter_many(self, frames: Iterable[FrameSource]) -> Frames: ...
    def turntable(self, frames: int, scene: SceneSource = ..., *, model: Union[ModelName, str, None] = ...,
                  size: Union[Size, None] = ..., **options: Any) -> list[Image]: ...
    def iter_turntable(self, frames: int, scene: SceneSource = ..., *, model: Union[ModelName, str, None] = ...,
                       size: Union[Size, None] = ..., **options: Any) -> Frames: ...
    def orbit_light(self, frames: int, scene: SceneSource = ..., *, model: Union[ModelName, str, None] = ...,
                    size: Union[Size, None] = ..., **options: Any) -> list[Image]: ...
    def iter_orbit_light(self, frames: int, scene: SceneSource = ..., *, model: Union[ModelName, str, None] = ...,
                         size: Union[Size, None] = ..., **options: Any) -> Frames: ...
    def compare(self, scene: SceneSource = ..., *, models: Union[str, Sequence[str]] = ...,
                reference: Union[str, None] = ..., size: Union[Size, None] = ...,
                mask_background: bool = ..., diff_scale: Union[str, int] = ...,
                **options: Any) -> Comparison: ...
    def validation_counts(self) -> tuple[int, int]: ...
    def close(self) -> None: ...
    def __enter__(self) -> "Renderer": ...
    def __exit__(self, *exc: Any) -> None: ...

def render(scene: SceneSource = ..., *, model: Union[ModelName, str, None] = ...,
           size: Union[Size, None] = ..., **options: Any) -> Image: ...
def compare(scene: SceneSource = ..., *, models: Union[str, Sequence[str]] = ...,
            reference: Union[str, None] = ..., size: Union[Size, None] = ...,
            mask_background: bool = ..., diff_scale: Union[str, int] = ...,
            **options: Any) -> Comparison: ...
@overload
def analytic_sphere(scene: SceneSource = ..., *, size: Union[Size, None] = ...,
                    with_coverage: Literal[False] = ..., **options: Any) -> Image: ...
@overload
def analytic_sphere(scene: SceneSource = ..., *, size: Union[Size, None] = ...,
                    with_coverage: Literal[True], **options: Any) -> tuple[Image, npt.NDArray[np.bool_]]: ...
def settings(scene: SceneSource = ..., *, model: Union[ModelName, str, None] = ...,
             size: Union[Size, None] = ..., **options: Any) -> dict[str, Any]: ...
