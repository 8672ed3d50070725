"""Write and open contact tables as NetCDF-4: atomic, compressed, validated both ways."""

from __future__ import annotations

from pathlib import Path

import xarray as xr

from profiles_db.io import atomic_output

from .errors import TableSchemaError
from .schema import validate

__all__ = ["write_table", "open_table"]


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
    encoding = {name: COMPRESSION for name in table.data_vars}
    with atomic_output(path) as temporary:
        table.to_netcdf(temporary, engine="netcdf4", encoding=encoding)
    return path


def open_table(path: str | Path) -> xr.Dataset:
    """Open a contact table and validate it against the schema.

    Raises
    ------
    FileNotFoundError
        No file at ``path``.
    TableSchemaError
        Not a contact table, or another schema version (the message says how to rebuild).
    """
    path = Path(path)
    if path.is_dir():
        raise FileNotFoundError(f"{path}: a folder, not a contact table file")
    if not path.is_file():
        raise FileNotFoundError(f"{path}: no such contact table")
    try:
        table = xr.load_dataset(path, engine="netcdf4")
    except (OSError, ValueError) as error:
        raise TableSchemaError(f"{path}: not a readable NetCDF contact table ({error})") from error
    return validate(table, str(path))
