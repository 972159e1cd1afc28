"""The WECC second-generation generic type-3 wind plant (issue 15): REGCA1 + REECA1 + REPCA1 + WTDTA1 + WTARA1 +
WTPTA1 + WTTQA1, one module per block, assembled into one device of the engine's device table (:mod:`.chain`).

Sources: WECC Renewable Energy Modeling Task Force, "WECC Second Generation Wind Turbine Models" (2014), and the
PSS/E 34 Model Library's REGCA1, REECA1, REPCA1, WTDTA1, WTARA1, WTPTA1, WTTQA1. Where the specification leaves
a choice open (the order of limits and freezes, the hold timers), the blocks follow ANDES 2.0's reading, the
reference the chain is validated against (tests/test_wecc.py; each module's docstring names its departures).
Units: per unit on the plant's MVA base (``sn_mva``) and its terminal voltage; time in s; pitch in degrees; PSS/E
signs (a positive reactive current injects Q).
"""

from .chain import *  # noqa: F403
from .chain import (  # noqa: F401  (named for readers and linters)
    LINEARISATION_KINK_TOL,
    PARAM_COLUMNS,
    PARAM_DEFAULTS,
    TABLE_MODEL,
    TABLE_SCHEMAS,
    WSIG_I,
    WSIG_IPCMD,
    WSIG_IQCMD,
    WSIG_PE,
    WSIG_QE,
    WSIG_V,
    WSIG_WG,
    chain_parameters,
    linearisation_parameters,
    plant_tables,
    wecc_algebra,
    wecc_clamp,
    wecc_eval,
    wecc_parameters,
    wecc_signal,
    wecc_steady_state,
    wecc_update,
)
from .indices import *  # noqa: F403
from .regca1 import lvg_gain, lvpl_limit, regca1_currents, wecc_current_jac  # noqa: F401
from .repca1 import plant_inputs  # noqa: F401
from .wttqa1 import speed_curve  # noqa: F401
