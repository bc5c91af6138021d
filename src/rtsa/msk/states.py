"""Model states: the OpenSim model file plus a named, ordered list of edits.

A *state* is what the geometry export runs on (``results/msk/geometry/{state}/{trial}``). The
anatomical state is the model as given (no edits). A state's edits are config-style dicts
(``{type: <edit>, ...params}``), listed in the config (``msk.states``) or made by a later stage
(the RTSA states of :mod:`rtsa.surgery`, in its states table), and every state runs through the
same export, :func:`rtsa.msk.paths.export_state_trial`, so the cached rule ``msk_geometry``
serves every state.

An edit is a function ``f(model, **params)`` that changes an OpenSim ``Model`` *before*
``initSystem()``. This stage defines none; the code that builds a state registers the edits its
states use (:func:`register_edit`, or the :func:`edit` decorator): the virtual-RTSA stage's with
``rtsa.surgery.register_edits()``. A state whose edit type is not registered is refused, naming
the registered ones.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

#: the registered model edits: ``type`` of a config edit -> the function
EDITS: dict[str, Callable] = {}


def register_edit(name: str, function: Callable) -> Callable:
    """Make ``function`` the model edit of type ``name``. Registering the same function again is
    harmless; another function under a registered name is refused (two stages would disagree on
    what the edit does)."""
    if EDITS.get(name, function) is not function:
        raise ValueError(f"model edit {name!r} is already registered ({EDITS[name].__module__}.{EDITS[name].__name__})")
    EDITS[name] = function
    return function


def edit(name: str):
    """Decorator registering a model edit under ``name`` (the ``type`` key in the config)."""

    def deco(fn):
        return register_edit(name, fn)

    return deco


def _check_known(state: str, edits) -> None:
    for e in edits:
        if e.get("type") not in EDITS:
            raise ValueError(f"state {state!r}: unknown edit type {e.get('type')!r}; registered: {sorted(EDITS)} "
                             "(the code that builds the state registers its edits: rtsa.msk.states.register_edit)")


@dataclass
class ModelState:
    name: str
    edits: list[dict] = field(default_factory=list)

    @classmethod
    def from_config(cls, name: str, states_cfg: dict) -> ModelState:
        if name not in states_cfg:
            raise KeyError(f"model state {name!r} is not defined in config msk.states "
                           f"(defined: {sorted(states_cfg)})")
        edits = list(states_cfg[name] or [])
        _check_known(name, edits)
        return cls(name, edits)

    def apply(self, model) -> None:
        """Apply the edits in order to a model that is not yet initialised."""
        _check_known(self.name, self.edits)
        for e in self.edits:
            params = {k: v for k, v in e.items() if k != "type"}
            EDITS[e["type"]](model, **params)


ANATOMICAL = ModelState("anatomical", [])


def build_model(model_path: str | Path, state: ModelState = ANATOMICAL):
    """Load the model file, apply the state's edits, initialise; return (model, sim_state)."""
    from rtsa.msk.osim import load_model

    return load_model(model_path, edit=state.apply)
