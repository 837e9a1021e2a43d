"""Frozen, validated options records loaded from YAML or mappings.

Every component has one frozen dataclass of options. Declare ranges and choices in the
field metadata with :func:`opt`; :func:`from_mapping` then rejects unknown keys, missing
keys, wrong types and out-of-range values with a :class:`ConfigError` naming the source,
the key and the allowed range.

Example::

    @dataclass(frozen=True)
    class FollowerOptions:
        lookahead_m: float = opt(0.6, gt=0.0, le=10.0)
        mode: str = opt("fast", choices=("fast", "exact"))

    options = from_mapping(FollowerOptions, {"lookahead_m": 0.8}, source="nav.yaml")
"""

from __future__ import annotations

import contextlib
import dataclasses
import functools
import gc
import math
import re
import types
import typing
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any, TypeVar

import yaml

from ackernav.errors import ConfigError

__all__ = ["StrictLoader", "from_mapping", "load_yaml", "opt", "parse_yaml", "read_text_file",
           "replace_checked", "to_mapping"]

T = TypeVar("T")
_MISSING = dataclasses.MISSING


def opt(
    default: Any = _MISSING,
    *,
    gt: float | None = None,
    ge: float | None = None,
    lt: float | None = None,
    le: float | None = None,
    choices: tuple[Any, ...] | None = None,
    doc: str = "",
) -> Any:
    """A dataclass field with a default and the allowed range or choices."""
    meta = {"gt": gt, "ge": ge, "lt": lt, "le": le, "choices": choices, "doc": doc}
    if default is _MISSING:
        return dataclasses.field(metadata=meta)
    if isinstance(default, (list, dict, set)):
        raise TypeError("use a tuple or a frozen record as a default, not a mutable value")
    if dataclasses.is_dataclass(default):
        return dataclasses.field(default_factory=lambda: default, metadata=meta)
    return dataclasses.field(default=default, metadata=meta)


def _range_text(meta: Mapping[str, Any]) -> str:
    parts = []
    if meta.get("gt") is not None:
        parts.append(f"> {meta['gt']}")
    if meta.get("ge") is not None:
        parts.append(f">= {meta['ge']}")
    if meta.get("lt") is not None:
        parts.append(f"< {meta['lt']}")
    if meta.get("le") is not None:
        parts.append(f"<= {meta['le']}")
    if meta.get("choices") is not None:
        parts.append("one of " + ", ".join(repr(c) for c in meta["choices"]))
    return " and ".join(parts) if parts else "any value of the right type"


def _check_range(value: Any, meta: Mapping[str, Any], where: str) -> None:
    choices = meta.get("choices")
    if choices is not None and value not in choices:
        raise ConfigError(f"{where}: {value!r} is not allowed; allowed: {_range_text(meta)}")
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        bad = (
            (meta.get("gt") is not None and not value > meta["gt"])
            or (meta.get("ge") is not None and not value >= meta["ge"])
            or (meta.get("lt") is not None and not value < meta["lt"])
            or (meta.get("le") is not None and not value <= meta["le"])
        )
        if bad or (isinstance(value, float) and math.isnan(value)):
            raise ConfigError(f"{where}: {value!r} is out of range; allowed: {_range_text(meta)}")


def _fast(value: Any, tp: Any) -> Any:
    """``value`` as ``tp`` when it is plainly right (numbers, strings and tuples of them), else
    ``_MISSING``: :func:`_coerce`'s shortcut past building the error context of each item."""
    kind = type(value)
    if tp is float:
        return float(value) if (kind is float or kind is int) and math.isfinite(value) \
            else _MISSING
    if tp is str or tp is int or tp is bool:
        return value if kind is tp else _MISSING
    if kind is not list and kind is not tuple:
        return _MISSING
    shape = _tuple_shape(tp)
    if shape is None:
        return _MISSING
    items = shape if isinstance(shape, tuple) else (shape,) * len(value)
    if len(items) != len(value):
        return _MISSING
    out = []
    for v, t in zip(value, items, strict=True):
        c = _fast(v, t)
        if c is _MISSING:
            return _MISSING
        out.append(c)
    return tuple(out)


