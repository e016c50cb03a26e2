"""What a workflow job pays before it computes (issue 25): a job's config is the
Snakefile's, validated once there, so a job fills in defaults without checking again
(psr.config's ``validated=True``), and a sweep job loads none of the libraries it does
not use."""

import json
import re
import subprocess
import sys

import pytest
from conftest import ROOT, TINY

import psr.config

#: Libraries a sweep job must never load: it reads its params, solves and writes a CSV.
#: (casadi and shapely are still loaded: psr.compiled and psr.workspace import them at
#: module level; see docs/speed.md.)
NOT_IN_A_SWEEP = ("jsonschema", "pandas", "scipy", "matplotlib", "plotly", "mujoco")


def settings_helpers(config: dict) -> dict:
    """The workflow's params helpers (``*_settings`` in workflow/rules/common.smk), bound
    to ``config`` as the Snakefile binds them."""
    text = (ROOT / "workflow" / "rules" / "common.smk").read_text()
    text = re.sub(r"^wildcard_constraints:\n(    .*\n)+", "", text, flags=re.MULTILINE)  # Snakemake's syntax, not Python
    scope = {"config": config, "expand": None}
    exec(compile(text, "common.smk", "exec"), scope)  # noqa: S102 - the workflow's own helpers
    return {name: f for name, f in scope.items() if name.endswith("_settings") and callable(f)}


def tiny_config(**changes) -> dict:
    """The tiny study's config as the Snakefile's load_merged makes it (config.yaml, then TINY)."""
    return psr.config.load_merged([ROOT / "config.yaml"], {**TINY, **changes}, check_sources=False)


def metres_config() -> dict:
    """config.yaml with the rig's lengths in metres: the length pairs filled the other way."""
    cfg = psr.config.read_yaml(ROOT / "config.yaml")
    rig = cfg["rig"]
    r = rig["rail_radius_m"]
    for key in ("rail_travel", "home_height"):
        value = rig.pop(f"{key}_r", None)
        if value is not None:
            rig[f"{key}_m"] = [v * r for v in value] if isinstance(value, list) else value * r
    return cfg


@pytest.mark.parametrize("which", ["config.yaml", "tiny", "metres"])
def test_a_jobs_params_filled_without_checks_equal_the_validated_ones(which):
    config = {"config.yaml": lambda: psr.config.load(ROOT / "config.yaml", check_sources=False), "tiny": tiny_config,
              "metres": lambda: psr.config.validate(metres_config(), "metres")}[which]()
    helpers = settings_helpers(config)
    assert {"sweep_settings", "rig_settings", "lookup_table_settings", "force_map_settings"} <= set(helpers)
    for name, helper in helpers.items():
        params = helper()
        # what validate() returns for a job's params is what the job's filled copy must be
        assert psr.config.with_defaults(params) == psr.config.validate(params, name), name
    assert psr.config.with_defaults({}) == psr.config.validate({}, "nothing")


@pytest.mark.parametrize("raw", [
    pytest.param(lambda: psr.config.read_yaml(ROOT / "config.yaml"), id="config.yaml"),
    pytest.param(metres_config, id="metres"),
    pytest.param(lambda: {**TINY, "profiles": {"v": {"generator": "validation"}, "b": {"generator": "boat", "sea_state": 2},
                                               "i": {"generator": "import", "source": "x.csv"}}}, id="each-generator"),
    pytest.param(lambda: {"sizing": {"s": {"sea": {"sea_state": 4}, "payload_kg": 15}}}, id="sizing"),
])
def test_the_defaults_of_a_valid_config_are_the_validators(raw):
    """Any valid mapping, however little of it is given: every default through every
    keyword the schema reaches an object by (its references, each profile generator's
    if/then, the sizing requirements' additionalProperties)."""
    assert psr.config.with_defaults(raw()) == psr.config.validate(raw(), "raw")


def test_a_validated_study_is_the_checked_one():
    params = settings_helpers(tiny_config())["sweep_settings"]()
    assert psr.config.study_from_dict(params, "p", validated=True) == psr.config.study_from_dict(params, "p")
    rig = settings_helpers(tiny_config())["rig_settings"]()
    assert (psr.config.rig_from_config(rig, "p", top6=None, validated=True)
            == psr.config.rig_from_config(rig, "p", top6=None))


def test_a_sweep_job_loads_no_library_it_does_not_use(tmp_path):
    """The sweep script itself, run as Snakemake runs it (a ``snakemake`` object in its
    globals) on one arm length of a small grid: afterwards none of NOT_IN_A_SWEEP is loaded."""
    params = settings_helpers(tiny_config(slider_grid={"heights": 20}))["sweep_settings"]()
    probe = f"""
import json, runpy, sys, types
ns = types.SimpleNamespace
snakemake = ns(params=ns(study=json.loads({json.dumps(json.dumps(params))})), wildcards=ns(l="0.95"),
               output=ns(table={str(tmp_path / "l_0.95.csv")!r}), log=[{str(tmp_path / "sweep.log")!r}],
               rule="sweep_designs")
runpy.run_path({str(ROOT / "workflow" / "scripts" / "sweep_designs.py")!r}, init_globals={{"snakemake": snakemake}})
print(json.dumps(sorted({{m.split(".")[0] for m in sys.modules}})))
"""
    run = subprocess.run([sys.executable, "-c", probe], check=False, capture_output=True, text=True, cwd=tmp_path,
                         env={"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin"})
    assert run.returncode == 0, run.stderr
    loaded = set(json.loads(run.stdout.splitlines()[-1]))
    assert "numpy" in loaded and "psr" in loaded  # the probe saw the job's modules
    assert (tmp_path / "l_0.95.csv").read_text().startswith("l,d,")
    assert loaded.isdisjoint(NOT_IN_A_SWEEP), sorted(loaded & set(NOT_IN_A_SWEEP))
