# Field cache, marching cubes, incremental re-meshing, mesh and VDB export.
blot_module(polygonize)
target_link_libraries(blot_polygonize PUBLIC blot_sketch blot_blobtree TBB::tbb)
