r"""Where the course's data live: the project's top-level ``data/`` folder.

The thesis's tables, the scenarios and every assumed parameter (each with the reason for its
value) are plain JSON/CSV files there, so a student can read and change them in one place.
"""

from __future__ import annotations

from pathlib import Path

__all__ = ["DATA_DIR", "data_path"]

DATA_DIR = Path(__file__).resolve().parents[1] / "data"


def data_path(name: str) -> Path:
    """Return the path of ``name`` in ``data/``; raise a clear error if it is not there."""
    path = DATA_DIR / name
    if not path.is_file():
        raise FileNotFoundError(
            f"{path} not found: the data files ship with the project's repository, not with a "
            "wheel -> install the package from a clone with `pip install -e .`"
        )
    return path
