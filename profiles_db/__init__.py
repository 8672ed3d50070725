"""profiles_db: wheel and rail profiles in one documented frame.

Read profile files (SIMPACK, MiniProf, CSV), generate standard profiles (S1002, EN 13715,
EN 15302, 60E1 ...), curate and smooth them, compute wear parameters, and look them up
by name. Frame and signs: ``docs/conventions.md``.
"""

from ._lazy import lazy_attributes

#: Where each public name lives: imported on first use (``profiles_db._lazy``).
_WHERE = {
    "Profile": ".profile",
    "load": ".registry",
    "load_file": ".registry",
    "resolve": ".registry",
    "list_profiles": ".registry",
    "describe": ".registry",
    "ProfileError": ".errors",
    "ProfileFormatError": ".errors",
    "ProfileGeometryError": ".errors",
    "ProfileOrientationError": ".errors",
    "UnknownProfileError": ".errors",
}
__all__ = list(_WHERE)
__getattr__, __dir__ = lazy_attributes(__name__, _WHERE)
