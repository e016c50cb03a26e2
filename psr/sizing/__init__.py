"""Sizing a rig to a requirement: from a sea and a payload to a config.yaml you can build (docs/sizing.md).

A requirement is what the rig must replicate (a sea, as boat-profile parameters, and/or
profile files) with a payload (mass, footprint, height of its centre of mass), and
optionally a ceiling on the rail travel, a motor catalogue and pulleys. The sizing:

1. **Design ratios** l/r, d/r and gamma from the study's ranking (Table III of
   ``reports/top6.csv``, every rank) or, without it, the config's built design (said so).
2. **Angles.** The roll-pitch workspace in degrees is scale-free, so the requirement's
   roll and pitch decide whether a design works at all: every sample must lie inside the
   workspace with the export's ball-joint and Eq. 16 margins (a coarse lookup table of
   the design with those margins; the exact inverse decides in step 6).
3. **Radius.** The slider heights of a pose are ``mid + r T(roll, pitch) + heave``, with
   T scale-free (from the same table), so in metres the tilt's slider motion grows with r
   and the heave's does not. The payload footprint bounds r from below (the platform
   d r must hold it), and so does a rail proportion (``max_rail_r``); the rail ceiling in
   metres, the speed and the acceleration limits bound it from above. The smallest r on
   a 5 mm grid that meets every bound is chosen, naming the bound that set it.
4. **Rail travel** from the heave and the slider motion at that r plus the rail margin at
   both ends (rounded up to 1 cm); home sits above the low margin as in the config.
5. **Pulley and motor.** Belt forces along the commanded motion (:mod:`psr.dynamics`)
   do not depend on the motor; every catalogue motor with every pulley gives the torque
   margin at once. The cheapest motor (the catalogue's ranking key) with a pulley that
   passes is chosen, and its pulley with the largest margin.
6. **Verification.** The config is written out, loaded with :func:`psr.config.validate`
   and :func:`psr.config.rig_from_config`, and every requirement profile is planned on that
   rig (:func:`psr.export.plan`: every safety check, torque included). The rig is
   accepted exactly when every plan is ok; a rail travel the leads need more of is
   lengthened, a motor whose margin the quantised steps take away is replaced.

7. **The sea state.** A sea is ``seeds`` realisations of it (default 40, at the sea's seed
   and the next ones), each one more profile of steps 2-6, so the rig holds the largest of
   their maxima: an unseen realisation exceeds it with probability 1/(seeds + 1) per
   quantity (:mod:`~psr.sizing.seas`). The ``holdout_seeds`` realisations after them are
   planned on the accepted rig and reported with the margin each keeps, never sized to.

Where no rig meets the requirement, :class:`Sizing` has ``ok`` False and a failure per
constraint, naming what it needs, what it has and by how much it fails.

The package: :mod:`~psr.sizing.requirement` (the requirement and the motor catalogue, read
and checked), :mod:`~psr.sizing.screening` (steps 1-3: the designs, the angle screen, the
bounds on r), :mod:`~psr.sizing.seas` (step 7: what each realisation asks, the
statistics, the held-out check), :mod:`~psr.sizing.drive` (step 5: pulley, motor and the sized rig's
``rig:`` section), :mod:`~psr.sizing.method` (:func:`size`: the steps in order, the
verification, :class:`Sizing`) and :mod:`~psr.sizing.report` (the files psr size writes
and its summary).
"""

from .drive import (DEFAULT_PULLEYS_M, TORQUE_TARGET, config_motor, drive_margins, pick, rig_section,
                    sized_config)
from .method import MAX_ATTEMPTS, Decision, Sizing, plan_failure, size
from .report import (OUTPUT_FILES, config_text, existing_outputs, refuse_existing, report_markdown, summary,
                     write_outputs)
from .requirement import (DEFAULT_COM_HEIGHT_M, DEFAULT_FOOTPRINT_M, DEFAULT_HOLDOUT_SEEDS, DEFAULT_SEEDS, Catalogue,
                          CatalogueMotor, Requirement, SizingError, check_requirement, read_catalogue,
                          requirement_from_spec)
from .screening import (BUILT_DESIGN, R_MAX_M, R_STEP_M, SCREEN_INCREMENTS, SCREEN_SLACK, TRAVEL_STEP_M, Bounds,
                        Failure, Screen, candidate_designs, margined, platform_edge_for, screen, screen_rates,
                        unit_rig)
from .seas import QUANTITIES, Realisation, SeaState, demands, hold_out

__all__ = [
    "BUILT_DESIGN", "DEFAULT_COM_HEIGHT_M", "DEFAULT_HOLDOUT_SEEDS", "DEFAULT_SEEDS", "QUANTITIES", "Realisation",
    "SeaState", "demands", "hold_out", "DEFAULT_FOOTPRINT_M", "DEFAULT_PULLEYS_M", "MAX_ATTEMPTS", "OUTPUT_FILES",
    "R_MAX_M", "R_STEP_M", "SCREEN_INCREMENTS", "SCREEN_SLACK", "TORQUE_TARGET", "TRAVEL_STEP_M",
    "Bounds", "Catalogue", "CatalogueMotor", "Decision", "Failure", "Requirement", "Screen", "Sizing", "SizingError",
    "candidate_designs", "check_requirement", "config_motor", "config_text", "drive_margins", "existing_outputs",
    "margined", "pick", "plan_failure", "platform_edge_for", "read_catalogue", "refuse_existing", "report_markdown",
    "requirement_from_spec", "rig_section", "screen", "screen_rates", "size", "sized_config", "summary", "unit_rig",
    "write_outputs",
]
