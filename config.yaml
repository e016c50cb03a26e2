# psr study: the parameter study of Talke et al. (2019), Section V, as the paper ran it.
# Every key is validated before any job runs (and by every `python -m psr` command that
# reads it) by psr.config: its type, range and meaning are in
# workflow/schemas/config.schema.yaml, whose top comment lists the rules that span
# several keys. A key given twice is refused; numbers are plain decimals (1_0, 0x10 and
# 010 are text); every number must be finite.
# Lengths are in units of the rail radius r (keys ending _r) or in metres (_m); speeds
# and accelerations in metres (they do not scale with the rig); angles in degrees.

slider_grid:
  slider1_height: 2.5   # slider 1 is held here; only relative heights set the orientation
  min_height: 0.0       # sliders 2 and 3 range from here ...
  max_height: 5.0       # ... to here
  heights: 200          # heights per slider: a 200 x 200 grid per design (at most 2930: memory)

designs:
  arm_length:           # l: one sweep job per value (41 jobs, as in the paper; at most 1000 values per range)
    start: 0.5
    stop: 1.5
    step: 0.025
  platform_edge:        # d: every sweep job scores all of these
    start: 0.5
    stop: 1.5
    step: 0.025

constraints:
  eq14: true            # arms stay outside the platform: <s_i - c_i, t_i> >= 0
  eq16_threshold: 0.45  # <s_i - c_i, z'>/l >= 0.45: hinge angle of at least ~26.7 deg (cuts kinematic lock)

ball_joint:
  limit_deg: 30         # the prototype's ball joints allow 30 deg
  mounting_angle_deg:   # gamma tried for every design (Table III)
    start: 20
    stop: 45
    step: 1

# How a workspace's area is measured (docs/workspace.md, "Two area rules"). boundary:
# the whole grid cells and the valid parts of the cells the constraint boundary cuts
# (converges at second order in the slider grid: within 0.05 % of its limit at 200
# heights). cells: whole cells only, as the paper measured (first order: 2-3 % low at
# 200 heights, enough to reorder Table III). reports/top6.csv gives both.
area: boundary

# Table II scores the workspace area inside this (roll, pitch) polygon, degrees. The
# paper's polygon (its Fig. 3b) is not given in its text: these vertices stand in for it,
# chosen to cut the kinematic-lock corners of the workspace.
scoring_polygon:
  - [-3.84, 54.0]
  - [3.84, 54.0]
  - [44.02, -29.71]
  - [38.26, -38.0]
  - [-38.26, -38.0]
  - [-44.02, -29.71]

ranking:
  top: 6                # ranks reported per table (reports/top6.csv)

animation:
  fps: 10               # GIF frames per second of profile time (real time at any rate)

