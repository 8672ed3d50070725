"""Shared fixtures: where the real profile files are."""

from __future__ import annotations

from pathlib import Path

import pytest

#: The shared folder of real profile files (CONTACT project, Apache-2.0), beside the checkout.
SHARED_PROFILES = Path(__file__).resolve().parents[1].parent / "shared" / "profiles"
#: The same files as bundled in the package (identical by sha256, see the manifest).
BUNDLED_PROFILES = Path(__file__).resolve().parents[1] / "profiles_db" / "data" / "contact"


@pytest.fixture(scope="session")
def profile_dir() -> Path:
    """Folder holding the real profile files: ../shared/profiles, or the bundled copies."""
    return SHARED_PROFILES if SHARED_PROFILES.is_dir() else BUNDLED_PROFILES


@pytest.fixture(scope="session")
def dask_client():
    """A LocalCluster of two one-thread worker processes (numba on one thread each), for the session."""
    from dask.distributed import Client, LocalCluster

    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, env={"NUMBA_NUM_THREADS": "1"},
                           dashboard_address=":0")  # fmt: skip
    with Client(cluster) as client:
        yield client
    cluster.close()
