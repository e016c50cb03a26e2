"""Every number psr prints or writes on a fixed set of inputs is the one recorded before
the restructuring of issue 24 (tests/recorded/outputs.json, written by
tests/recorded/record.py, which lists the commands).

Numbers agree to 1e-7 relative (1e-12 absolute near zero): a moved module may sum in
another order, but no result may change. Strings, keys and list lengths agree exactly.
"""

import json
import math

import pytest
from recorded import record

RECORDED = json.loads(record.OUTPUTS.read_text())
REL, ABS = 1e-7, 1e-12


def differences(old, new, path: str = "") -> list[str]:
    """Where ``new`` differs from ``old``: one line per difference, naming the key path
    (``cli.forward.stdout.roll_deg``) with the old and the new value."""
    if isinstance(old, bool) or isinstance(new, bool) or old is None or new is None:
        return [] if old is new or (type(old) is type(new) and old == new) else [f"{path}: {old!r} -> {new!r}"]
    if isinstance(old, (int, float)) and isinstance(new, (int, float)):
        if math.isnan(old) and math.isnan(new):
            return []
        return [] if math.isclose(old, new, rel_tol=REL, abs_tol=ABS) else [f"{path}: {old!r} -> {new!r}"]
    if isinstance(old, dict) and isinstance(new, dict):
        def at(k):
            return f"{path}.{k}" if path else k

        lines = [f"{at(k)}: key gone (was {old[k]!r:.80})" for k in old if k not in new]
        lines += [f"{at(k)}: new key ({new[k]!r:.80})" for k in new if k not in old]
        for k in old:
            if k in new:
                lines += differences(old[k], new[k], at(k))
        return lines
    if isinstance(old, list) and isinstance(new, list):
        if len(old) != len(new):
            return [f"{path}: {len(old)} items -> {len(new)}"]
        return [line for i, (a, b) in enumerate(zip(old, new)) for line in differences(a, b, f"{path}[{i}]")]
    return [] if type(old) is type(new) and old == new else [f"{path}: {old!r} -> {new!r}"]


def report(lines: list[str], most: int = 20) -> str:
    more = f"\n... and {len(lines) - most} more" if len(lines) > most else ""
    return f"{len(lines)} outputs differ from tests/recorded/outputs.json:\n" + "\n".join(lines[:most]) + more


@pytest.fixture(scope="module")
def cli_outputs(tmp_path_factory):
    return record.produce_cli(tmp_path_factory.mktemp("recorded"))


def test_the_commands_print_and_write_what_was_recorded(cli_outputs):
    assert list(cli_outputs) == [name for name, _, _ in record.COMMANDS]
    lines = differences(RECORDED["cli"], cli_outputs, "cli")
    assert not lines, report(lines)


def test_the_tiny_study_makes_what_was_recorded(tiny):
    new = record.produce_study(tiny.top6_csv, tiny.study_csv)
    lines = differences(RECORDED["study"], new, "study")
    assert not lines, report(lines)


def test_the_recording_holds_every_output():
    """Each command ran cleanly when recorded, and its numbers are there to compare."""
    cli = RECORDED["cli"]
    assert all(cli[name]["status"] == 0 for name in cli)
    assert set(cli) == {name for name, _, _ in record.COMMANDS}
    profile = cli["profile_boat"]["files"]["boat.csv"]
    assert profile["column_names"] == ["t_s", "roll_deg", "pitch_deg", "heave_m"]
    assert len(profile["columns"]["roll_deg"]) == 201
    steps = cli["export_steps"]["files"]["boat.steps.csv"]
    # 201 samples, 35 ticks of lead-in (home included) and 44 of lead-out (issue 27's joins)
    assert len(steps["columns"]["pos_1"]) == steps["header"]["ticks"] == 280
    # a G1 a tick after tick 0, which is home (the G92 line)
    assert len(cli["export_gcode"]["files"]["boat.gcode"]["moves"]["X"]) == 280 - 1
    assert cli["check_steps"]["stdout"]["verdict"] == "safe" and cli["size"]["stdout"]["ok"] is True
    assert RECORDED["study"]["reports/top6.csv"]["columns"]["rank"] == [1, 2, 3, 4, 5, 6] * 2
    assert len(RECORDED["study"]["reports/study.csv"]["columns"]["l"]) == 9
    text = json.dumps(RECORDED)  # no path of the directory it was recorded in
    assert "psr-record-" not in text and "/tmp/" not in text


@pytest.mark.parametrize("where, change", [
    (("cli", "forward", "stdout", "roll_deg"), lambda v: v * (1 + 3e-7)),
    (("cli", "export_steps", "files", "boat.steps.csv", "columns", "pos_2", 100), lambda v: v + 1),
    (("cli", "export_gcode", "files", "boat.gcode", "moves", "F", 7), lambda v: v * (1 + 2e-7)),
    (("cli", "inverse_exact", "stdout", "method"), lambda v: "interp"),
    (("study", "reports/top6.csv", "columns", "area_deg2", 0), lambda v: v * (1 - 5e-7)),
])
def test_the_comparison_names_a_changed_number(where, change):
    """A recorded output perturbed in memory (just beyond the tolerance): the comparison
    names it by its key path, with the old and the new value, and nothing else."""
    new = json.loads(json.dumps(RECORDED))
    node = new
    for key in where[:-1]:
        node = node[key]
    old_value = node[where[-1]]
    node[where[-1]] = change(old_value)
    lines = differences(RECORDED, new)
    path = where[0] + "".join(f"[{k}]" if isinstance(k, int) else f".{k}" for k in where[1:])
    assert lines == [f"{path}: {old_value!r} -> {node[where[-1]]!r}"]


def test_the_comparison_allows_rounding_and_names_shape_changes():
    assert differences({"a": 1.0, "z": 0.0}, {"a": 1.0 + 5e-8, "z": 1e-13}) == []
    assert differences({"a": [1, 2]}, {"a": [1, 2, 3]}) == ["a: 2 items -> 3"]
    assert differences({"a": 1, "b": 2}, {"a": 1, "c": 2}) == ["b: key gone (was 2)", "c: new key (2)"]
    assert differences({"a": True}, {"a": 1}) == ["a: True -> 1"]
    assert differences({"a": "1.5"}, {"a": 1.5}) == ["a: '1.5' -> 1.5"]
    assert differences({"a": None}, {"a": 0.0}) == ["a: None -> 0.0"]
