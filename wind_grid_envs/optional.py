"""Optional dependencies: import them with an error that says which extra of ``wind_grid_envs`` to install."""

from __future__ import annotations

import importlib
from types import ModuleType

#: module -> the extra of pyproject.toml that brings it in
EXTRAS = {
    "pettingzoo": "marl",
    "stable_baselines3": "sb3",
    "torch": "sb3",
    "yaml": "sb3",
    "ray": "ray",
    "ray.rllib": "rllib",
    "rl_zoo3": "zoo",
    "andes": "validation",
}


class MissingDependencyError(ModuleNotFoundError):
    """An optional dependency is not installed; the message names the extra that installs it."""


def require(module: str, feature: str, extra: str | None = None) -> ModuleType:
    """``import module``, or raise :class:`MissingDependencyError` saying that ``feature`` needs it and which
    extra installs it (``pip install "wind_grid_envs[EXTRA]"``).

    :param extra: the extra that installs ``module`` together with its own dependencies (``ray.rllib``: ``rllib``,
        i.e. ``ray[rllib]``). With it, a missing dependency of ``module`` itself (Ray installed without RLlib's
        ``dm_tree``) names that extra too; without it, such an error is re-raised as it is.
    """
    try:
        return importlib.import_module(module)
    except ModuleNotFoundError as exc:
        top = module.split(".")[0]
        if extra is not None:
            raise MissingDependencyError(
                f"{feature} needs {module!r} with its dependencies, which are not installed (missing module "
                f'{exc.name!r}): pip install "wind_grid_envs[{extra}]"',
                name=exc.name,
            ) from exc
        if exc.name is not None and exc.name.split(".")[0] != top:
            raise  # the module is there but one of its own imports is missing: let that error speak
        extra = EXTRAS.get(module, EXTRAS.get(top))
        how = f'pip install "wind_grid_envs[{extra}]"' if extra else f"pip install {top}"
        raise MissingDependencyError(
            f"{feature} needs the optional package {top!r}, which is not installed: {how}", name=top
        ) from exc


__all__ = ["EXTRAS", "MissingDependencyError", "require"]