@functools.cache
def _tuple_shape(tp: Any) -> Any:
    """The item type of ``tuple[X, ...]``, the item types of ``tuple[X, Y]``, or None."""
    if typing.get_origin(tp) is not tuple:
        return None
    args = typing.get_args(tp)
    if len(args) == 2 and args[1] is Ellipsis:
        return args[0]
    return tuple(args)


def _coerce(value: Any, tp: Any, where: str, source: str) -> Any:
    """Check ``value`` against the annotation ``tp`` and convert where lossless."""
    fast = _fast(value, tp)
    if fast is not _MISSING:
        return fast
    origin = typing.get_origin(tp)
    if tp is Any:
        return value
    if origin in (typing.Union, types.UnionType):
        args = typing.get_args(tp)
        if value is None and type(None) in args:
            return None
        errors = []
        for arg in args:
            if arg is type(None):
                continue
            try:
                return _coerce(value, arg, where, source)
            except ConfigError as exc:
                errors.append(str(exc))
        raise ConfigError(errors[0] if errors else f"{where}: invalid value {value!r}")
    if origin is typing.Literal:
        allowed = typing.get_args(tp)
        if value not in allowed:
            raise ConfigError(f"{where}: {value!r} is not one of {', '.join(map(repr, allowed))}")
        return value
    if origin is tuple:
        args = typing.get_args(tp)
        if not isinstance(value, (list, tuple)):
            raise ConfigError(f"{where}: expected a list, got {type(value).__name__} {value!r}")
        if len(args) == 2 and args[1] is Ellipsis:
            return tuple(_coerce(v, args[0], f"{where}[{i}]", source) for i, v in enumerate(value))
        if len(args) != len(value):
            raise ConfigError(f"{where}: expected {len(args)} values, got {len(value)}")
        return tuple(_coerce(v, a, f"{where}[{i}]", source)
                     for i, (v, a) in enumerate(zip(value, args, strict=True)))
    if dataclasses.is_dataclass(tp) and isinstance(tp, type):
        if isinstance(value, tp):
            return value
        if not isinstance(value, Mapping):
            raise ConfigError(f"{where}: expected a mapping, got {type(value).__name__}")
        return from_mapping(tp, value, source=source, section=where.split(": ", 1)[-1])
    if tp is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ConfigError(f"{where}: expected a number, got {type(value).__name__} {value!r}")
        if not math.isfinite(value):
            raise ConfigError(f"{where}: expected a finite number, got {value!r}")
        return float(value)
    if tp is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ConfigError(f"{where}: expected an integer, got {type(value).__name__} {value!r}")
        return value
    if tp is bool:
        if not isinstance(value, bool):
            raise ConfigError(f"{where}: expected true or false, got {value!r}")
        return value
    if tp is str:
        if not isinstance(value, str):
            raise ConfigError(f"{where}: expected a string, got {type(value).__name__} {value!r}")
        return value
    return value


@functools.cache
def _fields_and_hints(cls: type[Any]) -> tuple[dict[str, dataclasses.Field[Any]], dict[str, Any]]:
    """The init fields and resolved annotations of a dataclass (cached: resolving string
    annotations is the slow part of loading a scene with thousands of elements)."""
    fields = {f.name: f for f in dataclasses.fields(cls) if f.init}
    return fields, typing.get_type_hints(cls)


def _is_infinite(value: Any) -> bool:
    return isinstance(value, float) and math.isinf(value)


def from_mapping(cls: type[T], data: Mapping[str, Any] | None, *, source: str = "<options>",
                 section: str = "") -> T:
    """Build the frozen options record ``cls`` from ``data``, validating every key."""
    if data is None:
        data = {}
    prefix = f"{source}: " + (f"{section}." if section else "")
    if not isinstance(data, Mapping):
        raise ConfigError(f"{source}: {section or 'document'} must be a mapping, "
                          f"got {type(data).__name__}")
    if not dataclasses.is_dataclass(cls):
        raise TypeError(f"{cls!r} is not a dataclass")
    fields, hints = _fields_and_hints(cls)
    unknown = sorted(set(data) - set(fields), key=str)
    if unknown:
        raise ConfigError(f"{prefix}{unknown[0]}: unknown key; allowed keys: "
                          + ", ".join(sorted(fields)))
    kwargs: dict[str, Any] = {}
    for name, f in fields.items():
        where = f"{prefix}{name}"
        if name not in data:
            if f.default is _MISSING and f.default_factory is _MISSING:
                raise ConfigError(f"{where}: missing key ({_range_text(f.metadata)})")
            continue
        if _is_infinite(f.default) and data[name] == f.default:
            kwargs[name] = f.default  # an infinite default ("no limit") may be written out
            continue
        value = _coerce(data[name], hints[name], where, source)
        _check_range(value, f.metadata, where)
        kwargs[name] = value
    try:
        return cls(**kwargs)
    except ConfigError as exc:
        raise ConfigError(f"{source}: {section + ': ' if section else ''}{exc}") from None
    except (ValueError, TypeError) as exc:
        raise ConfigError(f"{source}: {section + ': ' if section else ''}{exc}") from None


