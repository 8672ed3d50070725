"""The bit fields a contact table stores, defined once.

The search kernels write them, the dynamics kernels read them and :mod:`contact_tables.schema`
names them (CF ``flag_masks`` / ``flag_meanings``). Plain integers, importable anywhere.
"""

from __future__ import annotations

#: ``status`` of a pose. CONFORMAL is set after the scan, from the candidates' flags.
STATUS_CONFORMAL = 1
STATUS_OVERFLOW = 2
STATUS_SEARCH_FAILED = 4
STATUS_ILL_CONDITIONED = 8
STATUS_EDGE = 16
STATUS_NO_CONTACT = 32
#: ``flags`` of a candidate. CONFORMAL is set after the scan (a conformal contact).
CANDIDATE_ILL_CONDITIONED = 1
CANDIDATE_EDGE = 2
CANDIDATE_CONFORMAL = 4
#: ``jump_branch_ends``: the branch touching before the jump does not continue past it (a fold:
#: its minimum vanishes); the branch touching after it does not reach back before it. Neither
#: set: a crossing, where both branches exist and touch.
JUMP_BEFORE_ENDS = 1
JUMP_AFTER_ENDS = 2
