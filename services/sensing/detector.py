"""MediaPipe Tasks on frames: FaceLandmarker (with the facial transformation
matrix and, unless turned off, the face blendshapes) and PoseLandmarker, in
video mode, behind a lock (they are not thread-safe). Frames are never kept:
only the features of :class:`Frame`."""

from __future__ import annotations

import importlib.abc
import importlib.machinery
import logging
import sys
import threading
import types
from pathlib import Path

import numpy as np

from heedful.shared.errors import ModelError
from heedful.shared.models import ModelStore

from .geometry import BODY_POINTS, LEFT_EYE_OUTER, NOSE_TIP, RIGHT_EYE_OUTER, Frame, Point, expression, head_angles

log = logging.getLogger(__name__)


def pose_model_path(choice: str, store: ModelStore | None = None) -> Path:
    """The pose model for ``choice`` ("lite" or "full"); lite falls back to full offline."""
    store = store or ModelStore()
    wanted = f"pose_landmarker_{choice}.task"
    if store.has(wanted) or choice == "full":
        return store.path(wanted)
    if store.has("pose_landmarker_full.task"):
        log.warning("%s is not fetched (it has no offline source); using pose_landmarker_full.task", wanted)
        return store.path("pose_landmarker_full.task")
    return store.path(wanted)  # raises the missing-model error naming the fix


_DRAWING = ("mediapipe.tasks.python.vision.drawing_utils", "mediapipe.tasks.python.vision.drawing_styles")


class _NoDrawing(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    """Loads MediaPipe's drawing helpers as empty modules.

    ``mediapipe.tasks.python.vision`` imports them, they import matplotlib,
    and matplotlib writes a font cache into the user's home. The service
    draws nothing and writes nothing, so it does without them.
    """

    def find_spec(self, name: str, path: object, target: object = None) -> importlib.machinery.ModuleSpec | None:
        return importlib.machinery.ModuleSpec(name, self) if name in _DRAWING else None

    def create_module(self, spec: importlib.machinery.ModuleSpec) -> types.ModuleType:
        return types.ModuleType(spec.name)

    def exec_module(self, module: types.ModuleType) -> None:
        pass


def _import_tasks():  # noqa: ANN202 - returns modules
    """MediaPipe and its vision tasks, without the drawing helpers."""
    if not any(isinstance(f, _NoDrawing) for f in sys.meta_path) and not any(n in sys.modules for n in _DRAWING):
        sys.meta_path.insert(0, _NoDrawing())
    import mediapipe as mp
    from mediapipe.tasks.python import BaseOptions, vision

    return mp, BaseOptions, vision


class Detector:
    """Face and pose landmarks for a stream of frames."""

    def __init__(self, *, face: bool = True, pose: bool = True, pose_model: str = "lite", store: ModelStore | None = None,
                 expressions: bool = True) -> None:
        # Imported here so that services which never see a camera never load MediaPipe.
        mp, BaseOptions, vision = _import_tasks()
        self._mp = mp
        self._lock = threading.Lock()
        self._last_ms = -1
        store = store or ModelStore()
        self.face = self.pose = None
        try:
            if face:
                self.face = vision.FaceLandmarker.create_from_options(vision.FaceLandmarkerOptions(
                    base_options=BaseOptions(model_asset_path=str(store.path("face_landmarker.task"))),
                    running_mode=vision.RunningMode.VIDEO, num_faces=1, output_facial_transformation_matrixes=True,
                    output_face_blendshapes=expressions,
                ))
            if pose:
                self.pose = vision.PoseLandmarker.create_from_options(vision.PoseLandmarkerOptions(
                    base_options=BaseOptions(model_asset_path=str(pose_model_path(pose_model, store))),
                    running_mode=vision.RunningMode.VIDEO, num_poses=1,
                ))
        except (RuntimeError, ValueError) as exc:
            self.close()
            raise ModelError(f"MediaPipe could not load a model ({exc}): run `heedful models fetch --force`") from exc

    def process(self, rgb: np.ndarray, t: float, *, pose: bool = True) -> Frame:
        """Features of one RGB frame taken at ``t`` seconds (strictly increasing).

        ``pose=False`` leaves the pose model out for this frame (the schedule's
        choice while nobody is there); the frame then shows no body.
        """
        with self._lock:
            ms = max(int(t * 1000), self._last_ms + 1)
            self._last_ms = ms
            image = self._mp.Image(image_format=self._mp.ImageFormat.SRGB, data=np.ascontiguousarray(rgb))
            face_result = self.face.detect_for_video(image, ms) if self.face else None
            pose_result = self.pose.detect_for_video(image, ms) if self.pose and pose else None
        features: dict = {"face": False}
        if face_result and face_result.face_landmarks:
            lm = face_result.face_landmarks[0]
            yaw, pitch, roll = head_angles(np.asarray(face_result.facial_transformation_matrixes[0]).tolist())
            features.update(face=True, yaw_deg=yaw, pitch_deg=pitch, roll_deg=roll, nose=Point(lm[NOSE_TIP].x, lm[NOSE_TIP].y),
                            face_width=abs(lm[LEFT_EYE_OUTER].x - lm[RIGHT_EYE_OUTER].x))
            if face_result.face_blendshapes:
                scores = {c.category_name: float(c.score) for c in face_result.face_blendshapes[0] if c.category_name}
                features["frown"], features["eyes_closed"], features["jaw_open"] = expression(scores)
        if pose_result and pose_result.pose_landmarks:
            lm = pose_result.pose_landmarks[0]
            features.update(body=True, pose={i: Point(lm[i].x, lm[i].y, lm[i].visibility or 0.0) for i in BODY_POINTS})
        return Frame(t=t, **features)

    def close(self) -> None:
        """Release the MediaPipe graphs."""
        for task in (self.face, self.pose):
            if task is not None:
                task.close()
        self.face = self.pose = None

    def __enter__(self) -> Detector:
        return self

    def __exit__(self, *_exc: object) -> None:
        self.close()
