"""The contact the vehicle models read: precomputed tables, and the online search that checks them.

:class:`~dynamics.contact.table.ContactTable` packs a contact table (``contact_tables``) for
the kernels, which interpolate it without ever crossing a contact jump;
:mod:`dynamics.contact.online` packs an assembly for the exact contact search at each pose,
the reference the tables are measured against. Kernels: ``dynamics._kernels.contact``.
"""
