"""The subcommands of ``rangemi``, one module each (see :mod:`rangemi.cli`).

Command modules import only click at module level; everything else (numpy,
numba, matplotlib, the rangemi API) is imported inside the command body so
that ``rangemi --help`` stays instant.
"""
