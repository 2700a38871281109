# Strokes -> variational curves -> 2D templates (filled by the sketch-pipeline issue).
blot_interface_module(sketch)
target_link_libraries(blot_sketch INTERFACE blot_blobtree)
