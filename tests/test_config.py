import pytest

from psr.config import ConfigError, load_study, study_from_dict


def test_default_study_is_the_papers():
    s = study_from_dict({})
    assert len(s.arm_lengths) == 41 and len(s.platform_edges) == 41
    assert s.arm_lengths[0] == 0.5 and s.arm_lengths[-1] == 1.5 and 0.825 in s.arm_lengths
    assert len(s.mounting_angles_deg) == 26 and s.mounting_angles_deg[10] == 30.0
    assert (s.grid.h1, s.grid.lo, s.grid.hi, s.grid.n) == (2.5, 0.0, 5.0, 200)
    assert s.constraints.eq16 == 0.45 and s.constraints.eq14 and s.ball_joint_limit_deg == 30


def test_repository_config_is_valid():
    from pathlib import Path

    s = load_study(Path(__file__).parents[1] / "config.yaml")
    assert s == study_from_dict({})  # config.yaml states exactly the defaults


@pytest.mark.parametrize("config, key", [
    ({"designs": {"arm_length": {"start": 0.5, "stop": 1.5, "step": 0.03}}}, "designs.arm_length.step"),
    ({"designs": {"platform_edge": {"start": -0.5, "stop": 1.5, "step": 0.025}}}, "designs.platform_edge.start"),
    ({"designs": {"arm_length": {"start": 0.5, "stop": 1.5}}}, "designs.arm_length"),
    ({"designs": {"arm_length": {"start": 1.5, "stop": 0.5, "step": 0.1}}}, "designs.arm_length"),
    ({"slider_grid": {"heights": "many"}}, "slider_grid.heights"),
    ({"slider_grid": {"heights": 1}}, "slider_grid.heights"),
    ({"slider_grid": {"min_height": 5, "max_height": 1}}, "slider_grid"),
    ({"constraints": {"eq16_threshold": 1.5}}, "constraints.eq16_threshold"),
    ({"ball_joint": {"limit_deg": -3}}, "ball_joint.limit_deg"),
    ({"ball_joint": {"mounting_angle_deg": {"start": 80, "stop": 100, "step": 5}}}, "ball_joint.mounting_angle_deg"),
    ({"scoring_polygon": [[0, 0], [1, 1], [1, 0], [0, 1]]}, "scoring_polygon"),
    ({"scoring_polygon": [[0, 0], [1, 1]]}, "scoring_polygon"),
    ({"ranking": {"top": 0}}, "ranking.top"),
    ({"area": "polygon"}, "area"),
    # integers no float holds skipped their ranges, or crashed a check (a hostile review)
    ({"refine": {"polygon_members": 10**309}}, "refine.polygon_members"),
    # the refine maxima that keep a job within hours (a 201 x 201 objective map: 40 minutes)
    ({"refine": {"map_points": 201}}, "refine.map_points"),
    ({"refine": {"polygon_members": 1000}}, "refine.polygon_members"),
    ({"refine": {"convergence_top": 1000}}, "refine.convergence_top"),
    ({"refine": {"convergence_heights": [100, 200, 10**400]}}, "refine.convergence_heights.2"),
    ({"slider_grid": {"heights": 10**400}}, "slider_grid.heights"),
    ({"rig": {"tick_hz": 10**400}}, "rig.tick_hz"),
    ({"slider_grid": {"min_height": -1e308, "max_height": 1e308}}, "slider_grid"),  # the span is no float
    ({"slider_grid": {"min_height": 0.0, "max_height": 5e-324}}, "slider_grid"),  # the step is 0
    # a second hostile review: heights far from 0 solve badly; values a file name rounds
    ({"slider_grid": {"min_height": 1e6, "max_height": 1e6 + 5, "slider1_height": 1e6 + 2.5}},
     "slider_grid.max_height"),
    ({"designs": {"arm_length": {"start": 1.0, "stop": 1.0000003, "step": 0.0000001}}}, "designs.arm_length"),
    ({"designs": {"platform_edge": {"start": 123456.5, "stop": 123457.5, "step": 0.5}}}, "designs.platform_edge"),
    ({"area": ["cells"]}, "area"),
    ({"rig_typo": {}}, "top level"),
])
def test_bad_config_names_the_key(config, key):
    with pytest.raises(ConfigError, match=key.replace(".", r"\.")):
        study_from_dict(config)


