"""biomech.viz.pictures: the README pictures command (the pictures themselves take a browser and
~30 s, so the suite only checks the command line; the browser path is tested in
test_viz_browser.py)."""

import pytest

from biomech.errors import InvalidInputError
from biomech.viz.pictures import PICTURES, main


def test_unknown_picture_names_list_the_valid_ones(tmp_path):
    with pytest.raises(InvalidInputError, match=r"unknown pictures \['dancing'\]; valid: models, "):
        main([str(tmp_path), "dancing"])
    assert "models" in PICTURES and not any(tmp_path.iterdir())
