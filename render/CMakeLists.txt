# Embree ray tracing of meshes and exact fields, picking (filled by the renderer issue).
blot_interface_module(render)
target_link_libraries(blot_render INTERFACE blot_polygonize)
