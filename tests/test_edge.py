"""The edge installs on a Raspberry Pi 5 and gets its models there.

These tests ask the package index (the one network this project uses) and
install nothing: pip resolves the edge profile for aarch64 as a Pi would, so
a dependency without an arm64 wheel fails here before it fails on a Pi.
The pose bundle is rebuilt from the platform-independent files of a wheel
and must come out byte for byte as pinned, and detect as the fetched one.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tomllib
import zipfile
from pathlib import Path

import pytest
from packaging.requirements import Requirement

from heedful.services.tools.models.catalogue import BY_NAME, POSE_BUNDLE_SHA
from heedful.services.tools.models.fetch import ModelFetcher
from heedful.shared.models import ModelStore, digest

from . import images
from .conftest import REPO

PYPROJECT = tomllib.loads((REPO / "pyproject.toml").read_text())
#: Raspberry Pi OS 12 has glibc 2.36; wheels for glibc 2.28 and older install
#: there. pip takes --platform literally, so every accepted tag is named:
#: vosk's arm64 wheel is manylinux2014 only, and pip on a Pi also takes linux_aarch64.
PI_PLATFORMS = [f"manylinux_2_{minor}_aarch64" for minor in range(28, 16, -1)] + ["manylinux2014_aarch64", "linux_aarch64"]
#: Pure-Python packages published only as source (vosk's srt, the checker's names): built here into a wheel,
#: which then installs anywhere (the Pi's pip builds them the same way).
SOURCE_ONLY = ("srt", "names")
#: mediapipe requirements that ./run leaves out on purpose (pyproject's [tool.heedful]).
LEFT_OUT = {"opencv-contrib-python", "matplotlib"}
#: What the edge profile must not pull in.
#: faster-whisper (and CTranslate2) are on the Pi since issue 28: tiny.en is its English recogniser.
NOT_ON_A_PI = {"llama-cpp-python", "torch", "pytest", "scikit-image", "matplotlib"}


def pip(*args: str, timeout: float = 240) -> subprocess.CompletedProcess[str]:
    result = subprocess.run([sys.executable, "-m", "pip", "--disable-pip-version-check", *args],
                            capture_output=True, text=True, timeout=timeout)
    assert result.returncode == 0, result.stderr[-3000:]
    return result


def resolve(requirements: list[str], platforms: list[str], python: str, tmp: Path, *extra: str) -> dict[str, dict]:
    """What pip would install for ``platforms`` and ``python``, by normalised name (resolution only)."""
    report = tmp / f"report-{python}-{len(list(tmp.iterdir()))}.json"
    tags = [arg for platform in platforms for arg in ("--platform", platform)]
    pip("install", "--dry-run", "--ignore-installed", "--quiet", "--only-binary=:all:", *tags, "--python-version", python,
        "--implementation", "cp", "--target", str(tmp / "target"), "--report", str(report), *extra, *requirements)
    installs = json.loads(report.read_text())["install"]
    return {Requirement(item["metadata"]["name"]).name.lower().replace("_", "-"): item for item in installs}


@pytest.fixture(scope="module")
def wheelhouse(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Wheels built here from the source-only pure-Python packages."""
    house = tmp_path_factory.mktemp("wheelhouse")
    pip("wheel", "--no-deps", "--quiet", "-w", str(house), *SOURCE_ONLY)
    return house


def edge_requirements() -> tuple[list[str], list[str]]:
    """(requirements installed with their dependencies, those installed without)."""
    project = PYPROJECT["project"]
    return [*project["dependencies"], *project["optional-dependencies"]["edge"]], PYPROJECT["tool"]["heedful"][
        "install-without-dependencies"
    ]


def test_source_only_packages_build_to_wheels_for_any_platform(wheelhouse: Path) -> None:
    built = sorted(p.name for p in wheelhouse.glob("*.whl"))
    assert len(built) == len(SOURCE_ONLY), built
    assert all(name.endswith("-py3-none-any.whl") or name.endswith("-py2.py3-none-any.whl") for name in built), built


