"""The models store: checksums on download, clear errors for missing and damaged files.

Official downloads are exercised against a real HTTP server on loopback; no
test reaches outside this machine or fetches from a registry.
"""

from __future__ import annotations

import hashlib
import http.server
import io
import threading
import zipfile
from collections.abc import Iterator
from pathlib import Path

import pytest

from heedful.services.tools.models.catalogue import MODELS, Download, Model, for_profile
from heedful.services.tools.models.fetch import ModelFetcher
from heedful.shared.errors import ModelError
from heedful.shared.models import ModelStore, digest


@pytest.fixture
def files_server(tmp_path: Path) -> Iterator[tuple[str, Path]]:
    """A real HTTP server on loopback serving a folder."""
    root = tmp_path / "www"
    root.mkdir()
    handler = lambda *a, **k: http.server.SimpleHTTPRequestHandler(*a, directory=str(root), **k)  # noqa: E731
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    yield f"http://127.0.0.1:{server.server_port}", root
    server.shutdown()


def zipped_model() -> bytes:
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w") as zf:
        zf.writestr("tiny-model/am/final.mdl", b"acoustic")
        zf.writestr("tiny-model/conf/model.conf", b"--sample-frequency=16000\n")
    return buf.getvalue()


def test_official_download_is_checked_unpacked_and_recorded(files_server, tmp_path: Path) -> None:
    url, root = files_server
    data = zipped_model()
    (root / "tiny.zip").write_bytes(data)
    model = Model(name="tiny-model", kind="dir", used_by="test",
                  official=(Download(f"{url}/tiny.zip", hashlib.sha256(data).hexdigest(), unpack="zip"),))
    store = ModelFetcher(tmp_path / "models")
    assert store.fetch(model, "official") == "official"
    path = store.path("tiny-model")
    assert (path / "am" / "final.mdl").read_bytes() == b"acoustic"
    assert store.manifest()["tiny-model"]["sha256"] == digest(path)
    assert store.fetch(model, "official") == "present"


def test_a_download_with_the_wrong_checksum_is_refused(files_server, tmp_path: Path) -> None:
    url, root = files_server
    (root / "face.task").write_bytes(b"not the real model")
    model = Model(name="face.task", kind="file", used_by="test", official=(Download(f"{url}/face.task", "0" * 64),))
    store = ModelFetcher(tmp_path / "models")
    with pytest.raises(ModelError, match="sha256"):
        store.fetch(model, "official")
    assert not (tmp_path / "models" / "face.task").exists()
    assert [p.name for p in (tmp_path / "models").iterdir()] == [], "staging files were left behind"


def test_unreachable_official_source_is_a_clear_error(files_server, tmp_path: Path) -> None:
    url, _ = files_server
    model = Model(name="gone.task", kind="file", used_by="test", official=(Download(f"{url}/nothing-here.task", None),))
    with pytest.raises(ModelError, match="could not fetch gone.task: official: .*404"):
        ModelFetcher(tmp_path / "models").fetch(model, "official")


def test_missing_and_damaged_models_name_the_file_and_the_fix(files_server, tmp_path: Path) -> None:
    url, root = files_server
    (root / "m.task").write_bytes(b"model bytes")
    store = ModelFetcher(tmp_path / "models")
    with pytest.raises(ModelError, match=r"m\.task is missing .*heedful models fetch m\.task"):
        store.path("m.task")
    store.fetch(Model(name="m.task", kind="file", used_by="test", official=(Download(f"{url}/m.task", None),)), "official")
    (tmp_path / "models" / "m.task").write_bytes(b"model bytez")
    with pytest.raises(ModelError, match=r"m\.task is damaged .*heedful models fetch --force m\.task"):
        store.path("m.task")


def test_every_catalogue_model_has_a_pinned_or_recorded_route() -> None:
    for model in MODELS:
        assert model.official or model.registry, model.name
        assert model.profiles, f"{model.name}: no set-up profile fetches it"
        for member in model.registry:
            assert "==" in member.package, f"{model.name}: registry packages are pinned to a version"


def test_the_edge_profile_fetches_what_the_pi_loads_and_no_more() -> None:
    edge = {model.name for model in for_profile("edge")}
    assert {"face_landmarker.task", "pose_landmarker_full.task", "en_US-joe-medium", "vosk-model-small-en-us-0.15"} <= edge
    assert not edge & {"faster-whisper-base", "SmolLM2-135M-Instruct.Q4_1.gguf", "gemma-3-270m-q4_k_m.gguf", "vosk-model-small-ko-0.22"}
    assert {model.name for model in for_profile("host")} == {"SmolLM2-135M-Instruct.Q4_1.gguf", "gemma-3-270m-q4_k_m.gguf",
                                                           "all-MiniLM-L6-v2-int8"}
    assert for_profile("all") == list(MODELS)


def test_set_up_fetched_the_offline_models() -> None:
    """What ./run's set-up put in the models directory is there and intact."""
    store = ModelStore()
    for name in ("face_landmarker.task", "pose_landmarker_full.task", "en_US-joe-medium",
                 "faster-whisper-base", "vosk-model-small-ko-0.22", "SmolLM2-135M-Instruct.Q4_1.gguf",
                 "gemma-3-270m-q4_k_m.gguf", "all-MiniLM-L6-v2-int8"):
        assert store.path(name).exists()


def test_the_pose_bundle_writer_is_a_fixed_point_of_the_fetched_bundle(tmp_path: Path) -> None:
    """Its models, written again, give the same bytes; their metadata says how MediaPipe normalises pixels."""
    from heedful.services.tools.models import pose_bundle
    from heedful.services.tools.models.catalogue import POSE_BUNDLE_SHA

    fetched = ModelStore().path("pose_landmarker_full.task")
    with zipfile.ZipFile(fetched) as bundle:
        detector, landmarks = bundle.read("pose_detector.tflite"), bundle.read("pose_landmarks_detector.tflite")
    again = tmp_path / "again.task"
    pose_bundle.write(again, detector, landmarks)
    assert digest(again) == digest(fetched) == POSE_BUNDLE_SHA
    md, tflite = pose_bundle.schema("metadata_schema_py_generated"), pose_bundle.schema("schema_py_generated")
    for model, mean, std in ((detector, 127.5, 127.5), (landmarks, 0.0, 255.0)):
        root = tflite.Model.GetRootAs(model, 0)
        (entry,) = [root.Metadata(i) for i in range(root.MetadataLength()) if root.Metadata(i).Name() == pose_bundle.METADATA_NAME]
        meta = md.ModelMetadataT.InitFromObj(md.ModelMetadata.GetRootAs(root.Buffers(entry.Buffer()).DataAsNumpy().tobytes(), 0))
        options = meta.subgraphMetadata[0].inputTensorMetadata[0].processUnits[0].options
        assert (list(options.mean), list(options.std)) == ([mean], [std])
