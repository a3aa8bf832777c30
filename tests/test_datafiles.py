import pytest

from lexsdp_teach.datafiles import DATA_DIR, data_path


def test_data_files_are_found_and_missing_ones_explained():
    assert data_path("kinton.json").parent == DATA_DIR
    with pytest.raises(FileNotFoundError, match="pip install -e"):
        data_path("no_such_file.json")