@pytest.mark.parametrize("python", ["3.11", "3.12"])
def test_every_edge_dependency_has_an_arm64_wheel(python: str, tmp_path: Path, wheelhouse: Path) -> None:
    with_deps, without_deps = edge_requirements()
    resolved = resolve(with_deps, PI_PLATFORMS, python, tmp_path, "--find-links", str(wheelhouse))
    alone = resolve(without_deps, PI_PLATFORMS, python, tmp_path, "--no-deps")
    for name, item in {**resolved, **alone}.items():
        wheel = item["download_info"]["url"].rsplit("/", 1)[-1]
        assert wheel.endswith(".whl"), f"{name} resolves to {wheel}, not a wheel"
        platform_tag = wheel[:-4].split("-")[-1]
        assert platform_tag == "any" or "aarch64" in platform_tag, f"{name}: {wheel} is not for arm64"
    assert not NOT_ON_A_PI & set(resolved), f"the edge profile pulls {NOT_ON_A_PI & set(resolved)}"
    # The packages installed without their requirements get them from [edge].
    for name, item in alone.items():
        for spec in item["metadata"].get("requires_dist", []):
            needed = Requirement(spec)
            if needed.marker and not needed.marker.evaluate({"python_version": python, "extra": ""}):
                continue
            wanted = needed.name.lower().replace("_", "-")
            assert wanted in LEFT_OUT or wanted in resolved, f"{name} needs {spec}, which the edge profile does not install"
            if wanted in resolved:
                version = resolved[wanted]["metadata"]["version"]
                assert needed.specifier.contains(version, prereleases=True), f"{name} needs {spec}; the edge resolves {wanted} {version}"


def test_the_pose_wheel_is_there_for_any_machine(tmp_path: Path) -> None:
    """The wheel the pose bundle comes from resolves whatever this machine is (a Pi has none of its own)."""
    member = BY_NAME["pose_landmarker_full.task"].registry[0]
    tag, python = member.platform.rsplit("-", 1)
    resolved = resolve([member.package], [tag], python, tmp_path, "--no-deps")
    assert resolved["mediapipe"]["metadata"]["version"] == member.package.split("==")[1]


def test_the_pose_bundle_rebuilds_byte_for_byte_and_detects_as_the_fetched_one(tmp_path: Path) -> None:
    from heedful.services.sensing.detector import Detector

    fetcher = ModelFetcher(tmp_path / "models")
    assert fetcher.fetch(BY_NAME["pose_landmarker_full.task"], "registry") == "registry"
    rebuilt = fetcher.path("pose_landmarker_full.task")
    assert digest(rebuilt) == POSE_BUNDLE_SHA
    with zipfile.ZipFile(rebuilt) as bundle:
        assert sorted(bundle.namelist()) == ["pose_detector.tflite", "pose_landmarks_detector.tflite"]

    def landmarks(store: ModelStore) -> dict:
        with Detector(face=False, pose_model="full", store=store) as detector:
            for i in range(3):
                frame = detector.process(images.astronaut(), 1.0 + i / 10)
        assert frame.body
        return frame.pose

    here = landmarks(ModelStore(tmp_path / "models"))
    fetched = landmarks(ModelStore())
    assert here == fetched


def run_script(*args: str, venv: Path) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "HEEDFUL_VENV": str(venv)}
    return subprocess.run([str(REPO / "run"), *args], capture_output=True, text=True, timeout=60, env=env)


def test_run_refuses_an_unknown_set_up_profile(tmp_path: Path) -> None:
    result = run_script("setup", "--pi", venv=tmp_path / "venv")
    assert result.returncode == 2 and "--all, --edge or --host" in result.stderr
    assert not (tmp_path / "venv").exists(), "an unknown profile still made a .venv"


@pytest.mark.parametrize("command", ["test", "demo"])
def test_a_pi_set_up_keeps_to_its_profile(command: str, tmp_path: Path) -> None:
    """The tests and the demo need llama.cpp and pytest: on an edge .venv they say how to get them, and install nothing."""
    venv = tmp_path / "venv"
    venv.mkdir()
    (venv / ".heedful-profile").write_text("edge\n")
    result = run_script(command, venv=venv)
    assert result.returncode == 2 and "./run setup --all" in result.stderr
    assert sorted(p.name for p in venv.iterdir()) == [".heedful-profile"]
