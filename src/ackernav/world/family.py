"""Scene families: YAML files of distributions that a generator draws scenes from.

A family file names its ``generator`` and gives each of the generator's keys as a
distribution (docs/scenes.md, "Generated scene families"):

- a number keys take a constant (``aisle_width_m: 3.0``) or ``[min, max]``, drawn uniformly
  (whole numbers for counts, inclusive);
- a choice key takes one name (``kerb: wall``), a list of names (equal weights) or a mapping
  of name to weight (``kerb: {wall: 0.7, none: 0.3}``).

Keys left out take the generator's defaults. Unknown keys, wrong types, ``min`` above ``max``,
values below a key's bound (a negative length, a slot shorter than zero) and unknown or
negative-weight choices are :class:`ConfigError` naming the file and the key. A scene is drawn
from a ``numpy.random.Generator`` seeded from the family's name and the seed
(:func:`family_rng`), so ``(family, seed)`` gives the same scene on every machine.
"""

from __future__ import annotations

import math
import zlib
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

from ackernav.errors import ConfigError

__all__ = ["Choice", "Distribution", "Family", "IntRange", "KeySpec", "Uniform", "family_rng",
           "length_key", "parse_family"]

_TOP_KEYS = ("name", "generator", "description")


@dataclass(frozen=True)
class Uniform:
    """A real number drawn uniformly from ``[lo, hi]`` (``lo == hi``: a constant)."""

    lo: float
    hi: float

    def sample(self, rng: np.random.Generator) -> float:
        """One draw."""
        return self.lo if self.lo == self.hi else float(rng.uniform(self.lo, self.hi))

    def describe(self) -> Any:
        """The YAML form."""
        return self.lo if self.lo == self.hi else [self.lo, self.hi]


@dataclass(frozen=True)
class IntRange:
    """A whole number drawn uniformly from ``lo..hi`` inclusive."""

    lo: int
    hi: int

    def sample(self, rng: np.random.Generator) -> int:
        """One draw."""
        return self.lo if self.lo == self.hi else int(rng.integers(self.lo, self.hi + 1))

    def describe(self) -> Any:
        """The YAML form."""
        return self.lo if self.lo == self.hi else [self.lo, self.hi]


@dataclass(frozen=True)
class Choice:
    """One of ``options``, drawn with ``weights`` (normalised)."""

    options: tuple[str, ...]
    weights: tuple[float, ...]

    def sample(self, rng: np.random.Generator) -> str:
        """One draw."""
        if len(self.options) == 1:
            return self.options[0]
        p = np.asarray(self.weights, dtype=float)
        return self.options[int(rng.choice(len(self.options), p=p / p.sum()))]

    def describe(self) -> Any:
        """The YAML form."""
        return dict(zip(self.options, self.weights, strict=True))


Distribution = Uniform | IntRange | Choice


@dataclass(frozen=True)
class KeySpec:
    """One key of a generator: its type, default (YAML form), allowed bound or choices."""

    kind: Literal["float", "int", "choice"]
    default: Any
    lo: float | None = None          # inclusive lower bound of every value
    lo_open: bool = False            # True: values must be strictly above ``lo``
    hi: float | None = None          # inclusive upper bound
    choices: tuple[str, ...] = ()
    doc: str = ""


def length_key(default: Any, hi: float, doc: str = "") -> KeySpec:
    """A length key: every value > 0 and <= ``hi``."""
    return KeySpec("float", default, lo=0.0, lo_open=True, hi=hi, doc=doc)


@dataclass(frozen=True)
class Family:
    """A parsed family: its name, generator, where it came from and one distribution a key."""

    name: str
    generator: str
    description: str
    source: str
    params: Mapping[str, Distribution]

    def draw(self, key: str, rng: np.random.Generator) -> Any:
        """One draw of ``key``."""
        return self.params[key].sample(rng)

    def bounds(self, key: str) -> tuple[float, float]:
        """``(min, max)`` of a number key."""
        d = self.params[key]
        assert isinstance(d, Uniform | IntRange)
        return float(d.lo), float(d.hi)

    def options(self, key: str) -> tuple[str, ...]:
        """The options of a choice key that have a positive weight."""
        d = self.params[key]
        assert isinstance(d, Choice)
        return tuple(o for o, w in zip(d.options, d.weights, strict=True) if w > 0)

    def to_mapping(self) -> dict[str, Any]:
        """The YAML form (every key, defaults filled in)."""
        out: dict[str, Any] = {"name": self.name, "generator": self.generator,
                               "description": self.description}
        out.update({k: d.describe() for k, d in self.params.items()})
        return out


