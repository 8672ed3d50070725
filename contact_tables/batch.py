"""Many contact tables at once, on ``dask.distributed``: resumable, idempotent, fault-isolated.

A batch is a list of rows, each a wheelset on a track: its wheel and rail profiles (registry
names with options, or files) and assembly overrides (``flange_back``, ``nominal_radius``,
per-side profiles and radii ...), read from a CSV by :func:`read_pairs`. :func:`build_many`
builds every row's table on a ``dask.distributed`` client (a ``LocalCluster`` of one-thread
worker processes, numba on one thread each, unless a client or a scheduler address is given)
and writes ``ROW.nc`` per row, atomically. A row whose table already exists with the same
input key (the sha256 of the assembly with its profiles' hashes, the grid and the scan
settings) is skipped, so an interrupted batch continues where it stopped and a second run
does nothing. A row that fails (a bad profile file, a failed search) fails alone, with its
message; a worker that dies has its row run again by the scheduler. ``summary.csv`` and
``summary.nc`` list every row: status, message (the error, or the table's warnings:
:func:`contact_tables.diagnostics.table_warnings`), output and the table's headline numbers.
"""

from __future__ import annotations

import csv
import hashlib
import json
import os
import re
import time
import traceback
import warnings
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np
import xarray as xr

from profiles_db import resolve
from profiles_db.io import atomic_output, prepare_output_folder
from profiles_db.registry import parse_option_value, split_spec

from .assembly import Assembly
from .build import DEFAULT_PSI, DEFAULT_Y, ScanSpec, build_table, builder_fingerprint, check_build_memory, check_grid
from .diagnostics import table_warnings
from .errors import AssemblyError
from .io import write_table
from .schema import SCHEMA_VERSION

__all__ = ["BatchRow", "read_pairs", "build_many", "dask_client", "close_owned", "SUMMARY_COLUMNS"]

#: Columns of a pairs CSV that name profiles (registry NAME[:key=value] or a file path).
PROFILE_COLUMNS = ("wheel", "rail", "wheel_left", "wheel_right", "rail_left", "rail_right")
#: Numeric assembly overrides a pairs CSV may carry.
NUMBER_COLUMNS = ("inclination", "gauge", "flange_back", "tape_offset", "nominal_radius", "nominal_radius_left",
                  "nominal_radius_right", "reference_load")  # fmt: skip
#: The summary's columns, in order.
SUMMARY_COLUMNS = ("id", "status", "message", "output", "input_key", "equivalent_conicity_2mm",
                   "equivalent_conicity_3mm", "equivalent_conicity_4mm", "jump_y_left", "jump_y_right",
                   "max_contact_angle", "flangeway_clearance", "build_seconds")  # fmt: skip
_HEADLINES = SUMMARY_COLUMNS[5:12]


@dataclass(frozen=True)
class BatchRow:
    """One wheelset of a batch: an id, profile specs and assembly overrides (SI)."""

    id: str
    profiles: dict[str, str]
    overrides: dict[str, float] = field(default_factory=dict)


def read_pairs(path: str | Path) -> list[BatchRow]:
    """Read a pairs CSV: a header line, then a row per wheelset.

    Columns: ``id`` (optional; default the row number), ``wheel`` and ``rail`` (or the
    per-side ``wheel_left`` ... ``rail_right``), and optional assembly overrides
    (:data:`NUMBER_COLUMNS`, SI: metres, tangent for the inclination, fractions like 1/40
    accepted). A profile is a registry ``NAME[:key=value,...]`` or a file with reader
    options the same way (``worn.ban:inclination=1/40``); a relative path is taken from the
    CSV's folder. Raises ``AssemblyError`` naming the file, line and column for an unknown
    column, a bad number or a duplicate id.
    """
    path = Path(path)
    rows: list[BatchRow] = []
    with path.open(newline="", encoding="utf-8") as stream:
        reader = csv.DictReader(line for line in stream if line.strip() and not line.lstrip().startswith("#"))
        unknown = set(reader.fieldnames or ()) - {"id", *PROFILE_COLUMNS, *NUMBER_COLUMNS}
        if unknown:
            raise AssemblyError(f"{path}: unknown column(s) {sorted(unknown)}; accepted: id, "
                                f"{', '.join(PROFILE_COLUMNS)}, {', '.join(NUMBER_COLUMNS)}")  # fmt: skip
        for number, record in enumerate(reader, start=2):
            row_id = (record.get("id") or "").strip() or f"row{number - 1:05d}"
            profiles = {}
            for key in PROFILE_COLUMNS:
                value = (record.get(key) or "").strip()
                if value:  # a file relative to the CSV's folder, with its reader options after a colon
                    profiles[key] = str(path.parent / value) if (path.parent / split_spec(value)[0]).exists() else value
            overrides = {}
            for key in NUMBER_COLUMNS:
                value = (record.get(key) or "").strip()
                if value:
                    overrides[key] = parse_option_value(value)
                    if isinstance(overrides[key], str):
                        raise AssemblyError(f"{path}:{number}: column {key} = {value!r} is not a number (or a "
                                            "fraction like 1/40)")  # fmt: skip
            if any(row.id == row_id for row in rows):
                raise AssemblyError(f"{path}:{number}: duplicate id {row_id!r}")
            rows.append(BatchRow(row_id, profiles, overrides))
    return rows


