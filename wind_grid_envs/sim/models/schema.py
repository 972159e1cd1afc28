"""The vocabulary of case-file table schemas, shared by :mod:`..case` and the device-family modules that declare
their own tables (a family module holds its equations, its parameters, its initialisation and its table schema),
and the error a bad table raises.

A column spec is ``(type, default or REQUIRED, check)``, check in {"any", "pos", "nonneg", "nonzero", "frac",
"bool", "inf_ok"}; a parameter-set spec maps each value's name to its check.
"""


class CaseError(ValueError):
    """A case file is malformed or physically inconsistent; the message names the offending item (also
    ``wind_grid_envs.sim.case.CaseError``)."""


class InitError(RuntimeError):
    """The case has no consistent steady state (e.g. a control output outside its limits)."""


#: a column without a default: every row must give it
REQUIRED = object()
#: column types
FLOAT, INT, STR = "float", "int", "str"
