"""Sphinx configuration of the wind_grid_envs documentation site.

Build (warnings are errors, a broken cross-reference among them)::

    python -m sphinx -W -b html docs docs/_build/html

The environment pages, the Results page and the Validation page are generated at build time by
``docs/_ext/wind_grid_docs.py`` from the code (the registry, ``WindGridEnv``'s docstring, the task specs) and from
``docs/results/``; the tutorials are MyST notebooks that myst-nb executes during the build.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

DOCS = Path(__file__).resolve().parent
ROOT = DOCS.parent
sys.path[:0] = [str(ROOT), str(DOCS / "_ext")]
os.environ.setdefault("OMP_NUM_THREADS", "1")  # torch on 2 shared cores (the tutorials train PPO)

import wind_grid_envs  # noqa: E402

project = "wind_grid_envs"
author = "wind_grid_envs developers"
copyright = "2026, wind_grid_envs developers"  # noqa: A001
release = version = wind_grid_envs.__version__

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.napoleon",
    "sphinx.ext.mathjax",
    "myst_nb",  # MyST Markdown pages and executed MyST notebooks (it brings myst_parser)
    "wind_grid_docs",
]

source_suffix = {".md": "myst-nb", ".rst": "restructuredtext"}
exclude_patterns = [
    "_build",
    "jupyter_execute",
    # the data folders hold the studies' outputs; the Results and Validation pages are generated from them
    "results/**",
    "figures/**",
    "environments/frames/**",
]
suppress_warnings: list[str] = []
smartquotes = False  # a command's "--flag" stays two hyphens, wherever a page writes it

# -- MyST ----------------------------------------------------------------------------------------------------------
myst_enable_extensions = ["colon_fence", "dollarmath", "deflist"]
myst_heading_anchors = 3

# -- myst-nb: the tutorials run during the build; an error in any cell fails it -----------------------------------
nb_execution_mode = "cache"
nb_execution_cache_path = str(DOCS / "_build" / ".jupyter_cache")
nb_execution_timeout = 900
nb_execution_raise_on_error = True
nb_execution_show_tb = True
nb_merge_streams = True

# -- autodoc -------------------------------------------------------------------------------------------------------
autodoc_member_order = "bysource"
autodoc_typehints = "description"
autodoc_inherit_docstrings = False  # Gymnasium's own docstrings are not this site's
autodoc_default_options = {"members": True, "show-inheritance": False}
napoleon_google_docstring = True
napoleon_numpy_docstring = False
# a reference to one of this project's names that does not resolve fails the build (-W); names of other
# projects (numpy, gymnasium, torch, ...) have no inventory here (the build machine has no network)
nitpicky = True
nitpick_ignore_regex = [
    (
        r"py:.*",
        r"(np|numpy|npt|numpy\.typing|gym|gymnasium|spaces|torch|scipy|numba|matplotlib|pettingzoo|"
        r"stable_baselines3|ray|argparse|pathlib|collections|typing|concurrent|dataclasses|os|types)(\..*)?",
    ),
    (
        r"py:class",
        r"(ArrayLike|NDArray|Path|Callable|Iterable|Sequence|Mapping|Any|ObsType|ActType|AutoresetMode|ndarray|"
        r"float64|int64|bool_)",
    ),
    # napoleon reads a type field's words ("dict per kind", "observation") as class names: not references
    (r"py:class", r"[a-z_]+|.* .*"),
    # a shape's symbol in a type field, "(B,)"
    (r"py:class", r"[A-Z]"),
]

# -- HTML ------------------------------------------------------------------------------------------------------------
html_theme = "furo"
html_title = "wind_grid_envs"
