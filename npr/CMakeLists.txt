# Particle-based pen-and-ink rendering (filled by the pen-and-ink issue).
blot_interface_module(npr)
target_link_libraries(blot_npr INTERFACE blot_render)
