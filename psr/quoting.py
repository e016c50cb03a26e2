"""Text from outside psr, quoted for the file it is written into: one place for every target.

A motor's name, a profile's path, a catalogue's file name reach psr's YAML, Markdown and
CSV files. Written as it is, such text can end a comment line and start a YAML key
(``"EVIL\\nsizing: {...}\\n#"``), break a Markdown table (``|``) or fence (backticks),
add a heading (``#``), a rule (``---``) or raw HTML, or become a formula in a spreadsheet
(a CSV cell starting ``=``, ``+``, ``-`` or ``@``). Every writer passes such text through
:func:`quote` (or its named forms), so no input can reach a file as anything but data.

Line breaks are more than ``\\n``: YAML also breaks lines at U+0085, U+2028 and U+2029,
and Markdown renderers at ``\\r``; every control, format (bidirectional overrides),
separator and unassigned character is escaped (``\\n``, ``\\t``, ``\\uNNNN``) wherever a
target has no way to hold it, so the text stays one line and shows what it held.
"""

from __future__ import annotations

import math
import re
import unicodedata

#: Unicode categories that are not plain text: controls, format characters (the
#: bidirectional overrides among them), surrogates, private use, unassigned, and the
#: line and paragraph separators.
NOT_PLAIN = frozenset({"Cc", "Cf", "Cs", "Co", "Cn", "Zl", "Zp"})
_SHORT = {"\n": "\\n", "\r": "\\r", "\t": "\\t", "\0": "\\0"}
#: Characters with a meaning in inline Markdown or HTML wherever they stand.
_MARKDOWN = re.compile(r"([\\`*_\[\]<>|#~&!$])")
#: A spreadsheet reads a cell starting with one of these as a formula (OWASP: CSV injection).
_FORMULA_START = ("=", "+", "-", "@", "\t", "\r")

TARGETS = ("yaml", "yaml-comment", "markdown", "csv")


class QuotingError(ValueError):
    """Text psr will not write (not a string)."""


def not_plain(text: str) -> str | None:
    """The first character of ``text`` that is not plain text, described (``U+000A (a
    control character)``), or None when every character is plain."""
    for ch in text:
        cat = unicodedata.category(ch)
        if cat in NOT_PLAIN:
            kind = {"Cc": "a control character", "Cf": "a format character", "Cs": "a surrogate",
                    "Co": "a private-use character", "Cn": "an unassigned code point",
                    "Zl": "a line separator", "Zp": "a paragraph separator"}[cat]
            return f"U+{ord(ch):04X} ({kind})"
    return None


def _escape_char(ch: str) -> str:
    if ch in _SHORT:
        return _SHORT[ch]
    n = ord(ch)
    return f"\\x{n:02X}" if n < 0x100 else f"\\u{n:04X}" if n < 0x10000 else f"\\U{n:08X}"


def one_line(text: str) -> str:
    """``text`` with every character that is not plain text escaped (``\\n``, ``\\uNNNN``):
    one line, and what it held visible. Plain text is returned as it is."""
    if not_plain(text) is None:
        return text
    return "".join(_escape_char(ch) if unicodedata.category(ch) in NOT_PLAIN else ch for ch in text)


def _text(value) -> str:
    if not isinstance(value, str):
        raise QuotingError(f"quoting: expected text, got {type(value).__name__}")
    return value


def yaml_scalar(value: str) -> str:
    """A double-quoted YAML scalar reading back as exactly ``value`` (``yaml.safe_load``),
    on one line: ``\\`` and ``"`` escaped, and every character that is not plain text as
    YAML's own escape. Safe as a key, a value, in flow and block context, and in a comment."""
    text = _text(value)
    out = []
    for ch in text:
        if ch in ('"', "\\"):
            out.append("\\" + ch)
        elif unicodedata.category(ch) in NOT_PLAIN:
            out.append(_escape_char(ch))
        else:
            out.append(ch)
    return '"' + "".join(out) + '"'


def yaml_comment(value: str) -> str:
    """Text for a ``#`` comment line: nothing in a comment has meaning but a line break,
    so only what is not plain text is escaped (:func:`one_line`)."""
    return one_line(_text(value))


def markdown_cell(value: str) -> str:
    """Text for a Markdown table cell or an inline run: one line, every character with an
    inline meaning (``\\ ` * _ [ ] < > | # ~ & ! $``) backslash-escaped, and a leading
    ``-``, ``+``, ``=`` or a list number (``1.``: a list, a rule, a setext heading) too."""
    text = _MARKDOWN.sub(r"\\\1", one_line(_text(value)))
    stripped = text.lstrip(" ")
    lead = len(text) - len(stripped)
    if stripped[:1] in ("-", "+", "="):
        text = text[:lead] + "\\" + stripped
    else:
        m = re.match(r"\d{1,9}([.)])(?=\s|$)", stripped)  # an ordered list's marker (CommonMark)
        if m:
            cut = lead + m.end(1) - 1
            text = text[:cut] + "\\" + text[cut:]
    return text


def csv_field(value: str) -> str:
    """One CSV field (RFC 4180) of ``value`` on one line: what is not plain text escaped
    (:func:`one_line`), a leading ``=``, ``+``, ``-``, ``@`` prefixed with ``'`` (so a
    spreadsheet shows it as text, never runs it), then quoted where it holds a comma, a
    quote or leading or trailing spaces."""
    raw = _text(value)
    text = ("'" + raw) if raw.startswith(_FORMULA_START) else raw
    text = one_line(text)
    if any(c in text for c in ',"') or text != text.strip(" "):
        text = '"' + text.replace('"', '""') + '"'
    return text


def quote(value: str, target: str) -> str:
    """``value`` quoted for ``target``: one of :data:`TARGETS`."""
    try:
        return {"yaml": yaml_scalar, "yaml-comment": yaml_comment, "markdown": markdown_cell,
                "csv": csv_field}[target](value)
    except KeyError:
        raise QuotingError(f"quoting: unknown target {target!r} (one of {', '.join(TARGETS)})") from None


def markdown_code_block(value: str) -> str:
    """``value`` as a fenced Markdown code block: its lines as they are (what is not plain
    text escaped, :func:`one_line`), inside a fence longer than any run of backticks they
    hold, so no line of theirs can close it."""
    lines = [one_line(line) for line in _text(value).split("\n")]
    runs = [len(m) for line in lines for m in re.findall(r"`+", line)]
    fence = "`" * max(3, max(runs, default=0) + 1)
    return "\n".join([fence, *lines, fence])


def plot_text(value: str) -> str:
    """Text for a matplotlib title or legend: one line, ``$`` escaped (two of them would
    start mathtext, and a formula matplotlib cannot parse fails the figure)."""
    return one_line(_text(value)).replace("$", r"\$")


def json_safe(obj):
    """``obj`` ready for JSON: every non-finite float as null (JSON has no NaN or
    infinity: a calm sea's peak period is infinite), numpy arrays and tuples as lists,
    numpy scalars as Python numbers."""
    import numpy as np

    if isinstance(obj, np.ndarray):
        return json_safe(obj.tolist())
    if isinstance(obj, dict):
        return {k: json_safe(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [json_safe(v) for v in obj]
    if isinstance(obj, (float, np.floating)):
        return float(obj) if math.isfinite(obj) else None
    if isinstance(obj, np.integer):
        return int(obj)
    return obj
