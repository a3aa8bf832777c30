r"""Where the course's data live: the project's top-level ``data/`` folder.

The thesis's tables, the scenarios and every assumed parameter (each with the reason for its
value) are plain JSON/CSV files there, so a student can read and change them in one place.

``data/`` is the only copy that is edited. A wheel carries it as the package folder
``lexsdp_teach/data`` (the build maps it there), so the helpers work after a regular
``pip install``; in a clone or an editable install the package reads ``data/`` itself.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

__all__ = ["DATA_DIR", "data_path"]


def _data_dir() -> Path:
    r"""Return the folder that holds the data files.

    Returns
    -------
    pathlib.Path
        ``lexsdp_teach/data`` inside an installed wheel, otherwise the checkout's ``data/``
        next to the package folder.
    """
    packaged = resources.files(__package__ or "lexsdp_teach") / "data"
    # pip installs wheels unzipped, so the packaged folder is a real directory on disk.
    if isinstance(packaged, Path) and packaged.is_dir():
        return packaged
    return Path(__file__).resolve().parents[1] / "data"


DATA_DIR: Path = _data_dir()


def data_path(name: str) -> Path:
    r"""Return the path of the data file ``name``.

    Parameters
    ----------
    name : str
        File name inside the data folder, e.g. ``"kinton.json"``.

    Returns
    -------
    pathlib.Path
        ``DATA_DIR / name``, checked to be a file.

    Raises
    ------
    FileNotFoundError
        If the file is not there, naming the folder that was searched and what it holds.
    """
    path = DATA_DIR / name
    if not path.is_file():
        present = sorted(entry.name for entry in DATA_DIR.iterdir()) if DATA_DIR.is_dir() else []
        raise FileNotFoundError(
            f"data file {name!r} not found in {DATA_DIR} (it holds {present or 'nothing'}) -> "
            "check the name; in a clone, data/ at the project's top level is where the files "
            "are edited; an installed package carries them: reinstall it with `pip install .`"
        )
    return path
