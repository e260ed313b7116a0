"""The observation's slot table and the kernels' cfg layout: each observation option is declared here once, and the
observation's size, its Box bounds, the kernels' cfg vector (with each slot group's offset) and the docs table all
come from these rows.

- :data:`OPTIONS`: one :class:`Option` row per observation option (an env kwarg and a field of
  :class:`uav_env.envs.observation.EgocentricObservation`, both generated from the row): its default, its check,
  the cfg entry that carries its value to the kernels, the slot groups it adds and its rules (needs another option,
  discrete env only).
- :data:`HEAD`: the slot groups every observation starts with (the UAV's own state and the goal in the body frame).
  The observation is ``HEAD`` followed by each option's slot groups, in row order; a group whose count is 0 is off.
- :data:`CFG_LAYOUT`: the entries of the kernels' cfg vector in index order. ``uav_env.envs._env_kernels`` turns
  them into the module-level ints ``C_*`` at import, which numba compiles in as constants. Append new entries at the
  end: numba's on-disk cache keeps the indices a kernel was compiled with and does not see this file change.

Adding an option is a row here (with its cfg entry, appended to ``CFG_LAYOUT``, if the kernel needs its value), its
``C_*`` name in ``_env_kernels`` and the kernel code that writes its slots (``observe_options``, at the offset the
group's ``at`` entry carries). The reward's entries are written by :class:`uav_env.envs.reward.RewardConfig`, the
actions' by ``EnvConfig.set_action_options``.
"""

from __future__ import annotations

import inspect
from collections.abc import Callable
from dataclasses import dataclass, field
from types import SimpleNamespace
from typing import Any

import numpy as np

Count = Callable[[Any], int]  # slots of a group, from the observation's options (an EgocentricObservation)


@dataclass(frozen=True)
class SlotGroup:
    """Consecutive slots of the observation that mean one thing.

    Attributes:
        name: short name.
        count: the number of slots from the options (0: the group is off), or an int.
        low, high: the bounds of every slot of the group.
        meaning: the docs table's text.
        label: the docs table's slots column: a fixed group's slots in terms of k (default: its offsets), an
            option's group's count.
        at: the cfg entry that carries the group's first slot to the kernel (0 when the group is off); None for
            a group the kernel writes at a fixed place (the head and the two patches).
    """

    name: str
    count: int | Count
    low: float
    high: float
    meaning: str
    label: str = ""
    at: str | None = None

    def size(self, obs: Any) -> int:
        return self.count if isinstance(self.count, int) else int(self.count(obs))


def _is_int(v: object) -> bool:
    return isinstance(v, int | np.integer) and not isinstance(v, bool)


def _is_bool(v: object) -> bool:
    return isinstance(v, bool | np.bool_)


def _is_patch_size(v: object) -> bool:
    """0 (no patch) or an odd integer >= 3 (a patch of v x v samples centred on the UAV)."""
    return _is_int(v) and (v == 0 or (v >= 3 and v % 2 == 1))


def _is_length(v: object) -> bool:
    return isinstance(v, int | float) and bool(np.isfinite(v)) and v > 0


