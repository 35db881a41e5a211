"""The import paths of sedmag 0.2 keep working for one release (sedmag._compat): every
name of every old module is the very object of its new home, with a DeprecationWarning
that names the new home."""

from __future__ import annotations

import importlib
import subprocess
import sys

import pytest

import sedmag  # noqa: F401  (installs the old paths)
from sedmag._compat import MOVED, RENAMED


@pytest.mark.parametrize("old", sorted(MOVED))
def test_every_name_of_an_old_module_is_the_new_object(old):
    module = importlib.import_module(old)
    for name, home in MOVED[old].items():
        assert getattr(module, name) is getattr(importlib.import_module(home), name), name


def test_a_renamed_name_is_its_new_object():
    from sedmag.results import write_files  # type: ignore[attr-defined]

    from sedmag.io.commit import commit_files

    assert write_files is commit_files
    assert RENAMED["sedmag.results"]["write_files"] == ("sedmag.io.commit", "commit_files")


def test_an_old_path_warns_with_its_new_home():
    code = ("import warnings; warnings.simplefilter('error');\n"
            "try:\n    import sedmag.simulator\nexcept DeprecationWarning as w:\n    print(w)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout
    assert "sedmag.simulator is an import path of sedmag 0.2" in out
    assert "sedmag.world.mission" in out and "sedmag.world.truth" in out


def test_a_name_the_old_module_never_had_is_an_attribute_error():
    import sedmag.simulator  # type: ignore[import-not-found]

    with pytest.raises(AttributeError, match="sedmag 0.3 moved its names"):
        sedmag.simulator.no_such_name  # noqa: B018


def test_the_old_paths_do_not_hide_a_real_module():
    """An old path is made only where no module of that name exists any more."""
    for old in MOVED:
        assert importlib.util.find_spec(old).loader.__class__.__name__ == "_OldPaths", old


def test_io_geo_keeps_the_names_that_moved_to_the_field_layer():
    from sedmag.field.geojson import read_region_geojson
    from sedmag.io import geo

    with pytest.warns(DeprecationWarning, match="sedmag.field.geojson.read_region_geojson"):
        assert geo.read_region_geojson is read_region_geojson
