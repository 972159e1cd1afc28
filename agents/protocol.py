"""The protocol an online learner is compared under: part of the agent's definition, stated and selectable.

An online learner's reported cost depends as much on how it was given its experience as on its update rule: how
many trials (episodes of the same fault) it sees before the reported one, how it explores, how often it decides,
and whether it still learns in the reported trial. Each online agent class states its protocol in ``PROTOCOL``;
``wind-grid-bench compare`` runs it by default, and ``--protocol family`` swaps the training trials for draws
from the scenario's random training family (the deployment case: the learner meets other faults first, then the
fixed scenario once).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, replace

#: where the trials before the reported one come from
TRAINING = ("scenario", "family")


@dataclass(frozen=True)
class Protocol:
    """How an online learner meets its scenario.

    :param trials: K, the trials of one run; the K-th is reported (the faithful agents: 2, paper Sec. III-C).
    :param exploration: what the learner adds to its action in the trials before the reported one, in words
        (the agent applies it; ``"none"``: the greedy action every trial).
    :param decision_dt_s: the interval between the learner's decisions, s (None: every control step); between
        decisions it holds its action.
    :param last_trial_learns: whether the reported trial still adapts (the paper's online deployment: yes).
    :param training: ``"scenario"``: every trial is the scenario's own fault (the paper's protocol);
        ``"family"``: trials 1 .. K-1 are drawn from the scenario's random training family (seeded by the run's
        seed), the K-th is the scenario.
    """

    trials: int
    exploration: str = "none"
    decision_dt_s: float | None = None
    last_trial_learns: bool = True
    training: str = "scenario"

    def __post_init__(self):
        if isinstance(self.trials, bool) or not isinstance(self.trials, int) or self.trials < 1:
            raise ValueError(f"trials must be a positive integer, got {self.trials!r}")
        if self.training not in TRAINING:
            raise ValueError(f"training must be one of {TRAINING}, got {self.training!r}")
        if self.decision_dt_s is not None and not self.decision_dt_s > 0:
            raise ValueError(f"decision_dt_s must be > 0 or None, got {self.decision_dt_s!r}")

    def with_training(self, training: str) -> Protocol:
        """The same protocol with its training trials from ``training`` (``"scenario"`` or ``"family"``)."""
        return replace(self, training=training)

    def describe(self) -> str:
        """One line for the report: K, exploration, decision interval, last trial, training trials."""
        dt = "every control step" if self.decision_dt_s is None else f"every {1e3 * self.decision_dt_s:.0f} ms"
        train = "the scenario" if self.training == "scenario" else "the random training family"
        return (f"{self.trials} trials ({self.trials - 1} on {train}), exploration {self.exploration}, decides "
                f"{dt}, the reported trial {'learns' if self.last_trial_learns else 'is frozen'}")  # fmt: skip

    def as_dict(self) -> dict:
        return asdict(self)


__all__ = ["Protocol", "TRAINING"]