@dataclass(frozen=True)
class Option:
    """One observation option: a field of ``EgocentricObservation`` and an env kwarg of ``EnvConfig``.

    Attributes:
        name: the field and kwarg name.
        type: its annotation (a string); ``default``: its default (the default observation has every group off).
        valid: the check of a value; ``allowed``: the error's text, ``"{name}={value!r} must be {allowed}"``.
        doc: what the option does (the docs' options table).
        cfg: the cfg entry that carries ``float(value)`` to the kernels (None: the kernels read no value).
        groups: the slot groups it adds (after the head, in row order).
        needs: an option that must be set with this one, and why (``"{name}=True needs a {needs[0]} ({needs[1]})"``).
        discrete_only: why the option is for the discrete env alone (None: both envs).
        env_type, env_default, env_check, to_obs: the env kwarg when it differs from the observation's field (set
            ``env_type``; the field sensor: the name of a registered potential in the env, on or off in the
            observation), and how the env's value becomes the observation's.
    """

    name: str
    type: str
    default: Any
    valid: Callable[[Any], bool]
    allowed: str
    doc: str
    cfg: str | None = None
    groups: tuple[SlotGroup, ...] = ()
    needs: tuple[str, str] | None = None
    discrete_only: str | None = None
    env_type: str | None = None
    env_default: Any = None
    env_check: Callable[[Any], None] | None = None
    to_obs: Callable[[Any], Any] | None = field(default=None, repr=False)

    def check(self, value: Any) -> None:
        """ValueError naming the option, the value and what is allowed."""
        if not self.valid(value):
            raise ValueError(f"{self.name}={value!r} must be {self.allowed}")

    def check_env(self, value: Any) -> None:
        """The env kwarg's check (the observation's unless the row has its own)."""
        (self.env_check or self.check)(value)

    def obs_value(self, env_value: Any) -> Any:
        return env_value if self.to_obs is None else self.to_obs(env_value)


def _check_potential(name: Any) -> None:
    if name is not None:
        from uav_env.envs.potentials import potential_fn  # lazy: the kernels import this table, not the world

        potential_fn(name)  # registered, or an error naming the registered ones


HEAD: tuple[SlotGroup, ...] = (
    SlotGroup("agl", 1, -10, 10, "altitude above the terrain under the UAV, / `alt_scale_m`"),
    SlotGroup("amsl", 1, -10, 10, "altitude AMSL / ceiling"),
    SlotGroup("heading", 2, -1, 1, "sin, cos of the heading psi (counter-clockwise from east)"),
    SlotGroup("path_angle", 1, -1, 1, "flight-path angle gamma of the last leg / (pi / 2)"),
    SlotGroup("goal_distance", 1, 0, 10, "3D distance to the goal / `dist_scale_m`"),
    SlotGroup("goal_bearing", 2, -1, 1, "sin, cos of the goal's bearing relative to the heading (left positive)"),
    SlotGroup("goal_elevation", 1, -1, 1, "elevation angle of the goal seen from the UAV / (pi / 2)"),
)

