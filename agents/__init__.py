"""Agents: the paper's online GrHDP controller, direct HDP, Model-HDP (HDP with a model network, least squares),
the PI baseline and the engineer's baselines (Gymnasium API only)."""

from .adp_base import CheckpointError
from .grhdp import GrHDP
from .hdp import HDP
from .ls_hdp import LSHDP, LSGrHDP
from .model_hdp import ModelHDP
from .pi_baseline import PIBaseline
from .settings import POWER_SYSTEM

__all__ = ["CheckpointError", "GrHDP", "HDP", "LSGrHDP", "LSHDP", "ModelHDP", "PIBaseline", "POWER_SYSTEM"]
from .lqr import LQR, InfoFeed  # noqa: E402
from .pod import POD  # noqa: E402

__all__ += ["InfoFeed", "LQR", "POD"]
