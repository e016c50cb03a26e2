"""The report of a sizing (docs/sizing.md): the sized rig's ``config.yaml``, ``sizing.md``,
``sizing.json`` and the figure (:func:`psr.plotting.plot_sizing`) in one folder, and the
terminal's summary."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from .. import config as psr_config
from ..design import Design
from .method import Sizing
from .requirement import SizingError


def config_text(result: Sizing) -> str:
    """The sized rig's config.yaml: every key written out, lengths of the rig in metres."""
    import yaml

    from ..quoting import yaml_comment

    req = result.requirement
    d = result.chosen.design
    head = [
        f"# psr size: a rig for requirement {req.name!r}: " + "; ".join(req.sources),
        f"# payload {req.payload_kg:g} kg on a {req.footprint_m[0]:g} x {req.footprint_m[1]:g} m footprint, centre "
        f"of mass {req.com_height_m:g} m up. Sized: r = {result.r_m:.3f} m, l/r = {d.l:g}, d/r = {d.d:g}, "
        f"gamma = {d.gamma_deg:g},",
        f"# rail travel 0..{result.travel_m:.2f} m, {result.pulley_m:g} m per motor turn, motor {result.motor.name}. "
        "Report: sizing.md next to this file.",
        "# Every key is psr's (psr/config.schema.yaml); the rig's lengths are in metres as built. The masses other",
        "# than the payload are the base config's scaled with the rig (platform with its area, arms with their",
        "# length): measure them on the rig you build, then `psr check` every profile again.",
    ]
    # names and paths are the user's text: no line break of theirs may end a comment
    head = [yaml_comment(line) for line in head] + [""]
    body = yaml.safe_dump({k: v for k, v in result.config.items() if k != "sizing"}, sort_keys=False,
                          default_flow_style=None, width=100)
    return "\n".join(head) + body


def report_markdown(result: Sizing, figure: str | None = "sizing.png") -> str:
    """The report ``sizing.md``; every text from outside psr (names, paths, reasons
    quoting them) passes :func:`psr.quoting.markdown_cell`, code blocks
    :func:`psr.quoting.markdown_code_block`."""
    from ..quoting import markdown_cell as q
    from ..quoting import markdown_code_block

    req = result.requirement
    lines = [f"# Sizing: {q(req.name)}", "", "## Requirement", ""]
    lines += [f"- {q(label)}" for label in req.sources]
    lines += [f"- payload {req.payload_kg:g} kg, footprint {req.footprint_m[0]:g} x {req.footprint_m[1]:g} m, "
              f"centre of mass {req.com_height_m:g} m above the platform",
              f"- rail ceiling: {req.max_rail_m:g} m" if req.max_rail_m else "- rail ceiling: none",
              f"- rail proportion: at most {req.max_rail_r:g} r" if req.max_rail_r else "- rail proportion: none",
              f"- motors: {q(req.catalogue.source)}" if req.catalogue else "- motors: the config's", ""]
    for p, label in zip(req.profiles, req.labels):
        lines.append(f"  - {q(label)}: roll {p.roll_deg.min():.1f}..{p.roll_deg.max():.1f} deg, pitch "
                     f"{p.pitch_deg.min():.1f}..{p.pitch_deg.max():.1f} deg, heave {p.heave_m.min():.2f}.."
                     f"{p.heave_m.max():.2f} m")
    lines += ["", "## Result", ""]
    if result.ok:
        lines += ["| quantity | value | binding constraint | why |", "| --- | --- | --- | --- |"]
        lines += [f"| {q(d.what)} | {q(d.value)} | {q(d.binding)} | {q(d.why)} |" for d in result.decisions]
    else:
        lines += ["**No rig meets the requirement.**", ""]
        lines += [f"- **{q(f.constraint)}**: {q(f.text)}" for f in result.failures]
    lines += ["", "## Designs tried", "", "| design | l/r | d/r | gamma | angles | smallest r (m) |",
              "| --- | --- | --- | --- | --- | --- |"]
    for s in result.screens:
        angles = "fit" if s.angles_ok else f"fail (fit scaled to {s.angle_scale:.3f})"
        r = getattr(s, "r_m", None)
        lines.append(f"| {q(s.label)} | {s.design.l:g} | {s.design.d:g} | {s.design.gamma_deg:g} | {angles} | "
                     f"{'-' if r is None else f'{r:.3f}'} |")
    if result.drives:
        lines += ["", "## Drives (screen: least torque margin over the requirement)", "",
                  "| motor | pulley (m/turn) | margin | limited by |", "| --- | --- | --- | --- |"]
        for m, p, margin, reason in result.drives:
            lines.append(f"| {q(m.name)} | {p:g} | {'-' if margin is None else f'{margin:.2f}'} | {q(reason)} |")
    if result.seas is not None:
        lines += sea_state_markdown(result)
    if result.reports:
        lines += ["", "## Safety checks of the sized rig (psr.export.plan)", ""]
        n = len(req.sea_seeds)
        for k, (label, rep) in enumerate(zip(req.labels, result.reports)):
            if 0 < k < n:
                continue  # the sea's further realisations: each passes (above); the first stands for them
            lines += [f"{q(label)}:", "", markdown_code_block(rep.text()), ""]
        if n > 1:
            lines += [f"The sea's other {n - 1} realisations (seeds {req.sea_seeds[1]}-{req.sea_seeds[-1]}) pass "
                      "every check too (the rig is accepted only then).", ""]
    if result.ok and figure:
        lines += ["", f"![the requirement's roll-pitch envelope in the rig's workspace; torque margin]({figure})", ""]
    lines += ["## Notes", ""] + [f"- {q(n)}" for n in result.notes]
    if result.ok:
        lines.append("- masses other than the payload: the base config's, the platform scaled with its area and the "
                     "arms with their length; carriage and counterweight as configured (measure them)")
    return "\n".join(lines) + "\n"


