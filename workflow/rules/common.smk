# Helpers only: the validated study, its targets and the settings each rule reads.
import psr.config
from psr.study import format_value

# The config is validated already (the Snakefile's psr.config.load_merged).
STUDY = psr.config.study_from_dict(config, "config")


wildcard_constraints:
    l=r"[0-9]+(\.[0-9]+)?",


def arm_lengths():
    return [format_value(l) for l in STUDY.arm_lengths]


def sweep_tables(wildcards):
    return expand("results/sweep/l_{l}.csv", l=arm_lengths())


def sweep_settings():
    """The config a sweep job depends on: changing anything else does not rerun it."""
    keys = ("slider_grid", "constraints", "ball_joint", "area", "scoring_polygon", "study_forces")
    settings = {k: config[k] for k in keys}
    settings["designs"] = {"platform_edge": config["designs"]["platform_edge"]}
    return settings


def ranking_settings():
    return {"ball_joint": config["ball_joint"], "ranking": config["ranking"], "area": config["area"]}


def workspace_figure_settings():
    return {k: config[k] for k in ("slider_grid", "scoring_polygon")}


def figure_settings():
    keys = ("slider_grid", "constraints", "ball_joint", "scoring_polygon", "designs")
    return {k: config[k] for k in keys}


def sweep_runtime_min(wildcards):
    # About 0.15 s per design on a 200 x 200 grid on one core, scaled with the grid;
    # four times that as margin, at least 5 minutes.
    per_design_s = 0.15 * (STUDY.grid.n / 200) ** 2
    return max(5, int(4 * per_design_s * len(STUDY.platform_edges) / 60) + 1)


def sweep_mem_mb(wildcards):
    # A sweep holds one grid of poses at a time (psr.config's measured bytes per grid
    # point, the same estimate that bounds slider_grid.heights), plus the interpreter
    # and libraries.
    return 600 + int(psr.config.SWEEP_BYTES_PER_POINT * STUDY.grid.n**2 / 1e6)


def rig_settings():
    return {k: config[k] for k in ("rig", "constraints")}


def rig_inputs(wildcards):
    """The study's tables, where the rig is the Table III optimum (the input named top6)."""
    return ["reports/top6.csv"] if config["rig"]["design"] == "table_iii" else []


def lookup_table_settings():
    """What the lookup table depends on: the design, the constraints and the table's
    increments (it is in units of r: the scale, the motors and the limits do not change it)."""
    keys = ("design", "arm_length_r", "platform_edge_r", "mounting_angle_deg", "ball_joint_limit_deg", "lookup_table")
    return {"rig": {k: config["rig"][k] for k in keys if k in config["rig"]}, "constraints": config["constraints"]}


def profile_names():
    return list(config["profiles"])


def profile_names_pattern():
    import re

    return "|".join(re.escape(n) for n in profile_names()) or "(?!)"


def profile_spec(wildcards):
    return config["profiles"][wildcards.name]


def profile_targets():
    return expand("reports/motion/{name}.profile.csv", name=profile_names())


def validation_profiles(wildcards):
    """The first validation profile of the config, drawn on Fig. 4 (none if there is none)."""
    names = [n for n, spec in config["profiles"].items() if spec["generator"] == "validation"]
    return expand("reports/motion/{name}.profile.csv", name=names[:1])


def export_targets():
    return expand("reports/motion/{name}.steps.csv", name=profile_names())


def animation_targets():
    return expand("reports/motion/{name}.gif", name=profile_names())


def forces_targets():
    return expand("reports/motion/{name}.forces.{ext}", name=profile_names(), ext=("csv", "png"))


def force_map_settings():
    """What the force maps depend on: the rig without its lookup table."""
    settings = rig_settings()
    settings["rig"] = {k: v for k, v in settings["rig"].items() if k != "lookup_table"}
    return settings


# -- sizing (workflow/rules/sizing.smk) ------------------------------------------------


def sizing_names():
    return list(config.get("sizing", {}))


def sizing_names_pattern():
    import re

    return "|".join(re.escape(n) for n in sizing_names()) or "(?!)"


def sizing_spec(wildcards):
    return config["sizing"][wildcards.name]


def sizing_sources(wildcards):
    """The files a requirement reads: its profiles and its motor catalogue."""
    spec = config["sizing"][wildcards.name]
    return list(spec.get("profiles", [])) + ([spec["motors"]] if "motors" in spec else [])


def sizing_settings():
    """The base config a sizing starts from: everything but the profiles and requirements."""
    return {k: v for k, v in config.items() if k not in ("profiles", "sizing")}


def sizing_targets():
    return expand("reports/sizing/{name}/{file}", name=sizing_names(), file=("config.yaml", "sizing.md"))


