"""Motion files: the steps and G-code files the rig runs, written and read back
(docs/export.md).

Both carry one header, ``key: <one line of JSON>`` (``#`` lines in a steps file, ``;``
comments in G-code), and a ``sha256`` over every byte of the file except its own line.
Reading a file verifies the hash, then the header's consistency with itself and with the
body; :func:`verify` then re-measures every safety check (:mod:`psr.safety`) on the
positions read back, from the file alone or against a configured rig. Nothing here opens
a path named inside a file, builds a lookup table or sets up IPOPT.

The package: :mod:`~psr.motionfile.header` (the formats, errors and header),
:mod:`~psr.motionfile.steps` and :mod:`~psr.motionfile.gcode` (each format, written and
read), :mod:`~psr.motionfile.checker` (reading either, the independent checker, replay).
"""

from ..files import GCODE_TITLE
from .checker import Verification, check_rate, kind_of, read, replay, verify
from .gcode import FIRMWARE_LINE_CHARS, GCODE_MAX_STEPS, gcode_addressable, gcode_text, gcode_tick_ms
from .header import (GCODE_FORMAT, GCODE_FORMAT_V2, MAX_FILE_BYTES, MAX_TICKS, PROFILE_LIMITS, STEPS_COLUMNS,
                     STEPS_FORMAT, STEPS_FORMAT_V1, STEPS_FORMAT_V2, MotionFile, MotionFileError, MotionFileWarning,
                     header_of, rig_from_header)
from .steps import steps_text

__all__ = ["FIRMWARE_LINE_CHARS", "GCODE_FORMAT", "GCODE_FORMAT_V2", "GCODE_MAX_STEPS", "GCODE_TITLE",
           "MAX_FILE_BYTES", "MAX_TICKS", "PROFILE_LIMITS", "STEPS_COLUMNS", "STEPS_FORMAT", "STEPS_FORMAT_V1",
           "STEPS_FORMAT_V2", "MotionFile", "MotionFileError", "MotionFileWarning", "Verification", "check_rate",
           "gcode_addressable", "gcode_text", "gcode_tick_ms", "header_of", "kind_of", "read", "replay",
           "rig_from_header", "steps_text", "verify"]