#: The files psr size writes into its folder, by role.
OUTPUT_FILES = (("config", "config.yaml"), ("report", "sizing.md"), ("figure", "sizing.png"),
                ("json", "sizing.json"))


def existing_outputs(out_dir) -> list[Path]:
    """The files of :data:`OUTPUT_FILES` that already exist (or are links) in ``out_dir``."""
    out = Path(out_dir)
    return [out / n for _, n in OUTPUT_FILES if (out / n).exists() or (out / n).is_symlink()]


def refuse_existing(out_dir, option: str = "out_dir") -> None:
    """Raise :class:`SizingError` naming the first output that exists in ``out_dir``:
    a sizing replaces another's config.yaml only when asked (``--force``)."""
    there = existing_outputs(out_dir)
    if there:
        raise SizingError(f"{there[0]}: exists ({option} {out_dir} holds an earlier sizing); "
                          "give --force to replace it, or another --out")


def write_outputs(result: Sizing, out_dir, inputs=(), force: bool = False) -> dict[str, Path]:
    """Write ``config.yaml``, ``sizing.md``, ``sizing.png`` and ``sizing.json`` of a
    successful sizing into ``out_dir`` (each atomically); returns the paths. An existing
    one is refused unless ``force``; every text is made before the first file is written."""
    from .. import workspace as ws
    from ..files import atomic_write, check_target
    from ..plotting import plot_sizing
    from ..quoting import json_safe, plot_text

    if not result.ok:
        raise SizingError(result.failure_line())
    out = Path(out_dir)
    paths = {k: out / n for k, n in OUTPUT_FILES}
    if not force:
        refuse_existing(out)
    for p in paths.values():
        if out.exists():
            check_target(p, inputs)
    text = config_text(result)
    # the written config must load and give the rig that was sized
    from ..config import rig_from_config

    again = rig_from_config(psr_config.validate(psr_config.parse_yaml(text, str(paths["config"])),
                                                str(paths["config"])))
    if again != result.rig:
        raise SizingError("the written config does not give the sized rig (a bug in psr)")
    report = report_markdown(result, paths["figure"].name)
    as_json = json.dumps(json_safe(result.as_json()), indent=1) + "\n"  # strict JSON, as --json
    d = result.chosen.design
    s = ws.sweep(Design(l=d.l, d=d.d, gamma_deg=d.gamma_deg, ball_joint_limit_deg=d.ball_joint_limit_deg))
    region = ws.region(s, s.valid(result.rig.constraints))
    out.mkdir(parents=True, exist_ok=True)
    for p in paths.values():
        check_target(p, inputs)
    envelopes, forces = _figure_series(result)
    # the figure first: it is the one that can still fail (matplotlib), before any text is in place
    plot_sizing(region, envelopes, forces, paths["figure"],
                title=plot_text(f"{result.requirement.name}: r = {result.r_m:.3f} m, l/r = {d.l:g}, d/r = {d.d:g}, "
                                f"gamma = {d.gamma_deg:g}; {result.motor.name} on {result.pulley_m:g} m/turn"))
    atomic_write(paths["config"], text, inputs=inputs)
    atomic_write(paths["report"], report, inputs=inputs)
    atomic_write(paths["json"], as_json, inputs=inputs)
    return paths