def _file_name(row_id: str) -> str:
    return re.sub(r"[^A-Za-z0-9._-]+", "_", row_id) + ".nc"


def _input_key(assembly: Assembly, y: np.ndarray, psi: np.ndarray, spec: ScanSpec) -> str:
    """sha256 of everything a row's table comes from: assembly (with the profiles' hashes), grids, scan, code."""
    text = json.dumps([SCHEMA_VERSION, builder_fingerprint(), assembly.to_json(), y.tolist(), psi.tolist(),
                       asdict(spec)], sort_keys=True)  # fmt: skip
    return hashlib.sha256(text.encode()).hexdigest()


def _existing_attrs(path: Path) -> dict | None:
    """The global attributes of the table at ``path``, or None if there is none (or it is unreadable)."""
    if not path.is_file():
        return None
    try:
        with xr.open_dataset(path, engine="netcdf4") as table:
            return dict(table.attrs)
    except (OSError, ValueError):
        return None  # unreadable (an earlier crash cannot leave one: writes are atomic): rebuild


def build_row(row: BatchRow, out_dir: str, y: np.ndarray, psi: np.ndarray, spec: ScanSpec) -> dict:
    """Build (or skip) one row's table; never raises: the outcome is in the returned summary row."""
    started = time.perf_counter()
    outcome: dict[str, object] = {"id": row.id, "output": "", "input_key": "", "message": ""}
    try:
        profiles = {key: resolve(value) for key, value in row.profiles.items()}
        assembly = Assembly(**profiles, **row.overrides)
        key = _input_key(assembly, y, psi, spec)
        path = Path(out_dir) / _file_name(row.id)
        outcome.update(input_key=key, output=str(path))
        existing = _existing_attrs(path)
        if existing is not None and existing.get("batch_input_key") == key:
            outcome.update({name: existing.get(name) for name in _HEADLINES}, status="skipped")
            return outcome
        with warnings.catch_warnings(record=True) as caught:  # a row's warnings go into its summary row
            warnings.simplefilter("always")
            table = build_table(assembly, y, psi, spec=spec, progress=False)
        found = [str(warning.message) for warning in caught] + table_warnings(table)
        outcome["message"] = "; ".join(dict.fromkeys(found))
        table.attrs["batch_input_key"] = key
        table.attrs["batch_row"] = row.id
        write_table(table, path)
        outcome.update({name: table.attrs.get(name) for name in _HEADLINES}, status="built")
    except Exception as error:  # noqa: BLE001 - a row's failure is its own (fault isolation)
        where = traceback.extract_tb(error.__traceback__)[-1]
        outcome.update(status="failed", message=f"{type(error).__name__}: {error} ({Path(where.filename).name}:"
                                                f"{where.lineno})")  # fmt: skip
    outcome["build_seconds"] = round(time.perf_counter() - started, 3)
    return outcome


def dask_client(client=None, scheduler: str | None = None, workers: int | None = None):
    """The dask client to use and whether the caller owns it (and must close it and its cluster).

    ``client`` as given; else a client of the scheduler at ``scheduler``; else a new
    ``LocalCluster`` of ``workers`` one-thread worker processes (default one per core), numba
    on one thread in each.
    """
    if client is not None:
        return client, False
    from dask.distributed import Client, LocalCluster

    if scheduler:
        return Client(scheduler), True
    # a free port for the dashboard (client.dashboard_link), so that two batches can run side by side
    cluster = LocalCluster(n_workers=workers or os.cpu_count() or 1, threads_per_worker=1, processes=True,
                           env={"NUMBA_NUM_THREADS": "1"}, dashboard_address=":0")  # fmt: skip
    return Client(cluster), True


