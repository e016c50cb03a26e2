"""psr's strict YAML reader: duplicate keys refused; YAML 1.2 plain scalars only, so
``1_0``, ``0x10``, ``1:30`` or ``010`` are text, not numbers; no tags, no merge keys.
Every error is one :class:`psr.validation.ConfigError` naming the file (and line).
"""

from __future__ import annotations

import re
from pathlib import Path

import yaml

from ..validation import ConfigError

#: A config file larger than this is refused unread.
MAX_CONFIG_BYTES = 1 << 20


class _Resolver(yaml.resolver.BaseResolver):
    """YAML 1.2 core-schema plain scalars, decimal only."""


_Resolver.add_implicit_resolver("tag:yaml.org,2002:bool", re.compile(r"^(?:true|True|TRUE|false|False|FALSE)$"),
                                list("tTfF"))
_Resolver.add_implicit_resolver("tag:yaml.org,2002:int", re.compile(r"^[-+]?(?:0|[1-9][0-9]*)$"),
                                list("-+0123456789"))
_Resolver.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^(?:[-+]?(?:\.[0-9]+|(?:0|[1-9][0-9]*)(?:\.[0-9]*)?)(?:[eE][-+]?[0-9]+)?"
               r"|[-+]?\.(?:inf|Inf|INF)|\.(?:nan|NaN|NAN))$"),
    list("-+0123456789."))
_Resolver.add_implicit_resolver("tag:yaml.org,2002:null", re.compile(r"^(?:~|null|Null|NULL|)$"),
                                ["~", "n", "N", ""])


class _Constructor(yaml.constructor.SafeConstructor):
    def construct_mapping(self, node, deep=False):
        if isinstance(node, yaml.MappingNode):
            seen = {}
            for key_node, _ in node.value:
                if key_node.tag == "tag:yaml.org,2002:merge":
                    raise yaml.constructor.ConstructorError(
                        None, None, "merge keys (<<) are not supported: write the keys out", key_node.start_mark)
                key = self.construct_object(key_node, deep=True)
                try:
                    first = seen.get(key)
                except TypeError:
                    raise yaml.constructor.ConstructorError(None, None, f"unhashable key {key!r}",
                                                            key_node.start_mark) from None
                if first is not None:
                    raise yaml.constructor.ConstructorError(
                        None, None, f"key {key!r} given twice (first on line {first.line + 1})", key_node.start_mark)
                seen[key] = key_node.start_mark
        return super().construct_mapping(node, deep=deep)


class StrictLoader(yaml.reader.Reader, yaml.scanner.Scanner, yaml.parser.Parser, yaml.composer.Composer,
                   _Constructor, _Resolver):
    """A safe YAML loader that refuses duplicate keys and reads numbers as YAML 1.2 does."""

    def __init__(self, stream):
        yaml.reader.Reader.__init__(self, stream)
        yaml.scanner.Scanner.__init__(self)
        yaml.parser.Parser.__init__(self)
        yaml.composer.Composer.__init__(self)
        _Constructor.__init__(self)
        _Resolver.__init__(self)


def parse_yaml(text: str, source: str = "config"):
    """The YAML document in ``text``; a syntax error names the line and column."""
    try:
        for token in yaml.scan(text):
            if isinstance(token, yaml.TagToken):  # !!int 012 would be octal: no tags, the plain value only
                line, column = token.start_mark.line + 1, token.start_mark.column + 1
                raise ConfigError(f"{source}: line {line}, column {column}: a YAML tag ({token.value[1]}) is not "
                                  "allowed in a config: write the plain value", source=source, problem="YAML tag")
        return yaml.load(text, Loader=StrictLoader)  # noqa: S506 (StrictLoader is safe)
    except RecursionError:
        raise ConfigError(f"{source}: nested too deeply to be a config", source=source, problem="too deep") from None
    except yaml.YAMLError as err:
        mark = getattr(err, "problem_mark", None)
        where = f" line {mark.line + 1}, column {mark.column + 1}:" if mark else ""
        problem = getattr(err, "problem", None) or str(err)
        context = getattr(err, "context", None)
        problem = " ".join(f"{problem}{f' ({context})' if context else ''}".split())
        raise ConfigError(f"{source}:{where} not valid YAML: {problem}", source=source, problem=problem) from None


def read_yaml(path):
    """The YAML document of the file at ``path`` (psr's strict loader); an unreadable
    file or a syntax error raises :class:`ConfigError` naming the file (and line)."""
    from ..files import FileError, read_regular

    path = Path(path)
    try:
        text = read_regular(path, MAX_CONFIG_BYTES, "config").decode("utf-8")
    except UnicodeDecodeError:
        raise ConfigError(f"{path}: not a text file (UTF-8)", source=str(path)) from None
    except FileError as err:
        raise ConfigError(str(err), source=str(path)) from None
    return parse_yaml(text, str(path))
