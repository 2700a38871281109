# Field cache, marching cubes, incremental re-meshing, export (filled by the polygonizer issue).
blot_interface_module(polygonize)
target_link_libraries(blot_polygonize INTERFACE blot_sketch)
