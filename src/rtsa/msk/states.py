"""Model states: the OpenSim model file plus a named, ordered list of edits.

A *state* is what the geometry export runs on (``results/msk/geometry/{state}/{trial}``). The
anatomical state is the model as given (no edits). A later stage (RTSA simulation: muscles
removed, centre of rotation shifted, humerus prolonged / lateralised) adds states by adding
edit functions here and listing them in the config::

    msk:
      states:
        anatomical: []
        rtsa_example:                       # (issue 6, not implemented here)
          - {type: shift_joint, joint: GlenoHumeral, medial_mm: 5, inferior_mm: 3}

and calls the same export, :func:`rtsa.msk.geometry.export_state_trial`, so the cached rule
``msk_geometry`` serves every state. An edit is a function ``f(model, **params)`` that changes
an OpenSim ``Model`` *before* ``initSystem()``; register it with :func:`edit`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

EDITS: dict[str, Callable] = {}
# modules that register edits when imported (loaded on first need; a missing one is skipped)
EDIT_MODULES = ["rtsa.surgery.edits"]


def _load_edit_modules() -> None:
    import importlib

    for name in EDIT_MODULES:
        try:
            importlib.import_module(name)
        except ImportError:
            pass


def edit(name: str):
    """Decorator registering a model edit under ``name`` (the ``type`` key in the config)."""

    def deco(fn):
        EDITS[name] = fn
        return fn

    return deco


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
        if any(e.get("type") not in EDITS for e in edits):
            _load_edit_modules()
        for e in edits:
            if e.get("type") not in EDITS:
                raise ValueError(f"state {name!r}: unknown edit type {e.get('type')!r}; "
                                 f"known: {sorted(EDITS)}")
        return cls(name, edits)

    def apply(self, model) -> None:
        """Apply the edits in order to a model that is not yet initialised."""
        if any(e.get("type") not in EDITS for e in self.edits):
            _load_edit_modules()
        for e in self.edits:
            if e.get("type") not in EDITS:
                raise ValueError(f"state {self.name!r}: unknown edit type {e.get('type')!r}; "
                                 f"known: {sorted(EDITS)}")
            params = {k: v for k, v in e.items() if k != "type"}
            EDITS[e["type"]](model, **params)


ANATOMICAL = ModelState("anatomical", [])


def build_model(model_path: str | Path, state: ModelState = ANATOMICAL):
    """Load the model file, apply the state's edits, initialise; return (model, sim_state)."""
    from rtsa.msk.osim import load_model

    return load_model(model_path, edit=state.apply)
