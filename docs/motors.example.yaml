# An EXAMPLE motor catalogue for `psr size --motors` (docs/sizing.md). Every motor below
# is MADE UP: plausible shapes for steppers of these sizes on a 48-70 V driver, NOT any
# manufacturer's data sheet. Replace each with the pull-out curve of a real motor at your
# driver's voltage and current, its rotor inertia (plus pulley) and your price.
#
# Format (checked by psr, definitions/motor_catalogue in psr/config.schema.yaml):
#   format: psr-motors/1            optional
#   rank_by: price                  a key every motor has a number for: the smallest that
#                                   passes the torque check is chosen (default price)
#   pulleys_m: [...]                belt travel per motor turn to choose from, metres
#                                   (optional; the requirement's pulleys_m wins)
#   motors: a list of
#     name: text                    unique; plain text on one line (a control, format or line
#                                   separator character is refused: names reach config.yaml
#                                   and sizing.md)
#     torque_curve: [[rev/s, N m], ...]  speeds from 0, increasing; no torque beyond the last
#     rotor_inertia_kgm2: number    rotor plus pulley, kg m^2
#     steps_per_rev: integer        optional (default: the config's rig.motors.steps_per_rev)
#     any other key: a number or plain text (price, rank, supplier, ...)
format: psr-motors/1
rank_by: price
pulleys_m: [0.10, 0.12, 0.15, 0.20, 0.25, 0.30]
motors:
  - name: EXAMPLE-23-3Nm
    note: EXAMPLE ONLY, not a real data sheet (NEMA 23 class, about 3 N m holding)
    torque_curve: [[0, 2.4], [1, 2.3], [2, 2.1], [3, 1.8], [5, 1.3], [7.5, 0.9], [10, 0.6], [15, 0.3], [20, 0.1]]
    rotor_inertia_kgm2: 0.8e-4
    price: 60
  - name: EXAMPLE-34-4.5Nm
    note: EXAMPLE ONLY, not a real data sheet (NEMA 34 class, about 4.5 N m holding)
    torque_curve: [[0, 3.7], [1, 3.6], [2, 3.3], [3, 2.9], [5, 2.2], [7.5, 1.6], [10, 1.2], [15, 0.7], [20, 0.4]]
    rotor_inertia_kgm2: 1.6e-4
    price: 110
  - name: EXAMPLE-34-8.5Nm
    note: EXAMPLE ONLY, the shape psr's default rig.motors.torque_curve has (NEMA 34 class, 8.5 N m holding)
    torque_curve: [[0, 7.0], [1, 6.8], [2, 6.3], [3, 5.6], [5, 4.3], [7.5, 3.1], [10, 2.3], [15, 1.4], [20, 0.8], [25, 0.4]]
    rotor_inertia_kgm2: 2.9e-4
    price: 190
  - name: EXAMPLE-42-20Nm
    note: EXAMPLE ONLY, not a real data sheet (NEMA 42 class, about 20 N m holding)
    torque_curve: [[0, 16.0], [1, 15.5], [2, 14.0], [3, 12.0], [5, 8.5], [7.5, 5.8], [10, 4.2], [15, 2.4], [20, 1.3]]
    rotor_inertia_kgm2: 1.1e-3
    price: 420
