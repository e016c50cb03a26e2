$schema: "https://json-schema.org/draft/2020-12/schema"
description: >
  The psr study configuration (config.yaml): every key, its type, range, default and
  meaning. psr.config is the one loader (the Snakefile, every workflow script and every
  CLI command use it): it reads YAML refusing duplicate keys and non-plain numbers,
  validates against this schema ("number" is always a finite number), then checks what
  JSON Schema cannot say, each error naming the key path.
# Units: a key ending _r is in units of the rail radius r (rig.rail_radius_m); _m in
# metres, _mps metres per second, _mps2 metres per second squared, _deg degrees, _kg, _hz;
# the study's sections (slider_grid, designs) and the design (arm_length_r,
# platform_edge_r) are in units of r. In units of r: rig.arm_length_r,
# rig.platform_edge_r, rig.rail_travel_r, rig.home_height_r, rig.limits.rail_margin_r. In
# metres: rig.rail_radius_m, rig.rail_travel_m, rig.home_height_m,
# rig.limits.rail_margin_m, rig.motors.travel_per_rev_m, rig.masses.payload_com_m; speeds
# and accelerations (rig.limits.speed_mps, acceleration_mps2) are always in metres: they
# are what a user measures, and they do not scale with the rig.
# The rules psr.config adds to this schema (psr/config.py):
#   - a range's stop is at least its start and its step divides stop - start, giving at
#     most MAX_RANGE_VALUES (1000) values;
#   - slider_grid: min_height < max_height; heights and rig.lookup_table.increments
#     within the memory budget (MEMORY_BUDGET_BYTES, 8 GiB; the error says what the grid
#     would need);
#   - rig: rail travel low < high; home height inside the travel less the rail
#     margin; design built: a design with a home pose; the motors' steps
#     per metre (steps_per_rev * microstepping / travel_per_rev_m) must give at least one
#     step per tick at the slowest useful slider speed (LOWEST_USEFUL_SPEED_MPS,
#     0.01 m/s) and limits.speed_mps in at most limits.steps_per_tick steps per tick;
#   - rig lengths in r or in metres: rail travel, home height and rail margin may each be
#     given in metres (rail_travel_m, home_height_m, limits.rail_margin_m) or in units of
#     r (rail_travel_r, home_height_r, limits.rail_margin_r), exactly one of each pair
#     (a later config file's key replaces the other of its pair from an earlier file);
#     psr.config resolves them to metres (value x rail_radius_m, to 12 significant
#     digits), so a Rig always holds metres. One left out takes its default in metres if
#     any of the three is given in metres (an older config keeps its meaning), else in
#     units of r: then rig.rail_radius_m alone sets the scale (docs/sizing.md);
#   - profiles: a name of letters, digits, _ and - only; the generator's parameters
#     (below); a boat profile of at most MAX_PROFILE_SAMPLES (1,000,000) samples
#     (duration_s * tick_hz) and of at most psr.profile.MAX_RUN_S (30 s) of estimated CPU
#     to generate and fit (24,590 samples, docs/motion.md "Bounds"), a hull inside its
#     domain, a spectrum with what it needs on a grid (domain_m, n) that holds it (the
#     sea's Hs within 5 % of the one asked for: docs/motion.md; domain_m and n left out are
#     chosen to hold it, 400 m x 128 where that does); an import's source readable, at the
#     rig's tick rate unless resample: true.
#   - tolerance: arm_length_mm and platform_edge_mm, in r at rig.rail_radius_m, below
#     the smallest design of their kind (designs.arm_length.start, platform_edge.start).
type: object
additionalProperties: false
definitions:
  range:
    type: object
    additionalProperties: false
    required: [start, stop, step]
    properties:
      start: {type: number, description: first value}
      stop: {type: number, description: last value (included)}
      step: {type: number, exclusiveMinimum: 0, description: "increment; must divide stop - start, giving at most 1000 values"}
  validation_profile:
    description: the workspace-validation path (paper Fig. 4, dashed)
    type: object
    additionalProperties: false
    properties:
      generator: {const: validation}
      fit: {enum: [refuse, scale]}
      speed_deg_s: {type: number, minimum: 0.1, maximum: 100, description: "speed along the path in the roll-pitch plane, deg/s (default 5)"}
  boat_profile:
    description: boat motion on a simulated sea (paper Fig. 8)
    type: object
    additionalProperties: false
    properties:
      generator: {const: boat}
      fit: {enum: [refuse, scale]}
      duration_s: {type: number, exclusiveMinimum: 0, maximum: 86400, description: "seconds (default 120); at most 24,590 samples at the tick rate (2,459 s at 10 Hz: the run bound, docs/motion.md)"}
      sea_state: {type: [integer, "null"], minimum: 0, maximum: 9, description: "Douglas / WMO code 0-9 (default 4); null: give the spectrum's parameters"}
      spectrum: {enum: [jonswap, pierson-moskowitz, phillips], description: "default jonswap"}
      seed: {type: integer, minimum: 0, maximum: 4294967295, description: "random phases (default 1)"}
      significant_height_m: {type: number, minimum: 0, maximum: 30, description: "default: from the sea state"}
      peak_period_s: {type: number, exclusiveMinimum: 0, maximum: 60, description: "default: from the sea state"}
      wind_speed_mps: {type: number, exclusiveMinimum: 0, maximum: 100, description: "for the Phillips spectrum (default: from the sea state)"}
      direction_deg: {type: number, minimum: -360, maximum: 360, description: "wave direction from +x (default 0)"}
      spread: {type: [number, "null"], exclusiveMinimum: 0, maximum: 100, description: "s of the cos^2s spreading (default 2); null: long-crested"}
      domain_m: {type: number, minimum: 1, maximum: 100000, description: "simulated sea, metres square; left out (no default is filled in): 400 m, or larger when the sea's peak wavelength needs it (psr.waves.choose_grid, docs/motion.md); given, exactly this, and with n it must hold the spectrum: longer than its peak wavelength g Tp^2 / (2 pi)"}
      n: {type: integer, minimum: 4, maximum: 512, multipleOf: 2, description: "modes per side, even; left out: 128, or 256 where a domain_m given needs them (psr.waves.choose_grid); given, exactly this"}
      length_m: {type: number, exclusiveMinimum: 0, maximum: 1000, description: "hull length (default 5)"}
      beam_m: {type: number, exclusiveMinimum: 0, maximum: 1000, description: "hull beam (default 2)"}
      heading_deg: {type: number, minimum: -360, maximum: 360, description: "heading from +x (default 0)"}
      speed_mps: {type: number, minimum: -50, maximum: 50, description: "boat speed (default 1)"}
  import_profile:
    description: a CSV of time, roll, pitch and heave with units in the column names (docs/motion.md)
    type: object
    additionalProperties: false
    required: [source]
    properties:
      generator: {const: import}
      fit: {enum: [refuse, scale]}
      source: {type: string, minLength: 1, description: the CSV to import, relative to the working directory}
      resample: {type: boolean, description: "resample to the rig's tick rate (default false: the source must be at it)"}
  sizing_requirement:
    description: >
      What a rig must replicate (psr size, docs/sizing.md): a sea (boat-profile
      parameters) and/or profile files, the payload, and optionally a rail ceiling, a
      motor catalogue, pulleys, counterweights and speed limits. Lengths in metres.
    type: object
    additionalProperties: false
    required: [payload_kg]
    properties:
      sea:
        $ref: "#/definitions/boat_profile"
        description: "boat-profile parameters of the sea to replicate (definitions/boat_profile: sea_state, duration_s, seed, spectrum, ...); generator and fit are not used"
      profiles:
        type: array
        minItems: 1
        maxItems: 100
        items: {type: string, minLength: 1}
        description: profile CSVs (psr profile import's format) the rig must run too, at the rig's tick rate
      payload_kg: {type: number, minimum: 0, maximum: 10000, description: payload mass (at most 10 t, as rig.masses.payload_kg)}
      payload_footprint_m:
        type: array
        minItems: 2
        maxItems: 2
        items: {type: number, exclusiveMinimum: 0, maximum: 100}
        description: "the payload's base, length x width in metres, centred on the platform (default [0.2, 0.2]): it must fit inside the platform triangle"
      payload_com_height_m: {type: number, minimum: 0, maximum: 100, description: "height of the payload's centre of mass above the platform, metres (default 0.10)"}
      max_rail_m: {type: [number, "null"], exclusiveMinimum: 0, maximum: 1000, description: "ceiling on the rail travel, metres (default none)"}
      max_rail_r: {type: [number, "null"], exclusiveMinimum: 0, maximum: 1000, description: "ceiling on the rail travel in units of r, a frame proportion (default none; the prototype's is 7.5)"}
      motors: {type: string, minLength: 1, description: "a motor catalogue (YAML, docs/sizing.md; default: the config's motor alone)"}
      pulleys_m:
        type: array
        minItems: 1
        maxItems: 100
        items: {type: number, exclusiveMinimum: 0, maximum: 10}
        description: "carriage travel per motor turn to choose from, metres (default [0.1, 0.12, 0.15, 0.2, 0.25, 0.3])"
      counterweight_kg: {type: number, minimum: 0, maximum: 10000, description: "each slider's counterweight (default: rig.masses.counterweight_kg)"}
      balance_counterweights: {type: boolean, description: "counterweights that balance the weight at home (a third of payload, platform and arms, plus a carriage), instead of counterweight_kg (default false)"}
      speed_mps: {type: number, exclusiveMinimum: 0, maximum: 100, description: "slider speed limit of the sized rig (default: rig.limits.speed_mps)"}
      acceleration_mps2: {type: number, exclusiveMinimum: 0, maximum: 1000, description: "slider acceleration limit of the sized rig (default: rig.limits.acceleration_mps2)"}
      seeds: {type: integer, minimum: 1, maximum: 200, default: 40, description: "realisations of the sea the rig is sized to, at seeds seed, seed + 1, ...: the rig runs every one, so an unseen realisation's maximum of each of rail travel, speed, acceleration and torque exceeds them with probability 1/(seeds + 1) (docs/sizing.md; 1: the sea's one record, as before)"}
      holdout_seeds: {type: integer, minimum: 0, maximum: 200, default: 10, description: "further realisations, at the seeds after the sizing's, the sized rig is checked against (not sized to): sizing.md reports the margin it keeps on each"}
  motor_catalogue:
    description: a motor catalogue for psr size (docs/sizing.md, docs/motors.example.yaml)
    type: object
    additionalProperties: false
    required: [motors]
    properties:
      format: {const: psr-motors/1}
      rank_by: {type: string, minLength: 1, description: "the key every motor has a number for; the smallest is chosen first among those strong enough (default price)"}
      pulleys_m:
        type: array
        minItems: 1
        maxItems: 100
        items: {type: number, exclusiveMinimum: 0, maximum: 10}
        description: pulleys (travel per turn, metres) to choose from, if the requirement names none
      motors:
        type: array
        minItems: 1
        maxItems: 1000
        items:
          type: object
          required: [name, torque_curve, rotor_inertia_kgm2]
          properties:
            name: {type: string, minLength: 1, maxLength: 100}
            torque_curve:
              type: array
              minItems: 2
              items: {type: array, minItems: 2, maxItems: 2, items: {type: number, minimum: 0}}
              description: pull-out torque against speed, [rev/s, N m], speeds from 0 and increasing (as rig.motors.torque_curve)
            rotor_inertia_kgm2: {type: number, minimum: 0, maximum: 100}
            steps_per_rev: {type: integer, minimum: 1, maximum: 100000}
            note: {type: string}
          additionalProperties: {type: [number, string]}
properties:
  slider_grid:
    description: the grid of slider heights swept for every design (units of r)
    type: object
    additionalProperties: false
    default: {}
    properties:
      slider1_height: {type: number, minimum: -1000, maximum: 1000, default: 2.5, description: "height of slider 1, held fixed (within 1000 r of the origin: further out the heights' rounding reaches the arms' length)"}
      min_height: {type: number, minimum: -1000, maximum: 1000, default: 0.0, description: lowest height of sliders 2 and 3}
      max_height: {type: number, minimum: -1000, maximum: 1000, default: 5.0, description: highest height of sliders 2 and 3}
      heights: {type: integer, minimum: 2, default: 200, description: "heights per slider (a grid of heights^2 points: about 1 kB each, within the memory budget)"}
  designs:
    description: the design grid (units of r)
    type: object
    additionalProperties: false
    default: {}
    properties:
      arm_length:
        $ref: "#/definitions/range"
        default: {start: 0.5, stop: 1.5, step: 0.025}
        description: arm lengths l; one sweep job per value
      platform_edge:
        $ref: "#/definitions/range"
        default: {start: 0.5, stop: 1.5, step: 0.025}
        description: platform edges d
  constraints:
    description: physical constraints of the study (docs/model.md)
    type: object
    additionalProperties: false
    default: {}
    properties:
      eq14: {type: boolean, default: true, description: arms stay outside the platform}
      eq16_threshold:
        type: number
        minimum: -1
        maximum: 1
        default: 0.45
        description: Eq. 16, <s_i - c_i, z'>/l at least this (0.45, a hinge angle of about 26.7 deg)
  ball_joint:
    description: the ball-joint constraint of Table III
    type: object
    additionalProperties: false
    default: {}
    properties:
      limit_deg: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 90, default: 30, description: largest ball-joint angle}
      mounting_angle_deg:
        $ref: "#/definitions/range"
        default: {start: 20, stop: 45, step: 1}
        description: mounting angles gamma tried for every design, degrees in [0, 90]
  area:
    description: >
      how a workspace's area is measured (docs/workspace.md, "Two area rules"): cells, the
      union of the grid cells whose four corners are valid (the paper's rule: it drops the
      cells the constraint boundary cuts, so it converges at first order in the slider
      grid and is 2-3 % low at 200 heights); boundary, which adds the valid parts of those
      cells, interpolated (second order: within 0.05 % of the converged area at 200)
    enum: [cells, boundary]
    default: boundary
  scoring_polygon:
    description: >
      (roll, pitch) vertices in degrees of the Table II scoring polygon. The paper's (its
      Fig. 3b) is not given numerically; the default stands in for it.
    type: array
    minItems: 3
    maxItems: 1000
    items: {type: array, minItems: 2, maxItems: 2, items: {type: number, minimum: -180, maximum: 180}}
    default: [[-3.84, 54.0], [3.84, 54.0], [44.02, -29.71], [38.26, -38.0], [-38.26, -38.0], [-44.02, -29.71]]
  study_forces:
    description: >
      an optional column of the study (docs/forces.md): for every design, the largest
      static belt force per unit payload weight over its scored workspace (Table II's:
      Eqs. 14 and 16, inside the scoring polygon), the payload alone at the platform
      centre, so designs can be compared by force as well as by area
    type: object
    additionalProperties: false
    default: {}
    properties:
      payload_force_stride:
        type: integer
        minimum: 0
        maximum: 50
        default: 0
        description: "0: no force column (the default: it costs time); k: evaluated at every k-th height of each slider of the scored workspace (1: every point; 4: a sixteenth of them)"
  ranking:
    description: the reported tables
    type: object
    additionalProperties: false
    default: {}
    properties:
      top: {type: integer, minimum: 1, default: 6, description: ranks per table}
  animation:
    description: the GIFs of the rig following each profile (reports/motion/NAME.gif)
    type: object
    additionalProperties: false
    default: {}
    properties:
      fps:
        type: number
        exclusiveMinimum: 0
        maximum: 30
        default: 10
        description: >
          frames per second of profile time: each frame shows the pose at its own time, so
          the GIF plays in real time at any rate; fewer frames render faster
  rig:
    description: >
      The rig that motion files are made for (paper Section VII). Lengths of the design
      in units of the rail radius r; rail travel, home height and rail margin in units of
      r (_r) or in metres (_m), one of each pair; everything else in metres.
    type: object
    additionalProperties: false
    default: {}
    properties:
      design:
        enum: [built, table_iii]
        default: built
        description: >
          built: the design below (default: the paper's prototype); table_iii: the rank-1
          design and mounting angle of Table III from reports/top6.csv
      rail_radius_m: {type: number, minimum: 0.001, maximum: 100, default: 0.40, description: "rail radius r in metres (at least 1 mm: every length psr prints is a multiple of it)"}
      arm_length_r: {type: number, exclusiveMinimum: 0, maximum: 1000, default: 0.975, description: arm length l / r (0.39 m on the prototype)}
      platform_edge_r: {type: number, exclusiveMinimum: 0, maximum: 1000, default: 1.15, description: platform edge d / r (0.46 m)}
      mounting_angle_deg: {type: number, minimum: 0, maximum: 90, default: 30, description: ball-joint mounting angle gamma}
      ball_joint_limit_deg: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 90, default: 30, description: largest ball-joint angle}
      tick_hz: {type: number, exclusiveMinimum: 0, maximum: 1000, default: 10, description: the controller's clock, ticks per second}
      rail_travel_m:
        type: array
        minItems: 2
        maxItems: 2
        items: {type: number, minimum: -1000, maximum: 1000}
        description: >
          lowest and highest usable slider height in METRES (measure on your rig); give
          this or rail_travel_r, not both. Default [0.0, 3.0] m where the rig's lengths
          are in metres, else rail_travel_r's
      rail_travel_r:
        type: array
        minItems: 2
        maxItems: 2
        items: {type: number, minimum: -1000, maximum: 1000}
        description: >
          the rail travel in UNITS OF r (metres = this x rail_radius_m): it scales with
          the rig. Give this or rail_travel_m, not both. Default [0.0, 7.5] (0..3.0 m at
          r = 0.40 m)
      home_height_m: {type: number, minimum: -1000, maximum: 1000, description: "slider height at step 0 (where homing leaves each carriage), METRES; this or home_height_r, not both. Default 0.10 m where the rig's lengths are in metres"}
      home_height_r: {type: number, minimum: -1000, maximum: 1000, description: "the home height in UNITS OF r; this or home_height_m, not both. Default 0.25 (0.10 m at r = 0.40 m)"}
      motors:
        type: object
        additionalProperties: false
        default: {}
        description: the stepper drives (measure or read off your rig)
        properties:
          steps_per_rev: {type: integer, minimum: 1, default: 200, description: full steps per motor revolution (NEMA 34, 1.8 deg)}
          microstepping: {type: integer, minimum: 1, default: 8, description: microsteps per full step set on the driver}
          travel_per_rev_m: {type: number, exclusiveMinimum: 0, default: 0.2, description: carriage travel per motor revolution (belt pulley circumference), metres}
          direction: {type: array, minItems: 3, maxItems: 3, items: {enum: [1, -1]}, default: [1, 1, 1], description: sign per motor that moves its carriage up}
          efficiency: {type: number, exclusiveMinimum: 0, maximum: 1, default: 0.9, description: "belt and gear efficiency: the motor supplies F p / (2 pi) / efficiency (read off your drive; docs/forces.md)"}
          rotor_inertia_kgm2: {type: number, minimum: 0, maximum: 100, default: 2.9e-4, description: "rotor inertia plus what turns with it (pulley, gear), kg m^2 (read off the motor's data sheet)"}
          torque_curve:
            type: array
            minItems: 2
            items: {type: array, minItems: 2, maxItems: 2, items: {type: number, minimum: 0, maximum: 100000}}
            default: [[0.0, 7.0], [1.0, 6.8], [2.0, 6.3], [3.0, 5.6], [5.0, 4.3], [7.5, 3.1], [10.0, 2.3], [15.0, 1.4], [20.0, 0.8], [25.0, 0.4]]
            description: >
              pull-out torque against speed, [revolutions per second, N m], speeds from 0 and
              increasing; none beyond the last. The default is an EXAMPLE shaped like a NEMA 34
              of 8.5 N m holding torque on a 48-70 V driver: replace it with the manufacturer's
              curve for your motor at your driver's voltage and current
      masses:
        type: object
        additionalProperties: false
        default: {}
        description: >
          the moving masses, for the torque check and psr forces (docs/forces.md). The
          defaults are examples (the paper's 15 kg payload, plausible values for the rest):
          measure on your rig
        properties:
          payload_kg: {type: number, minimum: 0, maximum: 10000, default: 15.0, description: "payload mass (the paper's 15 kg), at most 10 t (a larger figure is a typo: 1e308 made every force nan); measure on your rig"}
          payload_com_m:
            type: array
            minItems: 3
            maxItems: 3
            items: {type: number, minimum: -100, maximum: 100}
            default: [0.0, 0.0, 0.10]
            description: payload centre of mass from the platform centre, platform frame (x', y', z' of docs/model.md), metres; measure on your rig
          payload_inertia_kgm2:
            type: array
            minItems: 3
            maxItems: 3
            items: {type: number, minimum: 0, maximum: 100000}
            default: [0.1625, 0.1625, 0.225]
            description: principal moments of inertia of the payload about its centre of mass, platform axes, kg m^2 (default a 15 kg box 0.3 x 0.3 x 0.2 m); measure on your rig
          platform_kg: {type: number, minimum: 0, maximum: 10000, default: 3.0, description: platform mass (a uniform triangle); measure on your rig}
          arm_kg: {type: number, minimum: 0, maximum: 1000, default: 0.6, description: mass of each arm (a uniform rod); measure on your rig}
          carriage_kg: {type: number, minimum: 0, maximum: 1000, default: 2.0, description: mass of each slider's carriage; measure on your rig}
          counterweight_kg: {type: number, minimum: 0, maximum: 10000, default: 6.0, description: mass of each slider's counterweight (moves opposite its carriage); measure on your rig}
          gravity_mps2: {type: number, exclusiveMinimum: 0, maximum: 100, default: 9.81, description: gravitational acceleration}
      limits:
        type: object
        additionalProperties: false
        default: {}
        description: what every exported motion file is checked against
        properties:
          speed_mps: {type: number, exclusiveMinimum: 0, default: 1.5, description: largest slider speed}
          acceleration_mps2: {type: number, exclusiveMinimum: 0, default: 6.0, description: largest slider acceleration}
          steps_per_tick: {type: integer, minimum: 1, default: 2000, description: largest step count in one tick}
          rail_margin_m: {type: number, minimum: 0, maximum: 1000, description: "distance kept from either end of the rail travel, METRES; this or rail_margin_r, not both. Default 0.05 m where the rig's lengths are in metres"}
          rail_margin_r: {type: number, minimum: 0, maximum: 1000, description: "the rail margin in UNITS OF r; this or rail_margin_m, not both. Default 0.125 (0.05 m at r = 0.40 m)"}
          ball_joint_margin_deg: {type: number, minimum: 0, default: 1.0, description: kept below the ball-joint limit}
          eq16_margin_deg: {type: number, minimum: 0, default: 1.0, description: kept above the Eq. 16 boundary, as an angle between arm and platform}
          spike_factor: {type: number, exclusiveMinimum: 1, default: 4.0, description: a tick's step count may differ from its neighbours' mean by at most this times their local level}
          spike_floor_steps: {type: integer, minimum: 1, default: 50, description: jumps below this many steps are never spikes}
          torque_safety_factor: {type: number, minimum: 1, default: 1.5, description: "the torque a motor may be asked for is its pull-out curve divided by this (a stepper that runs out of torque loses steps unseen)"}
          pose_tolerance_deg: {type: number, exclusiveMinimum: 0, maximum: 1, default: 0.05, description: "the export's profile error check: the commanded motion in whole steps, solved forward, within this roll-pitch error of the profile at every sample (the default rig's profiles are within 0.012 deg)"}
          heave_tolerance_m: {type: number, exclusiveMinimum: 0, maximum: 0.05, default: 0.001, description: "the export's profile error check: within this heave error of the profile at every sample, METRES (the default rig's profiles are within 0.06 mm)"}
          yaw_deg: {type: number, exclusiveMinimum: 0, maximum: 180, default: 10.0, description: "the platform's uncommanded yaw, either way from the home pose's 0, degrees, at every tick (the forward solution at the commanded heights; the default rig's validation profile reaches 4.5 deg, its sea-state-4 boat profile 0.7 deg)"}
          surge_m: {type: number, exclusiveMinimum: 0, maximum: 1000, default: 0.5, description: "the platform centre's uncommanded surge (y, toward rail 1), either way from the home pose's 0, METRES, at every tick (the default rig's validation profile reaches 0.17 m; scales with the rail radius)"}
          sway_m: {type: number, exclusiveMinimum: 0, maximum: 1000, default: 0.5, description: "the platform centre's uncommanded sway (x), either way from the home pose's 0, METRES, at every tick (the default rig's validation profile reaches 0.16 m; scales with the rail radius)"}
      lookup_table:
        type: object
        additionalProperties: false
        default: {}
        description: the high-fidelity lookup table (paper Section VI)
        properties:
          increments: {type: integer, minimum: 10, default: 1000, description: "height increments per slider over 0..5 r (0.005 r); (increments + 1)^2 points of about 0.5 kB each, within the memory budget"}
  sizing:
    description: >
      Requirements to size a rig for (psr size; the workflow's size target writes
      reports/sizing/<name>/config.yaml and its report). None by default.
    type: object
    default: {}
    propertyNames: {pattern: "^[A-Za-z0-9_-]{1,100}$", description: "a requirement's name is part of its file names (at most 100 characters)"}
    additionalProperties: {$ref: "#/definitions/sizing_requirement"}
  profiles:
    description: >
      Motion profiles made by `make_profile` as reports/motion/<name>.profile.csv. Each
      names its generator (validation, boat or import) and that generator's parameters
      (docs/motion.md); fit: scale opts in to scaling a profile down to fit the rig. A
      parameter left out takes the generator's default (given in its description).
    type: object
    default:
      validation: {generator: validation, speed_deg_s: 5}
      boat_state4: {generator: boat, sea_state: 4, duration_s: 120, seed: 1}
    propertyNames: {pattern: "^[A-Za-z0-9_-]{1,100}$", description: "a profile's name is part of its file names (at most 100 characters: a file name has at most 255 bytes)"}
    additionalProperties:
      type: object
      required: [generator]
      properties:
        generator: {enum: [validation, boat, import]}
        fit: {enum: [refuse, scale], default: refuse}
      allOf:
        - if: {properties: {generator: {const: validation}}}
          then: {$ref: "#/definitions/validation_profile"}
        - if: {properties: {generator: {const: boat}}}
          then: {$ref: "#/definitions/boat_profile"}
        - if: {properties: {generator: {const: import}}}
          then: {$ref: "#/definitions/import_profile"}
  refine:
    description: >
      The study beyond its grid (psr/refine.py): the continuous optimum of each table,
      the slider grid's discretisation error (Richardson extrapolation) and Table II's
      sensitivity to the scoring polygon. The maxima keep each job within hours (a
      design scored at 200 heights costs about 30 ms, at 2930 about 13 s).
    type: object
    additionalProperties: false
    default: {}
    properties:
      starts: {type: integer, minimum: 1, maximum: 20, default: 5, description: "the optimiser starts from ranks 1..starts of each table"}
      tolerance_steps: {type: number, exclusiveMinimum: 0, maximum: 1, default: 0.02, description: "Nelder-Mead stops when its simplex spans at most this fraction of a design-grid step (l, d: designs' step; gamma: the mounting angles' step) ..."}
      tolerance_deg2: {type: number, minimum: 0, default: 0.01, description: "... and its scores agree to this, deg^2"}
      max_evaluations: {type: integer, minimum: 1, maximum: 5000, default: 200, description: "score evaluations per start"}
      map_points: {type: integer, minimum: 2, maximum: 61, default: 21, description: "the objective map around each optimum (the figure): map_points x map_points designs"}
      map_half_width_steps: {type: number, exclusiveMinimum: 0, maximum: 100, default: 2, description: "the map spans this many design-grid steps to each side of the optimum"}
      convergence_heights:
        type: array
        minItems: 3
        maxItems: 10
        items: {type: integer, minimum: 20}
        default: [100, 200, 400, 800]
        description: "slider grids of the convergence study, heights per side, strictly increasing (at least three: Richardson needs them), each of at least 20 heights (on 2-4 a workspace has no whole cell: a converged area of 0 +- 0) and within the memory budget"
      convergence_top: {type: integer, minimum: 1, maximum: 100, default: 10, description: "ranks of each table in the convergence study (with the paper's twelve designs)"}
      polygon_members: {type: integer, minimum: 1, maximum: 100, default: 8, description: "scoring polygons in the sensitivity ensemble"}
      polygon_shift_deg: {type: number, minimum: 0, maximum: 30, default: 2, description: "each vertex moves by up to this many degrees (uniform in a disc, independently)"}
      polygon_candidates: {type: integer, minimum: 1, maximum: 2000, default: 40, description: "Table II designs re-scored under each polygon (its first ranks)"}
      seed: {type: integer, minimum: 0, maximum: 4294967295, default: 1, description: "the ensemble's random draws (numpy default_rng)"}
  tolerance:
    description: >
      The build tolerance of the robust designs (psr/robust.py, reports/robust.csv): the
      half-widths of the box of (l, d, gamma) a built rig may come out anywhere in, in
      millimetres at rig.rail_radius_m (so the box scales with the rig: mm / 1000 /
      rail_radius_m in units of r), and a clearance the arm must keep from the platform
      (a margin on Eq. 14). The study and its ranks never read it; the robust score is
      the worst area over the box with the clearance applied.
    type: object
    additionalProperties: false
    default: {}
    properties:
      arm_length_mm: {type: number, minimum: 0, maximum: 1000, default: 1.0, description: "half-width of the arm length l's tolerance, mm"}
      platform_edge_mm: {type: number, minimum: 0, maximum: 1000, default: 1.0, description: "half-width of the platform edge d's tolerance, mm"}
      mounting_angle_deg: {type: number, minimum: 0, maximum: 10, default: 0.5, description: "half-width of the ball-joint mounting angle gamma's tolerance (Table III), degrees"}
      eq14_clearance_mm: {type: number, minimum: 0, maximum: 1000, default: 0.0, description: "the arm must clear the platform by this much: Eq. 14 becomes <s_i - c_i, t_i> >= this (mm, in r at rig.rail_radius_m); 0 is the paper's rule"}
      starts: {type: integer, minimum: 1, maximum: 20, default: 2, description: "the robust optimum's search starts from the first this many of each table's ranking.top designs by robust score"}
      max_evaluations: {type: integer, minimum: 1, maximum: 1000, default: 60, description: "robust scores per start (each a worst case over the box: 9 or 15 samples and its refinement)"}
      worst_case_evaluations: {type: integer, minimum: 0, maximum: 1000, default: 20, description: "the bounded search refining the worst sample of a box: at most this many steps (0: the samples' worst)"}
      map_points: {type: integer, minimum: 2, maximum: 41, default: 7, description: "the figure's maps: map_points x map_points designs, each a robust score"}