def family_rng(name: str, seed: int) -> np.random.Generator:
    """The generator of scene ``seed`` of family ``name`` (same on every machine)."""
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ConfigError(f"--seed: expected a whole number >= 0, got {seed!r}")
    return np.random.default_rng([zlib.crc32(name.encode("utf-8")), seed])


def _is_number(v: Any) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(float(v))


def _bound_text(spec: KeySpec) -> str:
    parts = []
    if spec.lo is not None:
        parts.append(f"{'>' if spec.lo_open else '>='} {spec.lo:g}")
    if spec.hi is not None:
        parts.append(f"<= {spec.hi:g}")
    return " and ".join(parts) or "any number"


def _check_bound(v: float, spec: KeySpec, where: str) -> None:
    low = spec.lo is not None and (v <= spec.lo if spec.lo_open else v < spec.lo)
    if low or (spec.hi is not None and v > spec.hi):
        raise ConfigError(f"{where}: {v:g} is out of range; allowed: {_bound_text(spec)}")


def _number(value: Any, spec: KeySpec, where: str) -> Distribution:
    form = "a whole number or [min, max] of whole numbers" if spec.kind == "int" else \
        "a number or [min, max]"
    if _is_number(value):
        lo = hi = value
    elif isinstance(value, list | tuple) and len(value) == 2 and all(map(_is_number, value)):
        lo, hi = value
    else:
        raise ConfigError(f"{where}: expected {form}, got {value!r}")
    if spec.kind == "int" and not (float(lo).is_integer() and float(hi).is_integer()):
        raise ConfigError(f"{where}: expected {form}, got {value!r}")
    if lo > hi:
        raise ConfigError(f"{where}: min {lo:g} is above max {hi:g}; give [min, max] with "
                          "min <= max")
    _check_bound(float(lo), spec, where)
    _check_bound(float(hi), spec, where)
    if spec.kind == "int":
        return IntRange(int(lo), int(hi))
    return Uniform(float(lo), float(hi))


def _choice(value: Any, spec: KeySpec, where: str) -> Choice:
    allowed = ", ".join(spec.choices)
    if isinstance(value, str):
        pairs = [(value, 1.0)]
    elif isinstance(value, list | tuple) and value:
        pairs = [(v, 1.0) for v in value]
    elif isinstance(value, Mapping) and value:
        pairs = list(value.items())
    else:
        raise ConfigError(f"{where}: expected a name, a list of names or a mapping of name to "
                          f"weight (names: {allowed}), got {value!r}")
    seen: set[str] = set()
    for name, weight in pairs:
        if not isinstance(name, str) or name not in spec.choices:
            raise ConfigError(f"{where}: {name!r} is not allowed; one of {allowed}")
        if name in seen:
            raise ConfigError(f"{where}: {name!r} is given twice")
        seen.add(name)
        if not _is_number(weight) or weight < 0:
            raise ConfigError(f"{where}.{name}: weight must be a number >= 0, got {weight!r}")
    if sum(float(w) for _, w in pairs) <= 0:
        raise ConfigError(f"{where}: every weight is 0; give at least one a positive weight")
    return Choice(tuple(n for n, _ in pairs), tuple(float(w) for _, w in pairs))


def parse_distribution(value: Any, spec: KeySpec, where: str) -> Distribution:
    """One key's distribution, checked against its spec."""
    if spec.kind == "choice":
        return _choice(value, spec, where)
    return _number(value, spec, where)


def parse_family(data: Any, source: str, schemas: Mapping[str, Mapping[str, KeySpec]],
                 default_name: str) -> Family:
    """A family from its YAML document; ``schemas`` maps generator names to their keys."""
    if not isinstance(data, Mapping):
        raise ConfigError(f"{source}: a family file must be a mapping, got "
                          f"{type(data).__name__}")
    gen = data.get("generator")
    if not isinstance(gen, str) or gen not in schemas:
        raise ConfigError(f"{source}: generator: expected one of {', '.join(schemas)}, got "
                          f"{gen!r}")
    schema = schemas[gen]
    allowed = (*_TOP_KEYS, *schema)
    for key in data:
        if key not in allowed:
            raise ConfigError(f"{source}: {key}: unknown key for generator {gen!r}; allowed: "
                              f"{', '.join(allowed)}")
    name = data.get("name", default_name)
    if not isinstance(name, str) or not name.strip():
        raise ConfigError(f"{source}: name: expected a non-empty text, got {name!r}")
    description = data.get("description", "")
    if not isinstance(description, str):
        raise ConfigError(f"{source}: description: expected a text, got {description!r}")
    params = {key: parse_distribution(data.get(key, spec.default), spec, f"{source}: {key}")
              for key, spec in schema.items()}
    return Family(name, str(gen), description, source, params)
