"""The field layer: where the sensors are, and nothing else.

Deployments (true positions, :mod:`~sedmag.field.deployment`), the random layouts
(:mod:`~sedmag.field.generators`), deployment files (:mod:`~sedmag.field.files`, text;
:mod:`~sedmag.field.geojson`, GeoJSON), fields shipped by name
(:mod:`~sedmag.field.shipped`), region polygons and sectors
(:mod:`~sedmag.field.regions`), the geographic frame (:mod:`~sedmag.field.frame`), and
:func:`~sedmag.field.build.build_deployment`, which turns a scenario into a field. It
builds on the core and physics layers; the world reads it, planners never do.
"""