def _share(x) -> str:
    return "-" if x is None else f"{100 * x:.1f} %"


def sea_state_markdown(result: Sizing) -> list[str]:
    """The report's sections on the sea's realisations: what the rig was sized to (the
    rule, the statistics of each quantity) and the margin it keeps on the held-out ones."""
    from ..quoting import markdown_cell as q
    from .seas import QUANTITIES

    seas, req = result.seas, result.requirement
    n = len(seas.sized)
    seeds = f"seed {req.sea_seeds[0]}" if n == 1 else f"seeds {req.sea_seeds[0]}-{req.sea_seeds[-1]}"
    duration = f"{req.profiles[0].t_s[-1] - req.profiles[0].t_s[0]:g} s"
    sized_to = (f"The rig runs every one of the {n} realisations of the sea it was sized to ({seeds}, each {duration}): "
                f"for each quantity it holds the largest of their {n} maxima (and of every other check's figure: "
                "the joint angles too)." if n > 1 else
                f"The rig runs the one realisation of the sea it was sized to ({seeds}, {duration}; --seeds 1): it "
                "holds that record's maxima.")
    lines = ["", f"## The sea state: {n} realisation{'s' if n > 1 else ''} ({seeds})", "",
             f"{sized_to} An unseen realisation's maximum exceeds that with probability 1/(N + 1) = "
             f"{100 * seas.exceedance:.1f} % per quantity (N = {n}, whatever the distribution: each of N + 1 is the "
             f"largest with equal chance; at most {100 * min(1.0, 4 * seas.exceedance):.0f} % for any of these four), "
             f"and below {100 * seas.exceedance_90:.1f} % at 90 % confidence; the rig's own margins lower it. "
             "Measured over the sea's own ticks, the leads from and to home left out.", "",
             "| quantity | mean of the maxima | sd | standard error of the mean | largest (seed) | the rig's |",
             "| --- | --- | --- | --- | --- | --- |"]
    for key, _, unit in QUANTITIES:
        st = seas.statistics(key)
        spread = f"{st['sd']:.3g} | {st['standard_error']:.3g}" if n > 1 else "- | -"  # none from one record
        lines.append(f"| {key} ({unit}) | {st['mean']:.4g} | {spread} | "
                     f"{st['largest']:.4g} ({st['largest_seed']}) | {st['capacity']:.4g} |")
    lines += ["", "Rail travel: a slider's largest distance from the middle of the usable rail (the travel less its "
              "margin at both ends), against half of it; torque: the largest share of the available torque "
              "(the curve over the safety factor) required."]
    held = seas.held_out
    lines += ["", "## Held-out realisations (not sized to)", ""]
    if not held:
        return lines + ["None (holdout_seeds 0)."]
    hs = f"seeds {held[0].seed}-{held[-1].seed}" if len(held) > 1 else f"seed {held[0].seed}"
    bad = [r for r in held if not r.ok]
    worst, key, share = seas.worst_held_out()
    if bad:
        lines.append(f"**{len(bad)} of {len(held)} held-out realisations do not fit** ({hs}): the first, seed "
                     f"{worst.seed}: {q(worst.first_failure)}. Size to more realisations (--seeds) or accept the risk.")
    else:
        lines.append(f"{len(held)} held-out realisations ({hs}) all fit: the least in hand is {_share(share)} of the "
                     f"{key} (seed {worst.seed}).")
    lines += ["", "Share of the rig's capacity left unused (negative: over it):", "",
              "| seed | fits | " + " | ".join(k for k, _, _ in QUANTITIES) + " | least |",
              "| --- | --- | " + " | ".join("---" for _ in QUANTITIES) + " | --- |"]
    for r in held:
        k, least = r.least_in_hand()
        lines.append(f"| {r.seed} | {'yes' if r.ok else 'no'} | "
                     + " | ".join(_share(r.in_hand(x)) for x, _, _ in QUANTITIES) + f" | {k} {_share(least)}"
                     + (" (screen estimate: out of reach)" if r.estimated else "") + " |")
    return lines


