"""The import paths of sedmag 0.2, kept working for one release after the layout of 0.3.

Version 0.3 moved every module into a layer folder (README, "Architecture"): ``sedmag.simulator``
is now ``sedmag.world`` (``World`` in ``world.truth``, ``run_mission`` in
``world.mission``), ``sedmag.config`` is ``sedmag.core.config``, and so on. A program
written for 0.2 that imports an old path still runs: the old module is made on first
import, with a :class:`DeprecationWarning` that names the new home, and each of its
names is the very object of the new module. :data:`MOVED` is the whole table; the
aliases will be removed in 0.4.
"""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.machinery
import sys
import types
import warnings
from typing import Any

__all__ = ["MOVED", "install"]

_C, _P, _G = "sedmag.core.config", "sedmag.physics.", "sedmag.planning."
_O = "sedmag.planning.ordering"

#: Old module -> {name: the module that holds it now}.
MOVED: dict[str, dict[str, str]] = {
    "sedmag.config": dict.fromkeys(
        ("DEFAULT_REGION", "DroneConfig", "LAYOUTS", "LocalizationConfig", "MAX_COORDINATE_M",
         "MAX_DRONE_SENSORS", "MAX_LINKS", "MAX_SENSORS", "MAX_SIGMA_DB", "RadioConfig",
         "Scenario", "check_drone_sensors", "expected_links", "polygon_area"), _C),
    "sedmag.validation": dict.fromkeys(
        ("Interval", "OneOf", "check_fields", "check_planner_object", "check_seed",
         "declared_limits", "option_names"), "sedmag.core.validation"),
    "sedmag.radio": {**dict.fromkeys(
        ("RECEPTION_TAIL_SIGMAS", "candidate_range", "distance_from_rss", "ground_to_slant",
         "hears", "measure_distance", "measure_rss_dbm", "slant_to_ground"), _P + "radio"),
        **dict.fromkeys(("path_loss_db", "power_for_range", "range_for_power"),
                        "sedmag.core.pathloss")},
    "sedmag.energy": {**dict.fromkeys(("ENERGY_MODELS", "RotaryWing"), _C), **dict.fromkeys(
        ("check_energy_model", "leg_lengths", "paper_energy_j", "rotary_wing_energy_j"),
        _P + "energy")},
    "sedmag.localization": dict.fromkeys(
        ("can_localize", "can_localize_ragged", "line_spread", "pad_ragged", "ragged_offsets",
         "trilaterate", "trilaterate_ragged"), _P + "localization"),
    "sedmag.grid": {"BallGrid": _P + "grid"},
    "sedmag.graph": dict.fromkeys(
        ("GraphReduction", "articulation_points", "graph_reduction", "hinge_sensors",
         "local_algebraic_connectivity", "reduce_graph"), _G + "graph"),
    "sedmag.analysis": dict.fromkeys(
        ("BHH_CONSTANT", "PathModel", "expected_path_per_target", "gray_area",
         "paper_expected_path"), _G + "analysis"),
    "sedmag.ordering": dict.fromkeys(
        ("METHODS", "VisitingOrder", "exact_dft_order", "is_feasible", "lkh_open_path",
         "planned_length", "scalable_order", "visiting_order"), _O),
    "sedmag.ordering_kernels": {**dict.fromkeys(
        ("fill_tables", "make_feasible", "near_tables", "new_oracle", "nn_tour",
         "pair_distances", "shortest_path"), _O + ".oracle_kernels"),
        "improve": _O + ".tour_kernels"},
    "sedmag.deployment": {**dict.fromkeys(
        ("Deployment", "checked_deployment", "is_connected", "unit_disk_graph"),
        "sedmag.field.deployment"), **dict.fromkeys(
        ("MAX_GROWTH_DRAWS", "clustered_positions", "generate_deployment", "grown_positions",
         "growth_budget", "hotspot_positions", "uniform_positions"), "sedmag.field.generators"),
        "load_deployment": "sedmag.field.files"},
    "sedmag.regions": dict.fromkeys(
        ("equal_area_sectors", "grid_sectors", "grid_shape", "make_region", "vertices"),
        "sedmag.field.regions"),
    "sedmag.io.shipped": dict.fromkeys(
        ("SHIPPED_DEPLOYMENTS", "resolve_deployment", "shipped_path"), "sedmag.field.shipped"),
    "sedmag.simulator": {"RANGE_CLASSES": "sedmag.world.truth", "World": "sedmag.world.truth",
                         "build_deployment": "sedmag.field.build",
                         "run_mission": "sedmag.world.mission"},
    "sedmag.faults": dict.fromkeys(
        ("FaultState", "HEARTBEAT_TIMEOUT_S", "draw_faults", "faults_enabled",
         "parse_drone_failure"), "sedmag.world.faults"),
    "sedmag.results": dict.fromkeys(
        ("DroneStats", "MissionResult", "TRACE_HEADER", "TraceRow"), "sedmag.world.results"),
    "sedmag.outputs": dict.fromkeys(
        ("Output", "STAGING_PREFIX", "check_outputs", "commit_files", "recover_stale",
         "write_outputs"), "sedmag.io.commit"),
    "sedmag.io.outputs": dict.fromkeys(
        ("GEO_OUTPUTS", "mission_outputs", "save_mission"), "sedmag.io.mission_files"),
    "sedmag.plotting": dict.fromkeys(
        ("figure_png", "plot_mission", "plot_split", "plot_sweep", "save_figure"),
        "sedmag.io.plots"),
    "sedmag.experiments": {**dict.fromkeys(
        ("SweepTask", "markdown_table", "run_sweep", "summarize", "sweep_tasks"),
        "sedmag.study.sweep"), "run_task": "sedmag.study.tasks"},
}

#: Names of 0.2 that 0.3 renamed: old module -> {old name: (new module, new name)}.
RENAMED: dict[str, dict[str, tuple[str, str]]] = {
    "sedmag.results": {"write_files": ("sedmag.io.commit", "commit_files")},
}


def _attribute(old: str, name: str) -> Any:
    if name in RENAMED.get(old, {}):
        home, new = RENAMED[old][name]
    elif name in MOVED[old]:
        home, new = MOVED[old][name], name
    else:
        raise AttributeError(f"module {old!r} has no attribute {name!r} (sedmag 0.3 moved "
                             f"its names: see sedmag._compat.MOVED)")
    return getattr(importlib.import_module(home), new)


class _OldPaths(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    """Makes the old module of :data:`MOVED` on import: a module whose attributes are
    looked up in their new homes (PEP 562)."""

    def find_spec(self, fullname: str, path: Any = None,
                  target: Any = None) -> importlib.machinery.ModuleSpec | None:
        if fullname not in MOVED:
            return None
        return importlib.machinery.ModuleSpec(fullname, self)

    def create_module(self, spec: importlib.machinery.ModuleSpec) -> types.ModuleType | None:
        return None

    def exec_module(self, module: types.ModuleType) -> None:
        old = module.__name__
        homes = sorted(set(MOVED[old].values()))
        warnings.warn(f"{old} is an import path of sedmag 0.2; its names are now in "
                      f"{', '.join(homes)} (the alias goes in 0.4)", DeprecationWarning,
                      stacklevel=2)
        module.__dict__.update(__getattr__=lambda name: _attribute(old, name),
                               __all__=sorted(MOVED[old]))


def install() -> None:
    """Put the old paths on ``sys.meta_path`` (once; called by ``import sedmag``)."""
    if not any(isinstance(f, _OldPaths) for f in sys.meta_path):
        sys.meta_path.append(_OldPaths())
