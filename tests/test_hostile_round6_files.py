"""Sixth hostile review (/tmp/attack3), the overwrite rule: it holds at write time, not
only when the command starts (F1); an image counts as psr's figure only with
matplotlib's producer mark (F2); G-code-like names get G-code, and a profile is not
written under a motion file's name (F5); psr's format line counts only where psr writes
it (F7). Each case is an attack first: it failed before its fix."""

from __future__ import annotations

import os

import numpy as np

import pytest

from psr import files, motion
from psr.cli.motion import motion_format

from helpers import one_line, run  # the world fixture: conftest.py

STEPS_HEAD = '# format: "psr-steps/2"\n# tick_hz: 10.0\n'


def _leftovers(folder):
    return sorted(p.name for p in folder.iterdir() if p.name.endswith(".tmp"))


# -- F1: the overwrite rule at write time -----------------------------------------------

@pytest.fixture(params=["renameat2", "no renameat2"])
def oses(request, monkeypatch):
    """Linux's renameat2, and an OS without it (a hard link / a check just before the rename)."""
    if request.param == "no renameat2":
        monkeypatch.setattr(files, "renameat2", lambda src, dst, dir_fd, flags: False)
    return request.param


def test_a_file_written_where_the_target_was_absent_is_kept(tmp_path, oses):
    """b3 TOCTOU: absent at start, the user's file written there meanwhile was replaced."""
    target = tmp_path / "late.steps.csv"
    files.check_target(target, kinds=("steps",))
    target.write_text("USER DATA keep\n")
    with pytest.raises(files.FileError, match="late.steps.csv: .*appeared while psr ran"):
        files.atomic_write(target, STEPS_HEAD)
    assert target.read_text() == "USER DATA keep\n"
    assert _leftovers(tmp_path) == []


def test_a_psr_file_swapped_for_a_foreign_one_is_kept(tmp_path, oses):
    """b3 TOCTOU2: a steps file psr wrote, swapped (mv) for the user's file mid-run."""
    target = tmp_path / "swap.steps.csv"
    target.write_text(STEPS_HEAD)
    files.check_target(target, kinds=("steps",))
    (tmp_path / "new").write_text("USER DATA keep\n")
    os.replace(tmp_path / "new", target)
    with pytest.raises(files.FileError, match="swap.steps.csv: .*changed while psr ran"):
        files.atomic_write(target, STEPS_HEAD + "# seed: 2\n")
    assert target.read_text() == "USER DATA keep\n"
    assert _leftovers(tmp_path) == []


def test_a_psr_file_rewritten_in_place_as_foreign_is_kept(tmp_path, oses):
    """Same inode, same size: the content no longer psr's is not replaced."""
    target = tmp_path / "same.steps.csv"
    target.write_text(STEPS_HEAD)
    st = os.stat(target)
    files.check_target(target, kinds=("steps",))
    target.write_text("USER DATA keep, same len\n"[:len(STEPS_HEAD)].ljust(len(STEPS_HEAD), "x"))
    os.utime(target, ns=(st.st_atime_ns, st.st_mtime_ns))
    with pytest.raises(files.FileError, match="same.steps.csv: .*changed while psr ran"):
        files.atomic_write(target, STEPS_HEAD + "# seed: 2\n")
    assert target.read_text().startswith("USER DATA")


@pytest.mark.parametrize("present", [False, True])
def test_force_still_replaces_what_changed(tmp_path, present, oses):
    target = tmp_path / "f.steps.csv"
    if present:
        target.write_text(STEPS_HEAD)
    files.check_target(target, kinds=("steps",), force=True)
    target.write_text("USER DATA\n")
    files.atomic_write(target, STEPS_HEAD)
    assert target.read_text() == STEPS_HEAD


def test_an_unchanged_target_is_replaced_and_the_approval_used_once(tmp_path, oses):
    target = tmp_path / "ok.steps.csv"
    files.check_target(target, kinds=("steps",))
    files.atomic_write(target, STEPS_HEAD)
    assert target.read_text() == STEPS_HEAD
    files.check_target(target, kinds=("steps",))  # psr's own file: replaced again
    files.atomic_write(target, STEPS_HEAD + "# seed: 3\n")
    assert target.read_text().endswith("# seed: 3\n")


