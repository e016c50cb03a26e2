# An example sizing: section (docs/sizing.md): a requirement for `psr size --requirement`.
#
#   psr size --config docs/examples/sizing.yaml --requirement ss5_40kg --out reports/sizing/ss5_40kg
#   snakemake -j2 size --configfile docs/examples/sizing.yaml     (over config.yaml)
#
# With `psr size --config` this file is the whole base config: every key it leaves out takes
# its default from psr/config.schema.yaml, the same rig as the repository's config.yaml (the
# prototype: margins, limits, masses, motor). Paths are relative to the working directory.
sizing:
  ss5_40kg:                          # a name: letters, digits, _ and - only
    sea: {sea_state: 5, duration_s: 120, seed: 1}   # the sea to replicate (boat-profile parameters)
    payload_kg: 40
    payload_footprint_m: [0.4, 0.4]  # its base, centred on the platform
    payload_com_height_m: 0.15       # its centre of mass above the platform
    max_rail_m: 6.0                  # a ceiling on the rail travel
    motors: docs/motors.example.yaml # a motor catalogue (EXAMPLE motors; default the config's motor)
    speed_mps: 2.0                   # the sized rig's slider speed limit: sea state 5's heave alone
                                     # needs 1.66 m/s, over the prototype's 1.5
    balance_counterweights: true     # counterweights that balance the weight at home
    seeds: 1                         # one record of the sea (seed 1): at the default 40 realisations no
                                     # example motor holds 40 kg at sea state 5 (docs/sizing.md)
