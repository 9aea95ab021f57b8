"""The wheel holds everything heedful reads at run time (issue 25, item 5).

The source tree is copied (without caches), built into a wheel offline
(``pip wheel --no-deps --no-build-isolation``: setuptools from this venv),
installed into a fresh venv without ``-e``, and commands run from that venv
read every data file: each non-Python file of the tree through
``importlib.resources``, and the real loaders (the question bank, the voice
file, the student scenario, the dashboard's page, the ROS 2 package).
The fresh venv borrows this venv's third-party packages through a path file
(not its site directory, so this venv's editable heedful is not seen).
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import sysconfig
import tomllib
import venv
import zipfile
from pathlib import Path

from .conftest import REPO

#: The folders the wheel is built from, and their import names.
PACKAGES = {"shared": "heedful.shared", "services": "heedful.services", "quiz": "heedful.quiz"}
SKIP = shutil.ignore_patterns("__pycache__", "*.pyc", "output")

#: Run in the fresh venv: read every data file through its package, and load each kind with its real loader.
READ_EVERYTHING = r"""
import json, sys
from importlib import resources
from pathlib import Path
import heedful

expected = json.loads(sys.argv[1])
found = {}
for name, files in expected.items():
    root = resources.files(name)
    for rel in files:
        found[f"{name}:{rel}"] = len(root.joinpath(rel).read_bytes())

from heedful.quiz.bank import builtin as bank
from heedful.shared.voice import builtin as voice
from heedful.shared.fallbacks import Fallbacks
from heedful.services.tools.student.scenario import load_scenario
from heedful.services.tools.dashboard.app import STATIC
from heedful.shared.ros2 import PACKAGE_DIR
print(json.dumps({
    "heedful": heedful.__path__[0],
    "files": found,
    "questions": len(bank().questions),
    "voice": type(voice()).__name__,
    "phrases": len(Fallbacks().all_phrases()),
    "scenario": type(load_scenario("default")).__name__,
    "page": '<template id="card-template">' in (STATIC / "index.html").read_text(),
    "ros2": sorted(p.name for p in PACKAGE_DIR.glob("msg/*.msg")),
}))
"""


def data_files() -> dict[str, list[str]]:
    """Every non-Python file under a package folder, by the package that holds it: what the wheel must carry."""
    packages = tomllib.loads((REPO / "pyproject.toml").read_text())["tool"]["setuptools"]["packages"]
    found: dict[str, list[str]] = {}
    for folder, name in PACKAGES.items():
        for path in sorted((REPO / folder).rglob("*")):
            if not path.is_file() or path.suffix in (".py", ".pyc") or "__pycache__" in path.parts:
                continue
            rel = path.relative_to(REPO / folder)
            # The deepest listed package that holds the file.
            parts = rel.parts[:-1]
            owner = next(".".join([name, *parts[:i]]) for i in range(len(parts), -1, -1) if ".".join([name, *parts[:i]]) in packages)
            found.setdefault(owner, []).append(str(path.relative_to(REPO / folder / Path(*owner.split(".")[2:]))))
    return found


def test_every_package_folder_is_listed_in_pyproject() -> None:
    """A new package (a folder with ``__init__.py``) that pyproject.toml does not list would be missing from the wheel."""
    listed = set(tomllib.loads((REPO / "pyproject.toml").read_text())["tool"]["setuptools"]["packages"])
    on_disk = {".".join([name, *init.parent.relative_to(REPO / folder).parts])
               for folder, name in PACKAGES.items() for init in (REPO / folder).rglob("__init__.py")}
    assert on_disk - listed == set(), f"add to [tool.setuptools] packages in pyproject.toml: {sorted(on_disk - listed)}"
    assert listed - on_disk == set(), f"listed but not on disk: {sorted(listed - on_disk)}"


def test_the_wheel_installed_without_editable_mode_reads_every_data_file(tmp_path: Path) -> None:
    source = tmp_path / "source"
    source.mkdir()
    for name in ("pyproject.toml", "README.md"):
        shutil.copy(REPO / name, source / name)
    for folder in PACKAGES:
        shutil.copytree(REPO / folder, source / folder, ignore=SKIP)
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}  # nothing but the wheel may provide heedful
    built = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "--no-index", "-q",
                            "--disable-pip-version-check", "-w", str(tmp_path / "dist"), str(source)],
                           capture_output=True, text=True, env=env, timeout=300)
    assert built.returncode == 0, built.stderr[-3000:]
    (wheel,) = (tmp_path / "dist").glob("heedful-*.whl")
    expected = data_files()
    inside = set(zipfile.ZipFile(wheel).namelist())
    missing = [f"{name}/{rel}" for name, files in expected.items() for rel in files
               if "/".join([*name.split("."), rel]) not in inside]
    assert not missing, f"data files not in the wheel (pyproject.toml's package-data): {missing}"

    fresh = tmp_path / "venv"
    venv.EnvBuilder(with_pip=False).create(fresh)
    python = fresh / "bin" / "python"
    fresh_site = subprocess.run([str(python), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                                capture_output=True, text=True, check=True).stdout.strip()
    # This venv's third-party packages, as a plain path: its .pth files (the editable heedful) are not run.
    (Path(fresh_site) / "borrowed.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    installed = subprocess.run([sys.executable, "-m", "pip", "--python", str(python), "install", "--no-deps", "--no-index", "-q",
                                "--disable-pip-version-check", str(wheel)], capture_output=True, text=True, env=env, timeout=300)
    assert installed.returncode == 0, installed.stderr[-3000:]

    run = subprocess.run([str(python), "-c", READ_EVERYTHING, json.dumps(expected)], capture_output=True, text=True,
                         env=env, cwd=tmp_path, timeout=120)
    assert run.returncode == 0, run.stderr[-3000:]
    report = json.loads(run.stdout.splitlines()[-1])
    assert Path(report["heedful"]).is_relative_to(fresh), f"heedful came from {report['heedful']}, not the wheel"
    assert len(report["files"]) == sum(len(files) for files in expected.values())
    for name, files in expected.items():
        for rel in files:
            assert report["files"][f"{name}:{rel}"] > 0, f"{name}/{rel} is empty in the wheel"
    assert report["questions"] > 10 and report["phrases"] > 10 and report["page"]
    assert report["ros2"] == sorted(p.name for p in (REPO / "shared" / "ros2" / "heedful_msgs" / "msg").glob("*.msg"))

    # The console script too, from the installed package.
    cli = subprocess.run([str(fresh / "bin" / "heedful"), "--help"], capture_output=True, text=True, env=env, timeout=60)
    assert cli.returncode == 0 and "dashboard" in cli.stdout, cli.stderr[-2000:]