OPTIONS: tuple[Option, ...] = (
    Option(
        "patch_size",
        "int",
        11,
        lambda k: _is_int(k) and k >= 1 and k % 2 == 1,
        "an odd integer >= 1",
        "k: the egocentric terrain and threat patches have k x k samples one leg apart",
        cfg="C_K",
        groups=(
            SlotGroup(
                "terrain",
                lambda o: o.patch_size**2,
                -10,
                10,
                "terrain patch: (terrain height - UAV altitude) / `alt_scale_m`; 10 (a wall) where the sample lies "
                "outside the area",
                "9 .. 9+k*k-1",
            ),
            SlotGroup(
                "threat",
                lambda o: o.patch_size**2,
                0,
                1,
                "threat patch: weather threat W at the UAV's altitude and the current time; 0 outside the area",
                "9+k*k .. 9+2*k*k-1",
            ),
        ),
    ),
    Option(
        "alt_scale_m",
        "float",
        1000.0,
        _is_length,
        "a positive finite length in metres",
        "metres per unit of the altitude and terrain slots",
        cfg="C_ALT",
    ),
    Option(
        "dist_scale_m",
        "float",
        10_000.0,
        _is_length,
        "a positive finite length in metres",
        "metres per unit of the goal distance slot",
        cfg="C_DIST",
    ),
    Option(
        "coarse_size",
        "int",
        0,
        _is_patch_size,
        "0 (none) or an odd integer >= 3",
        "c: a coarse terrain patch (a minimap) of c x c samples `coarse_stride` legs apart (0: none)",
        cfg="C_CK",
        groups=(
            SlotGroup(
                "coarse",
                lambda o: o.coarse_size**2,
                -10,
                10,
                "a coarse terrain patch (a minimap) like the terrain patch, c x c samples `coarse_stride` legs apart",
                "c*c",
                at="C_COARSE",
            ),
        ),
    ),
    Option(
        "coarse_stride",
        "float",
        4.0,
        lambda s: isinstance(s, int | float) and not isinstance(s, bool) and bool(np.isfinite(s)) and s > 0,
        "a positive number of legs",
        "legs between the coarse patch's samples",
        cfg="C_CSTRIDE",
    ),
    Option(
        "last_action",
        "bool",
        False,
        _is_bool,
        "True or False",
        "append the last action's two slots",
        groups=(
            SlotGroup(
                "last_action",
                lambda o: 2 if o.last_action else 0,
                -1,
                1,
                "the last action: the continuous one (heading change, flight-path angle), or the "
                "lattice move's turn and climb in {-1, 0, 1}; 0 at start",
                "2",
                at="C_LAST",
            ),
        ),
    ),
    Option(
        "field_sensor",
        "bool",
        False,
        _is_bool,
        "True or False",
        "None, or the name of a registered potential (`uav_env.envs.potentials`; `import agents.shaping` registers "
        '`"bestcost-field"` and `"isaa-field"`) whose slope the observation adds',
        groups=(
            SlotGroup(
                "field_sensor",
                lambda o: 2 if o.field_sensor else 0,
                -2,
                2,
                "the planner as a sensor: the slope of the world's potential (e.g. the best-cost "
                "field, in legs) one leg ahead minus one behind, and left minus right, halved; 0 in a world "
                "without one",
                "2",
                at="C_SENSOR",
            ),
        ),
        env_type="str | None",
        env_default=None,
        env_check=_check_potential,
        to_obs=lambda name: name is not None,
    ),
    Option(
        "move_sensor",
        "bool",
        False,
        _is_bool,
        "True or False",
        "with `field_sensor`, in the discrete env: also that potential's change over each of the 9 lattice moves",
        groups=(
            SlotGroup(
                "move_sensor",
                lambda o: 9 if o.move_sensor else 0,
                -2,
                2,
                "(discrete env, with `field_sensor`) the potential's change over each of the 9 ISAA "
                "moves from the UAV's lattice state, in legs (move m's landing state minus the current one); -2 "
                "for a move off the grid",
                "9",
                at="C_MOVES",
            ),
        ),
        needs=("field_sensor", "the potential whose change it reads"),
        discrete_only="its 9 lattice moves",
    ),
    Option(
        "wind_sensor",
        "bool",
        False,
        _is_bool,
        "True or False",
        "append the wind the UAV meets (the forecast, plus the episode's turbulence and gusts) in the UAV's frame",
        groups=(
            SlotGroup(
                "wind_sensor",
                lambda o: 3 if o.wind_sensor else 0,
                -2,
                2,
                "the wind the UAV meets in its frame, over its airspeed: along the heading (+: a tailwind), to the "
                "left, up (what an air-data system measures, ground velocity minus air velocity: the packed forecast "
                "at the UAV and the current time, plus the gust of the episode's turbulence and the discrete gusts "
                "that have begun; 0 in still, calm air)",
                "3",
                at="C_WIND",
            ),
        ),
    ),
    Option(
        "wind_patch",
        "int",
        0,
        _is_patch_size,
        "0 (none) or an odd integer >= 3",
        "c: a coarse wind patch ahead, c x c samples `coarse_stride` legs apart at the UAV's altitude (0: none)",
        cfg="C_WPC",
        groups=(
            SlotGroup(
                "wind_patch",
                lambda o: 2 * o.wind_patch**2,
                -2,
                2,
                "a coarse wind patch: at c x c points `coarse_stride` legs apart around the UAV (rows ahead, "
                "columns to the left) at its altitude, the forecast wind along the heading and to the left, over "
                "the airspeed (two slots a point; the forecast only, never a gust; 0 in still air)",
                "2*c*c",
                at="C_WPATCH",
            ),
        ),
    ),
    Option(
        "wind_column",
        "bool",
        False,
        _is_bool,
        "True or False",
        "append the forecast wind above and below the UAV: 1 and 3 legs of full climb up, 1 and 3 of full dive down",
        groups=(
            SlotGroup(
                "wind_column",
                lambda o: 8 if o.wind_column else 0,
                -2,
                2,
                "the forecast wind in the UAV's column, along the heading (+: a tailwind) and to the left, over the "
                "airspeed, at the heights one and three legs of full climb above the UAV and one and three of full "
                "dive below it (rows: +3, +1, -1, -3 legs; the shear the UAV could climb or dive into; the "
                "forecast only, never a gust; 0 in still air)",
                "8",
                at="C_WCOL",
            ),
        ),
    ),
    Option(
        "climb_sensor",
        "bool",
        False,
        _is_bool,
        "True or False",
        "append the climb the terrain ahead demands along five bearings, against the climb limit",
        groups=(
            SlotGroup(
                "climb_sensor",
                lambda o: 5 if o.climb_sensor else 0,
                -2,
                2,
                "the climb the terrain demands along the bearings 90 and 45 deg to the right, ahead, 45 and 90 deg "
                "to the left of the heading: the largest (terrain + clearance - UAV altitude) / distance over the "
                "samples every half leg out to 8 legs, over the tangent of the climb limit (above 1: a straight "
                "climb at the limit cannot clear it; 2 where a sample lies outside the area)",
                "5",
                at="C_CLIMB",
            ),
        ),
    ),
    Option(
        "shield_sensor",
        "bool",
        False,
        _is_bool,
        "True or False",
        "append one slot saying whether the env's safety shield is on (`shield_legs` > 0)",
        groups=(
            SlotGroup(
                "shield_sensor",
                lambda o: 1 if o.shield_sensor else 0,
                0,
                1,
                "1 where the env's safety shield checks the actions (`shield_legs` > 0), 0 where it does not (always "
                "in the discrete env): a policy trained in both can fly each way",
                "1",
                at="C_SHIELDOBS",
            ),
        ),
    ),
)

