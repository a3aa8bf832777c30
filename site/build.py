r"""Build the course website from the stored executed notebooks: ``python site/build.py``.

Writes ``site/_build/html``; open ``site/_build/html/index.html`` in a browser. The notebooks
are not executed again: the pages show their stored outputs and widget states. MathJax and the
widget manager are fetched once from npm into ``site/_build/npm`` and served by the site
itself, so the pages read with no network.
"""

from __future__ import annotations

import argparse
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SITE = ROOT / "site"
BUILD = SITE / "_build"

# Versions that match the ipywidgets 8 front end the notebooks were stored with.
NPM_PACKAGES = {"mathjax": "3.2.2", "@jupyter-widgets/html-manager": "1.0.15"}


def fetch_assets(build: Path) -> Path:
    r"""Copy MathJax and the widget manager from npm into the site's static folder.

    Parameters
    ----------
    build : pathlib.Path
        The build folder; npm installs into ``build/npm``.

    Returns
    -------
    pathlib.Path
        ``build/static``, with ``mathjax/`` and ``html-manager/``.
    """
    modules = build / "npm" / "node_modules"
    wanted = [f"{name}@{version}" for name, version in NPM_PACKAGES.items()]
    installed = all((modules / name / "package.json").is_file() for name in NPM_PACKAGES)
    if not installed:
        if shutil.which("npm") is None:
            raise SystemExit(
                "site/build.py needs npm (Node.js) once, to fetch "
                + ", ".join(wanted)
                + " into site/_build/npm: install Node.js (Debian: apt-get install npm)"
            )
        subprocess.run(
            [
                "npm",
                "install",
                "--no-save",
                "--no-package-lock",
                "--no-audit",
                "--no-fund",
                "--ignore-scripts",
                "--prefix",
                str(build / "npm"),
                *wanted,
            ],
            check=True,
        )
    static = build / "static"
    shutil.rmtree(static, ignore_errors=True)
    mathjax = modules / "mathjax" / "es5"
    (static / "mathjax" / "output" / "chtml").mkdir(parents=True)
    shutil.copy2(mathjax / "tex-chtml-full.js", static / "mathjax")
    shutil.copytree(
        mathjax / "output" / "chtml" / "fonts", static / "mathjax" / "output" / "chtml" / "fonts"
    )
    shutil.copytree(
        modules / "@jupyter-widgets" / "html-manager" / "dist",
        static / "html-manager",
        ignore=shutil.ignore_patterns("*.map", "*amd.js"),
    )
    return static


def stage_sources(build: Path) -> Path:
    r"""Gather the site's pages in one source folder for Sphinx.

    Parameters
    ----------
    build : pathlib.Path
        The build folder; the sources go to ``build/src``.

    Returns
    -------
    pathlib.Path
        ``build/src``: the site's own pages, README.md, environment.md and the notebooks,
        copied with their times so an unchanged page is not rebuilt.
    """
    source = build / "src"
    shutil.rmtree(source, ignore_errors=True)
    (source / "notebooks").mkdir(parents=True)
    for page in [*SITE.glob("*.md"), ROOT / "README.md", ROOT / "environment.md"]:
        shutil.copy2(page, source)
    for notebook in sorted((ROOT / "notebooks").glob("[0-9][0-9]_*.ipynb")):
        shutil.copy2(notebook, source / "notebooks")
    return source


def main(argv: list[str] | None = None) -> int:
    r"""Build the site and print where it is.

    Parameters
    ----------
    argv : list of str, optional
        Command-line arguments (``--out``, ``--clean``); ``sys.argv[1:]`` when ``None``.

    Returns
    -------
    int
        Sphinx's exit status.
    """
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=BUILD / "html", help="output folder")
    parser.add_argument("--clean", action="store_true", help="rebuild every page")
    args = parser.parse_args(argv)
    if args.clean:
        shutil.rmtree(args.out, ignore_errors=True)
        shutil.rmtree(BUILD / "doctrees", ignore_errors=True)
    fetch_assets(BUILD)
    source = stage_sources(BUILD)
    status = subprocess.run(
        [
            sys.executable,
            "-m",
            "sphinx",
            "-b",
            "html",
            "-q",
            "-c",
            str(SITE),
            "-d",
            str(BUILD / "doctrees"),
            str(source),
            str(args.out),
        ],
        check=False,
    ).returncode
    if status == 0:
        print(f"site built: open {args.out / 'index.html'}")
    return status


if __name__ == "__main__":
    sys.exit(main())
