"""Input and output: DEM readers, mission export (QGC, MAVLink WPL, GeoJSON, KML), atomic files, CLI arguments."""