OPTION = {o.name: o for o in OPTIONS}
N_OWN = sum(g.size(None) for g in HEAD)  # the head's slots, before the two patches

# The kernels' cfg vector, in index order (append only: see the module docstring). Each entry is written by one
# owner: an Option's ``cfg`` or a SlotGroup's ``at`` (the observation), RewardConfig (the reward), EnvConfig's
# set_action_options (the actions), or "C_OPTIONS" (the observation: its number of optional slots).
CFG_LAYOUT: tuple[str, ...] = (
    "C_BONUS",  # reward added on reaching the goal
    "C_PENALTY",  # reward subtracted on a collision
    "C_ALT",  # alt_scale_m
    "C_DIST",  # dist_scale_m
    "C_K",  # patch_size
    "C_GAMMA",  # the shaping's discount
    "C_CK",  # coarse_size (0: none)
    "C_CSTRIDE",  # coarse_stride, legs
    "C_LAST",  # first slot of the last action (0: off)
    "C_SHAPE",  # add the potential's shaping to the reward (0/1)
    "C_SENSOR",  # first slot of the field sensor (0: off)
    "C_SHIELD",  # the continuous action's safety shield: legs of look-ahead (0: off)
    "C_MOVES",  # first slot of the move sensor (0: off)
    "C_DEAD",  # the discrete env's dead-end masks (0/1)
    "C_COARSE",  # first slot of the coarse patch (0: off)
    "C_OPTIONS",  # number of optional slots after the two patches (0: the kernels skip observe_options)
    "C_WIND",  # first slot of the wind sensor (0: off)
    "C_TURB",  # where the turbulence's parameters start in cfg, after the named entries (0: still air)
    "C_WPC",  # wind_patch: the wind patch's size c (0: none)
    "C_WPATCH",  # first slot of the wind patch (0: off)
    "C_GUST",  # where the discrete gusts' parameters start in cfg, after the named entries (0: none)
    "C_WCOL",  # first slot of the wind column (0: off)
    "C_CLIMB",  # first slot of the climb sensor (0: off)
    "C_SHIELDOBS",  # the slot of the shield sensor (0: off)
)
CFG_INDEX: dict[str, int] = {name: i for i, name in enumerate(CFG_LAYOUT)}
N_CFG = len(CFG_LAYOUT)
REWARD_ENTRIES = ("C_BONUS", "C_PENALTY", "C_GAMMA", "C_SHAPE")  # written by uav_env.envs.reward.RewardConfig
ACTION_ENTRIES = ("C_SHIELD", "C_DEAD")  # written by EnvConfig.set_action_options
WEATHER_ENTRIES = ("C_TURB", "C_GUST")  # written by EnvConfig.with_weather