# The rig that motion files are made for (paper Section VII). The defaults are the
# paper's prototype: the Table III design scaled to r = 0.40 m (l = 0.39 m, d = 0.46 m).
rig:
  design: built           # built: the design below; table_iii: rank 1 of Table III from reports/top6.csv
  rail_radius_m: 0.40     # r, metres (at least 0.001)
  arm_length_r: 0.975     # l / r
  platform_edge_r: 1.15   # d / r
  mounting_angle_deg: 30  # gamma, the ball-joint mounting angle
  ball_joint_limit_deg: 30
  tick_hz: 10             # the controller takes motor steps per tick at this rate (at most 1000)
  # Rail travel, home height and rail margin in units of r, so that rail_radius_m alone
  # sets the scale (docs/sizing.md); each may be given in metres instead (rail_travel_m,
  # home_height_m, limits.rail_margin_m: one of each pair). At r = 0.40 m these are the
  # prototype's 0..3.0 m, 0.10 m and 0.05 m (examples: measure your rig).
  rail_travel_r: [0.0, 7.5]   # usable slider heights, units of r
  home_height_r: 0.25     # slider height at step 0, where homing leaves each carriage (inside
                          # the rail travel less the rail margin)
  motors:                 # NEMA 34 steppers driving belt carriages (read off your drives)
    steps_per_rev: 200    # full steps per revolution (1.8 deg motors)
    microstepping: 8      # set on the drivers
    travel_per_rev_m: 0.2 # carriage travel per motor revolution: the pulley's pitch circumference (measure)
                          # steps per metre = steps_per_rev * microstepping / travel_per_rev_m
                          # (8000): at least one step per tick at 0.01 m/s, and speed_mps
                          # within steps_per_tick
    direction: [1, 1, 1]  # per motor, the sign of a step that raises its carriage (applied at the motor)
    efficiency: 0.9       # belt and gear efficiency (docs/forces.md)
    rotor_inertia_kgm2: 2.9e-4  # rotor plus pulley, from the motor's data sheet
    # Pull-out torque against speed, [rev/s, N m]. An EXAMPLE shaped like a NEMA 34 of
    # 8.5 N m holding torque on a 48-70 V driver: replace it with your motor's curve at
    # your driver's voltage and current.
    torque_curve: [[0, 7.0], [1, 6.8], [2, 6.3], [3, 5.6], [5, 4.3], [7.5, 3.1], [10, 2.3], [15, 1.4], [20, 0.8], [25, 0.4]]
  masses:                 # the moving masses, for the torque check (examples: measure on your rig)
    payload_kg: 15.0      # the paper's payload
    payload_com_m: [0.0, 0.0, 0.10]   # its centre of mass from the platform centre, platform frame
    payload_inertia_kgm2: [0.1625, 0.1625, 0.225]  # principal moments about it (a 0.3 x 0.3 x 0.2 m box)
    platform_kg: 3.0      # a uniform triangle
    arm_kg: 0.6           # each arm, a uniform rod
    carriage_kg: 2.0      # each slider's carriage
    counterweight_kg: 6.0 # each slider's counterweight (moves opposite its carriage)
    gravity_mps2: 9.81
  limits:                 # every exported motion file is checked against these, and records them
    speed_mps: 1.5        # slider speed (sea state 4 heave needs about 1.2 m/s)
    acceleration_mps2: 6.0
    steps_per_tick: 2000  # what the controller can issue in one tick
    rail_margin_r: 0.125  # kept from both ends of the rail travel, units of r (0.05 m at r = 0.40 m)
    ball_joint_margin_deg: 1.0   # kept below the ball-joint limit
    eq16_margin_deg: 1.0  # kept above the Eq. 16 boundary (angle between arm and platform)
    torque_safety_factor: 1.5  # a motor may be asked for its pull-out torque divided by this
    spike_factor: 4.0     # a tick may not jump beyond 4x its neighbours' step level ...
    spike_floor_steps: 50 # ... unless the jump is below this many steps
    pose_tolerance_deg: 0.05  # the whole steps, solved forward, within this of the profile ...
    heave_tolerance_m: 0.001  # ... and this in heave (the default profiles: 0.012 deg, 0.06 mm)
    yaw_deg: 10.0         # the platform's uncommanded motion, either way (the validation profile: 4.5 deg ...
    surge_m: 0.5          # ... 0.17 m surge (y, toward rail 1) ...
    sway_m: 0.5           # ... and 0.16 m sway (x); every length scales with r: check yours)
  lookup_table:
    increments: 1000      # height increments per slider over 0..5 r: 0.005 r, about 0.1 deg (at most 4143: memory)

# Motion profiles, made as reports/motion/<name>.profile.csv (docs/motion.md). A profile
# the rig cannot follow is refused; `fit: scale` opts in to scaling it down to fit.
# Names are letters, digits, _ and - only. Each generator's parameters and ranges are in
# the schema (definitions: validation_profile, boat_profile, import_profile); an import's
# source must be at the rig's tick rate unless it says `resample: true`.
profiles:
  validation:             # the workspace-validation path (paper Fig. 4, dashed)
    generator: validation
    speed_deg_s: 5        # along the path in the roll-pitch plane
  boat_state4:            # boat motion in sea state 4 (paper Fig. 8)
    generator: boat
    sea_state: 4          # Douglas / WMO code: waves 1.25-2.5 m
    spectrum: phillips    # as the paper did (jonswap and pierson-moskowitz are available too)
    duration_s: 120
    seed: 1
    fit: scale            # Phillips' sea state 4 leaves the rails (slider 1 at 27 s): scaled down to fit

