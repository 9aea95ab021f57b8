"""Real photographs for perception tests: scikit-image ships them."""

from __future__ import annotations

import cv2
import numpy as np
import skimage.data


def astronaut() -> np.ndarray:
    """A real face and shoulders (512x512 RGB)."""
    return np.ascontiguousarray(skimage.data.astronaut())


def grace_hopper() -> np.ndarray:
    """A real portrait with a resting face (Matplotlib's sample data), its top 512x512 (RGB)."""
    from pathlib import Path

    import matplotlib

    path = Path(matplotlib.get_data_path()) / "sample_data" / "grace_hopper.jpg"
    return np.ascontiguousarray(cv2.cvtColor(cv2.imread(str(path)), cv2.COLOR_BGR2RGB)[:512, :512])


def lfw_face(index: int, size: int = 512) -> np.ndarray:
    """One of the hundred faces of scikit-image's LFW subset (25x25 grey crops), enlarged to ``size``."""
    grey = (skimage.data.lfw_subset()[index] * 255).astype(np.uint8)
    grey = cv2.resize(grey, (size, size), interpolation=cv2.INTER_CUBIC)
    return np.ascontiguousarray(np.stack([grey] * 3, axis=-1))


def blank(shape: tuple[int, int, int] = (512, 512, 3)) -> np.ndarray:
    return np.full(shape, 127, np.uint8)


def noise(seed: int = 0, shape: tuple[int, int, int] = (512, 512, 3)) -> np.ndarray:
    return np.random.default_rng(seed).integers(0, 256, shape, dtype=np.uint8)


def shifted(image: np.ndarray, dx: float, dy: float = 0, angle: float = 0.0) -> np.ndarray:
    """The photograph moved and turned in the frame, as a child shifting in their seat."""
    h, w = image.shape[:2]
    matrix = cv2.getRotationMatrix2D((w / 2, h / 2), angle, 1.0)
    matrix[:, 2] += (dx, dy)
    return cv2.warpAffine(image, matrix, (w, h), borderMode=cv2.BORDER_REPLICATE)


def empty_scene() -> np.ndarray:
    """A real photograph with no person in it (a cat on a sofa), as the camera sees an empty seat."""
    return np.ascontiguousarray(cv2.resize(skimage.data.chelsea(), (512, 512), interpolation=cv2.INTER_AREA))


_TURNED: dict[float, np.ndarray] = {}


def turned(degrees: float = -50.0) -> np.ndarray:
    """The astronaut with her head turned about its vertical axis, made from the photograph itself.

    MediaPipe's own 3D face landmarks of the frontal photograph are rotated by
    ``degrees`` and the photograph is warped piecewise-affinely onto them
    (the hair, the body and the background stay where they are). -50 degrees
    gives a head MediaPipe still finds, at a yaw of about -37 degrees.
    """
    if degrees in _TURNED:
        return _TURNED[degrees]
    import mediapipe as mp
    from mediapipe.tasks.python import BaseOptions, vision
    from skimage.transform import PiecewiseAffineTransform, warp

    from heedful.shared.models import ModelStore

    face = astronaut()
    options = vision.FaceLandmarkerOptions(
        base_options=BaseOptions(model_asset_path=str(ModelStore().path("face_landmarker.task"))), num_faces=1
    )
    with vision.FaceLandmarker.create_from_options(options) as landmarker:
        found = landmarker.detect(mp.Image(image_format=mp.ImageFormat.SRGB, data=face))
    h, w = face.shape[:2]
    points = np.array([(p.x * w, p.y * h, p.z * w) for p in found.face_landmarks[0]])
    centre = points.mean(axis=0)
    angle = np.radians(degrees)
    rotated_x = centre[0] + (points[:, 0] - centre[0]) * np.cos(angle) + (points[:, 2] - centre[2]) * np.sin(angle)
    # A ring around the head and the picture's border stay fixed.
    radius = 0.8 * np.ptp(points[:, 0])
    around = np.linspace(0, 2 * np.pi, 24, endpoint=False)
    ring = np.c_[centre[0] + radius * np.cos(around), centre[1] + 1.3 * radius * np.sin(around)]
    border = np.array([[0, 0], [w - 1, 0], [w - 1, h - 1], [0, h - 1], [w // 2, 0], [w - 1, h // 2], [w // 2, h - 1], [0, h // 2]], float)
    source = np.vstack([points[:, :2], ring, border])
    target = np.vstack([np.c_[rotated_x, points[:, 1]], ring, border])
    if hasattr(PiecewiseAffineTransform, "from_estimate"):  # scikit-image 0.26 on
        transform = PiecewiseAffineTransform.from_estimate(target, source)
    else:
        transform = PiecewiseAffineTransform()
        transform.estimate(target, source)
    image = warp(face, transform, output_shape=face.shape[:2], mode="edge", preserve_range=True).astype(np.uint8)
    _TURNED[degrees] = np.ascontiguousarray(image)
    return _TURNED[degrees]