def _observation_entries() -> tuple[str, ...]:
    out = [o.cfg for o in OPTIONS if o.cfg is not None]
    out += [g.at for o in OPTIONS for g in o.groups if g.at is not None]
    return (*out, "C_OPTIONS")


def _check_layout() -> None:
    """Every cfg entry has exactly one owner, and only the options' groups move (the head and the patches, which the
    kernels write at fixed places, come first)."""
    owners = [*_observation_entries(), *REWARD_ENTRIES, *ACTION_ENTRIES, *WEATHER_ENTRIES]
    if sorted(owners) != sorted(CFG_LAYOUT):
        raise AssertionError(f"cfg entries {sorted(owners)} do not match CFG_LAYOUT {sorted(CFG_LAYOUT)}")
    groups = [g for o in OPTIONS for g in o.groups]
    fixed = [g.name for g in groups if g.at is None]
    if [g.name for g in groups[: len(fixed)]] != fixed or fixed != ["terrain", "threat"]:
        raise AssertionError(f"the groups the kernel writes at fixed places must come first: {fixed}")


_check_layout()


# ---------------------------------------------------------------------------------------------- derived layout
def groups(obs: Any) -> list[tuple[SlotGroup, int, int]]:
    """(group, first slot, count) of every group of the observation ``obs`` (an EgocentricObservation), in order;
    a group that is off has count 0 (and the first slot where it would start)."""
    out, at = [], 0
    for g in (*HEAD, *(g for o in OPTIONS for g in o.groups)):
        n = g.size(obs)
        out.append((g, at, n))
        at += n
    return out


def size(obs: Any) -> int:
    """The number of slots of ``obs``."""
    return sum(n for _, _, n in groups(obs))


def bounds(obs: Any) -> tuple[np.ndarray, np.ndarray]:
    """(low, high) float32 of every slot of ``obs``."""
    parts = groups(obs)
    low = np.concatenate([np.full(n, float(g.low)) for g, _, n in parts])
    high = np.concatenate([np.full(n, float(g.high)) for g, _, n in parts])
    return low.astype(np.float32), high.astype(np.float32)


def write_observation_cfg(obs: Any, cfg: np.ndarray) -> None:
    """Write the observation's entries of the kernels' ``cfg``: its options' values, each optional group's first
    slot (0 when off) and the number of optional slots."""
    for o in OPTIONS:
        if o.cfg is not None:
            cfg[CFG_INDEX[o.cfg]] = float(getattr(obs, o.name))
    fixed = N_OWN
    for g, at, n in groups(obs)[len(HEAD) :]:
        if g.at is None:
            fixed = at + n
        else:
            cfg[CFG_INDEX[g.at]] = float(at) if n > 0 else 0.0
    cfg[CFG_INDEX["C_OPTIONS"]] = float(size(obs) - fixed)


