"""hri-sim as a user gets it: the built wheel (not the checkout) installed into a fresh
virtual environment and run from another folder, its models found as package data."""

import json
import os
import shutil
import subprocess
import sys
import sysconfig
from pathlib import Path

import pytest

#: Real processes, physics or long solves: left out by `make test-fast`.
pytestmark = pytest.mark.slow

REPO = Path(__file__).resolve().parent.parent
SOURCES = ("pyproject.toml", "README.md", "LICENSE", "hri_sim", "controllers", "study", "mjcf")


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    """(venv bin folder, site-packages, a run folder outside the checkout)."""
    root = tmp_path_factory.mktemp("wheel")
    src = root / "src"
    src.mkdir()
    for name in SOURCES:   # build from a copy: nothing is written into the checkout
        if (REPO / name).is_dir():
            shutil.copytree(REPO / name, src / name, ignore=shutil.ignore_patterns("__pycache__"))
        else:
            shutil.copy2(REPO / name, src / name)
    dist = root / "dist"
    pip = [sys.executable, "-m", "pip", "--disable-pip-version-check", "--quiet"]
    subprocess.run(pip + ["wheel", "--no-deps", "--no-build-isolation", "-w", str(dist), str(src)],
                   check=True, cwd=root)
    wheel, = dist.glob("hri_sim-*.whl")
    venv = root / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True)
    python = venv / "bin" / "python"
    subprocess.run(pip + ["--python", str(python), "install", "--no-deps", "--no-index", str(wheel)],
                   check=True, cwd=root)
    site = Path(subprocess.run([str(python), "-c", "import sysconfig; print(sysconfig.get_paths()"
                                "['purelib'])"], check=True, capture_output=True, text=True
                               ).stdout.strip())
    # The dependencies come from the test environment's site-packages, added as a plain
    # path (its .pth files, the editable checkout among them, are not processed).
    (site / "test_dependencies.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    run = root / "run"
    run.mkdir()
    return venv / "bin", site, run


def clean_env() -> dict:
    """This environment without PYTHONPATH (nothing may point at the checkout)."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env.setdefault("MUJOCO_GL", "egl")
    return env


def hri_sim(installed, *args):
    bin_dir, _, run = installed
    return subprocess.run([str(bin_dir / "hri-sim"), *args], cwd=run, env=clean_env(),
                          capture_output=True, text=True)


def test_the_installed_package_is_the_wheel_not_the_checkout(installed):
    bin_dir, site, run = installed
    out = subprocess.run([str(bin_dir / "python"), "-c", "import hri_sim, mjcf, controllers, study; "
                          "print(hri_sim.__file__, mjcf.model_path('scene.xml'), controllers.__file__,"
                          " study.__file__)"], cwd=run, capture_output=True, text=True, check=True,
                         env=clean_env())
    for path in out.stdout.split():
        assert Path(path).is_relative_to(site)
    assert (site / "mjcf" / "head" / "assets" / "upper_lid.obj").is_file()


def test_version_comes_from_the_installed_metadata(installed):
    result = hri_sim(installed, "--version")
    assert result.returncode == 0 and result.stdout.strip() == "hri-sim 0.1.0"


def test_the_installed_wheel_runs_a_recorded_physics_session(installed):
    result = hri_sim(installed, "session", "--seconds", "3", "--render-workers", "0", "--out", "s")
    assert result.returncode == 0, result.stderr
    folder = installed[2] / "s"
    summary = json.loads((folder / "summary.json").read_text())
    assert summary["kinematic"] is False and summary["robot_eye_contact_realised"] > 0.5
    assert (folder / "session.rrd").stat().st_size > 10_000


def test_the_installed_wheel_runs_a_physics_study(installed):
    result = hri_sim(installed, "study", "--participants", "2", "--seconds", "3-3", "--workers", "1",
                     "--quiet", "--out", "st")
    assert result.returncode == 0, result.stderr
    manifest = json.loads((installed[2] / "st" / "manifest.json").read_text())
    assert manifest["command"] == "study"
    assert manifest["config"]["design"]["kinematic"] is False
    assert (installed[2] / "st" / "report.md").is_file()


def test_a_deleted_mesh_in_the_installed_copy_is_one_line_naming_it(installed):
    mesh = installed[1] / "mjcf" / "head" / "assets" / "upper_lid.obj"
    kept = mesh.read_bytes()
    mesh.unlink()
    try:
        result = hri_sim(installed, "session", "--seconds", "3", "--out", "broken")
    finally:
        mesh.write_bytes(kept)
    assert result.returncode == 2
    assert len(result.stderr.strip().splitlines()) == 1 and "upper_lid.obj" in result.stderr
    assert not (installed[2] / "broken").exists()


def test_the_installed_wheel_makes_the_gymnasium_env_from_its_entry_point(installed):
    bin_dir, site, run = installed
    code = ("from importlib.metadata import entry_points; import gymnasium; "
            "ep, = entry_points(group='gymnasium.envs', name='hri_sim'); ep.load()(); "
            "env = gymnasium.make('hri_sim/EyeContact-v1', seconds=2, render_mode='rgb_array'); "
            "env.reset(seed=0); env.step(1); import hri_sim; "
            "print(env.render().shape, hri_sim.__file__)")
    out = subprocess.run([str(bin_dir / "python"), "-c", code], cwd=run, capture_output=True,
                         text=True, env=clean_env())
    assert out.returncode == 0, out.stderr
    shape, module = out.stdout.strip().rsplit(" ", 1)
    assert shape == "(240, 320, 3)" and Path(module).is_relative_to(site)