def to_mapping(record: Any) -> dict[str, Any]:
    """A plain dict (tuples as lists) of a frozen options record, for YAML and JSON."""
    def plain(v: Any) -> Any:
        if dataclasses.is_dataclass(v) and not isinstance(v, type):
            return {f.name: plain(getattr(v, f.name)) for f in dataclasses.fields(v)}
        if isinstance(v, tuple):
            return [plain(x) for x in v]
        return v
    out = plain(record)
    assert isinstance(out, dict)
    return out


def replace_checked(record: T, source: str = "<override>", **changes: Any) -> T:
    """``dataclasses.replace`` with the same validation as :func:`from_mapping`."""
    data = to_mapping(record)
    data.update(changes)
    return from_mapping(type(record), data, source=source)


_BaseLoader: Any = getattr(yaml, "CSafeLoader", yaml.SafeLoader)   # libyaml when present


class StrictLoader(_BaseLoader):  # type: ignore[misc]
    """YAML's safe loader (libyaml's C parser where installed) that refuses duplicate keys
    and reads ``1e-3`` as a number (YAML 1.1 wants ``1.0e-3``)."""

    _tags: typing.ClassVar[dict[str, str]] = {}  # a memo of a pure function of the text

    def resolve(self, kind: Any, value: Any, implicit: Any) -> Any:
        """The tag of a node; plain scalars' tags are cached by text (the resolver's regular
        expressions are the slow part of reading a large scene)."""
        if kind is yaml.ScalarNode and implicit[0]:
            tag = self._tags.get(value)
            if tag is None:
                tag = super().resolve(kind, value, implicit)
                if len(self._tags) < _TAG_CACHE_SIZE:
                    self._tags[value] = tag
            return tag
        return super().resolve(kind, value, implicit)


_TAG_CACHE_SIZE = 1 << 16
_STR, _INT, _FLOAT = ("tag:yaml.org,2002:str", "tag:yaml.org,2002:int",
                      "tag:yaml.org,2002:float")
_NULL, _BOOL = "tag:yaml.org,2002:null", "tag:yaml.org,2002:bool"
_SEQ, _MAP = "tag:yaml.org,2002:seq", "tag:yaml.org,2002:map"
_MERGE = "tag:yaml.org,2002:merge"
_SIMPLE_INT = re.compile(r"[-+]?(?:0|[1-9][0-9]*)")
_SIMPLE_FLOAT = re.compile(r"[-+]?[0-9]+\.[0-9]*(?:[eE][-+]?[0-9]+)?|[-+]?[0-9]+[eE][-+]?[0-9]+")