# ---------------------------------------------------------------------------------------------- declared fields
def with_option_fields(env: bool = False, after: str | None = None) -> Callable[[type], type]:
    """A class decorator (below ``@dataclass``) that declares one field per row of :data:`OPTIONS`: the
    observation's fields, or with ``env`` the env kwargs (their ``env_type`` and ``env_default``), after the
    class's own field ``after`` (default: before its own fields)."""

    def deco(cls: type) -> type:
        own = dict(inspect.get_annotations(cls))
        new = {o.name: (o.env_type or o.type) if env else o.type for o in OPTIONS}
        clash = sorted(set(own) & set(new))
        if clash:
            raise TypeError(f"{cls.__name__} declares option fields {clash} of its own")
        names = list(own)
        cut = 0 if after is None else names.index(after) + 1
        cls.__annotations__ = {
            **{n: own[n] for n in names[:cut]},
            **new,
            **{n: own[n] for n in names[cut:]},
        }
        for o in OPTIONS:
            setattr(cls, o.name, o.env_default if env and o.env_type is not None else o.default)
        return cls

    return deco


# ---------------------------------------------------------------------------------------------- docs
def _range(g: SlotGroup) -> str:
    fmt = lambda v: str(int(v)) if float(v).is_integer() else str(v)  # noqa: E731
    return f"[{fmt(g.low)}, {fmt(g.high)}]"


def slots_markdown() -> str:
    """The docs' slot table (the default observation's slots, then the groups the options append)."""
    defaults = SimpleNamespace(**{o.name: o.default for o in OPTIONS})
    rows = ["| slots | meaning | range |", "|---|---|---|"]
    for g, at, n in groups(defaults):
        if g.at is not None:
            continue
        label = g.label or (str(at) if n == 1 else f"{at}, {at + 1}" if n == 2 else f"{at} .. {at + n - 1}")
        rows.append(f"| {label} | {g.meaning} | {_range(g)} |")
    rows += ["", "Options that append slots (off by default), in this order after the threat patch:", ""]
    rows += ["| option | slots | meaning | range |", "|---|---|---|---|"]
    rows += [
        f"| `{o.name}` | {g.label} | {g.meaning} | {_range(g)} |" for o in OPTIONS for g in o.groups if g.at is not None
    ]
    return "\n".join(rows) + "\n"


def docs_markdown() -> str:
    """The docs page's tables: the options, then the slots."""
    return f"### Options\n\n{options_markdown()}\n### Slots\n\n{slots_markdown()}"


def options_markdown() -> str:
    """The docs' table of the observation options (env kwargs)."""
    rows = ["| option | default | allowed | what it does |", "|---|---|---|---|"]
    for o in OPTIONS:
        default = o.env_default if o.env_type is not None else o.default
        allowed = "a registered potential's name or None" if o.env_check is not None else o.allowed
        rules = []
        if o.needs is not None:
            rules.append(f"needs `{o.needs[0]}`")
        if o.discrete_only is not None:
            rules.append("discrete env only")
        extra = f" ({'; '.join(rules)})" if rules else ""
        rows.append(f"| `{o.name}` | `{default!r}` | {allowed} | {o.doc}{extra} |")
    return "\n".join(rows) + "\n"


def check_option_rules(values: dict[str, Any], discrete: bool | None = None) -> None:
    """The rows' rules over the env's values of the options: ``needs`` (always) and ``discrete_only`` (when
    ``discrete`` is given)."""
    for o in OPTIONS:
        on = values[o.name] is True
        if o.needs is not None and on and values[o.needs[0]] is None:
            raise ValueError(f"{o.name}=True needs a {o.needs[0]} ({o.needs[1]})")
        if discrete is False and o.discrete_only is not None and values[o.name]:
            raise ValueError(f"{o.name}=True is for UAVTerrainDiscrete-v0 ({o.discrete_only}), not this env")