# Rigs to size to a requirement (psr size, docs/sizing.md): `snakemake -j2 size` writes,
# for each entry, reports/sizing/<name>/config.yaml (a complete config for that rig) and
# its report (sizing.md, sizing.png). None by default; an example:
# sizing:
#   ss5_40kg:                        # a name: letters, digits, _ and - only
#     sea: {sea_state: 5, duration_s: 120, seed: 1}   # the sea to replicate (boat-profile parameters)
#     # profiles: [my_log.csv]       # and/or profile CSVs the rig must run too
#     payload_kg: 40
#     payload_footprint_m: [0.4, 0.4]  # its base, centred on the platform
#     payload_com_height_m: 0.15     # its centre of mass above the platform
#     max_rail_m: 6.0                # a ceiling on the rail travel (optional)
#     motors: docs/motors.example.yaml   # a motor catalogue (EXAMPLE motors; default this config's motor)
#     speed_mps: 2.0                 # the sized rig's slider speed limit (default rig.limits.speed_mps)
#     balance_counterweights: true   # or counterweight_kg: 6.0 (default rig.masses.counterweight_kg)
#     seeds: 1                       # realisations of the sea sized to (default 40: an unseen one exceeds
#                                    # each quantity with probability 1/41); 1: this one record
#     holdout_seeds: 10              # further realisations checked against the sized rig (default 10)

# The study beyond its grid (psr/refine.py, docs/study.md "Beyond the grid"):
# reports/optimum.csv, reports/convergence.csv, reports/polygon_sensitivity.csv.
refine:
  starts: 5                 # the optimiser starts from ranks 1..5 of each table
  tolerance_steps: 0.02     # it stops when its simplex is this fraction of a design-grid step across ...
  tolerance_deg2: 0.01      # ... and the scores on it agree to this (deg^2)
  max_evaluations: 200      # per start
  map_points: 21            # the objective map around each optimum: 21 x 21 designs ...
  map_half_width_steps: 2   # ... spanning 2 design-grid steps to each side
  convergence_heights: [100, 200, 400, 800]  # slider grids (heights per side, each >= 20) of the convergence study
  convergence_top: 10       # ranks of each table in it (the paper's twelve designs join them)
  polygon_members: 8        # scoring polygons in the sensitivity ensemble ...
  polygon_shift_deg: 2      # ... each vertex moved by up to this (uniform in a disc) ...
  polygon_candidates: 40    # ... re-scoring Table II's first 40 designs
  seed: 1                   # the ensemble's random draws

# The design that survives its build tolerance (psr/robust.py, docs/study.md "The
# design that survives its build tolerance"): reports/robust.csv, reports/figures/robust.png.
# Half-widths of the tolerance box in mm at rig.rail_radius_m (they scale with the rig).
tolerance:
  arm_length_mm: 1.0        # l is built to +-1 mm ...
  platform_edge_mm: 1.0     # ... d to +-1 mm ...
  mounting_angle_deg: 0.5   # ... and the ball joints' mounting angle to +-0.5 deg (Table III)
  eq14_clearance_mm: 0.0    # the arm must clear the platform by this much (Eq. 14's margin; 0: the paper's rule)
  starts: 2                 # the robust optimum's search starts from the 2 best of ranking.top by robust score ...
  max_evaluations: 60       # ... with at most 60 robust scores each ...
  worst_case_evaluations: 20  # ... each refining its box's worst sample in at most 20 steps
  map_points: 7             # the figure: 7 x 7 robust scores around each table's optima