def test_bad_yaml_names_file_and_line(tmp_path):
    path = tmp_path / "config.yaml"
    path.write_text("slider_grid:\n  heights: [200\n")
    with pytest.raises(ConfigError, match=r"config\.yaml: line \d+"):
        load_study(path)


def test_missing_file(tmp_path):
    with pytest.raises(ConfigError, match="cannot read"):
        load_study(tmp_path / "nope.yaml")


BOTH_TRAVEL = "rig:\n  rail_travel_m: [0.0, 3.0]\n  rail_travel_r: [0.0, 7.5]\n"
BOTH_HOME = "rig:\n  home_height_r: 0.25\n  home_height_m: 0.10\n"
BOTH_MARGIN = "rig:\n  limits:\n    rail_margin_r: 0.125\n    rail_margin_m: 0.05\n"
METRES = "rig:\n  rail_travel_m: [0.0, 2.8]\n  home_height_m: 0.12\n"


@pytest.mark.parametrize("text", [BOTH_TRAVEL, BOTH_HOME, BOTH_MARGIN])
def test_both_units_in_one_file_refused_by_every_loader(tmp_path, text):
    """Within one file a length in both units is an error for the CLI's loader (load) and
    the workflow's (load_merged, after config.yaml); the workflow dropped the first key."""
    from pathlib import Path

    from psr.config import load, load_merged

    path = tmp_path / "both.yaml"
    path.write_text(text)
    for read in (lambda: load(path), lambda: load_merged([path]),
                 lambda: load_merged([Path(__file__).parents[1] / "config.yaml", path])):
        with pytest.raises(ConfigError, match=r"both\.yaml: rig\.\S+: give .* not both"):
            read()


def test_a_later_file_replaces_the_partner_unit(tmp_path):
    """Across files, a later file's length replaces its partner in the other unit."""
    from pathlib import Path

    from psr.config import load, load_merged

    path = tmp_path / "metres.yaml"
    path.write_text(METRES)
    cfg = load_merged([Path(__file__).parents[1] / "config.yaml", path])
    assert cfg["rig"]["rail_travel_m"] == [0.0, 2.8] and "rail_travel_r" not in cfg["rig"]
    assert cfg["rig"]["home_height_m"] == 0.12 and "home_height_r" not in cfg["rig"]
    assert load(path)["rig"]["rail_travel_m"] == [0.0, 2.8]
    # the other way round: units of r in the later file replace the earlier metres
    back = tmp_path / "r.yaml"
    back.write_text("rig:\n  rail_travel_r: [0.0, 7.0]\n")
    cfg = load_merged([path, back])
    assert cfg["rig"]["rail_travel_r"] == [0.0, 7.0] and "rail_travel_m" not in cfg["rig"]


def test_each_bound_is_the_schemas():
    """The ±1000 r length bound, the tick range (0, 1000] Hz and the paper's Eq. 16
    threshold are defined once in the model; the schema states the same numbers."""
    from psr import constraints, design, profile, rig
    from psr.validation import node

    rig_keys = "properties/rig/properties"
    for key in ("arm_length_r", "platform_edge_r"):
        assert node(f"{rig_keys}/{key}")["maximum"] == design.MAX_LENGTH_R
    for key in ("slider1_height", "min_height", "max_height"):
        rule = node(f"properties/slider_grid/properties/{key}")
        assert (rule["minimum"], rule["maximum"]) == (-design.MAX_LENGTH_R, design.MAX_LENGTH_R)
    tick = node(f"{rig_keys}/tick_hz")
    assert (tick["exclusiveMinimum"], tick["maximum"]) == (0, profile.MAX_TICK_HZ)
    assert profile.TICK_RANGE == "(0, 1000] Hz"
    assert node("properties/constraints/properties/eq16_threshold")["default"] == constraints.EQ16_THRESHOLD
    assert rig.RIG_EQ16_FLOOR == constraints.EQ16_THRESHOLD


def test_schema_read_by_libyaml_as_pure_python_reads_it():
    """Every psr process (41 sweep jobs, every command) reads the schema once: libyaml's
    loader takes 8 ms where PyYAML's Python one took 80. The same mapping either way."""
    import yaml

    from psr import validation

    text = validation.SCHEMA_PATH.read_text()
    if yaml.__with_libyaml__:
        assert validation.SCHEMA_LOADER is yaml.CSafeLoader
    assert validation.schema() == yaml.load(text, Loader=yaml.SafeLoader)