def study_force_targets():
    """The area-against-force figure, where the study computes its force column."""
    return ["reports/figures/study_force.png"] if STUDY.payload_force_stride else []


# -- the study beyond its grid (workflow/rules/refine.smk) -----------------------------


def _area_setting():
    """The area rule (config key area), where the config has one."""
    return {k: config[k] for k in ("area",) if k in config}


def refine_settings():
    """What the optimiser depends on: the study's grid, design ranges, constraints, mounting
    angles, polygon and area rule (its start designs come from the sweep tables), and its own
    settings."""
    keys = ("slider_grid", "designs", "constraints", "ball_joint", "scoring_polygon")
    settings = {k: config[k] for k in keys}
    own = ("starts", "tolerance_steps", "tolerance_deg2", "max_evaluations", "map_points", "map_half_width_steps")
    settings["refine"] = {k: config["refine"][k] for k in own}
    return {**settings, **_area_setting()}


def convergence_settings():
    """What the convergence study depends on besides its designs (the sweep tables, its
    input): its grids (the study's slider range, not its number of heights), constraints,
    mounting angles, polygon, area rule and how many ranks it takes."""
    grid = {k: v for k, v in config["slider_grid"].items() if k != "heights"}
    settings = {k: config[k] for k in ("constraints", "ball_joint", "scoring_polygon")}
    settings["slider_grid"] = grid
    settings["refine"] = {k: config["refine"][k] for k in ("convergence_heights", "convergence_top")}
    return {**settings, **_area_setting()}


def sensitivity_settings():
    """What the polygon ensemble depends on: the study's grid, constraints, polygon and area
    rule, the mounting angles (the sweep tables it ranks have their columns; they change with
    them anyway), and the ensemble's settings."""
    settings = {k: config[k] for k in ("slider_grid", "constraints", "ball_joint", "scoring_polygon")}
    own = ("polygon_members", "polygon_shift_deg", "polygon_candidates", "seed")
    settings["refine"] = {k: config["refine"][k] for k in own}
    return {**settings, **_area_setting()}


def refinement_figure_settings():
    """The figures draw the design grid's points (the design ranges) and the slider grid's steps."""
    return {k: config[k] for k in ("designs", "slider_grid")}


def run_outputs():
    """Every output of this run's jobs (made or found up to date), for the summary at its
    end (psr.summary.in_run); None where this Snakemake keeps its DAG elsewhere."""
    try:
        return [str(f) for job in workflow.dag.jobs for f in job.output]
    except Exception:  # noqa: BLE001 - Snakemake's internals differ between versions
        return None


#: Seconds of a boat file the twin's clip shows (render_twin_clip).
TWIN_CLIP_S = 20


def simulation_targets():
    return expand("reports/motion/{name}.sim.{ext}", name=profile_names(), ext=("json", "png"))


def twin_rendering():
    """Whether MuJoCo renders offscreen here (a child process tries): the clip is made
    only where it does, so the workflow never fails for lack of OpenGL."""
    import os
    import subprocess
    import sys

    probe = "import mujoco; mujoco.Renderer(mujoco.MjModel.from_xml_string('<mujoco/>'), 8, 8)"
    env = {**os.environ, "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")}
    try:
        return subprocess.run([sys.executable, "-c", probe], env=env, capture_output=True, timeout=60).returncode == 0
    except (OSError, subprocess.SubprocessError):
        return False


def twin_clip_targets():
    boats = [n for n, spec in config["profiles"].items() if spec["generator"] == "boat"]
    return expand("reports/motion/{name}.twin.gif", name=boats) if boats and twin_rendering() else []


# -- the design that survives its build tolerance (workflow/rules/robust.smk) ----------


def robust_settings():
    """What the robust designs depend on besides the sweep tables and reports/optimum.csv
    (their inputs): the study's grid, design ranges, constraints, mounting angles, polygon
    and area rule, how many designs a table reports (ranking.top: the grid rows), the
    tolerance and the rail radius its millimetres are taken at. Not the rest of rig: or
    refine: (the optimum's settings reach it through reports/optimum.csv)."""
    keys = ("slider_grid", "designs", "constraints", "ball_joint", "scoring_polygon", "ranking", "tolerance")
    settings = {k: config[k] for k in keys}
    settings["rig"] = {"rail_radius_m": config["rig"]["rail_radius_m"]}
    return {**settings, **_area_setting()}


def robust_figure_settings():
    """The figure draws the tolerance boxes: the tolerance and the rail radius."""
    return {"tolerance": config["tolerance"], "rig": {"rail_radius_m": config["rig"]["rail_radius_m"]}}