class _Builder:
    """Python objects from a composed YAML node tree, the safe constructor's way but in one
    lean pass; a node reached twice (an alias) is built once and shared."""

    def __init__(self, loader: Any) -> None:
        self.loader = loader
        self.memo: dict[int, Any] = {}

    def build(self, node: Any) -> Any:
        memo = self.memo.get(id(node), _MISSING)
        if memo is not _MISSING:
            return memo
        tag = node.tag
        if isinstance(node, yaml.ScalarNode):
            out = self.scalar(node, tag)
        elif isinstance(node, yaml.SequenceNode) and tag == _SEQ:
            out = []
            self.memo[id(node)] = out
            out.extend(self.build(item) for item in node.value)
        elif isinstance(node, yaml.MappingNode) and tag == _MAP:
            out = {}
            self.memo[id(node)] = out
            self.mapping(node, out)
        else:  # sets, ordered maps, !!binary...: the safe constructor's own way
            out = self.loader.construct_object(node, deep=True)
        self.memo[id(node)] = out
        return out

    def scalar(self, node: Any, tag: str) -> Any:
        value = node.value
        if tag == _STR:
            return value
        if tag == _FLOAT and _SIMPLE_FLOAT.fullmatch(value):
            return float(value)
        if tag == _INT and _SIMPLE_INT.fullmatch(value):
            return int(value)
        if tag == _NULL:
            return None
        if tag == _BOOL:
            return self.loader.bool_values[value.lower()]
        return self.loader.construct_object(node, deep=True)

    def mapping(self, node: Any, out: dict[Any, Any]) -> None:
        if any(key_node.tag == _MERGE for key_node, _ in node.value):
            self.check_duplicates(node)
            out.update(self.loader.construct_mapping(node, deep=True))
            return
        lines: dict[Any, int] = {}
        for key_node, value_node in node.value:
            key = self.build(key_node)
            self.remember(lines, key, key_node, node)
            out[key] = self.build(value_node)

    def check_duplicates(self, node: Any) -> None:
        lines: dict[Any, int] = {}
        for key_node, _ in node.value:
            if key_node.tag != _MERGE:
                self.remember(lines, self.build(key_node), key_node, node)

    @staticmethod
    def remember(lines: dict[Any, int], key: Any, key_node: Any, node: Any) -> None:
        line = key_node.start_mark.line + 1
        try:
            seen = key in lines
        except TypeError:
            raise yaml.constructor.ConstructorError(
                "while constructing a mapping", node.start_mark,
                "found an unhashable key", key_node.start_mark) from None
        if seen:
            raise yaml.constructor.ConstructorError(
                None, None, f"duplicate key {key!r} (lines {lines[key]} and {line})",
                key_node.start_mark)
        lines[key] = line


def _construct_mapping(loader: Any, node: Any, deep: bool = False) -> Any:
    """A mapping, refusing a key given twice (both lines named): what ``yaml.load`` with
    :class:`StrictLoader` uses; :func:`parse_yaml` builds mappings with ``_Builder``."""
    out: dict[Any, Any] = {}
    _Builder(loader).mapping(node, out)
    return out


StrictLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG,
                             _construct_mapping)
StrictLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*)(?:\.[0-9_]*)?[eE][-+]?[0-9]+$"),
    list("-+0123456789"))


@contextlib.contextmanager
def _no_cyclic_gc() -> Iterator[None]:
    """Pause the cyclic garbage collector (reference counting still frees everything)."""
    was = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was:
            gc.enable()


def parse_yaml(text: str, where: str) -> Any:
    """Parse YAML text strictly (see :class:`StrictLoader`); ConfigError naming ``where``."""
    loader = StrictLoader(text)
    try:
        with _no_cyclic_gc():  # millions of new small objects: the collector's scans of
            node = loader.get_single_node()  # them took 3/4 of a 10^5-obstacle scene's parse
            return None if node is None else _Builder(loader).build(node)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark
        at = "" if mark is None else f"line {mark.line + 1}, column {mark.column + 1}: "
        what = " ".join(str(x) for x in (exc.context, exc.problem) if x)
        raise ConfigError(f"{where}: not valid YAML: {at}{what}") from None
    except yaml.YAMLError as exc:
        flat = " ".join(str(exc).split())
        raise ConfigError(f"{where}: not valid YAML ({flat})") from None
    except RecursionError:
        raise ConfigError(f"{where}: not valid YAML: nested too deeply") from None
    finally:
        loader.dispose()


def read_text_file(path: str | Path, what: str = "file") -> str:
    """A UTF-8 text file's contents; ConfigError naming the file if it is missing, unreadable
    or not UTF-8 text."""
    p = Path(path)
    try:
        return p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ConfigError(f"{p}: {what} not found") from None
    except IsADirectoryError:
        raise ConfigError(f"{p}: is a folder, expected a {what}") from None
    except UnicodeDecodeError as exc:
        raise ConfigError(f"{p}: not UTF-8 text (byte {exc.start}: {exc.reason}); save the "
                          f"{what} as UTF-8") from None
    except OSError as exc:
        raise ConfigError(f"{p}: cannot read ({exc.strerror})") from None


def load_yaml(path: str | Path) -> Any:
    """Read a YAML file, turning I/O, encoding and syntax problems into :class:`ConfigError`."""
    return parse_yaml(read_text_file(path), str(Path(path)))
