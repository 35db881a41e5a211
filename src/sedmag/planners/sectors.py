"""Multi-drone missions: which sensors each drone serves, decided from what drones observe.

Nobody knows where the sensors are before the mission, so the sectors of the region
(one per drone, :func:`sedmag.field.regions.equal_area_sectors`) only say where each drone
*starts*. Which sensors it is responsible for comes from observations alone:

1. Every drone collects the (network-wide) neighbour tables, then makes first contact
   from its sector's centre and posts that beacon's replies (who heard it, at what
   measured distance) to the ground station under ``"first-contact"``.
2. Drone 0, the coordinator, gathers all the first contacts and computes the split:

   - **roots** (:func:`allocate_roots`): in drone order, each drone takes the nearest
     sensor of its first contact that no earlier drone took (eligible sensors first:
     for the reduced variant, the fixed ones);
   - **cells** (:func:`graph_cells`): every eligible sensor goes to the root nearest in
     the graph metric of the RSS-estimated link lengths (one multi-source Dijkstra).
     A cell is a subtree of the shortest-path forest from the roots, so it is connected
     and contains its root; a sensor on a sector border belongs to exactly one cell.
     Sensors that are not eligible (removed by the reduction) follow their nearest
     eligible neighbour;
   - optionally **balancing** (:mod:`sedmag.planners.balancing`);
   - **repair** (:func:`repair_cells`): any part of a cell cut off from its root (after
     balancing, say) joins the neighbouring cell it has the most links with, so no
     sensor is dropped.

   It posts the result under ``"assignment"``; the other drones gather it. A drone then
   flies its planner's mission over its own cell only.

Everything a drone learns from another comes through the ground station, so the
conformance check records and replays it like any observation. With one drone nothing
is posted and the planners behave exactly as single-drone SEDMAG.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Generator
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import connected_components, dijkstra

from sedmag.planners.base import DroneControl
from sedmag.protocol import Action, BeaconHeard, Gather, Mailbox, Observation, Post

__all__ = [
    "SectorAssignment",
    "allocate_roots",
    "graph_cells",
    "repair_cells",
    "follow_nearest",
    "split_sensors",
    "claim_sensors",
    "reachable_from",
    "reassign_lost",
]

#: ``balance(links, owner, roots, eligible) -> (owner, facts)``: a balancing step.
Balancer = Callable[[csr_matrix, np.ndarray, list[int | None], np.ndarray],
                    tuple[np.ndarray, dict[str, Any]]]


@dataclass(frozen=True, eq=False)
class SectorAssignment:
    """The split of the sensors among drones.

    Attributes
    ----------
    owner : (N,) int, the drone responsible for each sensor (-1: none).
    roots : each drone's root sensor index (None for a drone that found no sensor).
    facts : what the split reports: targets per cell before and after balancing
        (``cells_initial``, ``cells``), each sensor's drone before and after
        (``owner_initial``, ``owner``, by sensor index), the balancing's predicted times
        and moves, and how many sensors the repair moved.
    """

    owner: np.ndarray
    roots: tuple[int | None, ...]
    facts: dict[str, Any] = field(default_factory=dict)

    def mine(self, drone: int) -> np.ndarray:
        """Indices of the sensors ``drone`` serves."""
        return np.flatnonzero(self.owner == drone)


def allocate_roots(contacts: list[tuple[np.ndarray, np.ndarray] | None],
                   eligible: np.ndarray) -> list[int | None]:
    """Each drone's root, in drone order: the nearest replier of its first contact not
    yet taken, eligible repliers first; None when all its repliers are taken.

    ``contacts[i]`` is drone ``i``'s (sensor indices, measured distances), or None.
    """
    taken: set[int] = set()
    roots: list[int | None] = []
    for contact in contacts:
        root = None
        if contact is not None:
            sensors, distances = (np.asarray(c) for c in contact)
            order = np.lexsort((sensors, distances))
            ranked = [int(s) for s in sensors[order] if int(s) not in taken]
            preferred = [s for s in ranked if eligible[s]]
            pool = preferred or ranked
            root = pool[0] if pool else None
        if root is not None:
            taken.add(root)
        roots.append(root)
    return roots


def graph_cells(links: csr_matrix, roots: list[int | None], eligible: np.ndarray) -> np.ndarray:
    """(N,) owner of each sensor: the drone whose root is nearest in the graph metric over
    the eligible sensors; other sensors follow their nearest eligible neighbour; -1 for
    sensors no root reaches (see :func:`repair_cells`)."""
    n = links.shape[0]
    owner = np.full(n, -1, dtype=np.int64)
    starts = [(d, r) for d, r in enumerate(roots) if r is not None]
    if not starts:
        return owner
    idx = np.flatnonzero(eligible)
    local = np.full(n, -1, dtype=np.int64)
    local[idx] = np.arange(idx.size)
    sub = links[idx][:, idx]
    drone_of_local = {int(local[r]): d for d, r in starts}
    _, _, sources = dijkstra(sub, directed=False, indices=sorted(drone_of_local),
                             min_only=True, return_predecessors=True)
    reached = sources >= 0
    owner[idx[reached]] = [drone_of_local[int(s)] for s in sources[reached]]
    return follow_nearest(links, owner, eligible)


def follow_nearest(links: csr_matrix, owner: np.ndarray, eligible: np.ndarray) -> np.ndarray:
    """Give each sensor that is not eligible the owner of its nearest (by estimated link
    length) owned eligible neighbour; -1 when it has none."""
    owner = owner.copy()
    for v in np.flatnonzero(~eligible).tolist():
        nbrs = links.indices[links.indptr[v]:links.indptr[v + 1]]
        lengths = links.data[links.indptr[v]:links.indptr[v + 1]]
        ok = eligible[nbrs] & (owner[nbrs] >= 0)
        owner[v] = owner[nbrs[ok][np.argmin(lengths[ok])]] if ok.any() else -1
    return owner


def repair_cells(links: csr_matrix, owner: np.ndarray, roots: list[int | None],
                 eligible: np.ndarray) -> tuple[np.ndarray, int]:
    """Make every cell's eligible part connected and rooted: a part cut off from its
    root (or a sensor no root reached) joins the adjacent cell it has the most links
    with. Returns the repaired owner array and the number of sensors moved."""
    owner = owner.copy()
    moved = 0
    n = links.shape[0]
    for _ in range(n + 1):
        stray = _stray_parts(links, owner, roots, eligible)
        if not stray:
            break
        progress = False
        for part in stray:
            nbr_owner = _neighbour_owners(links, part, owner)
            if nbr_owner is None:
                continue
            owner[part] = nbr_owner
            moved += part.size
            progress = True
        if not progress:
            break
    for v in np.flatnonzero(~eligible & (owner < 0)).tolist():
        nbrs = links.indices[links.indptr[v]:links.indptr[v + 1]]
        known = nbrs[owner[nbrs] >= 0]
        if known.size:
            owner[v] = owner[known[0]]
            moved += 1
    return owner, moved


def _stray_parts(links: csr_matrix, owner: np.ndarray, roots: list[int | None],
                 eligible: np.ndarray) -> list[np.ndarray]:
    """Connected parts of cells (eligible sensors) that do not hold their cell's root,
    and eligible sensors with no owner."""
    parts = []
    unowned = np.flatnonzero(eligible & (owner < 0))
    if unowned.size:
        parts.append(unowned)
    for drone in np.unique(owner[eligible & (owner >= 0)]).tolist():
        members = np.flatnonzero(eligible & (owner == drone))
        count, labels = connected_components(links[members][:, members], directed=False)
        if count <= 1 and roots[drone] is not None and owner[roots[drone]] == drone:
            continue
        root = roots[drone]
        keep = labels[np.searchsorted(members, root)] if root is not None and \
            owner[root] == drone else -1
        parts.extend(members[labels == c] for c in range(count) if c != keep)
    return parts


def _neighbour_owners(links: csr_matrix, part: np.ndarray, owner: np.ndarray) -> int | None:
    """The other cell with the most links into ``part`` (lowest drone on ties)."""
    inside = np.zeros(owner.shape[0], dtype=bool)
    inside[part] = True
    rows = np.repeat(np.arange(owner.shape[0]), np.diff(links.indptr))
    cols = links.indices
    crossing = inside[rows] & ~inside[cols] & (owner[cols] >= 0)
    if not crossing.any():
        return None
    counts = np.bincount(owner[cols[crossing]])
    return int(np.argmax(counts))


def reachable_from(links: csr_matrix, root: int) -> np.ndarray:
    """Indices (ascending) of the sensors connected to ``root`` in the neighbour graph:
    all of them on a connected field; without the silent or cut-off ones otherwise
    (dead sensors, :mod:`sedmag.world.faults`), which no traversal from ``root`` can reach."""
    count, labels = connected_components(links, directed=False)
    if count == 1:
        return np.arange(links.shape[0])
    return np.flatnonzero(labels == labels[root])


def reassign_lost(links: csr_matrix, owner: np.ndarray, lost: tuple[int, ...]) -> np.ndarray:
    """The owners after drones ``lost`` dropped out: each of their sensors goes to the
    surviving drone whose cell is nearest to it in the graph metric of the estimated link
    lengths (one multi-source Dijkstra from every surviving drone's sensors). A pure
    function of the split and the lost set, so every survivor computes the same; a sensor
    no survivor's cell reaches keeps its lost owner."""
    owner = np.asarray(owner, dtype=np.int64).copy()
    orphan = np.isin(owner, list(lost))
    sources = np.flatnonzero(~orphan & (owner >= 0))
    if not orphan.any() or sources.size == 0:
        return owner
    _, _, nearest = dijkstra(links, directed=False, indices=sources, min_only=True,
                             return_predecessors=True)
    take = np.flatnonzero(orphan & (nearest >= 0))
    owner[take] = owner[nearest[take]]
    return owner


def split_sensors(links: csr_matrix, contacts: list[tuple[np.ndarray, np.ndarray] | None],
                  eligible: np.ndarray, balance: Balancer | None = None) -> SectorAssignment:
    """The coordinator's computation (module notes, step 2), a pure function of the
    neighbour tables and the drones' first contacts."""
    eligible = np.asarray(eligible, dtype=bool).copy()
    roots = allocate_roots(contacts, eligible)
    for r in roots:
        if r is not None:
            eligible[r] = True
    owner = graph_cells(links, roots, eligible)
    facts: dict[str, Any] = {"cells_initial": _cell_sizes(owner, eligible, len(roots)),
                             "owner_initial": owner.tolist()}
    if balance is not None:
        t0 = time.perf_counter()
        owner, balance_facts = balance(links, owner, list(roots), eligible)
        owner = follow_nearest(links, owner, eligible)
        facts.update(balance_facts, balance_time_s=time.perf_counter() - t0)
    owner, repaired = repair_cells(links, owner, list(roots), eligible)
    facts.update(cells=_cell_sizes(owner, eligible, len(roots)), repaired=repaired,
                 owner=owner.tolist())
    return SectorAssignment(owner, tuple(roots), facts)


def _cell_sizes(owner: np.ndarray, eligible: np.ndarray, drones: int) -> list[int]:
    """Targets (eligible sensors) per drone."""
    return np.bincount(owner[eligible & (owner >= 0)], minlength=drones).tolist()


def claim_sensors(drone: DroneControl, links: csr_matrix, heard: BeaconHeard | None,
                  eligible: np.ndarray, balance: Balancer | None = None) -> Generator[
                      Action, Observation, SectorAssignment]:
    """The ground-station exchange of the module notes, for one drone of a multi-drone
    mission: post the first contact, and either compute and post the split (drone 0)
    or wait for it."""
    brief = drone.brief
    contact = None if heard is None else {
        "sensors": heard.sensors.tolist(), "distances": heard.ground_distances_m.tolist()}
    yield Post("first-contact", contact)
    if brief.drone == 0:
        mail = yield Gather("first-contact", brief.drone_count)
        assert isinstance(mail, Mailbox)
        contacts = [_contact(mail.from_drone(i)) for i in range(brief.drone_count)]
        split = split_sensors(links, contacts, eligible, balance)
        # wall times stay with the coordinator: a message is part of what others observe
        shared = {k: v for k, v in split.facts.items() if not k.endswith("_time_s")}
        yield Post("assignment", {"owner": split.owner.tolist(), "roots": list(split.roots),
                                  "facts": shared})
        return split
    mail = yield Gather("assignment", 1)
    assert isinstance(mail, Mailbox)
    if not mail.messages:  # the coordinator was lost before it posted: compute it here
        mail = yield Gather("first-contact", brief.drone_count)
        assert isinstance(mail, Mailbox)
        contacts = [_contact(mail.from_drone(i)) for i in range(brief.drone_count)]
        return split_sensors(links, contacts, eligible, balance)
    message = mail.messages[0]
    return SectorAssignment(np.asarray(message["owner"], dtype=np.int64),
                            tuple(message["roots"]), dict(message["facts"]))


def _contact(message: Any) -> tuple[np.ndarray, np.ndarray] | None:
    if not message:
        return None
    return (np.asarray(message["sensors"], dtype=np.int64),
            np.asarray(message["distances"], dtype=float))
