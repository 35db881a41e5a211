"""Static-path baselines: the drone flies a fixed route and beacons at fixed points.

A static path ignores the sensors entirely: it depends only on the region polygon and a
``resolution`` (m), so its energy does not depend on the density (paper Fig. 8) and some
sensors may end with too few or collinear beacons (paper Fig. 5). Definitions are ours,
built from the original papers' descriptions (see ``docs/baselines.md``):

* **Z-curve / Z-power** (Rezazadeh et al., IEEE Sensors J. 14(9), 2014; SEDMAG ref. [13]):
  the bounding box is split into quadrants recursively until a cell's sides are at most
  ``resolution``; the drone visits the cell centres in Z (Morton) order. Z-power's
  transmit-power rule (:func:`zpower_ranges`): at each beacon point the drone uses the
  least power whose range reaches the previous and the next beacon point on the curve,
  never less than the default beacon range.
* **SCAN** (Koutsonikolas, Das, Hu, Computer Communications 30(13), 2007): lines parallel
  to x, ``resolution`` apart at most, joined at the ends (boustrophedon). **Double-SCAN**:
  SCAN along x, then along y.
* **HILBERT** (same paper): the order-``n`` Hilbert curve through the centres of the
  ``4**n`` cells of the bounding box, cell sides at most ``resolution``.
* **CIRCLES** (Huang and Zaruba, 2007): concentric circles about the region's centroid,
  radii ``(k - 1/2) resolution``, each a regular polygon with sides at most
  ``resolution``, joined by radial steps.
* **LMAT** (Han et al., 2013): the vertices of a lattice of equilateral triangles of side
  ``resolution``, row by row (boustrophedon); every sensor inside a triangle hears its
  three vertices, which are never collinear.

Every route is built on the polygon's bounding box and then fitted to the polygon
(:func:`clip_route`): design points outside it are moved to the nearest point of the
polygon, and the pieces of the route outside it are replaced by walks along its boundary,
so the drone never leaves its sector. Route construction is pure (functions returning
``(K, 2)`` arrays of waypoints, m); the planners only fly the result.

Modules: one per route family (``curves``: Z-curve and HILBERT, ``scans``, ``circles``,
``lmat``), ``geometry`` (fitting a route to its polygon), ``beacons`` (where and at what
power a route beacons, and its flight) and ``planners`` (the registry's dataclasses).
"""

from sedmag.planners.static.beacons import BEACON_MODES, beacon_schedule, zpower_ranges
from sedmag.planners.static.circles import circles_route
from sedmag.planners.static.curves import (
    hilbert_order,
    hilbert_route,
    morton_order,
    quadtree_depth,
    zcurve_route,
)
from sedmag.planners.static.geometry import clip_route, route_length, snap_points
from sedmag.planners.static.lmat import lmat_lattice, lmat_route
from sedmag.planners.static.planners import (
    CirclesPlanner,
    DoubleScanPlanner,
    HilbertPlanner,
    LmatPlanner,
    ScanPlanner,
    ZcurvePlanner,
)
from sedmag.planners.static.scans import double_scan_route, scan_route

__all__ = [
    "BEACON_MODES",
    "ZcurvePlanner",
    "ScanPlanner",
    "DoubleScanPlanner",
    "HilbertPlanner",
    "CirclesPlanner",
    "LmatPlanner",
    "zcurve_route",
    "scan_route",
    "double_scan_route",
    "hilbert_route",
    "circles_route",
    "lmat_route",
    "lmat_lattice",
    "clip_route",
    "snap_points",
    "route_length",
    "beacon_schedule",
    "zpower_ranges",
    "morton_order",
    "hilbert_order",
    "quadtree_depth",
]