# -- F2: an image is psr's figure only with matplotlib's mark ----------------------------

@pytest.mark.parametrize("name, data", [("photo.jpg", b"\xff\xd8\xff\xe0 my holiday photo"),
                                        ("thesis.pdf", b"%PDF-1.4 my thesis"),
                                        ("logo.png", b"\x89PNG\r\n\x1a\n not matplotlib's"),
                                        ("anim.gif", b"GIF89a a cat"),
                                        ("draw.svg", b'<?xml version="1.0"?>\n<svg>by hand</svg>')])
def test_a_foreign_image_is_not_a_figure_psr_wrote(tmp_path, name, data):
    """b1: --plot photo.jpg / thesis.pdf replaced the user's file unasked."""
    path = tmp_path / name
    path.write_bytes(data)
    assert files.written_kind(path) is None
    with pytest.raises(files.FileError, match=f"{name}: exists and is not a figure"):
        files.check_target(path, kinds=("figure",))


@pytest.mark.parametrize("fmt", ["png", "pdf", "svg", "jpg"])
def test_a_figure_psr_wrote_is_one(tmp_path, fmt):
    """What psr's own plotting writes (plotting.common.save_figure) keeps counting as its figure."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from psr import plotting

    fig = plt.figure(figsize=(2, 2))
    # random data: a PDF of 31 KB, whose producer sits past its first 16 KB
    fig.add_subplot().plot(np.random.default_rng(0).random(20000))
    path = tmp_path / f"fig.{fmt}"
    plotting.common.save_figure(plt, fig, path)
    assert files.written_kind(path) == "figure"


def test_psr_animation_is_a_figure_it_wrote(tmp_path, solver):
    """psr's GIF (Pillow's, no producer of its own) carries the mark as a comment."""

    from psr import plotting

    poses = solver.series(np.linspace(0, 10, 3), np.zeros(3), np.linspace(0, 0.3, 3))
    corners = np.array([p.corners_r.ravel() for p in poses])
    heights = np.array([p.heights_r for p in poses])
    path = tmp_path / "a.gif"
    plotting.animate_rig(solver.rig, corners, heights, np.arange(3) / 10, path)
    assert files.written_kind(path) == "figure"


# -- F5: G-code names, profiles under a motion file's name ------------------------------

@pytest.mark.parametrize("ext", [".ngc", ".tap", ".gc", ".cnc", ".NGC"])
def test_gcode_like_names_get_gcode(ext):
    """b: `psr export boat.csv --out b.ngc` wrote '# format: psr-steps/2'."""
    assert motion_format(f"b{ext}", None) == "gcode"


@pytest.mark.parametrize("name", ["v.gcode", "v.ngc", "v.steps.csv", "v.STEPS.CSV"])
def test_a_profile_under_a_motion_file_name_is_refused(tmp_path, capsys, name):
    """`psr profile validation --out v.gcode` wrote a profile CSV named .gcode."""
    out = tmp_path / name
    code, _, err = run(["profile", "validation", "--out", out], capsys)
    line = one_line(err)
    assert code == 2, line
    assert "--out" in line and name.lower().split(".", 1)[1] in line.lower()
    assert not out.exists()


# -- F7: the format line counts only where psr writes it --------------------------------

@pytest.mark.parametrize("name, text", [
    ("notes.csv", "my notes, keep\n# format: psr-profile/1\n"),
    ("notes.steps.csv", "t,a\n# format: \"psr-steps/2\"\n"),
    ("mine.gcode", "G1 X0\n; psr motion file edited by hand\n"),
    ("mine2.gcode", "G1 X0\n; format: \"psr-gcode/2\"\n"),
])
def test_a_format_line_below_the_header_does_not_count(tmp_path, name, text):
    """b1: notes.csv with '# format: psr-profile/1' on line 2 was replaced by psr profile."""
    path = tmp_path / name
    path.write_text(text)
    assert files.written_kind(path) is None


def test_the_files_psr_writes_keep_their_kind(world):
    assert files.written_kind(world["prof"]) == "profile"
    assert files.written_kind(world["steps"]) == "steps"
    assert files.written_kind(world["gcode"]) == "gcode"
