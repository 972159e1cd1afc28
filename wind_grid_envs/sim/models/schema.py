"""The vocabulary of case-file table schemas, shared by :mod:`..case` and the device-family modules that declare
their own tables (a family module holds its equations, its parameters, its initialisation and its table schema).

A column spec is ``(type, default or REQUIRED, check)``, check in {"any", "pos", "nonneg", "nonzero", "frac",
"bool", "inf_ok"}; a parameter-set spec maps each value's name to its check.
"""

#: a column without a default: every row must give it
REQUIRED = object()
#: column types
FLOAT, INT, STR = "float", "int", "str"
