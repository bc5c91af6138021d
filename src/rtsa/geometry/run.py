"""How every job that runs the geometry method runs it, in one object built once from the config.

The geometry stage's shoulders, the verification stage's virtual surgeries, sensitivity cells,
cache check and centring versions, and the uncertainty stage's refits all run the same method with
the same settings: the config's ``geometry`` section (:class:`GeometrySettings` through
``settings_from_config``), the CT bone threshold and the radiograph reader's pixel-spacing
arguments (the config's ``magnification`` spacing keys), and, when
``geometry.magnification_range_pct`` is empty, the magnification study's statistics table as the
scan range. :func:`rtsa.geometry.targets.geometry_run` builds the :class:`GeometryRun` of a config
(the workflow builds it once, workflow/rules/common.smk); every rule passes :meth:`GeometryRun.params`
and declares :attr:`GeometryRun.statistics_inputs`, and a job rebuilds it with :func:`geometry_run`
(or :func:`rtsa.geometry.job_arguments` for a shoulder of the checked sheet).

Imports nothing of the method, so that the targets modules and the Snakefile read it for free.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from rtsa.geometry.shoulder import GeometrySettings

#: the config ``magnification`` keys of the radiograph reader's pixel spacing
RADIOGRAPH_KEYS = ("spacing_tag", "spacing_fallback", "device_correction")


@dataclass(frozen=True, kw_only=True)
class GeometryRun:
    """The method's settings and reader arguments of a run (see the module doc). ``config`` is the
    config's ``geometry`` section, ``threshold_hu`` its ``bone_threshold_hu``, ``radiograph_kw``
    the reader's spacing arguments, ``statistics`` the magnification study's statistics table
    (None: the config gives the scan range); a sheet's file columns are relative to ``root``."""

    config: Mapping
    threshold_hu: float
    radiograph_kw: Mapping
    statistics: str | None = None
    root: str = "."

    @property
    def statistics_inputs(self) -> list[str]:
        """The statistics table as a rule's input (none when the config gives the range)."""
        return [self.statistics] if self.statistics else []

    def params(self) -> dict:
        """What a rule passes to its job (its ``params``; :func:`geometry_run` rebuilds the run):
        the settings, the threshold and the reader arguments. The threshold is a parameter of its
        own beside the settings that hold it, as the rules have passed it since the first results."""
        return {"settings": self.config, "threshold_hu": self.threshold_hu, "radiograph": self.radiograph_kw}

    def settings(self, **override) -> GeometrySettings:
        """The method's settings (the observed magnification range from :attr:`statistics` when
        the config leaves it empty), with ``override`` applied."""
        from rtsa.geometry.pipeline import settings_from_config

        return settings_from_config(dict(self.config), self.statistics, **override)

    def run_kw(self) -> dict:
        """The readers' keyword arguments of ``run_shoulder``, ``load_shoulder`` and ``compare_search``."""
        return {"threshold_hu": float(self.threshold_hu), "radiograph_kw": dict(self.radiograph_kw)}


def run_of_config(config: Mapping, statistics: str | None) -> GeometryRun:
    """The :class:`GeometryRun` of a whole config (its ``geometry`` and ``magnification``
    sections); ``statistics``: the magnification statistics table the run reads when the scan
    range is not configured. The one place that picks the run's values out of the config."""
    g, m = config["geometry"], config["magnification"]
    return GeometryRun(config=g, threshold_hu=g["bone_threshold_hu"], radiograph_kw={k: m[k] for k in RADIOGRAPH_KEYS},
                       statistics=None if g["magnification_range_pct"] else statistics)


def geometry_run(settings: Mapping, statistics, threshold_hu: float, *, radiograph_kw: Mapping,
                 root=".") -> GeometryRun:
    """A job's :class:`GeometryRun` from the parameters its rule passed (:meth:`GeometryRun.params`:
    ``settings``, ``threshold_hu``, ``radiograph``) and its statistics input (None or "": none)."""
    return GeometryRun(config=dict(settings), threshold_hu=float(threshold_hu), radiograph_kw=dict(radiograph_kw),
                       statistics=str(statistics) if statistics else None, root=str(root))
