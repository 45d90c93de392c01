# core/mapping: colormaps, thermographic point map, meshing, map store and exporters.
set(_mapping_deps tm_geometry)
if(TARGET tm_io)
  list(APPEND _mapping_deps tm_io)
endif()
thermomap_add_module(mapping
  SOURCES
    src/colormap.cpp
  DEPS ${_mapping_deps})
