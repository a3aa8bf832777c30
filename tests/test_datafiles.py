import json
from pathlib import Path

import pytest

from lexsdp_teach.datafiles import DATA_DIR, data_path

ROOT = Path(__file__).resolve().parents[1]


def test_a_checkout_reads_the_top_level_data_folder():
    # Run from a clone (or an editable install): data/ itself, not a copy, is read.
    assert DATA_DIR == ROOT / "data"
    assert data_path("kinton.json").parent == DATA_DIR
    assert json.loads(data_path("kinton.json").read_text(encoding="utf-8"))["joints"]


def test_a_missing_file_is_named_with_the_folder_and_what_it_holds():
    with pytest.raises(FileNotFoundError, match=r"'no_such_file.json'.*kinton\.json.*pip install"):
        data_path("no_such_file.json")
