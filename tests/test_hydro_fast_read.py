"""The shipped NETCDF3 databases are read with scipy alone (no xarray import, ~10 ms), to the
same database value for value as xarray's reading; anything unusual is left to xarray."""
from __future__ import annotations

import dataclasses
import subprocess
import sys

import numpy as np
import pytest

from wave_actuator_ocp.models import hydro_database as hd

xr = pytest.importorskip("xarray")


def _same(a, b) -> None:
    """Every field of two databases equal: arrays of the same dtype, shape and values, the
    attributes and convergence figures of the same types."""
    for f in dataclasses.fields(hd.HydroDatabase):
        va, vb = getattr(a, f.name), getattr(b, f.name)
        if isinstance(va, np.ndarray):
            assert va.dtype == vb.dtype and va.shape == vb.shape, f.name
            assert np.array_equal(va, vb), f.name
        elif isinstance(va, dict):
            assert va.keys() == vb.keys(), f.name
            for k in va:
                if isinstance(va[k], np.ndarray):
                    assert np.array_equal(va[k], vb[k]), (f.name, k)
                else:
                    assert va[k] == vb[k] and type(va[k]) is type(vb[k]), (f.name, k)
        else:
            assert va == vb and type(va) is type(vb), f.name


@pytest.mark.parametrize("name", hd.SHIPPED)
def test_the_fast_reader_gives_xarrays_database(name):
    path = hd.shipped_path(name)
    fast = hd._read_netcdf3(path)
    assert fast is not None  # a shipped database is read without xarray
    _same(fast, hd._from_dataset(xr.load_dataset(path), path))


def test_a_file_xarray_would_decode_is_left_to_xarray(tmp_path):
    ds = xr.load_dataset(hd.shipped_path("box"))
    plain = tmp_path / "plain.nc"
    ds.to_netcdf(plain, engine="scipy")  # as written: the fast reader takes it
    fast = hd._read_netcdf3(plain)
    assert fast is not None
    _same(fast, hd._from_dataset(xr.load_dataset(plain), plain))
    ds["added_mass"].encoding.update(scale_factor=2.0, dtype="float64")
    path = tmp_path / "scaled.nc"
    ds.to_netcdf(path, engine="scipy")
    assert hd._read_netcdf3(path) is None  # scale_factor: xarray's decoding applies
    _same(hd._read(path), hd._from_dataset(xr.load_dataset(path), path))


def test_a_bad_file_is_named_by_the_validation(tmp_path):
    ds = xr.load_dataset(hd.shipped_path("box"))
    ds["radiation_damping"].values.flat[3] = np.nan
    path = tmp_path / "nan.nc"
    ds.to_netcdf(path, engine="scipy")
    assert hd._read_netcdf3(path) is None
    with pytest.raises(hd.InputError) as e:
        hd._read(path)
    assert e.value.field == "hull variable radiation_damping"


def test_loading_a_shipped_hull_imports_no_xarray():
    code = ("import sys; from wave_actuator_ocp.models.hydro_database import load_database; "
            "load_database('default'); print('xarray' in sys.modules, 'pandas' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout.split()
    assert out == ["False", "False"]
