# Embree ray tracing of meshes and exact fields, shading, picking, PNG output.
blot_module(render)
find_package(embree 3.0 REQUIRED)
find_package(PNG REQUIRED)
# Embree and libpng stay out of the public headers.
target_link_libraries(blot_render PUBLIC blot_polygonize blot_view blot_blobtree TBB::tbb PRIVATE embree PNG::PNG)
