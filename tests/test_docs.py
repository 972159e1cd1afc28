"""The documentation site's generated parts: one page per registered id, read from the code; the README's tables
are the generated ones. (The site's build itself, with its executed tutorials, and the browser check of the built
pages are run by .ci/run: ``python -m sphinx -W ...`` and ``docs/tests/test_site.py``.)"""

from __future__ import annotations

import inspect
import json
import sys

import gymnasium as gym
import numpy as np
import pytest
import readme_commands as rc

import wind_grid_envs  # noqa: F401
from wind_grid_envs.envs.grid_env import WindGridEnv

sys.path.insert(0, str(rc.ROOT / "docs" / "_ext"))
import wind_grid_docs  # noqa: E402

IDS = sorted(i for i in gym.registry if i.startswith("WindGrid/"))


@pytest.fixture(scope="module")
def pages(tmp_path_factory) -> dict[str, str]:
    out = tmp_path_factory.mktemp("environments")
    written = wind_grid_docs.env_pages(out, frames=False)
    return {p.stem: p.read_text() for p in written}


def test_every_registered_id_has_an_env_page_in_the_index(pages):
    assert sorted(k for k in pages if k != "index") == sorted(i.split("/", 1)[1] for i in IDS)
    for env_id in IDS:
        assert f"[{env_id}]({env_id.split('/', 1)[1]}.md)" in pages["index"]


@pytest.mark.parametrize("env_id", IDS)
def test_an_env_page_has_the_spaces_reward_arguments_and_info_keys_of_its_env(pages, env_id):
    page = pages[env_id.split("/", 1)[1]]
    env = gym.make(env_id)
    assert f"`{env.observation_space}`" in page and f"`{env.action_space}`" in page
    for section in ("## Rewards", "## Arguments", "## Info", "## Episode end", "## Version history"):
        assert section in page, section
    for name in inspect.signature(WindGridEnv.__init__).parameters:
        if name != "self":
            assert f"| `{name}` |" in page, name
    _, info = env.reset(seed=0)
    for key in info:
        assert f"| `{key}` |" in page, key
    assert f"max_episode_steps | {gym.spec(env_id).max_episode_steps} " in page


def test_an_info_key_the_docstring_does_not_describe_fails_the_page(monkeypatch):
    facts = wind_grid_docs.env_facts("WindGrid/TwoArea-v1")
    facts["info_keys"]["an_undocumented_key"] = ""
    _, sections = wind_grid_docs.docstring_sections(WindGridEnv)
    with pytest.raises(wind_grid_docs.DocsError, match="an_undocumented_key"):
        wind_grid_docs.env_page(facts, sections, None)


def test_the_readme_results_table_is_the_one_generated_from_docs_results():
    from benchmarks.report import headline_table

    results = rc.ROOT / "docs" / "results"
    table = headline_table(json.loads((results / "summary.json").read_text()),
                           json.loads((results / "costs.json").read_text()))  # fmt: skip
    assert table in rc.readme()
    assert table in wind_grid_docs.results_page()


def test_the_readme_env_table_lists_the_newest_version_of_every_id():
    readme = rc.readme()
    for env_id in IDS:
        name, version = env_id.rsplit("-v", 1)
        newest = max(int(i.rsplit("-v", 1)[1]) for i in IDS if i.rsplit("-v", 1)[0] == name)
        listed = f"| `{env_id}` |" in readme
        assert listed == (int(version) == newest), env_id


def test_the_validation_page_computes_the_cart_pole_table_from_the_per_run_results():
    page = wind_grid_docs.validation_page()
    blob = json.loads((rc.ROOT / "docs/results/adp_cartpole.d/none_100runs.json").read_text())
    grhdp = blob["summary"]["grhdp/none"]
    assert f"| grhdp, none | {grhdp['runs']} | {grhdp['success_pct']:.0f} % | {grhdp['mean_trials']:.1f} |" in page


def test_a_reference_to_a_name_that_does_not_exist_stays_broken():
    """The API reference's ``missing-reference`` handler shows an existing but undocumented name of the project
    as code; a name that exists nowhere stays a broken reference, which ``sphinx -W`` fails."""
    import wind_grid_envs.sim.engine.kernel  # noqa: F401  (loaded, as autodoc loads it)

    found = wind_grid_docs._own_object
    assert found("kernel.advance_serial", "wind_grid_envs.sim", "").endswith("kernel.advance_serial")
    assert found("models.family.Family.buses", "wind_grid_envs.sim", "")  # a dataclass field, default None
    assert found("status", "wind_grid_envs.sim.engine.simulation", "Simulation")  # an instance attribute
    assert found("kernel.no_such_function", "wind_grid_envs.sim", "") is None
    assert found("NoSuchClass", "wind_grid_envs.envs", "WindGridEnv") is None


def test_the_validation_json_is_current_and_every_case_is_within_the_tolerances():
    """docs/results/validation.json (the Validation page's ANDES table) is what the study measures now: Kundur's
    case re-measured here, and every case within the test suite's tolerances."""
    sys.path.insert(0, str(rc.ROOT / "benchmarks" / "studies"))
    import validation_vs_andes as study

    blob = json.loads((rc.ROOT / "docs/results/validation.json").read_text())
    assert sorted(blob["cases"]) == sorted(study.CASES)
    for case, row in blob["cases"].items():
        assert not study.within_tolerances(row), case
    from benchmarks.studies.andes_references import DISTURBANCES

    dist = blob["kundur_disturbances"]
    assert sorted(dist) == sorted(["fault8", *(n for n in DISTURBANCES if n != "fault8_check")])
    for name, row in dist.items():
        assert sorted(k for k in row if k != "disturbance") == sorted(study.SETTINGS), name
        for label, r in row.items():
            assert label == "disturbance" or not study.within_tolerances(r), (name, label)
    fresh = study.measure("kundur_andes")
    stored = blob["cases"]["kundur_andes"]
    for key in ("power_flow_v_pu", "speed_pu", "voltage_pu", "tie_pct_of_range", "mode_freq_rel"):
        assert fresh[key] == pytest.approx(stored[key], rel=1e-6, abs=1e-12), key
    assert np.allclose(fresh["modes"], stored["modes"], rtol=1e-9, atol=0)
    again = study.disturbances()
    for name, row in dist.items():
        for label in study.SETTINGS:
            for key in ("speed_pu", "tie_pct_of_range"):
                assert again[name][label][key] == pytest.approx(row[label][key], rel=1e-6, abs=1e-12), (name, label)
