# Particle-based pen-and-ink rendering: particles on the field, silhouettes, strokes, SVG.
blot_module(npr)
target_link_libraries(blot_npr PUBLIC blot_render blot_view blot_blobtree TBB::tbb)
