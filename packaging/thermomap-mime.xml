<?xml version="1.0" encoding="UTF-8"?>
<!-- ThermoMap's map store: an SQLite database (docs/mapping.md, "map.tmdb"). -->
<mime-info xmlns="http://www.freedesktop.org/standards/shared-mime-info">
  <mime-type type="application/x-thermomap-map">
    <comment>ThermoMap map</comment>
    <sub-class-of type="application/vnd.sqlite3"/>
    <generic-icon name="thermomap"/>
    <glob pattern="*.tmdb"/>
  </mime-type>
</mime-info>
