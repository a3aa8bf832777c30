"""The wheel carries the data files: build it, install it outside the checkout, run the helpers.

A student brings the helpers into their own work with a regular ``pip install`` (from a clone,
a git URL or a wheel). The wheel is installed into a fresh virtual environment in a temporary
folder; the dependencies come from this environment's site-packages through a ``.pth`` line
(so nothing is downloaded), and the script runs with no ``PYTHONPATH`` from a folder outside
the checkout, so only the installed copy of ``lexsdp_teach`` can be imported.
"""

import importlib.util
import os
import subprocess
import sys
import sysconfig
import textwrap
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

# The few public calls the installed package must serve, kept in one place to update them
# when the scenarios move.
SCRIPT = textwrap.dedent(
    """
    import sys
    from pathlib import Path

    import lexsdp_teach
    from lexsdp_teach import scenarios
    from lexsdp_teach.datafiles import DATA_DIR
    from lexsdp_teach.robots import Kinton

    prefix = Path(sys.prefix).resolve()
    assert Path(lexsdp_teach.__file__).resolve().is_relative_to(prefix), lexsdp_teach.__file__
    assert DATA_DIR.resolve().is_relative_to(prefix), DATA_DIR

    robot = Kinton.from_data()
    planar = scenarios.planar4_scenario(1).run(progress=False)
    mission = scenarios.uam_mission()
    steps = mission.run(duration=5 * mission.dt, progress=False)
    print("OK", robot.n, planar.q.shape[0], steps.q.shape[0], DATA_DIR)
    """
)


@pytest.fixture(scope="module")
def wheel(tmp_path_factory: pytest.TempPathFactory) -> Path:
    if importlib.util.find_spec("hatchling") is None:
        pytest.fail("the wheel is built with this environment's hatchling: pip install -e '.[dev]'")
    out = tmp_path_factory.mktemp("dist")
    subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "wheel",
            "--quiet",
            "--no-deps",
            "--no-build-isolation",
            "--wheel-dir",
            str(out),
            str(ROOT),
        ],
        check=True,
    )
    (built,) = out.glob("lexsdp_teach-*.whl")
    return built


def test_wheel_carries_every_data_file(wheel: Path) -> None:
    with zipfile.ZipFile(wheel) as archive:
        names = set(archive.namelist())
    expected = {f"lexsdp_teach/data/{p.name}" for p in (ROOT / "data").iterdir() if p.is_file()}
    assert expected, "data/ is empty"
    assert expected <= names, sorted(expected - names)
    assert not any(name.startswith("data/") for name in names), "data/ must live in the package"


def test_installed_wheel_runs_the_scenarios_outside_the_checkout(
    wheel: Path, tmp_path: Path
) -> None:
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True)
    python = venv / "bin" / "python"
    subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "--python",
            str(python),
            "install",
            "--quiet",
            "--no-deps",
            "--no-index",
            str(wheel),
        ],
        check=True,
    )
    site_packages = Path(
        subprocess.run(
            [str(python), "-c", "import sysconfig; print(sysconfig.get_path('purelib'))"],
            check=True,
            capture_output=True,
            text=True,
        ).stdout.strip()
    )
    dependencies = {sysconfig.get_path("purelib"), sysconfig.get_path("platlib")}
    (site_packages / "zz_dependencies.pth").write_text("\n".join(sorted(dependencies)) + "\n")

    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    env["MPLBACKEND"] = "Agg"
    run = subprocess.run(
        [str(python), "-c", SCRIPT],
        cwd=tmp_path,
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert run.returncode == 0, run.stderr[-3000:]
    assert run.stdout.startswith("OK 10 "), run.stdout
