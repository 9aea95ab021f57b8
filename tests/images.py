"""Real photographs for perception tests: scikit-image ships them."""

from __future__ import annotations

import cv2
import numpy as np
import skimage.data


def astronaut() -> np.ndarray:
    """A real face and shoulders (512x512 RGB)."""
    return np.ascontiguousarray(skimage.data.astronaut())


def blank(shape: tuple[int, int, int] = (512, 512, 3)) -> np.ndarray:
    return np.full(shape, 127, np.uint8)


def noise(seed: int = 0, shape: tuple[int, int, int] = (512, 512, 3)) -> np.ndarray:
    return np.random.default_rng(seed).integers(0, 256, shape, dtype=np.uint8)


def shifted(image: np.ndarray, dx: int, dy: int = 0, angle: float = 0.0) -> np.ndarray:
    """The photograph moved and turned in the frame, as a child shifting in their seat."""
    h, w = image.shape[:2]
    matrix = cv2.getRotationMatrix2D((w / 2, h / 2), angle, 1.0)
    matrix[:, 2] += (dx, dy)
    return cv2.warpAffine(image, matrix, (w, h), borderMode=cv2.BORDER_REPLICATE)
