"""File formats: shipped deployments, GeoJSON and map projection, flight files (MAVLink
WPL, QGroundControl plan, KML), the interactive HTML viewer.

Each module renders to text or bytes and never writes: files are written together, at
the end, by :func:`sedmag.io.commit.commit_files`. Nothing here depends on the reception
model or on a planner: every writer reads only a :class:`~sedmag.world.results.MissionResult`
(its trace, region and per-sensor arrays).
"""