def close_owned(client) -> None:
    """Close a client from :func:`dask_client` that the caller owns, and its local cluster."""
    cluster = getattr(client, "cluster", None)
    client.close()
    if cluster is not None:
        cluster.close()


def build_many(
    rows: list[BatchRow],
    out_dir: str | Path,
    *,
    client=None,
    scheduler: str | None = None,
    workers: int | None = None,
    y=None,
    psi=None,
    spec: ScanSpec | None = None,
    progress: bool = True,
) -> xr.Dataset:
    """Build every row's table on a dask cluster; write ``ROW.nc``, ``summary.csv`` and ``summary.nc``.

    Parameters
    ----------
    rows : list of BatchRow
        :func:`read_pairs`.
    out_dir : path
        Output folder (created; checked writable before any work).
    client : dask.distributed.Client, optional
        Use this client; else connect to ``scheduler`` (an address), else start a
        ``LocalCluster`` of ``workers`` one-thread processes (default: one per core).
    y, psi : array_like, optional
        The grid of every table (defaults as :func:`contact_tables.build_table`). [m], [rad]
    spec : ScanSpec, optional
        Scan settings of every table.
    progress : bool
        A progress bar of rows done, with the built, skipped and failed counts.

    Returns
    -------
    xarray.Dataset
        The summary over ``row`` (:data:`SUMMARY_COLUMNS`).
    """
    from dask.distributed import as_completed

    out_dir = prepare_output_folder(out_dir)
    y = check_grid(DEFAULT_Y if y is None else y, "y", "m")
    psi = check_grid(DEFAULT_PSI if psi is None else psi, "psi", "rad")
    spec = spec or ScanSpec()
    check_build_memory(y.size * psi.size, spec.candidates, f"{y.size} x {psi.size}")  # each worker holds one
    client, owned = dask_client(client, scheduler, workers)
    outcomes: dict[str, dict] = {}
    try:
        # a fresh task key per call (pure=False): a second batch must look at the files again
        futures = {client.submit(build_row, row, str(out_dir), y, psi, spec, pure=False): row for row in rows}
        bar = _bar(len(rows), progress)
        for future in as_completed(futures):
            row = futures[future]
            try:
                outcomes[row.id] = future.result()
            except Exception as error:  # noqa: BLE001 - e.g. the task's workers kept dying
                outcomes[row.id] = {"id": row.id, "status": "failed", "message": f"{type(error).__name__}: {error}"}
            counts = {status: sum(o.get("status") == status for o in outcomes.values())
                      for status in ("built", "skipped", "failed")}  # fmt: skip
            bar.set_postfix(counts, refresh=False)
            bar.update(1)
        bar.close()
    finally:
        if owned:
            close_owned(client)
    summary = _summary([outcomes[row.id] for row in rows])
    _write_summary(summary, out_dir)
    return summary


def _bar(total: int, enabled: bool):
    from tqdm.auto import tqdm

    return tqdm(total=total, unit="table", desc="batch", disable=not enabled)


def _summary(outcomes: list[dict]) -> xr.Dataset:
    columns = {}
    for name in SUMMARY_COLUMNS:
        values = [outcome.get(name) for outcome in outcomes]
        if name in ("id", "status", "message", "output", "input_key", "jump_y_left", "jump_y_right"):
            columns[name] = ("row", np.array(["" if v is None else str(v) for v in values], dtype=object))
        else:
            columns[name] = ("row", np.array([np.nan if v is None else float(v) for v in values]))
    summary = xr.Dataset(columns, coords={"row": np.arange(len(outcomes))})
    for name, units in (("equivalent_conicity_2mm", "1"), ("equivalent_conicity_3mm", "1"),
                        ("equivalent_conicity_4mm", "1"), ("max_contact_angle", "rad"), ("flangeway_clearance", "m"),
                        ("build_seconds", "s")):  # fmt: skip
        summary[name].attrs["units"] = units
    summary["jump_y_left"].attrs["long_name"] = "jump positions at psi = 0, JSON list [m]"
    summary["jump_y_right"].attrs["long_name"] = "jump positions at psi = 0, JSON list [m]"
    return summary


def _write_summary(summary: xr.Dataset, out_dir: Path) -> None:
    with atomic_output(out_dir / "summary.csv") as temporary, open(temporary, "w", newline="") as stream:
        writer = csv.writer(stream)
        writer.writerow(SUMMARY_COLUMNS)
        for n in range(summary.sizes["row"]):
            writer.writerow([summary[name].values[n] for name in SUMMARY_COLUMNS])
    with atomic_output(out_dir / "summary.nc") as temporary:
        summary.to_netcdf(temporary, engine="netcdf4")
