"""profiles_db: wheel and rail profiles in one documented frame.

Read profile files (SIMPACK, MiniProf, CSV), generate standard profiles (S1002, EN 13715,
EN 15302, 60E1 ...), curate and smooth them, compute wear parameters, and look them up
by name. Frame and signs: ``docs/conventions.md``.
"""

from .errors import (
    ProfileError,
    ProfileFormatError,
    ProfileGeometryError,
    ProfileOrientationError,
    UnknownProfileError,
)
from .profile import Profile
from .registry import describe, list_profiles, load, load_file, resolve

__all__ = [
    "Profile",
    "load",
    "load_file",
    "resolve",
    "list_profiles",
    "describe",
    "ProfileError",
    "ProfileFormatError",
    "ProfileGeometryError",
    "ProfileOrientationError",
    "UnknownProfileError",
]