def _figure_series(result: Sizing):
    """The figure's roll-pitch samples and torque margins: each profile's, except that the
    sea's realisations make one cloud of samples, and their torque margin is shown for the
    first and for the one of the least margin."""
    from ..quoting import plot_text

    req = result.requirement
    n = len(req.sea_seeds)
    labels = [plot_text(lab) for lab in req.labels]
    if n <= 1:
        return ([(lab, p.roll_deg, p.pitch_deg) for lab, p in zip(labels, req.profiles)],
                list(zip(labels, result.forces)))
    sea = req.profiles[:n]
    envelopes = [(plot_text(req.sources[0]), np.concatenate([p.roll_deg for p in sea]),
                  np.concatenate([p.pitch_deg for p in sea]))]
    envelopes += [(lab, p.roll_deg, p.pitch_deg) for lab, p in zip(labels[n:], req.profiles[n:])]
    least = min(range(n), key=lambda k: float(np.min(result.forces[k].margin)))
    forces = [(labels[k], result.forces[k]) for k in sorted({0, least})]
    return envelopes, forces + list(zip(labels[n:], result.forces[n:]))


def summary(result: Sizing) -> str:
    """A few lines for the terminal (a path's control characters escaped: no terminal escapes)."""
    from ..quoting import one_line

    if not result.ok:
        return result.failure_line()
    lines = [one_line(f"{d.what:26s} {d.value:22s} [{d.binding}] {d.why}") for d in result.decisions]
    lines.append(f"every safety check passes on {len(result.reports)} profile(s), least torque margin "
                 f"{min(float(np.min(f.margin)) for f in result.forces):.2f}")
    seas = result.seas
    if seas is not None and seas.held_out:
        worst, key, share = seas.worst_held_out()
        bad = [r.seed for r in seas.held_out if not r.ok]
        n = len(seas.sized)
        lines.append(f"sized to {n} realisation(s) of the sea (an unseen one exceeds each quantity with probability "
                     f"{100 * seas.exceedance:.1f} %); "
                     + (f"{len(bad)} of {len(seas.held_out)} held-out realisations do NOT fit (seeds "
                        f"{', '.join(map(str, bad))}): seed {worst.seed}: {worst.first_failure}" if bad else
                        f"{len(seas.held_out)} held-out realisations all fit, least in hand {_share(share)} of the "
                        f"{key} (seed {worst.seed})"))
    return "\n".join(lines)
