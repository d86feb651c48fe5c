"""Rendering, apart from planning: what people and autopilots read.

* :mod:`.plots`: figures of walks, missions and teams (matplotlib);
* :mod:`.missionfile`: mission files an autopilot loads (QGroundControl ``.plan``, WPL ``.waypoints``, GeoJSON,
  KML), checked before they are written (on the globe, finite, times increasing);
* :mod:`.htmlmap`: one offline HTML map per result (Leaflet inlined from ``static/``).

Planning (``planning/``) computes walks and missions; this package only draws and writes them.
"""
