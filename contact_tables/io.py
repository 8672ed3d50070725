"""Write and open contact tables as NetCDF-4: atomic, compressed, validated both ways."""

from __future__ import annotations

from pathlib import Path

import xarray as xr

from profiles_db.io import atomic_output

from .errors import TableSchemaError
from .schema import validate

__all__ = ["write_table", "open_table", "write_netcdf", "load_netcdf"]


#: zlib level 1 without the shuffle filter: of levels 1, 2 and 4 with and without shuffle, the
#: fastest to write and among the smallest (the default table: 105 ms and 1.49 MB, against 176 ms
#: and 2.02 MB at level 4 with shuffle, measured in one run).
COMPRESSION = {"zlib": True, "complevel": 1, "shuffle": False}


def write_table(table: xr.Dataset, path: str | Path) -> Path:
    """Validate ``table`` and write it to ``path`` atomically (temporary file, then rename).

    An interrupted write leaves no file, or the previous one, at ``path``.

    Returns
    -------
    Path
        The path written.
    """
    path = Path(path)
    validate(table, str(path))
    return write_netcdf(table, path, {name: COMPRESSION for name in table.data_vars})


def write_netcdf(dataset: xr.Dataset, path: str | Path, encoding: dict) -> Path:
    """Write ``dataset`` to ``path`` as NetCDF-4 with ``encoding``, atomically (temporary file, then rename)."""
    path = Path(path)
    with atomic_output(path) as temporary:
        dataset.to_netcdf(temporary, engine="netcdf4", encoding=encoding)
    return path


def load_netcdf(path: str | Path, kind: str) -> xr.Dataset:
    """Load a NetCDF file of the ``kind`` named in the messages ("contact table", "creep table").

    Raises
    ------
    FileNotFoundError
        No file at ``path`` (or a folder).
    TableSchemaError
        Not readable as NetCDF.
    """
    path = Path(path)
    if path.is_dir():
        raise FileNotFoundError(f"{path}: a folder, not a {kind} file")
    if not path.is_file():
        raise FileNotFoundError(f"{path}: no such {kind}")
    try:
        return xr.load_dataset(path, engine="netcdf4")
    except (OSError, ValueError) as error:
        raise TableSchemaError(f"{path}: not a readable NetCDF {kind} ({error})") from error


def open_table(path: str | Path) -> xr.Dataset:
    """Open a contact table and validate it against the schema.

    Raises
    ------
    FileNotFoundError
        No file at ``path``.
    TableSchemaError
        Not a contact table, or another schema version (the message says how to rebuild).
    """
    return validate(load_netcdf(path, "contact table"), str(path))
