"""The workflow scripts' common entry: each job's ``log:`` file, with its error.

Every script in ``workflow/scripts/`` starts with
``psr.joblog.start(snakemake.log, snakemake.rule)``: the script's :mod:`logging` goes to
the rule's log file, and an error that ends the job is written there too, as it is on
the terminal. A psr error (a bad input: every psr error is a ValueError, or an OSError
from a file) is one line, ``psr: <rule>: <message>``, in both; anything unexpected is
that line and, in the log only, its traceback (the terminal says where it is). A job
draws no progress bar (:mod:`psr.progress`): its output goes to its log. The arguments
are plain values (paths and a name): the scripts read them from Snakemake's object.
At its end a job logs its CPU seconds, its own and its reaped workers', as one line
``psr.joblog: rule=<rule> cpu_s=<s> workers_cpu_s=<s>`` (``benchmarks/bench_main.py``
sums them: Snakemake's ``benchmark:`` files sample a job's CPU and miss a long one's end).
"""

from __future__ import annotations

import atexit
import logging
import resource
import sys
import traceback
from pathlib import Path

FORMAT = "%(asctime)s %(message)s"


def _one_line(text) -> str:
    return "; ".join(part.strip() for part in str(text).splitlines() if part.strip()) or "(no message)"


def start(logs, rule: str, level: int = logging.INFO) -> Path | None:
    """Log to the job's log file and record there the error that ends the job (see the
    module docstring); no progress bar in the job.

    Parameters
    ----------
    logs
        The rule's ``log:`` paths (a sequence; the first is the job's log), or None or
        empty for a rule without a log, whose errors go to the terminal only.
    rule
        The rule's name, in each error line (``job`` where empty).
    level
        The lowest :mod:`logging` level written to the log.

    Returns the log's path (None without a log)."""
    from . import progress

    logs = list(logs or ())
    rule = str(rule or "job")
    path = Path(logs[0]) if logs else None
    progress.set_quiet()
    if path is not None:
        path.parent.mkdir(parents=True, exist_ok=True)
        logging.basicConfig(filename=path, level=level, format=FORMAT, force=True)
    sys.excepthook = lambda kind, err, tb: _record(rule, path, kind, err, tb)
    if path is not None:
        atexit.register(_log_cpu, rule)
    return path


def cpu_seconds() -> tuple[float, float]:
    """CPU seconds (user + system) of this process and of its children that have ended."""
    own, children = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime, children.ru_utime + children.ru_stime


def _log_cpu(rule: str) -> None:
    own, workers = cpu_seconds()
    logging.getLogger().info("psr.joblog: rule=%s cpu_s=%.3f workers_cpu_s=%.3f", rule, own + workers, workers)


def _record(rule: str, path: Path | None, kind, err, tb) -> None:
    """sys.excepthook: the error in the job's log and one line on the terminal."""
    if issubclass(kind, KeyboardInterrupt):
        line, trace = f"psr: {rule}: interrupted", None
    elif isinstance(err, (ValueError, OSError)):
        line, trace = f"psr: {rule}: {_one_line(err)}", None
    else:
        line = f"psr: {rule}: internal error: {kind.__name__}: {_one_line(err)}"
        trace = "".join(traceback.format_exception(kind, err, tb))
    if path is not None:
        try:
            logging.getLogger().error("%s%s", line, f"\n{trace}" if trace else "")
            for handler in logging.getLogger().handlers:
                handler.flush()
        except Exception:  # noqa: BLE001 - a log that cannot be written must not hide the error
            pass
    where = f" (traceback in {path})" if trace and path is not None else ""
    print(line + where, file=sys.stderr)
    if trace and path is None:
        print(trace, file=sys.stderr, end="")


def lookup_table(path, rig):
    """The workflow's lookup table at ``path``, refused (saying how to rebuild it) if it
    was made for another design or grid than ``rig`` (the workflow's config)."""
    from . import lookup

    table = lookup.load(path)
    if table.meta != lookup.table_meta(rig):
        m = table.meta
        raise ValueError(f"{path}: made for another design or grid (l = {m.get('l_r')}, d = {m.get('d_r')}, "
                         f"gamma = {m.get('gamma_deg')} deg, {m.get('grid', {}).get('n')} heights) than the "
                         "workflow's config: rebuild it with 'snakemake -j2 --forcerun build_lookup_table' "
                         "(the psr commands keep their own tables for other designs)")
    return table
