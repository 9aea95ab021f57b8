"""Writes a PoseLandmarker ``.task`` from MediaPipe's detector and landmark models.

The two ``.tflite`` files are the same in every mediapipe 0.10.21 wheel, so
any platform's wheel will do (a Pi gets them from the x86 one). MediaPipe
reads each model's input normalisation from its TFLite metadata: the
detector takes pixels as (x - 127.5) / 127.5, the landmark model as x / 255.
This module writes that metadata itself with ``flatbuffers`` and the
flatbuffer schemas that the installed (current) mediapipe ships as plain
Python; nothing of the old mediapipe is imported or run.

The output is what mediapipe 0.10.21's metadata writer made, byte for byte,
so the bundle's checksum is pinned in the catalogue and a bundle built on any
machine is verified against it.
"""

from __future__ import annotations

import importlib.util
import io
import types
import zipfile
from functools import cache
from pathlib import Path

import flatbuffers

from heedful.shared.errors import ModelError

#: A fixed date makes the bundle byte-for-byte reproducible.
EPOCH = (1980, 1, 1, 0, 0, 0)
#: The metadata parser version the fields written here need: image
#: properties, normalisation and stats are all in metadata schema 1.0.0.
MIN_PARSER_VERSION = "1.0.0"
METADATA_NAME = b"TFLITE_METADATA"
_INPUT_NAME = "image"
_INPUT_DESCRIPTION = "Input image to be processed."


@cache
def schema(module: str) -> types.ModuleType:
    """One of the flatbuffer schemas in ``mediapipe/tasks/metadata``, loaded by path.

    Loading the file alone keeps ``mediapipe/__init__`` (and its native
    graph runtime) out of the process: the generated code needs only flatbuffers.
    """
    package = importlib.util.find_spec("mediapipe")
    candidates = (
        [Path(root) / "tasks" / "metadata" / f"{module}.py" for root in (package.submodule_search_locations or [])] if package else []
    )
    path = next((c for c in candidates if c.is_file()), None)
    if path is None:
        raise ModelError(f"the installed mediapipe has no tasks/metadata/{module}.py to write the pose bundle with")
    spec = importlib.util.spec_from_file_location(f"heedful_mediapipe_{module}", path)
    assert spec is not None and spec.loader is not None
    found = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(found)
    return found


def image_metadata(model: bytes, name: str, mean: float, std: float) -> bytes:
    """The ``ModelMetadata`` flatbuffer of an RGB image model normalised as (x - mean) / std."""
    md, tflite = schema("metadata_schema_py_generated"), schema("schema_py_generated")
    graph = tflite.Model.GetRootAs(model, 0).Subgraphs(0)
    tensor_name = graph.Tensors(graph.Outputs(0)).Name().decode()

    image = md.TensorMetadataT()
    image.name, image.description = _INPUT_NAME, _INPUT_DESCRIPTION
    image.content = md.ContentT()
    image.content.contentPropertiesType = md.ContentProperties.ImageProperties
    image.content.contentProperties = md.ImagePropertiesT()
    image.content.contentProperties.colorSpace = md.ColorSpaceType.RGB
    normalise = md.ProcessUnitT()
    normalise.optionsType = md.ProcessUnitOptions.NormalizationOptions
    normalise.options = md.NormalizationOptionsT()
    normalise.options.mean, normalise.options.std = [mean], [std]
    image.processUnits = [normalise]
    image.stats = md.StatsT()
    image.stats.min, image.stats.max = [(0.0 - mean) / std], [(255.0 - mean) / std]
    # mediapipe's writer gave every output one shared entry named after the
    # first output tensor; kept, so that the bundle stays byte-identical.
    # MediaPipe reads no output metadata of these models.
    output = md.TensorMetadataT()
    output.name = tensor_name

    graph_md = md.SubGraphMetadataT()
    graph_md.inputTensorMetadata = [image]
    graph_md.outputTensorMetadata = [output] * graph.OutputsLength()
    meta = md.ModelMetadataT()
    meta.name, meta.description = name, f"MediaPipe {name}"
    meta.subgraphMetadata = [graph_md]
    meta.minParserVersion = MIN_PARSER_VERSION
    builder = flatbuffers.Builder(0)
    builder.Finish(meta.Pack(builder), b"M001")
    return bytes(builder.Output())


def with_metadata(model: bytes, metadata: bytes) -> bytes:
    """``model`` with ``metadata`` as its TFLITE_METADATA buffer (replacing any)."""
    tflite = schema("schema_py_generated")
    unpacked = tflite.ModelT.InitFromObj(tflite.Model.GetRootAs(model, 0))
    buffer = tflite.BufferT()
    buffer.data = metadata
    unpacked.buffers = unpacked.buffers or []
    unpacked.metadata = unpacked.metadata or []
    existing = [entry for entry in unpacked.metadata if entry.name == METADATA_NAME]
    if existing:
        unpacked.buffers[existing[0].buffer] = buffer
    else:
        unpacked.buffers.append(buffer)
        entry = tflite.MetadataT()
        entry.name, entry.buffer = METADATA_NAME, len(unpacked.buffers) - 1
        unpacked.metadata.append(entry)
    builder = flatbuffers.Builder(0)
    builder.Finish(unpacked.Pack(builder), b"TFL3")
    return _with_archive(bytes(builder.Output()))


def _with_archive(model: bytes) -> bytes:
    """``model`` followed by its zip of associated files (none here, so an empty zip).

    MediaPipe's writer always appends that zip; it is kept so that the bundle
    stays byte-identical to the one it made.
    """
    out = io.BytesIO(model)
    out.seek(0, io.SEEK_END)
    with zipfile.ZipFile(out, "a"):
        pass
    return out.getvalue()


def write(out: Path, detector: bytes, landmarks: bytes) -> None:
    """Write the ``.task`` bundle of the two models to ``out``."""
    entries = {
        "pose_detector.tflite": with_metadata(detector, image_metadata(detector, "pose_detector", 127.5, 127.5)),
        "pose_landmarks_detector.tflite": with_metadata(landmarks, image_metadata(landmarks, "pose_landmarks_detector", 0.0, 255.0)),
    }
    with zipfile.ZipFile(out, "w", zipfile.ZIP_STORED) as bundle:
        for name, data in entries.items():
            bundle.writestr(zipfile.ZipInfo(name, date_time=EPOCH), data)
